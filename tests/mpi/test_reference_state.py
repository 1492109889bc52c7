"""The d80d923 reference state on 2 and 3 ranks, to round-off (tests/physics/
test_reference_state.py runs it on 1 and says why round-off)."""

from tests.physics.test_reference_state import test_state_is_that_of_d80d923_to_round_off  # noqa: F401

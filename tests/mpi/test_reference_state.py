"""The d80d923 reference state on 2 and 3 ranks (tests/physics/test_reference_state.py runs
it on 1)."""

from tests.physics.test_reference_state import test_state_is_bitwise_that_of_d80d923  # noqa: F401

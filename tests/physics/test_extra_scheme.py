"""The extra scheme on one rank (tests/mpi/test_extra_scheme.py runs it on 2 and 3)."""

from tests.mpi.test_extra_scheme import (  # noqa: F401
    test_extra_scheme_runs_the_standing_wave_on_any_rank_count,
)

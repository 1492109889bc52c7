"""A kernel compilation that fails on one rank ends every rank with the same error."""

import pytest
from mpi4py import MPI

from pulph.warmup import warm_up


class FailsOn:
    """A scheme stand-in whose warm-up (its loops' compilation) fails on one rank."""

    def __init__(self, rank):
        self.rank = rank

    def warm_up(self):
        if MPI.COMM_WORLD.Get_rank() == self.rank:
            raise ValueError("no cache for you")


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize("rank", [0, 1])
def test_a_rank_that_fails_to_compile_stops_them_all(rank):
    with pytest.raises(RuntimeError, match=f"rank {rank}: ValueError: no cache for you"):
        warm_up(MPI.COMM_WORLD, [FailsOn(rank)])

"""Named argument groups of the Numba loops.

A loop takes a few of these instead of a long positional list: the neighbourhood
(``Pairs``), the particle state (``Particles``) and, per scheme, a group of the fields it
reads, a group of scalar coefficients and a group of outputs (defined beside the loops).
Numba compiles a namedtuple as a typed record, so the grouping costs nothing in the loops.
Row layout (owned rows first, then halo, then ghosts): pulph/state.py.
"""

from __future__ import annotations

from collections import namedtuple

# n_own : owned rows (the rows a loop writes); start int64[n_own + 1], index int64[...] :
# CSR neighbour lists (neighbours of i are index[start[i]:start[i+1]], in global-key
# order); h : smoothing length [m]
Pairs = namedtuple("Pairs", "n_own start index h")

# pos, vel float64[n, 2] [m, m/s]; rho float64[n] [kg/m^3]; mass float64[n] [kg/m], every row
Particles = namedtuple("Particles", "pos vel rho mass")

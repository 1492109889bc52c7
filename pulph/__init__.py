"""pulph: ULPH-ESDT and delta-plus-SPH for free-surface flows, MPI-parallel.

The Python API (pulph/api.py) is here without importing MPI until it is used::

    import pulph
    res = pulph.run("standing_wave", re=2500, scheme="ulph-esdt", steps=50)
"""

_API = ("run", "open_run", "Result", "RunError")
__all__ = list(_API)


def __getattr__(name):  # the API's names, imported on first use (mpi4py is heavy)
    if name in _API:
        from pulph import api

        return getattr(api, name)
    raise AttributeError(f"module 'pulph' has no attribute {name!r}")

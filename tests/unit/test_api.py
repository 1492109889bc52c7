"""The Python API (pulph/api.py) gives the command line's results: the same diagnostics
and snapshots, bit for bit, from the same case, parameters and options."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
PARAMS = {"dx": 0.05, "length": 1.0, "re": 2500.0}


def test_the_api_gives_the_command_lines_diagnostics(tmp_path):
    import pulph

    cli_out = tmp_path / "cli"
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    sets = [a for k, v in PARAMS.items() for a in ("--set", f"{k}={v}")]
    res = subprocess.run([sys.executable, "-m", "pulph", "standing_wave", *sets, "--set",
                          "scheme=ulph-esdt", "--scheme", "m_iso=0", "--steps", "50",
                          "--out", str(cli_out)], cwd=ROOT, env=env, capture_output=True,
                         text=True, timeout=180)
    assert res.returncode == 0, res.stderr

    api = pulph.run("standing_wave", scheme="ulph-esdt", options={"m_iso": 0.0}, steps=50,
                    out=tmp_path / "api", **PARAMS)
    ref = pulph.open_run(cli_out)
    a, b = api.diagnostics, ref.diagnostics
    assert set(a) == set(b)
    for k in a:
        if k not in ("wall_time", "config"):
            assert np.array_equal(a[k], b[k]), k
    assert len(a["time"]) > 2 and a["config"] == b["config"]
    assert api.snapshots() == ref.snapshots() and api.snapshots()[-1][1] == 50
    sa, sb = api.snapshot(), ref.snapshot(step=50)
    for k in ("id", "position", "velocity", "density", "mass", "pressure", "class"):
        assert np.array_equal(sa[k], sb[k]), k
    assert np.all(np.diff(sa["id"]) > 0) and sa["step"] == 50
    assert api.snapshot(t=0.0)["step"] == 0
    assert api.plot().is_file() and api.view(field="vorticity").is_file()
    assert api.config["scheme"]["name"] == "ulph-esdt"


def test_api_errors():
    import pulph
    from pulph.config import ConfigError

    with pytest.raises(ConfigError, match="unknown parameter 'dxx'"):
        pulph.run("standing_wave", dxx=1.0)
    with pytest.raises(ConfigError, match="no diagnostics.h5"):
        pulph.open_run(ROOT / "tests" / "data")
    with pytest.raises(AttributeError):
        pulph.nothing_here  # noqa: B018


def test_to_xarray_holds_the_diagnostics(tmp_path):
    """Only where xarray is installed (pulph does not need it)."""
    xr = pytest.importorskip("xarray")
    import pulph

    res = pulph.run("standing_wave", steps=10, out=tmp_path / "run", **PARAMS)
    ds, d = res.to_xarray(), res.diagnostics
    assert isinstance(ds, xr.Dataset) and ds["time"].attrs["units"] == "s"
    assert np.array_equal(ds["mechanical_energy"].values, d["mechanical_energy"])
    assert ds["elevation"].dims == ("time", "probe") and ds.attrs["E0"] == d["E0"]


def test_without_xarray_to_xarray_says_what_to_install(tmp_path, monkeypatch):
    import builtins

    import pulph

    real = builtins.__import__

    def no_xarray(name, *a, **k):
        if name == "xarray":
            raise ImportError("No module named 'xarray'")
        return real(name, *a, **k)

    res = pulph.run("standing_wave", steps=2, out=tmp_path / "run", **PARAMS)
    monkeypatch.setattr(builtins, "__import__", no_xarray)
    with pytest.raises(ImportError, match="pip install xarray"):
        res.to_xarray()

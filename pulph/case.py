"""The case API: what a case file in ``cases/`` declares and how it is loaded.

A case file defines

* ``Params``: a frozen dataclass whose fields are made with :func:`pulph.config.param`
  (unit, default, valid range); only these can be changed with ``--set``;
* ``build(params) -> Case``: the domain, boundaries, fluid region, initial fields,
  physics and scheme options, end time and output intervals;
* a module docstring whose first line is the one-line description (``--list``).

See ``cases/README.md`` for a worked example.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pulph.config import ConfigError, param, resolve, split_pairs

CASES_DIR = Path(__file__).resolve().parent.parent / "cases"
SCHEMES = ("delta-plus-sph", "ulph-esdt", "ulph")
VISCOUS_FORMS = ("mc", "laplacian")
# ULPH vicinity shift: "chi" (seed Eq. 6 as printed), "tangent" (projected on the surface
# tangent, as delta-plus-SPH does), "none" (not shifted), "full" (inner formula, projected)
VICINITY_SHIFTS = ("chi", "tangent", "none", "full")
# ULPH Eq. 9 fluxes: "sum" as printed, "surface" = difference form (j - i) on free-surface
# and vicinity rows, "diff" = difference form on every row
SHIFT_FLUXES = ("sum", "surface", "diff")
# ULPH velocity diffusion pairs left out: "none", "free" = pairs with a free-surface
# particle, "surface" = pairs with a free-surface or vicinity particle
DELTA_U_SKIPS = ("none", "free", "surface")
# per-scheme defaults of the options that differ (Scheme.make)
_ULPH_DEFAULTS = {"cfl": 1.0, "shift_n": 0.4, "mass_flux": True, "delta_u": 0.01,
                  "delta_u_skip": "free"}
SCHEME_DEFAULTS = {"delta-plus-sph": {"cfl": 1.5, "shift_n": 4.0, "mass_flux": False,
                                      "delta_u": 0.0, "delta_u_skip": "none"},
                   "ulph-esdt": dict(_ULPH_DEFAULTS), "ulph": dict(_ULPH_DEFAULTS)}
SIDES = ("left", "right", "bottom", "top")
KINDS = ("periodic", "slip", "noslip", "open")
LATTICES = ("square", "hex")


@dataclass(frozen=True)
class Scheme:
    """Scheme name and options (reference numerics.md §3, §8).

    Cases set these from their own parameters; ``--scheme KEY=VALUE`` on the command line
    overrides any field afterwards (checked against the ranges declared here).
    """

    name: str = param("delta-plus-sph", "", "numerical scheme", choices=SCHEMES)
    h_dx: float = param(2.0, "-", "smoothing length over particle spacing", lo=1.0, hi=3.0)
    cfl: float = param(1.5, "-", "acoustic CFL number, dt = cfl h / c0", lo=0.05, hi=2.0)
    delta: float = param(0.1, "-", "density diffusion coefficient", lo=0.0, hi=1.0)
    delta_u: float = param(0.0, "-", "ULPH: velocity diffusion coefficient (not in the seed; "
                           "0 = off)", lo=0.0, hi=1.0)
    delta_u_skip: str = param("none", "", "ULPH: velocity diffusion pairs left out (with a "
                              "free-surface particle, or with a surface or vicinity one)",
                              choices=DELTA_U_SKIPS)
    shifting: bool = param(True, "", "particle shifting (and its consistent terms)")
    shift_r: float = param(0.2, "-", "anti-clumping amplitude R", lo=0.0, hi=10.0)
    shift_n: float = param(4.0, "-", "anti-clumping exponent n", lo=0.0, hi=10.0)
    shift_ma: float = param(0.0, "-", "fixed shifting Mach number; 0 = max speed / c0",
                            lo=0.0, hi=1.0)
    shift_cap: float = param(0.0, "-", "limit |du| to shift_cap * U_max; 0 = no limit",
                             lo=0.0, hi=100.0)
    u_div_du: bool = param(True, "", "include -u (div du) in momentum (§2.9)")
    free_surface: bool = param(True, "", "free-surface detection (where there is one)")
    viscous: str = param("mc", "", "ULPH viscous form", choices=VISCOUS_FORMS)
    m_prime: bool = param(False, "", "ULPH: diagonal M' (Eq. 5) on free-surface and vicinity "
                          "rows")
    m_iso: float = param(0.5, "-", "ULPH: operator matrix (1 - m_iso) M^-1 + m_iso (2/tr M) I; "
                         "0 = Eq. 4 as printed (docs/ulph_study.md Part 4)", lo=0.0,
                         hi=1.0)
    grad_full: bool = param(True, "", "ULPH: full M^-1 (not M') for <grad rho> in the diffusion")
    shift_flux: str = param("diff", "", "ULPH form of <div(rho du)>, <div(u du)>: sum form, "
                            "difference form near the surface, or everywhere",
                            choices=SHIFT_FLUXES)
    strict_inner: bool = param(True, "", "ULPH: ESDT shifting only where i and all its "
                               "neighbours are inner")
    vicinity_shift: str = param("none", "", "ULPH vicinity shift", choices=VICINITY_SHIFTS)
    surface_normal: bool = param(False, "", "vicinity normals from the free-surface neighbours")
    freeze_free: bool = param(False, "", "ULPH study switch: drho/dt = 0 on free-surface rows")
    phi_sph: bool = param(False, "", "ULPH: SPH kernel-gradient weight in the diffusion")
    mass_flux: bool = param(False, "", "ULPH: ALE mass flux of the shifting, dm/dt = V "
                            "<div(rho du)> (not in the seed; docs/ulph_study.md Part 5)")
    # 2/tr(M) I instead of M^-1 in div u and div du breaks the energy pairing with the
    # Eq. 4 pressure gradient (docs/ulph_study.md), hence off
    diag_div: bool = param(False, "", "ULPH: diagonal-average M in div u and div du")

    @classmethod
    def make(cls, name: str, cfl: float = 0.0, shift_n: float = -1.0, **kw) -> Scheme:
        """The scheme ``name`` with its own defaults where cfl <= 0 or shift_n < 0.

        Measured defaults (docs/ulph_study.md): delta-plus-SPH CFL 1.5 and n = 4 (Sun et
        al. 2019); the ULPH schemes CFL 1.0 (Part 7: 1.5 gives the standing wave's errors of
        1.0 to 2-3 digits, but the dam break blows up within 8 steps at 1.5 at its free-surface
        corner, against 0.3-0.4 s at 1.0) and n = 0.4 as the seed's Eq. 7 prints it
        (n = 4 is unstable at h = 1.35dx, dx = H/100), with the mass flux of the shifting
        (Part 5: without it the shifted particles carry their mass across the fluid, and Em
        drifts by 0.003 E0 per period at Re = 2500) and the velocity diffusion delta_u = 0.01
        (Part 5: without it the inviscid wave feeds grid-scale noise and loses 3 % of its
        energy per period; with it 0.3 %), left out on the pairs with a free-surface
        particle (Part 6: there the truncated support's first-order <grad u> makes it act on
        the wave itself; 0.24 % per period).
        """
        d = SCHEME_DEFAULTS.get(name, SCHEME_DEFAULTS["delta-plus-sph"])
        for key in ("mass_flux", "delta_u", "delta_u_skip"):
            kw.setdefault(key, d[key])
        return cls(name=name, cfl=cfl if cfl > 0 else d["cfl"],
                   shift_n=shift_n if shift_n >= 0 else d["shift_n"], **kw)

    @property
    def is_ulph(self) -> bool:
        return self.name in ("ulph-esdt", "ulph")


@dataclass
class Case:
    """A fully specified run. Lengths in m, times in s, SI units throughout.

    ``fluid(x, y)`` returns a bool array: which lattice points (spacing dx, offset dx/2
    from ``lo``) are fluid. ``velocity(x, y)`` returns (u, v) and ``pressure(x, y)`` p
    [Pa] of the initial state. ``boundaries`` maps each side to one of ``KINDS``.
    """

    name: str
    lo: tuple[float, float]
    hi: tuple[float, float]
    dx: float
    fluid: Callable
    velocity: Callable
    pressure: Callable
    boundaries: dict[str, str]
    scheme: Scheme
    c0: float
    rho0: float = 1000.0
    nu: float = 0.0  # kinematic viscosity [m^2/s], 0 = inviscid
    gravity: tuple[float, float] = (0.0, -9.81)
    t_end: float = 1.0
    diag_interval: float = 0.01
    snapshot_interval: float = 0.0  # 0 = only the initial and final states
    period: float | None = None  # a characteristic period for reporting [s]
    reference: Callable | None = None  # t -> reference Em/E0, for the end-of-run table
    # t_end -> dict of reference histories: "time" [s], "kinetic" and "mechanical" (Ek/E0,
    # Em/E0) and "elevation" [m] float64[nt, len(probes)] (for plots and error tables)
    reference_curves: Callable | None = None
    # x [m] of the free-surface elevation probes (diagnostics "elevation"; needs a free
    # surface)
    probes: tuple = ()
    # the largest |u|/c0 the flow is expected to reach: it sizes the halo, within which the
    # neighbour skin follows the actual speed each step (a faster flow stops the run)
    mach: float = 0.1
    params: object = None
    # how the case was named: a name in cases/ or the absolute path of a case file (what
    # --resume rebuilds it from)
    source: str = ""
    # parameters that only schedule the run (its end, sampling, snapshots): the ones
    # --resume may change (the case module's RUN_CONTROL)
    run_control: tuple = ()
    extra: dict = field(default_factory=dict)
    # initial particle arrangement: "square" (spacing dx) or "hex" (rows alternately
    # offset by half a spacing, cell area ~ dx^2; stable under pressure at h = 1.35dx)
    lattice: str = "square"

    def validate(self) -> None:
        """Raise ConfigError for an inconsistent case."""
        if not 0.0 < self.mach < 1.0:
            raise ConfigError(f"mach={self.mach:g} must be in (0, 1): the largest |u|/c0 "
                              "the flow is expected to reach")
        if self.scheme.name not in SCHEMES:
            raise ConfigError(f"unknown scheme {self.scheme.name!r}; valid: "
                              + ", ".join(SCHEMES))
        if self.scheme.delta_u > 0 and not self.scheme.is_ulph:
            raise ConfigError(f"delta_u is a ULPH option, not one of {self.scheme.name}; valid: "
                              "delta_u=0, or scheme ulph-esdt or ulph")
        if self.scheme.mass_flux and not self.scheme.is_ulph:
            raise ConfigError(f"mass_flux is a ULPH option, not one of {self.scheme.name}; valid: "
                              "mass_flux=0, or scheme ulph-esdt or ulph")
        if self.scheme.vicinity_shift not in VICINITY_SHIFTS:
            raise ConfigError(f"unknown vicinity shift {self.scheme.vicinity_shift!r}; valid: "
                              + ", ".join(VICINITY_SHIFTS))
        if self.scheme.viscous not in VISCOUS_FORMS:
            raise ConfigError(f"unknown viscous form {self.scheme.viscous!r}; valid: "
                              + ", ".join(VISCOUS_FORMS))
        for side in SIDES:
            kind = self.boundaries.get(side)
            if kind not in KINDS:
                raise ConfigError(f"boundary {side}={kind!r}; valid: " + ", ".join(KINDS))
        for a, b in (("left", "right"), ("bottom", "top")):
            if (self.boundaries[a] == "periodic") != (self.boundaries[b] == "periodic"):
                raise ConfigError(f"boundaries {a} and {b} must both be periodic or neither")
        if self.boundaries["bottom"] == "periodic":
            raise ConfigError("periodic y is not supported; slabs are cut along x only")
        if self.boundaries["left"] == "open":
            raise ConfigError("open x sides are not supported; use periodic, slip or noslip")
        if not (self.dx > 0):
            raise ConfigError(f"dx={self.dx} must be > 0")
        if self.lattice not in LATTICES:
            raise ConfigError(f"unknown lattice {self.lattice!r}; valid: " + ", ".join(LATTICES))
        if self.hi[0] - self.lo[0] < 4 * self.dx or self.hi[1] - self.lo[1] < 2 * self.dx:
            raise ConfigError(f"dx={self.dx} is too large for the domain")
        if self.c0 <= 0 or self.rho0 <= 0 or self.nu < 0 or self.t_end <= 0:
            raise ConfigError("c0, rho0 and t_end must be > 0 and nu >= 0")

    @property
    def h(self) -> float:
        return self.scheme.h_dx * self.dx

    def lattice_spacing(self) -> tuple[float, float]:
        """(ax, ay) [m]: column and row spacing of the initial lattice.

        square: (dx, dx), with round(extent / dx) columns and rows. hex: ax ~ dx (2/sqrt 3)^½
        and ay ~ dx^2 / ax (equilateral triangles of cell area dx^2), rounded so that whole
        columns fill the x extent and an even number of rows fills the y extent. The cell
        area ax * ay is the initial particle volume (within 1 % of dx^2 for a domain of 50
        cells or more).
        """
        if self.lattice == "square":
            return self.dx, self.dx
        lx, ly = self.hi[0] - self.lo[0], self.hi[1] - self.lo[1]
        ax = lx / max(4, round(lx / (self.dx * (2.0 / 3.0**0.5) ** 0.5)))
        ny = max(2, 2 * round(ly * ax / self.dx**2 / 2.0))
        return ax, ly / ny

    def lattice_shape(self) -> tuple[int, int]:
        """(nx, ny): columns along x and rows along y of the initial lattice."""
        ax, ay = self.lattice_spacing()
        nx = int(round((self.hi[0] - self.lo[0]) / ax))
        ny = int(round((self.hi[1] - self.lo[1]) / ay))
        return nx, ny

    def columns(self, ix: np.ndarray):
        """Lattice points of columns ``ix``: (ids int64, x, y) of the fluid points only.

        Column i covers lo[0] + [i, i + 1) ax. ids = ix * ny + iy index the global
        lattice, so they do not depend on ranks.
        """
        nx, ny = self.lattice_shape()
        ax, ay = self.lattice_spacing()
        iy = np.arange(ny)
        gx, gy = np.meshgrid(ix, iy, indexing="ij")
        gx, gy = gx.ravel(), gy.ravel()
        off = 0.5 if self.lattice == "square" else 0.25 + 0.5 * (gy % 2)
        x = self.lo[0] + (gx + off) * ax
        y = self.lo[1] + (gy + 0.5) * ay
        keep = np.asarray(self.fluid(x, y), dtype=bool)
        ids = (gx * ny + gy).astype(np.int64)
        return ids[keep], x[keep], y[keep]


def available_cases() -> dict[str, str]:
    """Case name -> one-line description, for every file in ``cases/``."""
    out = {}
    for path in sorted(CASES_DIR.glob("*.py")):
        if path.name.startswith("_"):
            continue
        mod = _load_module(path)
        doc = (mod.__doc__ or "").strip().splitlines()
        out[path.stem] = doc[0] if doc else ""
    return out


def _load_module(path: Path):
    spec = importlib.util.spec_from_file_location(f"pulph_case_{path.stem}", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look the module up while building Params
    spec.loader.exec_module(mod)
    return mod


def load_case_module(name_or_path: str):
    """The case module for a name in ``cases/`` or a path to a case file."""
    p = Path(name_or_path)
    if p.suffix == ".py" and p.exists():
        path = p
    else:
        path = CASES_DIR / f"{name_or_path}.py"
        if not path.exists():
            raise ConfigError(f"unknown case {name_or_path!r}; valid: "
                              + ", ".join(available_cases()))
    mod = _load_module(path)
    for attr in ("Params", "build"):
        if not hasattr(mod, attr):
            raise ConfigError(f"case file {path} defines no {attr}")
    return mod


def build_case(name_or_path: str, overrides, scheme_overrides=()) -> Case:
    """Load, resolve the parameters (checked), build and validate a case.

    ``scheme_overrides`` (KEY=VALUE strings or a dict) replace fields of the scheme the
    case built, after it is built, with the checks declared on :class:`Scheme`.
    """
    mod = load_case_module(name_or_path)
    params = resolve(mod.Params, overrides)
    case = mod.build(params)
    case.params = params
    p = Path(name_or_path)
    case.source = str(p.resolve()) if p.suffix == ".py" and p.exists() else str(name_or_path)
    case.run_control = tuple(getattr(mod, "RUN_CONTROL", ()))
    if scheme_overrides:
        case.scheme = override_scheme(case.scheme, scheme_overrides)
    case.validate()
    return case


def override_scheme(scheme: Scheme, overrides) -> Scheme:
    """``scheme`` with the fields in ``overrides`` (KEY=VALUE strings or a dict) replaced.

    Raises ConfigError for an unknown field (listing the valid ones) or a bad value.
    """
    new = resolve(Scheme, overrides)  # parses and checks the overridden fields
    keys = overrides.keys() if isinstance(overrides, dict) else [k for k, _ in
                                                                  split_pairs(overrides)]
    return dataclasses.replace(scheme, **{k: getattr(new, k) for k in keys})

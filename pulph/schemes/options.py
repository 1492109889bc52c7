"""Scheme options: one frozen dataclass per scheme, fields made with :func:`pulph.config.param`.

The options every particle scheme here shares (smoothing length, time step, density
diffusion, shifting) are declared once in :class:`Common`; each scheme's class adds its
own and resets the defaults that differ. An option of another scheme is refused by name
(:func:`resolve_options`), never silently ignored. Equations: docs/method.md.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import ClassVar

from pulph.config import ConfigError, param, resolve, split_pairs

INTEGRATORS = ("rk4", "verlet")
# the largest CFL at which Stormer-Verlet held on the standing wave and the dam break
VERLET_CFL = 0.7
CFL_MIN = 0.05  # a set cfl below this is refused (0 means the integrator's default)


def cfl_param(defaults: dict):
    """The ``cfl`` option of a scheme whose integrators take ``defaults`` (integrator name
    -> CFL number) when it is 0; the help text names them."""
    own = ", ".join(f"{k} {v:g}" for k, v in defaults.items())
    return param(0.0, "-", f"acoustic CFL number, dt = cfl h / c0; 0 = the integrator's "
                 f"default ({own})", lo=0.0, hi=2.0)


@dataclass(frozen=True)
class Common:
    """Options of every scheme (docs/method.md §2, §3)."""

    # the CFL number each integrator takes when cfl is 0: the one measured for it with this
    # scheme (docs/method.md §5.1); a scheme's class may reset it
    CFL_DEFAULTS: ClassVar[dict] = {"rk4": 1.5, "verlet": 0.6}

    h_dx: float = param(2.0, "-", "smoothing length over particle spacing", lo=1.0, hi=3.0)
    cfl: float = cfl_param(CFL_DEFAULTS)
    integrator: str = param("rk4", "", "time integrator: classical Runge-Kutta (4 rate "
                            "evaluations a step) or Stormer-Verlet (2 a step; held to CFL "
                            "0.7; docs/method.md §5.1)", choices=INTEGRATORS)
    force_cfl: float = param(0.25, "-", "force criterion: a step is split into substeps "
                             "of at most force_cfl sqrt(h / |a|max) (0 = off; "
                             "docs/method.md §5.2)", lo=0.0, hi=2.0)
    wall_cfl: float = param(0.0, "-", "contact criterion (with force_cfl > 0): substeps "
                            "of at most wall_cfl / rate, rate the fastest closing of a "
                            "particle on a wall image or the wall spring's frequency "
                            "(0 = off; docs/method.md §5.2)", lo=0.0, hi=2.0)
    delta: float = param(0.1, "-", "density diffusion coefficient (0 = off)", lo=0.0, hi=1.0)
    shifting: bool = param(True, "", "particle shifting (and its consistent terms)")
    shift_r: float = param(0.2, "-", "anti-clumping amplitude R", lo=0.0, hi=10.0)
    shift_n: float = param(4.0, "-", "anti-clumping exponent n", lo=0.0, hi=10.0)
    shift_ma: float = param(0.0, "-", "fixed shifting Mach number; 0 = max speed / c0",
                            lo=0.0, hi=1.0)
    shift_cap: float = param(0.0, "-", "limit |du| to shift_cap * U_max; 0 = no limit",
                             lo=0.0, hi=100.0)
    u_div_du: bool = param(True, "", "include -u (div du) in momentum")
    shift_wall: float = param(0.25, "-", "near a wall, shifting moves a particle toward it by "
                              "at most this fraction of its distance per step (0 = no "
                              "limit; docs/method.md §6)", lo=0.0, hi=1.0)
    free_surface: bool = param(True, "", "free-surface detection (where there is one)")

    def __post_init__(self):
        if 0.0 < self.cfl < CFL_MIN:
            raise ConfigError(f"option cfl={self.cfl:g} is out of range; valid: 0 (the "
                              f"integrator's default) or [{CFL_MIN:g}, 2.0]")


def step_cfl(options) -> float:
    """The CFL number a run steps at: ``options.cfl``, or where it is 0 the default of
    the options' integrator (``CFL_DEFAULTS``). Options without those (a scheme written
    outside pulph) give their ``cfl``."""
    if options.cfl > 0.0 or not hasattr(options, "CFL_DEFAULTS"):
        return options.cfl
    return options.CFL_DEFAULTS[getattr(options, "integrator", "rk4")]


def option_names(options_cls) -> list[str]:
    return [f.name for f in dataclasses.fields(options_cls)]


def resolve_options(scheme: str, options_cls, overrides, foreign=()) -> object:
    """Options of ``scheme`` from KEY=VALUE strings or a dict, each checked.

    ``foreign`` : the option names of the other schemes; one of those is refused with
    a line that says which scheme has it, an unknown name with the valid ones.
    """
    items = overrides.items() if isinstance(overrides, dict) else list(split_pairs(overrides))
    own = set(option_names(options_cls))
    for key, _ in items:
        if key not in own:
            if key in foreign:
                raise ConfigError(f"option {key} is not one of scheme {scheme} (valid: "
                                  + ", ".join(sorted(own)) + ")")
            raise ConfigError(f"unknown scheme option {key!r}; valid for {scheme}: "
                              + ", ".join(sorted(own)))
    return resolve(options_cls, dict(items))


def replace_options(options, scheme: str, overrides, foreign=()) -> object:
    """``options`` with the fields in ``overrides`` replaced (checked as above)."""
    items = overrides.items() if isinstance(overrides, dict) else list(split_pairs(overrides))
    new = resolve_options(scheme, type(options), dict(items), foreign)
    return dataclasses.replace(options, **{k: getattr(new, k) for k, _ in items})

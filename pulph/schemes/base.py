"""What every scheme is: options, fields, a plan of loops and exchanges, a time-step rule.

A scheme module defines a subclass of :class:`Scheme` and registers it
(pulph/schemes/__init__.py). The simulation only ever calls the methods here; it knows no
scheme's internals. The plans (:meth:`Scheme.step_plan`, :meth:`Scheme.stage_plan`) are
the one declaration of which loops run and which fields are exchanged after them: the
same lists drive the halo refresh, the ``--dry-run`` description and the warm-up that
compiles the loops before the timed run.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import ClassVar

import numpy as np

from pulph.physics import freesurface
from pulph.physics.timestep import time_step
from pulph.physics.walls import limit_shift_toward_mirrors, limit_shift_toward_walls
from pulph.schemes.options import VERLET_CFL, step_cfl
from pulph.state import Field


@dataclass(frozen=True)
class Scene:
    """What a scheme needs to know of the run. SI units.

    dx : initial spacing [m]; h : smoothing length [m]; c0 [m/s]; rho0 [kg/m^3];
    nu : kinematic viscosity [m^2/s]; gravity : (gx, gy[, gz]) [m/s^2] (its magnitude
    enters the time step); free_surface : the fluid has a free surface and its
    detection is on (else every particle is INNER and no detection runs); dim : the
    dimension, 2 or 3 (the loops are compiled for it).
    """

    dx: float
    h: float
    c0: float
    rho0: float
    nu: float
    gravity: tuple
    free_surface: bool
    dim: int = 2


@dataclass(frozen=True)
class Loop:
    """A loop over the owned rows: its name, what it computes, and the call (nb) -> None."""

    name: str
    what: str
    run: Callable


@dataclass(frozen=True)
class Exchange:
    """Halo and ghost rows of ``fields`` ((name, ghost rule), ...) in one message, because
    a later loop reads them from neighbours (``why``)."""

    fields: tuple
    why: str


# what a rate evaluation computes: everything (RK4), or the half a Stormer-Verlet
# evaluation uses: the kick's acceleration, or the drift's continuity rates (both with
# the shifting velocity); pulph/integrator.py
PARTS = ("all", "momentum", "continuity")

# the free-surface detection's fields (docs/method.md §4)
SURFACE_FIELDS = (Field("lam", doc="lambda_min(B) [-]"),
                  Field("is_free", (), np.int8, doc="1 on free-surface rows"))


class Scheme:
    """Base of the schemes: options, scene, the shared free-surface step and run order.

    ``Options`` must have at least ``h_dx`` (h / dx), ``cfl`` and ``free_surface`` (bool);
    a scheme overrides ``stage_plan`` and ``rates`` and, if it has any, ``step_plan`` and
    ``fields``.
    """

    name: ClassVar[str] = ""
    Options: ClassVar[type]
    evolves_mass: ClassVar[bool] = False  # masses change (the ULPH mass flux)

    def __init__(self, options, scene: Scene):
        self.options, self.scene = options, scene
        self.umax = 0.0
        self.mu = scene.rho0 * scene.nu

    # the dimensions whose loops the scheme has (a scheme refuses a scene of another)
    dims: ClassVar[tuple] = (2,)

    @classmethod
    def option_refusal(cls, options, dim: int) -> str | None:
        """Why ``options`` have no loops in ``dim`` dimensions (one line), or None."""
        return None

    # ------------------------------------------------------------- declarations
    def fields(self) -> list[Field]:
        """The extra per-row arrays the scheme's loops read or write."""
        out = [Field("cls", (), np.int8, doc="class: 0 inner, 1 vicinity, 2 free surface"),
               Field("normal", ("dim",), doc="outward unit normal estimate"),
               Field("dist_free", (), np.float64, np.inf,
                     doc="distance to the nearest free-surface particle l_i [m]")]
        if self.scene.free_surface:
            out += SURFACE_FIELDS
        return out

    def surface_plan(self) -> list:
        """Free-surface detection and classes, once per step (docs/method.md §4)."""
        if not self.scene.free_surface:
            return []
        normals = self.surface_normals()  # the vicinity rows read the surface's normals
        flags = (("is_free", "copy"), ("normal", "vector")) if normals else (
            ("is_free", "copy"),)
        return [Loop("detect", "free-surface detection", self._detect),
                Exchange(flags, "the classes read the neighbours' flags"
                         + (", the vicinity rows the free-surface rows' normals"
                            if normals else "")),
                Loop("classify", "classes inner / vicinity / free"
                     + (", vicinity normals from the nearest free-surface particle"
                        if normals else ""), self._classify)]

    def surface_normals(self) -> bool:
        """Whether a vicinity row takes the normal of its nearest free-surface particle
        (option ``vicinity_normal=surface``, docs/method.md §3.4) instead of its own."""
        return getattr(self.options, "vicinity_normal", "own") == "surface"

    def step_plan(self) -> list:
        """Loops and exchanges once per step (at the first stage), after the classes."""
        return []

    def stage_plan(self, part: str = "all") -> list:
        """Loops and exchanges at every stage; the last loop leaves the rates. ``part``
        (one of PARTS): all the rates, or only what a Stormer-Verlet evaluation uses
        (a scheme may compute more than it is asked for)."""
        raise NotImplementedError

    def time_step(self) -> float:
        """dt [s] (docs/method.md §5.2): the acoustic, viscous and body-force limits."""
        s = self.scene
        g = (float(np.hypot(*s.gravity)) if len(s.gravity) == 2
             else float(np.sqrt(np.dot(s.gravity, s.gravity))))
        return time_step(step_cfl(self.options), s.h, s.c0, s.nu, g)

    def cautions(self) -> list[str]:
        """Warnings for the start of a run: option values inside the allowed ranges that
        the measurements found wanting."""
        o = self.options
        if self.integrator_name == "verlet" and step_cfl(o) > VERLET_CFL:
            return [f"integrator verlet at cfl {step_cfl(o):g}: it held to cfl {VERLET_CFL:g} "
                    "(at 0.9 the dam break's toe rang and most steps were split; "
                    "docs/method.md §5.1)"]
        return []

    def describe(self) -> list[str]:
        """Lines for --dry-run: the options, then the plans."""
        opts = ", ".join(f"{k}={v}" for k, v in asdict(self.options).items())
        lines = [f"scheme {self.name}: {opts}; steps at cfl {step_cfl(self.options):g}"]
        once = self.surface_plan() + self.step_plan()
        if once:
            lines.append("per step, first stage: " + _plan_text(once))
        state = "pos/vel/rho/mass" if self.evolves_mass else "pos/vel/rho"
        evals = ("per Stormer-Verlet evaluation (x2)" if self.integrator_name == "verlet"
                 else "per RK4 stage (x4)")
        lines.append(f"{evals}: exchange {state} -> ghosts -> "
                     + _plan_text(self.stage_plan()))
        return lines

    # --------------------------------------------------------------- execution
    def begin_step(self, umax: float) -> None:
        """The shifting velocity scale of this step [m/s]: the global max speed, or the
        fixed shift_ma c0."""
        ma = getattr(self.options, "shift_ma", 0.0)
        self.umax = ma * self.scene.c0 if ma > 0 else umax

    def first_stage(self, nb) -> None:
        """Run the once-per-step plan on the refreshed state of the first stage."""
        run_plan(self._plans()[0], nb)

    def run_stage(self, nb, part: str = "all") -> None:
        """Run the every-stage plan of ``part`` (its last loop leaves the rates)."""
        run_plan(self._plans()[1] if part == "all" else self._part_plan(part), nb)

    def _plans(self):
        """(once-per-step plan, every-stage plan), made once: options and scene are fixed."""
        if not hasattr(self, "_plan_cache"):
            self._plan_cache = (self.surface_plan() + self.step_plan(), self.stage_plan())
        return self._plan_cache

    def _part_plan(self, part):
        """The every-stage plan of a part of the rates, made once."""
        if not hasattr(self, "_part_cache"):
            self._part_cache = {}
        if part not in self._part_cache:
            self._part_cache[part] = self.stage_plan(part)
        return self._part_cache[part]

    @property
    def integrator_name(self) -> str:
        """The time integrator the options choose ("rk4" where they have none)."""
        return getattr(self.options, "integrator", "rk4")

    def takes_parts(self) -> bool:
        """Whether ``rates`` takes ``part``: a scheme written before it (or outside pulph)
        may define rates(nb, vel) and then computes every rate at each evaluation."""
        return "part" in inspect.signature(self.rates).parameters

    def rates(self, nb, vel, part: str = "all"):
        """(dpos, dvel, drho, dmass or None) of the owned rows at one stage; dvel without
        the body force (the simulation adds gravity and the case's force). With ``part``
        "momentum" only dpos and dvel are meant, with "continuity" only dpos, drho and
        dmass; the others may be NaN (PARTS)."""
        raise NotImplementedError

    # ------------------------------------------------------------ shared loops
    def _limit_shift_at_walls(self, nb):
        """The shifting's wall limit on the owned rows, before du is exchanged."""
        if nb.has_walls:
            loc = nb.loc
            limit_shift_toward_walls(loc.pos[:loc.n_own], loc.du[:loc.n_own], nb.walls,
                                     self.time_step(), float(self.options.shift_wall))
            if nb.mirrors:  # the walls of solids inside the box
                limit_shift_toward_mirrors(loc.pos[:loc.n_own], loc.du[:loc.n_own],
                                           nb.mirrors, self.time_step(),
                                           float(self.options.shift_wall))

    def _detect(self, nb):
        loc = nb.loc
        freesurface.detect_loop(self.scene.dim)(nb.pairs, loc.particles(), loc.lam,
                                                loc.normal, loc.is_free)

    def _classify(self, nb):
        loc = nb.loc
        freesurface.classify_loop(self.scene.dim, self.surface_normals())(
            nb.pairs, loc.pos, loc.is_free, loc.cls, loc.dist_free, loc.normal)

    # ------------------------------------------------------------------ warm-up
    def warm_up(self) -> None:
        """Compile this scheme's loops on a 6 x 6 (x 6) lattice with a free surface (no
        MPI)."""
        from pulph.neighbourhood import LocalRows

        dx, dim = self.scene.dx, self.scene.dim
        g = (np.arange(6) + 0.5) * dx
        grid = np.meshgrid(*([g] * dim), indexing="ij")
        pos = np.column_stack([c.ravel() for c in grid])
        nb = LocalRows(pos, self.scene.h, 2.0 * self.scene.h * 1.05, self.fields())
        n = len(pos)
        rho = np.full(n, self.scene.rho0)
        nb.loc.mass[:] = rho * dx ** dim
        vel = np.zeros((n, dim))
        self.begin_step(1.0)
        nb.refresh_state(pos, vel, rho, nb.loc.mass.copy() if self.evolves_mass else None)
        self.first_stage(nb)
        self.rates(nb, vel)
        if self.integrator_name == "verlet" and self.takes_parts():
            for part in PARTS[1:]:  # the variants of its two evaluations
                self.rates(nb, vel, part)


def run_plan(plan, nb) -> None:
    """Execute loops and exchanges in order."""
    for item in plan:
        if isinstance(item, Loop):
            item.run(nb)
        else:
            nb.refresh(item.fields)


def _plan_text(plan) -> str:
    parts = []
    for item in plan:
        if isinstance(item, Loop):
            parts.append(f"loop {item.name} ({item.what})")
        else:
            parts.append("exchange " + ", ".join(f for f, _ in item.fields))
    return " -> ".join(parts)

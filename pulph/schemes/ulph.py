"""ULPH and ULPH-ESDT (docs/method.md §2): the paper's method and its plain variant.

ULPH-ESDT averages the operator matrices of a pair, (A_i + A_j)/2, in the shifting, the
shift fluxes, the density diffusion and the viscous term; plain ULPH uses A_i. The two
share everything else, so ``Ulph`` is ULPH-ESDT with ``esdt = False``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from pulph.config import param
from pulph.physics import ulph
from pulph.schemes.base import PARTS, Exchange, Loop, Scheme
from pulph.schemes.options import INTEGRATORS, Common, cfl_param
from pulph.state import Field

VISCOUS_FORMS = ("mc", "laplacian")
SHIFT_FLUXES = ("sum", "diff")
VICINITY_SHIFTS = ("chi", "none")
M_ISO_REFS = ("iso", "smooth")


@dataclass(frozen=True)
class UlphOptions(Common):
    """ULPH options. Defaults measured at h = 1.35dx (docs/method.md §7): Stormer-Verlet at
    CFL 0.6 (RK4 at 1.0 where chosen; §5.1), n = 0.4 as the paper prints it, and the four
    named departures from the paper that the evidence favours (m_iso, shift_flux,
    mass_flux, delta_u), each a switch."""

    CFL_DEFAULTS: ClassVar[dict] = {"verlet": 0.6, "rk4": 1.0}

    cfl: float = cfl_param(CFL_DEFAULTS)
    integrator: str = param("verlet", "", "time integrator: Stormer-Verlet (2 rate "
                            "evaluations a step; held to CFL 0.7) or classical Runge-Kutta "
                            "(4 a step; docs/method.md §5.1)", choices=INTEGRATORS)
    shift_n: float = param(0.4, "-", "anti-clumping exponent n", lo=0.0, hi=10.0)
    viscous: str = param("mc", "", "viscous form: Monaghan-Cleary with the ULPH weight, or "
                         "the ULPH Laplacian", choices=VISCOUS_FORMS)
    m_iso: float = param(0.5, "-", "operator matrix (1 - m_iso) M^-1 + m_iso (2/tr M) I; "
                         "0 = Eq. 4 as printed", lo=0.0, hi=1.0)
    m_iso_ref: str = param("iso", "", "what the blend m_iso moves A toward: the scalar "
                           "(2/tr M) I (iso) or the inverse of the neighbours' mean M "
                           "(smooth: exact on an affinely strained lattice)",
                           choices=M_ISO_REFS)
    m_iso_grad: bool = param(True, "", "the pressure gradient takes the blended matrix A "
                             "(on) or the full M^-1 (off: exact for linear fields; the blend "
                             "then acts in the divergences only)")
    m_tr_min: float = param(0.6, "-", "trace bound of M as a fraction of a full "
                            "support's: a smaller M is scaled to the trace reflected about "
                            "it (0 = none; docs/method.md §2.2)", lo=0.0, hi=1.0)
    m_eig_min: float = param(0.4, "-", "lower bound of M's eigenvalues, as a fraction of "
                             "a full support's second moment (0 = none)", lo=0.0, hi=1.0)
    m_prime: bool = param(False, "", "Eq. 5's diagonal M' on free-surface and vicinity rows "
                          "(the paper; off: the full M)")
    diag_div: bool = param(False, "", "2/tr(M) I in div u and div du (the paper's "
                           "suggestion; off: A, energy-conjugate with the pressure gradient)")
    shift_flux: str = param("diff", "", "Eq. 9's fluxes: sum form as printed, or "
                            "difference form", choices=SHIFT_FLUXES)
    vicinity_shift: str = param("none", "", "vicinity rows: Eq. 6's short-range shift "
                                "(chi, the paper) or none", choices=VICINITY_SHIFTS)
    mass_flux: bool = param(True, "", "ALE mass flux of the shifting, dm/dt = V "
                            "<div(rho du)> (not in the paper)")
    mass_bound: float = param(2.0, "-", "the mass flux may grow a particle's volume m/rho "
                              "to mass_bound dx^2 and shrink it to dx^2 / mass_bound "
                              "(0 = no bound)", lo=0.0, hi=100.0)
    shift_cap: float = param(0.5, "-", "limit |du| to shift_cap * U_max; 0 = no limit",
                             lo=0.0, hi=100.0)
    contact: float = param(0.5, "-", "range of the contact spring between fluid particles, "
                           "as a fraction of their size sqrt(m/rho) (0 = off; "
                           "docs/method.md §6)", lo=0.0, hi=1.0)
    delta_u: float = param(0.01, "-", "velocity diffusion coefficient (not in the paper; "
                           "0 = off)", lo=0.0, hi=1.0)


class UlphEsdt(Scheme):
    """ULPH with the extended support domain technique (the paper's method)."""

    name = "ulph-esdt"
    Options = UlphOptions
    esdt = True
    tuned_h_dx = 1.35  # the smoothing length the defaults were measured at
    dims = (2, 3)

    def cautions(self):
        if abs(self.options.h_dx - self.tuned_h_dx) < 1e-9:
            return super().cautions()
        verlet = ("; Stormer-Verlet at CFL 0.6 stopped the a/25 dam break at h = 1.2dx and "
                  "2.5dx, where RK4 at 1.0 ended (integrator=rk4; docs/method.md §5.1)"
                  if self.integrator_name == "verlet" else "")
        return [*super().cautions(),
                f"the {self.name} defaults are tuned at h = {self.tuned_h_dx:g}dx; at "
                "h = 1.6dx and 2dx the standing wave's Em error was 20 to 140 times larger "
                "(docs/method.md, error against cost)" + verlet]

    @classmethod
    def option_refusal(cls, options, dim):
        if dim == 3 and options.m_iso > 0 and options.m_iso_ref != "iso":
            return ("m_iso_ref=smooth has 2-D loops only; in 3-D the blend moves A toward "
                    "(3/tr M) I (m_iso_ref=iso)")
        return None

    def __init__(self, options, scene):
        super().__init__(options, scene)
        o, s = options, scene
        dim = s.dim
        self.m_ref = ulph.full_support_moment(s.h, dim)  # the unit of M's bounds [m^2]
        self.evolves_mass = o.mass_flux and o.shifting
        self.chi_tab = ulph.chi_table(s.h, s.dx, o.shift_r, o.shift_n)
        self.smooth_ref = o.m_iso > 0 and o.m_iso_ref != "iso"
        # the detection's sums in the moments' pass over the pairs, unless M' needs the
        # classes that the detection leads to
        # (in 2-D: the fused pass is written for the 2-D test)
        self.fused_detect = s.free_surface and not o.m_prime and dim == 2
        self.moments_loop = ulph.moments_loop(
            ulph.MomentTerms(o.m_prime, o.m_iso > 0 and not self.smooth_ref,
                             self.fused_detect, dim))
        self.esdt_rows_loop = ulph.esdt_rows_loop(dim)
        self.pterms = ulph.PrepareTerms(esdt=self.esdt, gradrho=o.delta > 0,
                                        gradu=o.delta_u > 0, shifting=o.shifting,
                                        vicinity_chi=o.vicinity_shift == "chi", dim=dim)
        # a Stormer-Verlet evaluation's half (schemes.base.PARTS): the kick reads no
        # density gradient, the drift no velocity gradient
        self.part_pterms = {
            "all": self.pterms,
            "momentum": self.pterms._replace(gradrho=False),
            "continuity": self.pterms._replace(gradu=False)}
        self.prepare_loops = {p: ulph.prepare_loop(t) for p, t in self.part_pterms.items()}
        self.prepare_loop = self.prepare_loops["all"]
        self.rterms = ulph.RatesTerms(viscous=o.viscous if self.mu > 0 else "none",
                                      diffusion=o.delta > 0,
                                      shifting=o.shifting, u_div_du=o.u_div_du,
                                      sum_form=o.shift_flux == "sum", diag_div=o.diag_div,
                                      esdt=self.esdt, velocity_diffusion=o.delta_u > 0,
                                      mass_flux=self.evolves_mass,
                                      grad_full=o.m_iso > 0 and not o.m_iso_grad, dim=dim)
        self.part_rterms = {p: self.rterms._replace(part=p) for p in PARTS}
        self.rates_loops = {p: ulph.rates_loop(t) for p, t in self.part_rterms.items()}
        self.rates_loop = self.rates_loops["all"]
        self.coefs = ulph.RatesCoefs(float(s.c0), float(s.rho0), float(o.delta),
                                     float(self.mu), float(o.delta_u), float(o.mass_bound),
                                     float(s.dx) ** dim)
        self._no_dmass = np.zeros(1)  # placeholders the variant does not touch
        self._no_gradu = np.zeros((1, dim * dim))

    def fields(self):
        dim = self.scene.dim
        # symmetric matrices by their (xx, xy, yy) or (xx, xy, xz, yy, yz, zz) entries
        sym, which = (3, "xx, xy, yy") if dim == 2 else (6, "xx, xy, xz, yy, yz, zz")
        out = [*super().fields(),
               Field("minv", (sym,), doc=f"operator matrix A ({which}) [1/m^2]"),
               Field("minv_full", (sym,), doc=f"full M^-1 ({which}) [1/m^2]"),
               Field("mdiag", fill=1.0, doc="mean diagonal of M [m^2]"),
               Field("gradrho", ("dim",), doc="<grad rho> [kg/m^4]"),
               Field("du", ("dim",), doc="shifting velocity [m/s]"),
               Field("esdt_row", (), np.int8, 0 if self.scene.free_surface else 1,
                     doc="1 where the ESDT branch of Eq. 6 applies")]
        if self.options.delta_u > 0:
            out.append(Field("gradu", (dim * dim,),
                             doc="<grad u>, du_a/dx_b at dim a + b [1/s]"))
        if self.evolves_mass:
            out.append(Field("rho_src", fill=1.0, doc="density of the row's particle"))
        return out

    def surface_plan(self):
        """The free-surface detection, in the moments' pass when it can be
        (``fused_detect``): both sum over the same pairs of the same state."""
        if not self.fused_detect:
            return super().surface_plan()
        _, *rest = super().surface_plan()
        return [Loop("detect+moments", "free-surface detection, " + self._moments_what(),
                     self._moments), *rest]

    def _moments_what(self):
        o = self.options
        what = "M^-1" + (", M' near the surface" if o.m_prime else "")
        return what + (f", isotropic blend {o.m_iso:g}"
                       if o.m_iso > 0 and not self.smooth_ref else "")

    def step_plan(self):
        """Once per step, after the classes: M (unless the detection's pass made it), the
        blend, then one exchange of what the stages read from neighbours (the operator
        matrices and the classes), then the ESDT rows."""
        o, fs = self.options, self.scene.free_surface
        plan = []
        if not self.fused_detect:  # reads only its own rows' classes (M')
            plan.append(Loop("moments", self._moments_what(), self._moments))
        # the ESDT rows of Eq. 6 and the velocity diffusion's pair skip read the
        # neighbours' classes: they travel with the first matrix exchange
        cls = (("cls", "copy"),) if fs and (o.shifting or o.delta_u > 0) else ()
        if self.smooth_ref:
            plan += [Exchange((("minv_full", "matrix"), *cls), "the blend reads the "
                              "neighbours' M" + (", the ESDT rows their classes" if cls
                                                 else "")),
                     Loop("smooth_blend", f"blend {o.m_iso:g} toward the neighbours' mean M",
                          self._smooth_blend)]
            cls = ()
        full = ((("minv_full", "matrix"),) if self.rterms.grad_full and not self.smooth_ref
                else ())
        plan.append(Exchange((("minv", "matrix"), *full, *cls),
                             "the pressure gradient and the pair matrix read the neighbours' "
                             "A" + (" and full M^-1" if full else "")
                             + (", the ESDT rows and the velocity diffusion's skip their "
                                "classes" if cls else "")))
        if fs and o.shifting:
            plan.append(Loop("esdt_rows", "rows of the ESDT branch of Eq. 6",
                             self._esdt_rows))
        return plan

    def stage_plan(self, part="all"):
        p, r = self.part_pterms[part], self.part_rterms[part]
        what = ", ".join(w for w, on in (("grad rho", p.gradrho), ("shifting du", p.shifting),
                                         ("grad u", p.gradu), ("ESDT", p.esdt)) if on)
        read = [(f, rule) for f, rule, on in (("gradrho", "density_gradient", p.gradrho),
                                              ("du", "vector", p.shifting),
                                              ("gradu", "velocity_gradient", p.gradu)) if on]
        # with no diffusion, shifting or velocity diffusion, prepare computes nothing
        plan = [Loop("prepare", what, lambda nb: self._prepare(nb, part))] if read else []
        if self.evolves_mass and part != "momentum":
            plan.insert(0, Loop("rho_src", "the density of each row's particle",
                                self._source_density))
        if read:
            plan.append(Exchange(tuple(read), "the rates read the neighbours' values"))
        terms = ", ".join(w for w, on in (
            ("diffusion", r.diffusion), ("viscous " + self.options.viscous, r.viscous != "none"),
            ("shift terms", r.shifting), ("velocity diffusion", r.velocity_diffusion),
            ("mass flux", r.mass_flux)) if on)
        parts = {"all": "continuity, momentum", "momentum": "momentum",
                 "continuity": "continuity"}[part]
        plan.append(Loop("rates", parts + (", " + terms if terms else ""),
                         lambda nb: self._rates(nb, part)))
        return plan

    # ------------------------------------------------------------------ loops
    def _esdt_rows(self, nb):
        loc = nb.loc
        self.esdt_rows_loop(nb.pairs, loc.pos, loc.cls, loc.esdt_row)

    def _source_density(self, nb):
        """rho_src: rho on owned and halo rows, on a ghost its source's rho (without the
        hydrostatic correction), so that the mass flux through a wall is antisymmetric."""
        loc = nb.loc
        b = loc.n_own + loc.n_halo
        loc.rho_src[:b] = loc.rho[:b]
        nb.copy_to_ghosts(loc.rho_src)

    def _gradu(self, loc):
        """<grad u> where the velocity diffusion reads it, else a placeholder."""
        return loc.gradu if self.pterms.gradu else self._no_gradu

    def _matrices(self, loc):
        return ulph.Matrices(loc.minv, loc.minv_full, loc.mdiag)

    def _moments(self, nb):
        loc = nb.loc
        self.moments_loop(nb.pairs, loc.particles(), loc.cls, self.m_ref,
                          float(self.options.m_iso), float(self.options.m_eig_min),
                          float(self.options.m_tr_min),
                          self._matrices(loc),
                          ulph.SurfaceOut(loc.lam, loc.normal, loc.is_free)
                          if self.fused_detect else ulph.NO_SURFACE)

    def _smooth_blend(self, nb):
        loc = nb.loc
        floor = ulph.M_FLOOR * 5.0 / 18.0 * self.scene.h ** 2  # smooth: 2-D only
        ulph.smooth_blend(nb.pairs, loc.particles(), float(self.options.m_iso), floor,
                          self._matrices(loc))

    def _prepare(self, nb, part="all"):
        loc = nb.loc
        c = ulph.PrepareCoefs(float(self.umax if self.options.shifting else 0.0),
                              float(self.options.shift_cap))
        self.prepare_loops[part](nb.pairs, loc.particles(), self._matrices(loc),
                          ulph.Surface(loc.cls, loc.dist_free, loc.esdt_row),
                          self.chi_tab, c, ulph.PrepareOut(loc.gradrho, loc.du,
                                                           self._gradu(loc)))
        if self.pterms.shifting:
            self._limit_shift_at_walls(nb)

    def _rates(self, nb, part="all"):
        loc, n = nb.loc, nb.loc.n_own
        # what a part leaves out stays NaN (never read: schemes.base.Scheme.rates)
        self.drho = np.empty(n) if part != "momentum" else np.full(n, np.nan)
        d = self.scene.dim
        self.acc = np.empty((n, d)) if part != "continuity" else np.full((n, d), np.nan)
        self.dmass = np.zeros(n) if self.evolves_mass else self._no_dmass
        rho_src = loc.rho_src if self.evolves_mass else loc.rho
        f = ulph.RatesIn(loc.du, loc.gradrho, self._gradu(loc), loc.cls, rho_src)
        self.rates_loops[part](nb.pairs, loc.particles(), self._matrices(loc), f, self.coefs,
                               ulph.RatesOut(self.drho, self.acc, self.dmass))

    def rates(self, nb, vel, part="all"):
        self.run_stage(nb, part)
        return (vel + nb.loc.du[:nb.loc.n_own], self.acc, self.drho,
                self.dmass if self.evolves_mass else None)


class Ulph(UlphEsdt):
    """Plain ULPH: the operator matrix of row i alone (no ESDT pair average)."""

    name = "ulph"
    esdt = False

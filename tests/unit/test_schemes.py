"""The scheme registry and declarations: options, fields, plans (no run)."""

import pytest

from pulph import schemes
from pulph.config import ConfigError
from pulph.schemes.options import step_cfl


def _scene(nu=0.0, free_surface=True):
    return schemes.Scene(0.01, 0.0135, 30.0, 1000.0, nu, (0.0, -9.81), free_surface)


def _plan_text(scheme):
    """The plan lines of --dry-run, without the options line."""
    return " ".join(scheme.describe()[1:])


def test_options_of_another_scheme_are_refused_by_name():
    with pytest.raises(ConfigError, match="option m_iso is not one of scheme delta-plus-sph"):
        schemes.make("delta-plus-sph", m_iso=0.2)
    with pytest.raises(ConfigError, match="unknown scheme option 'nope'; valid for ulph"):
        schemes.make("ulph", nope=1)
    with pytest.raises(ConfigError, match="unknown scheme 'sph'; valid: delta-plus-sph"):
        schemes.make("sph")
    c = schemes.make("ulph-esdt", h_dx=1.35, cfl=0)  # cfl 0: the scheme's default
    assert (c.cfl, c.shift_n, c.m_iso) == (0.0, 0.4, 0.5)
    assert schemes.from_dict(c.asdict()) == c


def test_cfl_zero_is_the_integrators_default():
    """ULPH steps with Stormer-Verlet at 0.6 by default and RK4 at 1.0 where chosen,
    delta-plus-SPH with RK4 at 1.5; a set cfl is kept; 0 < cfl < 0.05 is refused."""
    def used(name, **kw):
        c = schemes.make(name, **kw)
        return c.integrator, step_cfl(c.options)

    assert used("ulph-esdt") == ("verlet", 0.6)
    assert used("ulph-esdt", integrator="rk4") == ("rk4", 1.0)
    assert used("ulph") == ("verlet", 0.6)
    assert used("delta-plus-sph") == ("rk4", 1.5)
    assert used("delta-plus-sph", integrator="verlet") == ("verlet", 0.6)
    assert used("ulph-esdt", cfl=0.45) == ("verlet", 0.45)
    # replacing the integrator later (--scheme) takes the new one's default
    c = schemes.make("ulph-esdt").with_overrides(["integrator=rk4"])
    assert step_cfl(c.options) == 1.0
    with pytest.raises(ConfigError, match="cfl=0.01 is out of range; valid: 0"):
        schemes.make("ulph-esdt", cfl=0.01)
    # the time step follows the CFL used: dt = cfl h / c0 (the acoustic limit here)
    sc = _scene()
    dt_v = schemes.make("ulph-esdt").build(sc).time_step()
    dt_r = schemes.make("ulph-esdt", integrator="rk4").build(sc).time_step()
    assert dt_v == pytest.approx(0.6 * sc.h / sc.c0) and dt_r == pytest.approx(sc.h / sc.c0)


def test_fields_are_only_those_the_loops_read():
    def names(name, **kw):
        return {f.name for f in schemes.make(name, **kw).build(_scene()).fields()}

    dps, ulph = names("delta-plus-sph"), names("ulph-esdt")
    assert "minv" not in dps and "gradu" not in dps and "rho_src" not in dps
    assert {"minv", "gradu", "rho_src"} <= ulph
    assert "gradu" not in names("ulph-esdt", delta_u=0.0)
    assert "rho_src" not in names("ulph-esdt", mass_flux=False)
    no_fs = {f.name for f in schemes.make("ulph").build(_scene(free_surface=False)).fields()}
    assert "is_free" not in no_fs and "lam" not in no_fs


def test_plans_leave_out_what_is_off():
    inviscid = _plan_text(schemes.make("ulph-esdt").build(_scene()))
    viscous = _plan_text(schemes.make("ulph-esdt").build(_scene(nu=1e-3)))
    assert "viscous" not in inviscid and "viscous mc" in viscous
    assert "exchange gradrho, du, gradu" in inviscid
    bare = _plan_text(schemes.make("delta-plus-sph", delta=0.0, shifting=False).build(_scene()))
    assert "prepare" not in bare and "exchange gradrho" not in bare
    closed = _plan_text(schemes.make("ulph-esdt").build(_scene(free_surface=False)))
    assert "detect" not in closed and "esdt_rows" not in closed and "exchange cls" not in closed
    # a term that is off is not in the compiled loop: its variant is another loop
    on = schemes.make("ulph-esdt").build(_scene(nu=1e-3))
    off = schemes.make("ulph-esdt").build(_scene())
    assert on.rates_loop is not off.rates_loop and on.rterms.viscous == "mc"
    assert off.rterms.viscous == "none"

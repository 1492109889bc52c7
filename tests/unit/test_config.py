"""Case parameters: unknown keys, types and ranges are rejected with the valid choices."""

import math

import pytest

from pulph.case import available_cases, build_case
from pulph.config import ConfigError


def test_cases_are_listed_with_descriptions():
    cases = available_cases()
    assert {"standing_wave", "hydrostatic_tank"} <= set(cases)
    assert all(desc for desc in cases.values())


def test_defaults_resolve_and_inf_means_inviscid():
    case = build_case("standing_wave", [])
    assert case.nu == 0.0 and case.dx == 0.01 and case.scheme.h_dx == 2.0
    case = build_case("standing_wave", ["re=2500"])
    assert case.nu == pytest.approx(math.sqrt(9.81) / 2500)


@pytest.mark.parametrize(
    "sets,needle",
    [
        (["dxx=0.1"], "unknown parameter 'dxx'; valid: dx, h_dx"),
        (["dx=0"], "dx=0.0 is out of range"),
        (["dx=-1"], "out of range"),
        (["dx=abc"], "not a valid float"),
        (["scheme=foo"], "unknown scheme 'foo'; valid: delta-plus-sph"),
        (["samples=2.5"], "not a valid int"),
        (["dx"], "KEY=VALUE"),
        (["periods=inf"], "must be finite"),
    ],
)
def test_bad_values_are_rejected_with_one_line(sets, needle):
    with pytest.raises(ConfigError) as err:
        build_case("standing_wave", sets)
    assert needle in str(err.value)
    assert "\n" not in str(err.value)


def test_unknown_case_names_the_valid_ones():
    with pytest.raises(ConfigError,
                       match="unknown case 'nope'; valid: dam_break, elliptic_drop, hydrostatic"):
        build_case("nope", [])


def test_scheme_overrides_replace_only_the_given_fields():
    import dataclasses

    from pulph.case import build_case

    sets = ["scheme=ulph-esdt", "h_dx=1.35"]
    base = build_case("standing_wave", sets).scheme
    s = build_case("standing_wave", sets,
                   ["m_prime=on", "shift_n=2", "vicinity_shift=chi"]).scheme
    assert (s.name, s.h_dx, s.m_prime, s.shift_n, s.vicinity_shift) == (
        "ulph-esdt", 1.35, True, 2.0, "chi")
    changed = {f.name for f in dataclasses.fields(s.options)
               if getattr(s, f.name) != getattr(base, f.name)}
    assert changed == {"m_prime", "shift_n", "vicinity_shift"}  # the rest is untouched
    # an override wins over what the case set from its own parameter
    assert build_case("standing_wave", ["h_dx=1.35"], {"h_dx": 2.0}).scheme.h_dx == 2.0

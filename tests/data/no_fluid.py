"""A case whose fluid predicate selects nothing (a test of the refusal)."""

from dataclasses import dataclass

from pulph import schemes
from pulph.case import Case


@dataclass(frozen=True)
class Params:
    pass


def build(p):
    return Case(name="no_fluid", lo=(0.0, 0.0), hi=(1.0, 1.0), dx=0.05,
                fluid=lambda x, y: x > 2.0, velocity=lambda x, y: (0 * x, 0 * x),
                pressure=lambda x, y: 0 * x,
                boundaries={"left": "slip", "right": "slip", "bottom": "slip", "top": "open"},
                scheme=schemes.make("delta-plus-sph"), c0=10.0, t_end=0.1)

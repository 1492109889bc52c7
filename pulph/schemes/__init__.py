"""The schemes and their registry.

A scheme is a module here with a :class:`pulph.schemes.base.Scheme` subclass; adding one
is that module plus one line in ``REGISTRY``. Each scheme's options are a frozen
dataclass (``Scheme.Options``) with defaults, units and ranges: ``python -m pulph
--schemes`` lists them.
"""

from __future__ import annotations

import dataclasses

from pulph.config import ConfigError
from pulph.schemes.base import Scene, Scheme
from pulph.schemes.deltaplus import DeltaPlusSPH
from pulph.schemes.options import option_names, replace_options, resolve_options
from pulph.schemes.ulph import Ulph, UlphEsdt

REGISTRY: dict[str, type[Scheme]] = {
    DeltaPlusSPH.name: DeltaPlusSPH,
    UlphEsdt.name: UlphEsdt,
    Ulph.name: Ulph,
}


def register(cls: type[Scheme]) -> type[Scheme]:
    """Add a scheme class to the registry (tests and extensions; a decorator)."""
    REGISTRY[cls.name] = cls
    return cls


def scheme_class(name: str) -> type[Scheme]:
    try:
        return REGISTRY[name]
    except KeyError:
        raise ConfigError(f"unknown scheme {name!r}; valid: " + ", ".join(REGISTRY)) from None


def _foreign(name: str) -> set[str]:
    return {k for n, c in REGISTRY.items() if n != name for k in option_names(c.Options)}


@dataclasses.dataclass(frozen=True)
class Choice:
    """A scheme and its options, as a case states it and a run records it."""

    name: str
    options: object

    def asdict(self) -> dict:
        return {"name": self.name, **dataclasses.asdict(self.options)}

    def with_overrides(self, overrides) -> Choice:
        """The same scheme with options replaced (``--scheme KEY=VALUE``), checked."""
        return Choice(self.name, replace_options(self.options, self.name, overrides,
                                                 _foreign(self.name)))

    def require_dim(self, dim: int) -> None:
        """ConfigError unless the scheme has loops of dimension ``dim`` for its options."""
        cls = scheme_class(self.name)
        if dim not in cls.dims:
            raise ConfigError(f"scheme {self.name} has no {dim}-D loops (it has "
                              + ", ".join(f"{d}-D" for d in cls.dims) + ")")
        why = cls.option_refusal(self.options, dim)
        if why:
            raise ConfigError(f"scheme {self.name}: {why}")

    def build(self, scene: Scene) -> Scheme:
        self.require_dim(scene.dim)
        return scheme_class(self.name)(self.options, scene)

    def __getattr__(self, key):  # the options read through: choice.h_dx, choice.cfl
        if key.startswith("_") or key in ("name", "options"):
            raise AttributeError(key)
        return getattr(self.options, key)


def make(name: str, **options) -> Choice:
    """Scheme ``name`` with ``options`` (checked); the rest at the scheme's defaults.

    For the cases' convenience cfl <= 0 and shift_n < 0 mean the scheme's default.
    """
    cls = scheme_class(name)
    if options.get("cfl", 1.0) <= 0:
        options.pop("cfl")
    if options.get("shift_n", 0.0) < 0:
        options.pop("shift_n")
    return Choice(name, resolve_options(name, cls.Options, options, _foreign(name)))


def from_dict(d: dict) -> Choice:
    """The Choice recorded by :meth:`Choice.asdict` (a run's stored config)."""
    d = dict(d)
    name = d.pop("name")
    return Choice(name, resolve_options(name, scheme_class(name).Options, d, _foreign(name)))


__all__ = ["REGISTRY", "Choice", "Scene", "Scheme", "from_dict", "make", "register",
           "scheme_class"]

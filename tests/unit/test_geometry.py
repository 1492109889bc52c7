"""The box and its sides: validation, walls, periodic axes."""

import pytest

from pulph.config import ConfigError
from pulph.geometry import Box


def _box(**sides):
    base = {"left": "slip", "right": "slip", "bottom": "slip", "top": "open"}
    return Box((0.0, 0.0), (2.0, 1.0), {**base, **sides})


def test_walls_periodic_axes_and_open_sides():
    b = _box(left="periodic", right="periodic", top="noslip")
    b.validate()
    assert b.periodic(0) and not b.periodic(1)
    assert b.walls() == [(1, 0.0, False), (1, 1.0, True)]
    assert not b.has_open_side()
    assert _box().has_open_side() and _box().walls()[0] == (0, 0.0, False)
    p = _box(bottom="periodic", top="periodic")
    p.validate()
    assert p.periodic(1) and p.length(1) == 1.0


@pytest.mark.parametrize("sides,needle", [
    ({"left": "periodic"}, "left and right must both be periodic"),
    ({"top": "periodic"}, "bottom and top must both be periodic"),
    ({"top": "lid"}, "boundary top='lid'; valid: periodic, slip, noslip, open"),
])
def test_bad_sides_are_refused_with_one_line(sides, needle):
    with pytest.raises(ConfigError, match=needle):
        _box(**sides).validate()

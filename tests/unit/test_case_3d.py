"""The dimension stated once (issue 17): 3-D boxes, sides, lattices and their refusals."""

import dataclasses

import numpy as np
import pytest

from pulph.case import build_case
from pulph.config import ConfigError
from pulph.geometry import Box


def test_a_three_dimensional_box_has_front_and_back_and_a_two_dimensional_one_not():
    sides = {"left": "periodic", "right": "periodic", "bottom": "slip", "top": "open",
             "front": "noslip", "back": "noslip"}
    box = Box((0.0, 0.0, 0.0), (2.0, 1.0, 0.5), sides)
    box.validate()
    assert box.dim == 3 and box.periodic(0) and not box.periodic(2)
    assert [(a, w) for a, w, _ in box.walls()] == [(1, 0.0), (2, 0.0), (2, 0.5)]
    with pytest.raises(ConfigError, match="back is not a side of a 2-D box"):
        Box((0.0, 0.0), (1.0, 1.0), sides).validate()
    with pytest.raises(ConfigError, match="both be periodic or neither"):
        Box((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), {**sides, "front": "periodic"}).validate()
    with pytest.raises(ConfigError, match="2 coordinates"):
        Box((0.0,), (1.0,), {}).validate()


def test_three_dimensional_lattice_is_the_two_dimensional_one_in_layers():
    two = build_case("standing_wave", ["dx=0.1"])
    three = build_case("standing_wave_3d", ["dx=0.1", "layers=6"])
    assert three.dim == 3 and three.lattice_shape() == (*two.lattice_shape(), 6)
    nx = two.lattice_shape()[0]
    ids2, x2, y2 = two.columns(np.arange(nx))
    ids3, x3, y3, z3 = three.columns(np.arange(nx))
    assert len(np.unique(ids3)) == len(ids3) == 6 * len(ids2)
    assert np.array_equal(ids3 // 6, np.repeat(ids2, 6))
    assert np.array_equal(x3, np.repeat(x2, 6)) and np.array_equal(y3, np.repeat(y2, 6))
    assert np.allclose(np.unique(z3), 0.05 + 0.1 * np.arange(6))
    # the particle volumes fill the box's fluid
    spacing = three.lattice_spacing()
    assert len(ids3) * np.prod(spacing) == pytest.approx(2.0 * 1.0 * 0.6, rel=1e-12)


def test_three_dimensional_inputs_are_refused_where_they_are_not_built():
    with pytest.raises(ConfigError, match="m_iso_ref=smooth has 2-D loops only"):
        build_case("standing_wave_3d", ["scheme=ulph-esdt", "h_dx=1.35"],
                   ["m_iso_ref=smooth"])
    case = build_case("standing_wave_3d", ["dx=0.1"])
    with pytest.raises(ConfigError, match="gravity=.* must have 3 components"):
        dataclasses.replace(case, gravity=(0.0, -9.81)).validate()
    with pytest.raises(ConfigError, match="2-D only"):
        dataclasses.replace(case, probes=(0.5,)).validate()
    with pytest.raises(ConfigError, match="2-D only"):
        build_case("hydrostatic_tank_3d", ["block=0.3"])

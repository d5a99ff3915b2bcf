"""The thesis truck built from its description file equals the former hand-written builder.

``tests/data/tractor_semitrailer_builder_4bdd09c.npz`` holds the matrices that
``vehicles/tractor_semitrailer.py`` built by hand (commit 4bdd09c, before the description files):
M, C, K, Kf, Cf, Mf, the output rows and the road input positions, at the thesis parameters, at a
changed set (inerters, a seat stiffness and two geometry values) and with the geometric axle
positions; and K with gravity's stiffness. Issue 13's acceptance: equal to 1e-12 relative.
"""
from pathlib import Path

import numpy as np
import pytest

from ridecomfort.gravity import STANDARD_GRAVITY
from ridecomfort.vehicles import builtin_text, load, tractor_semitrailer

REFERENCE = np.load(Path(__file__).parent / "data" / "tractor_semitrailer_builder_4bdd09c.npz")
CASES = {"default": {}, "geometric": {"axle_positions": "geometric"},
         "changed": dict(b_cfz=300.0, b_sx=20.0, k_sz=12000.0, l_cs=0.3, h_5st=0.7)}


def _close(actual, expected):
    scale = max(float(np.max(np.abs(expected))), 1e-300)
    return float(np.max(np.abs(actual - expected))) / scale


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_file_built_truck_equals_the_hand_written_builder(case):
    model = tractor_semitrailer(**CASES[case])
    mats = model.matrices()
    for name in ("M", "C", "K", "Kf", "Cf", "Mf"):
        assert _close(getattr(mats, name), REFERENCE[f"{case}_{name}"]) <= 1e-12, name
    Cq, Cu = model.output_matrices()
    n = REFERENCE[f"{case}_Cq"].shape[0]            # the builder's outputs: Table 3.5's and more
    assert model.output_names[n:] == ("cab_front_fore_aft_deflection",
                                      "cab_front_vertical_deflection",
                                      "cab_rear_vertical_deflection")
    assert _close(Cq[:n], REFERENCE[f"{case}_Cq"]) <= 1e-12
    assert _close(Cu[:n], REFERENCE[f"{case}_Cu"]) <= 1e-12
    np.testing.assert_allclose(model.input_positions, REFERENCE[f"{case}_positions"], rtol=1e-12)


def test_gravity_stiffness_equals_the_former_one():
    K = tractor_semitrailer(gravity=STANDARD_GRAVITY).matrices().K
    assert _close(K, REFERENCE["gravity_K"]) <= 1e-12


def test_a_copy_of_the_file_builds_the_same_model(tmp_path):
    path = tmp_path / "truck.toml"
    path.write_text(builtin_text("tractor_semitrailer"), encoding="utf-8")
    copy, builtin = load(path).model(), load("tractor_semitrailer").model()
    for name in ("M", "C", "K", "Kf"):
        np.testing.assert_array_equal(getattr(copy.matrices(), name),
                                      getattr(builtin.matrices(), name))


def test_the_cab_mount_strokes_are_their_elements_coordinates():
    """Not in the thesis: each cab mount's own deflection (a layout's travel at a cab site) is
    the coordinate d = a.q of its element, the one its spring force k d acts on."""
    model = tractor_semitrailer(l_cf=0.8)
    Cq, Cu = model.output_matrices()
    struts = {s.name: s for s in model.struts}
    for element in ("cab front fore-aft", "cab front vertical", "cab rear vertical"):
        row = model.output_names.index(element.replace(" ", "_").replace("-", "_")
                                       + "_deflection")
        a = np.array([struts[element].dofs.get(d, 0.0) for d in model.dofs], dtype=float)
        np.testing.assert_array_equal(Cq[row], a)
        assert np.count_nonzero(a) >= 2 and not Cu[row].any()

"""Model assembly: structure, invariants and errors (thesis eq. 46-49)."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from ridecomfort.errors import ParameterError, UnstableModelError
from ridecomfort.frequency import frf
from ridecomfort.model import InertiaTerm, LinearModel, RoadInput, Strut
from ridecomfort.vehicles.tractor_semitrailer import (DOFS, SPECS, THESIS_AXLE_POSITIONS,
                                                     default_parameters, geometric_axle_positions,
                                                     tractor_semitrailer)

VERTICAL = ("z_s", "z_c", "z_tr", "z_1", "z_2", "z_3", "z_4", "z_5")


def test_dofs_in_the_order_of_eq31():
    m = tractor_semitrailer()
    assert m.dofs == ("x_s", "z_s", "x_c", "z_c", "theta_c", "x_tr", "z_tr", "theta_tr",
                      "theta_st", "z_1", "z_2", "z_3", "z_4", "z_5")
    assert m.output_names == ("seat_fore_aft", "seat_vertical", "seat_fore_aft_deflection",
                              "seat_vertical_deflection", "cab_deflection", "cab_pitch",
                              "cab_front_fore_aft_deflection", "cab_front_vertical_deflection",
                              "cab_rear_vertical_deflection")


def test_mass_matrix_entries_against_eq47():
    """Spot checks of M against the printed symbolic entries of eq. 47 (M_3, M_4 blocks)."""
    p = default_parameters(b_cfz=10.0, b_crz=20.0)
    M = tractor_semitrailer(p).matrices().M
    i = {n: k for k, n in enumerate(DOFS)}
    bf, br = 10.0, 20.0
    assert M[i["z_tr"], i["z_tr"]] == pytest.approx(bf + br + p.m_st + p.m_tr)
    assert M[i["theta_tr"], i["theta_tr"]] == pytest.approx(
        p.m_st * p.h_tr5**2 + p.m_st * p.l_tr5**2 + bf * p.l_trfc**2 + br * p.l_trrc**2 + p.I_tr)
    assert M[i["z_tr"], i["theta_tr"]] == pytest.approx(-bf * p.l_trfc - br * p.l_trrc - p.l_tr5 * p.m_st)
    assert M[i["theta_st"], i["theta_st"]] == pytest.approx(p.m_st * (p.h_5st**2 + p.l_5st**2) + p.I_st)
    assert M[i["theta_tr"], i["theta_st"]] == pytest.approx(p.m_st * (p.h_5st * p.h_tr5 + p.l_5st * p.l_tr5))
    assert M[i["z_c"], i["theta_c"]] == pytest.approx(-(bf * p.l_cf + br * p.l_cr))
    assert M[i["x_tr"], i["theta_st"]] == pytest.approx(p.h_5st * p.m_st)


def test_forcing_matrix_is_the_tyre_stiffness():
    p = default_parameters()
    mats = tractor_semitrailer(p).matrices()
    expect = np.zeros((14, 5))
    for n in range(5):
        expect[DOFS.index(f"z_{n + 1}"), n] = p[f"k_{n + 1}"]
    np.testing.assert_array_equal(mats.Kf, expect)
    assert not mats.Cf.any() and not mats.Mf.any()


def test_axle_positions():
    assert tractor_semitrailer().input_positions.tolist() == list(THESIS_AXLE_POSITIONS)
    geo = geometric_axle_positions(default_parameters())
    np.testing.assert_allclose(geo, [0.0, 3.8, 9.16, 10.47, 11.78], atol=1e-12)
    np.testing.assert_allclose(tractor_semitrailer(axle_positions="geometric").input_positions, geo)
    np.testing.assert_allclose(tractor_semitrailer().delays(25.0), np.array(THESIS_AXLE_POSITIONS) / 25.0)


def test_with_params_is_a_validated_copy():
    m = tractor_semitrailer()
    m2 = m.with_params(b_cfz=300.0)
    assert m2.params["b_cfz"] == 300.0 and m.params["b_cfz"] == 0.0
    with pytest.raises(ParameterError, match="did you mean b_cfz"):
        m.with_params(b_cfzz=1.0)


@pytest.mark.parametrize("name,value,msg", [
    ("m_s", 0.0, "must be > 0"), ("I_c", -1.0, "must be > 0"), ("k_sx", -5.0, "must be >= 0"),
    ("c_trf", -1.0, "must be >= 0"), ("b_sx", -0.1, "must be >= 0"), ("k_1", np.nan, "finite"),
    ("l_cf", np.inf, "finite"),
])
def test_invalid_parameters_are_refused(name, value, msg):
    with pytest.raises(ParameterError, match=msg):
        default_parameters(**{name: value})


def test_batch_assembly_equals_one_by_one():
    b = np.array([0.0, 100.0, 300.0])
    k = np.array([10000.0, 20000.0, 40000.0])
    batch = tractor_semitrailer(b_cfz=b, k_crz=k).matrices()
    for j in range(3):
        one = tractor_semitrailer(b_cfz=b[j], k_crz=k[j]).matrices()
        for name in ("M", "C", "K", "Kf", "Cf", "Mf"):
            np.testing.assert_array_equal(getattr(batch, name)[j], getattr(one, name))


def test_batched_geometry_assembly_equals_one_by_one():
    """Geometry varying over the batch takes the general assembly path (a pattern per
    configuration); each configuration alone takes the shared-pattern path. They must agree."""
    p = default_parameters()
    batch = {"l_cf": p.l_cf * np.array([1.0, 1.2, 0.8]), "h_cs": p.h_cs * np.array([1.0, 1.1, 0.9]),
             "l_tr5": p.l_tr5 * np.array([1.0, 0.7, 1.3]), "k_crz": np.array([1e4, 2e4, 4e4]),
             "b_cfz": np.array([0.0, 100.0, 300.0]), "k_1": p.k_1 * np.array([1.0, 0.9, 1.1])}
    model = tractor_semitrailer(**batch)
    assert any(np.ndim(v) for s in model.struts for v in s.dofs.values())   # the general path
    mats = model.matrices()
    for j in range(3):
        one = tractor_semitrailer(**{k: float(v[j]) for k, v in batch.items()}).matrices()
        for name in ("M", "C", "K", "Kf", "Cf", "Mf"):
            np.testing.assert_allclose(getattr(mats, name)[j], getattr(one, name), rtol=1e-12,
                                       atol=1e-12 * np.abs(getattr(one, name)).max(), err_msg=name)


def test_unstable_models_are_refused():
    neg = LinearModel("negative spring", ("x",), (InertiaTerm("m", 1.0, {"x": 1}),),
                      (Strut("s", {"x": 1}, k=-1.0, road={"u": -1}),), (), (RoadInput("u", 0.0),))
    with pytest.raises(UnstableModelError, match="stiffness matrix is not positive semidefinite"):
        neg.validate()
    massless = LinearModel("massless", ("x", "y"), (InertiaTerm("m", 1.0, {"x": 1}),),
                           (Strut("s", {"x": 1, "y": -1}, k=1.0),), (), (RoadInput("u", 0.0),))
    with pytest.raises(UnstableModelError, match="mass matrix is not positive definite"):
        massless.validate()


def _random_params(draw):
    values = {}
    for name, spec in SPECS.items():
        if spec.kind in ("mass", "inertia", "stiffness", "damping"):
            values[name] = spec.default * draw(st.floats(0.3, 3.0))
        elif spec.kind == "inertance":
            values[name] = draw(st.floats(0.0, 500.0))
        else:  # geometry: keep signs, perturb magnitudes
            values[name] = spec.default * draw(st.floats(0.7, 1.3))
    return values


@st.composite
def parameter_sets(draw):
    return _random_params(draw)


@settings(max_examples=25, deadline=None)
@given(parameter_sets())
def test_invariants_on_random_valid_parameters(values):
    model = tractor_semitrailer(**values)
    mats = model.validate()
    for X in (mats.M, mats.C, mats.K):
        np.testing.assert_allclose(X, X.T, rtol=0, atol=1e-9 * np.abs(X).max())
    assert np.linalg.eigvalsh(mats.M).min() > 0
    # static gain to a uniform road displacement: every vertical DOF follows the road (-> 1),
    # pitch and fore-aft DOFs stay at rest (-> 0) as f -> 0
    dof_outputs = [(d, {d: 1}) for d in DOFS]
    probe = LinearModel(model.name, model.dofs, model.inertias, model.struts,
                        tuple(__import__("ridecomfort.model", fromlist=["Output"]).Output(d, c, d)
                              for d, c in dof_outputs),
                        tuple(RoadInput(r.name, 0.0) for r in model.road_inputs))
    H = frf(probe, np.array([1e-4]), 25.0)[0]
    for j, d in enumerate(DOFS):
        if d in VERTICAL:
            assert abs(H[j] - 1) < 1e-5, d
        elif d != "x_tr" and not d.startswith("x_"):
            assert abs(H[j]) < 1e-5, d

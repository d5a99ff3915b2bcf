"""Frequency engine: quadrature accuracy is checked, FRFs are exact solves."""
import numpy as np
import pytest

from ridecomfort.errors import RideComfortError, UnstableModelError
from ridecomfort.frequency import evaluate, frf, response_spectra
from ridecomfort.iso8608 import Road
from ridecomfort.model import InertiaTerm, LinearModel, MetricSpec, Output, RoadInput, Strut
from ridecomfort.quadrature import GAUSS_WEIGHTS, KRONROD_WEIGHTS, NODES
from ridecomfort.vehicles.tractor_semitrailer import tractor_semitrailer


def test_kronrod_and_gauss_rules_have_their_degrees():
    for d in range(23):
        exact = 2.0 / (d + 1) if d % 2 == 0 else 0.0
        assert NODES**d @ KRONROD_WEIGHTS == pytest.approx(exact, abs=1e-14)
        if d <= 13:
            assert NODES**d @ GAUSS_WEIGHTS == pytest.approx(exact, abs=1e-14)
    assert abs(NODES**14 @ GAUSS_WEIGHTS - 2 / 15) > 1e-6      # so the estimate can see errors


@pytest.mark.parametrize("overrides,speed", [({}, 25.0), ({"b_cfz": 300.0, "b_crz": 300.0}, 25.0),
                                             ({"c_cfz": 500.0, "c_crz": 500.0}, 8.0),
                                             ({"b_sx": 30.0, "b_sz": 30.0}, 33.0)])
def test_quadrature_error_within_tolerance_against_dense_reference(overrides, speed):
    model = tractor_semitrailer(**overrides)
    road = Road.iso("A")
    ev = evaluate(model, speed, road)                     # default tol 1e-4
    ref = evaluate(model, speed, road, tol=1e-11)
    for name, value in ev.metrics.items():
        assert abs(value / ref.metrics[name] - 1) <= 1e-4, name
        assert ev.quadrature_error[name] <= 1e-4


def test_frf_equals_a_direct_dense_solve():
    model = tractor_semitrailer(b_cfz=100.0)
    mats = model.matrices()
    f = np.array([0.3, 1.7, 12.0])
    H = frf(model, f, 20.0)
    Cq, _ = model.output_matrices()
    tau = model.delays(20.0)
    for i, fi in enumerate(f):
        w = 2 * np.pi * fi
        Z = mats.K + 1j * w * mats.C - w**2 * mats.M
        x = np.linalg.solve(Z, mats.Kf @ np.exp(-1j * w * tau))
        np.testing.assert_allclose(H[i], Cq @ x, rtol=1e-10)


def test_rms_scales_with_road_roughness():
    m = tractor_semitrailer()
    a = evaluate(m, 25.0, Road.iso("A")).metrics
    c = evaluate(m, 25.0, Road.iso("C")).metrics
    for k in a:   # Gd(n0) x 16 -> RMS x 4 for a linear model
        assert c[k] / a[k] == pytest.approx(4.0, rel=1e-9)


def test_combined_and_vector_sums():
    ev = evaluate(tractor_semitrailer(), 25.0, Road.iso("A")).metrics
    assert ev["seat_combined_wrms"] == pytest.approx(np.hypot(ev["seat_fore_aft_wrms"], ev["seat_vertical_wrms"]))
    assert ev["seat_vector_sum_health_wrms"] == pytest.approx(
        np.hypot(1.4 * ev["seat_fore_aft_wrms"], ev["seat_vertical_wrms"]))


def test_spectra_integrate_to_the_metrics():
    model, road = tractor_semitrailer(), Road.iso("A")
    ev = evaluate(model, 25.0, road, tol=1e-8)
    f = np.geomspace(0.5, 80, 40001)
    sp = response_spectra(model, 25.0, road, f)
    rms = np.sqrt(np.trapezoid(sp.psd["seat_vertical_wrms"], f))
    assert rms == pytest.approx(ev.metrics["seat_vertical_wrms"], rel=1e-5)


def test_geometric_axle_positions_change_the_result():
    a = evaluate(tractor_semitrailer(), 25.0, Road.iso("A")).metrics
    g = evaluate(tractor_semitrailer(axle_positions="geometric"), 25.0, Road.iso("A")).metrics
    assert a["seat_vertical_wrms"] != pytest.approx(g["seat_vertical_wrms"], rel=1e-4)


def _one_mass(k=1.0e4, extra_dof=False):
    """A mass on a spring to the road; with ``extra_dof`` a massless node between them (M singular)."""
    dofs = ("x", "y") if extra_dof else ("x",)
    struts = ((Strut("upper", {"x": 1, "y": -1}, k=k), Strut("lower", {"y": 1}, k=k, road={"u": -1}))
              if extra_dof else (Strut("spring", {"x": 1}, k=k, road={"u": -1}),))
    return LinearModel("one mass", dofs, (InertiaTerm("m", 100.0, {"x": 1}),), struts,
                       (Output("x", {"x": 1}, "mass height"),), (RoadInput("u", 0.0),),
                       metrics=(MetricSpec("x_rms", "x", 0, None, "road", "m", "mass RMS"),))


@pytest.mark.parametrize("engine", ["direct", "modal"])
def test_frf_and_spectra_refuse_a_model_that_is_not_passive(engine):
    f = np.array([0.5, 2.0])
    assert np.all(np.isfinite(frf(_one_mass(), f, 10.0, engine=engine)))
    with pytest.raises(UnstableModelError, match="stiffness matrix is not positive semidefinite"):
        frf(_one_mass(k=-1.0e4), f, 10.0, engine=engine)
    with pytest.raises(UnstableModelError, match="stiffness matrix is not positive semidefinite"):
        response_spectra(_one_mass(k=-1.0e4), 10.0, Road.iso("A"), f, engine=engine)
    # a singular M is the project's error, not numpy's LinAlgError (modal) or a number (direct)
    with pytest.raises(UnstableModelError, match="mass matrix is not positive definite"):
        frf(_one_mass(extra_dof=True), f, 10.0, engine=engine)
    with pytest.raises(UnstableModelError, match="mass matrix is not positive definite"):
        response_spectra(_one_mass(extra_dof=True), 10.0, Road.iso("A"), f, engine=engine)


@pytest.mark.parametrize("bad", [{"speed": 0.0}, {"speed": np.nan}, {"f": [0.0, 1.0]},
                                 {"f": [np.inf]}])
def test_frf_refuses_bad_speed_and_frequencies(bad):
    args = {"f": [1.0], "speed": 10.0, **bad}
    with pytest.raises(RideComfortError):
        frf(_one_mass(), args["f"], args["speed"])


@pytest.mark.parametrize("engine", ["modal", "update", "direct"])
def test_a_sweep_of_the_geometry_an_output_depends_on_equals_each_configuration_alone(engine):
    """The seat's mount lever arm l_cs moves the seat's deflection outputs (their coefficients
    vary over the batch): every configuration as if evaluated alone (once an internal error)."""
    road = Road.iso("B")
    l_cs = np.array([0.1, 0.23, 0.4, 0.23])
    c_sz = np.array([600.0, 788.0, 900.0, 1200.0])    # two configurations share their outputs
    model = tractor_semitrailer(l_cs=l_cs, c_sz=c_sz)
    assert model.outputs_vary()
    batch = evaluate(model, 25.0, road, engine=engine)
    for i in range(l_cs.size):
        one = evaluate(tractor_semitrailer(l_cs=l_cs[i], c_sz=c_sz[i]), 25.0, road,
                       engine=engine)
        for name, value in one.metrics.items():
            np.testing.assert_allclose(batch.metrics[name][i], value, rtol=1e-9, err_msg=name)


def test_one_output_matrix_for_a_batch_whose_outputs_vary_is_refused():
    model = tractor_semitrailer(l_cs=np.array([0.1, 0.4]))
    with pytest.raises(RideComfortError, match="output 'seat_vertical_deflection' .* varies over the batch"):
        model.output_matrices()
    Cq, Cu = model.output_matrices(batched=True)
    assert Cq.shape == (2, len(model.outputs), len(model.dofs)) and Cu.shape[:2] == (2, 9)
    np.testing.assert_array_equal(Cq[1], tractor_semitrailer(l_cs=0.4).output_matrices()[0])
    same = tractor_semitrailer(l_cs=np.array([0.23, 0.23]))             # an array, one value
    assert not same.outputs_vary()
    np.testing.assert_array_equal(same.output_matrices()[0],
                                  tractor_semitrailer().output_matrices()[0])

"""The modal engine: agreement with the direct solve, checked quadrature, free mode, fallbacks."""
import numpy as np
import pytest

from ridecomfort import frequency, frf_engines
from ridecomfort.frequency import evaluate, frf
from ridecomfort.iso8608 import Road
from ridecomfort.model import InertiaTerm, LinearModel, MetricSpec, Output, RoadInput, Strut
from ridecomfort.thesis.cases import CASES, THESIS_SPEED, case_parameters, random_suspensions
from ridecomfort.vehicles.isolator import isolator
from ridecomfort.vehicles.tractor_semitrailer import default_parameters, tractor_semitrailer

ROAD = Road.iso("A")


def _rel(a, b):
    return np.max(np.abs(np.asarray(a) / np.asarray(b) - 1))


def _case_model(name):
    base = default_parameters()
    _, values = case_parameters(CASES[name], base)
    return tractor_semitrailer(base.with_values(**values))


def _random_model(n, seed):
    """n random cab/seat configurations of the thesis vehicle (plausible k, c, b ranges)."""
    return tractor_semitrailer(default_parameters(**random_suspensions(n, seed)))


@pytest.mark.parametrize("name", sorted(CASES))
def test_modal_equals_direct_on_the_thesis_cases(name):
    model = _case_model(name)
    modal = evaluate(model, THESIS_SPEED, ROAD)
    direct = evaluate(model, THESIS_SPEED, ROAD, engine="direct")
    assert modal.details["engine"] == "modal" and not modal.details["direct"].any()
    for k in modal.metrics:
        assert modal.metrics[k].shape == (144,)
        assert _rel(modal.metrics[k], direct.metrics[k]) <= 1e-6, k
    np.testing.assert_array_equal(modal.details["grid_level"], direct.details["grid_level"])


@pytest.mark.parametrize("panels_per_decade", [None, 4.0])
def test_quadrature_error_against_a_dense_reference(panels_per_decade):
    """1e-4 holds against a 1e-10 direct-solve reference and the estimate bounds the true error,
    on the default grid and on a coarse one where about half the configurations need refining."""
    model = _random_model(24, seed=3)
    options = {} if panels_per_decade is None else {"panels_per_decade": panels_per_decade}
    ev = evaluate(model, 25.0, ROAD, **options)
    ref = evaluate(model, 25.0, ROAD, tol=1e-10, engine="direct")
    assert np.all(ref.details["nodes"] > ev.details["nodes"])  # the reference is finer
    worst = np.zeros(24)
    for k in ev.metrics:
        err = np.abs(ev.metrics[k] / ref.metrics[k] - 1)
        assert err.max() <= 1e-4, k
        worst = np.maximum(worst, err)
        assert ev.quadrature_error[k] <= 1e-4
    assert np.all(worst <= ev.details["error"] + 1e-12)       # the estimate is a bound
    if panels_per_decade == 4.0:
        levels = ev.details["grid_level"]
        assert 0 < np.mean(levels >= 1) < 1                   # only some needed refining


def test_a_configuration_does_not_depend_on_its_batch_or_threads():
    model = _random_model(80, seed=5)
    whole = evaluate(model, 25.0, ROAD, threads=2)
    one = evaluate(model, 25.0, ROAD, threads=1)
    p = model.params
    three = {k: v[50:53] for k, v in p.changed().items()}
    part = evaluate(tractor_semitrailer(p.with_values(**three)), 25.0, ROAD)
    for k in whole.metrics:
        np.testing.assert_array_equal(whole.metrics[k], one.metrics[k])
        np.testing.assert_array_equal(part.metrics[k], whole.metrics[k][50:53])


def test_scalar_and_two_dimensional_batches_keep_their_shape():
    ev = evaluate(tractor_semitrailer(), 25.0, ROAD)
    assert isinstance(ev.metrics["seat_vertical_wrms"], float)
    assert isinstance(ev.details["grid_level"], int)
    b = np.linspace(0, 300, 6).reshape(2, 3)
    ev2 = evaluate(tractor_semitrailer(b_cfz=b), 25.0, ROAD)
    assert ev2.metrics["cab_deflection_rms"].shape == (2, 3)
    alone = evaluate(tractor_semitrailer(b_cfz=0.0), 25.0, ROAD)
    assert ev2.metrics["cab_deflection_rms"][0, 0] == alone.metrics["cab_deflection_rms"]


def test_unknown_engine_is_a_clear_error():
    with pytest.raises(frequency.RideComfortError, match="unknown engine"):
        evaluate(tractor_semitrailer(), 25.0, ROAD, engine="fast")


# ------------------------------------------------------------------- the free fore-aft mode
def test_the_vehicle_has_one_free_fore_aft_mode_and_it_is_removed_exactly():
    model = tractor_semitrailer(b_cfz=np.array([0.0, 300.0]))
    mats = frf_engines._flatten(model.matrices())
    (idx, phi), = frf_engines._free_modes(model, mats.K)       # shared by the batch: one eigh
    assert idx.tolist() == [0, 1] and phi.shape == (2, 14, 1)
    w = np.linalg.eigvalsh(mats.K)
    assert np.sum(w < 1e-10 * w.max(axis=-1, keepdims=True), axis=-1).tolist() == [1, 1]
    np.testing.assert_allclose(mats.K @ phi, 0, atol=1e-13 * np.abs(mats.K).max())
    dofs = tractor_semitrailer().dofs
    moving = {dofs[i] for i in np.flatnonzero(np.abs(phi[0, :, 0]) > 1e-8)}
    assert moving == {"x_s", "x_c", "x_tr"}              # the rigid fore-aft translation
    assert np.allclose(np.abs(phi[0, [0, 2, 5], 0]), 1 / np.sqrt(3))
    T = frf_engines._reduction_basis(mats.M, phi)
    assert T.shape == (2, 14, 13)
    np.testing.assert_allclose(np.swapaxes(T, 1, 2) @ T, np.broadcast_to(np.eye(13), (2, 13, 13)),
                               atol=1e-13)
    assert np.abs(np.swapaxes(phi, 1, 2) @ mats.M @ T).max() < 1e-9 * np.abs(mats.M).max()


def test_without_the_reduction_the_state_matrix_is_defective():
    A, *_ = tractor_semitrailer().state_space()
    lam, V = np.linalg.eig(A)
    assert np.sum(np.abs(lam) < 1e-6) == 2                  # double zero eigenvalue ...
    zero = np.flatnonzero(np.abs(lam) < 1e-6)
    assert abs(np.vdot(V[:, zero[0]], V[:, zero[1]])) > 1 - 1e-6   # ... with one eigenvector
    mats = frf_engines._flatten(tractor_semitrailer().matrices())
    Cq, _ = tractor_semitrailer().output_matrices()
    (form,) = frf_engines._forms(tractor_semitrailer(), mats, Cq, "modal")
    assert isinstance(form, frf_engines._ModalForm)
    assert form.lam.shape == (1, 26) and np.abs(form.lam).min() > 1.0


def test_modal_frf_equals_direct_including_fore_aft_outputs_at_low_frequency():
    model = tractor_semitrailer(b_cfz=120.0, b_sx=10.0)
    f = np.array([1e-3, 0.1, 0.7, 1.5, 4.0, 11.0])
    a = frf(model, f, 25.0)
    b = frf(model, f, 25.0, engine="modal")
    # atol: the modal form's quasi-static fore-aft outputs move by ~6e-12 of the largest
    # response under a 1e-16 relative change of K (measured: sparse vs dense assembly order),
    # so 1e-10 of the largest response is the engine's property; the direct solve moves by 1e-13
    np.testing.assert_allclose(b, a, rtol=1e-8, atol=1e-10 * np.abs(a).max())


def test_configurations_with_different_free_modes_in_one_batch():
    """k_sx = c_sx = b_sx = 0 frees the seat fore-aft: that configuration has two free modes, the
    others one; each group is reduced by its own, and all agree with the direct solve."""
    zero = np.array([8510.0, 0.0, 8510.0])
    model = tractor_semitrailer(k_sx=zero, c_sx=np.where(zero > 0, 606.0, 0.0))
    mats = frf_engines._flatten(model.matrices())
    groups = frf_engines._free_modes(model, mats.K)
    assert {tuple(idx): phi.shape[-1] for idx, phi in groups} == {(0, 2): 1, (1,): 2}
    modal = evaluate(model, 25.0, ROAD)
    direct = evaluate(model, 25.0, ROAD, engine="direct")
    assert not modal.details["direct"].any()
    for k in modal.metrics:
        np.testing.assert_allclose(modal.metrics[k], direct.metrics[k], rtol=1e-8, atol=1e-12)
    assert modal.metrics["seat_fore_aft_wrms"][1] < 1e-12      # the free seat does not move


def test_a_damped_free_mode_is_solved_directly():
    """k_sx = 0 with c_sx > 0: the seat hangs on its damper alone, a free motion that the damper
    couples to the cab. Removing it would not be exact, so that configuration is solved directly."""
    model = tractor_semitrailer(k_sx=np.array([8510.0, 0.0]))
    modal = evaluate(model, 25.0, ROAD)
    assert modal.details["direct"].tolist() == [False, True]
    direct = evaluate(model, 25.0, ROAD, engine="direct")
    for k in modal.metrics:
        np.testing.assert_allclose(modal.metrics[k], direct.metrics[k], rtol=1e-8)


def _two_mass_with_road_inerter(b_road):
    """x1 on a tyre (k, c) to the road; x2 tied to the road only by an inerter: a free mode that
    the road's acceleration forces (Mf), which the reduction must not drop."""
    return LinearModel(
        "probe", ("x1", "x2"),
        (InertiaTerm("m1", 10.0, {"x1": 1}), InertiaTerm("m2", 5.0, {"x2": 1})),
        (Strut("tyre", {"x1": 1}, 4000.0, 30.0, road={"u": -1}),
         Strut("inerter", {"x2": 1}, 0.0, 0.0, b_road, road={"u": -1})),
        (Output("x1", {"x1": 1}, "x1"), Output("x2", {"x2": 1}, "x2")),
        (RoadInput("u", 0.0),),
        (MetricSpec("x1_rms", "x1", 0, None, "road", "m", "x1"),
         MetricSpec("x2_acc", "x2", 2, "Wk", "comfort", "m/s^2", "x2")))


def test_a_free_mode_forced_through_road_rates_is_solved_directly():
    model = _two_mass_with_road_inerter(np.array([0.0, 2.0]))
    f = np.geomspace(0.3, 30, 7)
    np.testing.assert_allclose(frf(model, f, 20.0, engine="modal"), frf(model, f, 20.0), rtol=1e-12)
    H = frf(model, f, 20.0)
    np.testing.assert_allclose(np.abs(H[1, :, 1]), 2.0 / 7.0, rtol=1e-12)   # x2 = b/(m2+b) u
    ev = evaluate(model, 20.0, ROAD)
    assert ev.details["direct"].tolist() == [False, True]
    direct = evaluate(model, 20.0, ROAD, engine="direct")
    for k in ev.metrics:
        np.testing.assert_allclose(ev.metrics[k], direct.metrics[k], rtol=1e-12)


# ---------------------------------------------------------------- ill-conditioned fallback
def test_a_critically_damped_mode_falls_back_to_the_direct_solve():
    m, k = 3.0, 1200.0
    zeta = np.array([0.3, 1.0])                                  # 1.0: defective double pole
    c = 2 * zeta * np.sqrt(m * k)
    model = isolator(m=m, k=k, c=c)
    mats = frf_engines._flatten(model.matrices())
    Cq, _ = model.output_matrices()
    forms = frf_engines._forms(model, mats, Cq, "modal")
    kinds = {type(f).__name__: f.idx.tolist() for f in forms}
    assert kinds == {"_PairForm": [0], "_DirectForm": [1]}
    f = np.geomspace(0.1, 100, 50)
    np.testing.assert_allclose(frf(model, f, 1.0, engine="modal"), frf(model, f, 1.0), rtol=1e-12)


# ----------------------------------------------------------------------- real pair form
def test_each_configuration_gets_the_form_its_eigenvalues_allow():
    """zeta 0.3: a conjugate pair (pair form); 2.0: two real poles, overdamped (complex modal
    form); 1.0: a defective double pole (direct). All three give the direct solve's FRF,
    with the base's damper and inerter forcing the mass (orders 1 and 2 of the pair form)."""
    m, k = 3.0, 1200.0
    zeta = np.array([0.3, 2.0, 1.0])
    model = isolator(m=m, k=k, c=2 * zeta * np.sqrt(m * k), b=np.array([0.5, 0.5, 0.0]))
    mats = frf_engines._flatten(model.matrices())
    Cq, _ = model.output_matrices()
    forms = frf_engines._forms(model, mats, Cq, "modal")
    assert {type(f).__name__: f.idx.tolist() for f in forms} == {
        "_PairForm": [0], "_ModalForm": [1], "_DirectForm": [2]}
    pair = next(f for f in forms if isinstance(f, frf_engines._PairForm))
    assert pair.powers == 4                                    # (jw)^0 .. (jw)^(2 + 1)
    f = np.geomspace(0.1, 100, 50)
    np.testing.assert_allclose(frf(model, f, 1.0, engine="modal"), frf(model, f, 1.0), rtol=1e-12)


@pytest.mark.parametrize("power", [False, True])
def test_the_pair_form_equals_the_complex_modal_form(monkeypatch, power):
    """The same configurations through both modal forms: FRFs and metrics to round-off."""
    model = _random_model(20, seed=3)
    f = np.geomspace(0.05, 90, 300)
    pair = frf(model, f, 25.0, engine="modal")
    ev_pair = evaluate(model, 25.0, ROAD)
    forms = frf_engines._forms(model, frf_engines._flatten(model.matrices()),
                             model.output_matrices()[0], "modal")
    assert [type(x).__name__ for x in forms] == ["_PairForm"]
    monkeypatch.setattr(frf_engines, "_conjugate_pairs", lambda lam: np.zeros(len(lam), bool))
    complex_ = frf(model, f, 25.0, engine="modal")
    ev_complex = evaluate(model, 25.0, ROAD)
    np.testing.assert_allclose(pair, complex_, rtol=1e-9, atol=1e-12 * np.abs(complex_).max())
    for k in ev_pair.metrics:
        assert _rel(ev_pair.metrics[k], ev_complex.metrics[k]) <= 1e-11, k


def test_conjugate_pairs_are_recognised_only_in_lapack_order():
    lam = np.array([[1j - 1, -1j - 1, 2j - 3, -2j - 3],      # pairs, upper half first
                    [-1j - 1, 1j - 1, 2j - 3, -2j - 3],      # lower half first
                    [1j - 1, -1j - 1, -2.0, -3.0],           # two real (overdamped) poles
                    [1j - 1, -1j - 1.5, 2j - 3, -2j - 3]])   # not conjugates
    assert frf_engines._conjugate_pairs(lam).tolist() == [True, False, False, False]
    assert not frf_engines._conjugate_pairs(np.array([[1j - 1, -1j - 1, -2.0]])).any()


def test_forcing_the_fallback_everywhere_gives_the_direct_results(monkeypatch):
    model = _case_model("case3")
    direct = evaluate(model, THESIS_SPEED, ROAD, engine="direct")
    monkeypatch.setattr(frf_engines, "MAX_MODAL_CONDITION", 0.0)
    fallback = evaluate(model, THESIS_SPEED, ROAD)
    assert fallback.details["direct"].all()
    for k in direct.metrics:
        np.testing.assert_array_equal(fallback.metrics[k], direct.metrics[k])


def test_repeated_eigenvalues_are_caught_by_the_residual_check():
    """Two identical, uncoupled isolators: every eigenvalue is double (semisimple). Whatever basis
    eig returns, the result must equal the direct solve."""
    model = LinearModel(
        "twins", ("a", "b"),
        (InertiaTerm("ma", 3.0, {"a": 1}), InertiaTerm("mb", 3.0, {"b": 1})),
        (Strut("sa", {"a": 1}, 1200.0, 20.0, road={"u": -1}),
         Strut("sb", {"b": 1}, 1200.0, 20.0, road={"u": -1})),
        (Output("a", {"a": 1}, "a"), Output("b", {"b": 1}, "b")),
        (RoadInput("u", 0.0),))
    f = np.geomspace(0.1, 100, 40)
    np.testing.assert_allclose(frf(model, f, 1.0, engine="modal"), frf(model, f, 1.0), rtol=1e-10)

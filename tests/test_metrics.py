"""The one home of metrics (ridecomfort.metrics) and element-force outputs (the dynamic tyre load)
in both engines, against a quarter car written out by hand here: its 2x2 dynamic stiffness, the
tyre force Z_t (Z_u - U) and the ISO 8608 road PSD integrated with scipy's adaptive quad."""
import numpy as np
import pytest
from scipy.integrate import quad

from ridecomfort import metrics, timedomain
from ridecomfort.errors import RideComfortError
from ridecomfort.frequency import evaluate, frf, response_spectra
from ridecomfort.iso8608 import Road, synthesize_profile
from ridecomfort.model import (InertiaTerm, LinearModel, MetricSpec, Output, RoadInput, Strut,
                               VectorSum)

V = 90 / 3.6                      # [m/s]
ROAD = Road.iso("B")
P = dict(m_s=400.0, m_u=40.0, k_s=20e3, c_s=1.5e3, b_s=50.0, k_t=200e3, c_t=100.0)


def quarter_car(band="road", **changes):
    p = {**P, **changes}
    metric_list = (
        MetricSpec("body_vertical_wrms", "body", 2, "Wk", "comfort", "m/s^2", "body Wk"),
        MetricSpec("suspension_deflection_rms", "suspension_deflection", 0, None, band, "m",
                   "suspension deflection"),
        MetricSpec("tyre_load_rms", "tyre_load", 0, None, band, "N", "dynamic tyre load"),
        MetricSpec("suspension_force_rms", "suspension_force", 0, None, band, "N",
                   "suspension force"))
    return LinearModel(
        "quarter car", ("z_s", "z_u"),
        (InertiaTerm("body", p["m_s"], {"z_s": 1}), InertiaTerm("wheel", p["m_u"], {"z_u": 1})),
        (Strut("suspension", {"z_s": 1, "z_u": -1}, p["k_s"], p["c_s"], p["b_s"]),
         Strut("tyre", {"z_u": 1}, p["k_t"], p["c_t"], road={"u": -1})),
        (Output("body", {"z_s": 1}, "body position"),
         Output("suspension_deflection", {"z_s": 1, "z_u": -1}, "suspension deflection",
                kind="deflection"),
         Output("tyre_load", {"z_u": 1}, "dynamic tyre load", unit="N", kind="force",
                element="tyre", road={"u": -1}),
         Output("suspension_force", {"z_s": 1, "z_u": -1}, "suspension force", unit="N",
                kind="force", element="suspension")),
        (RoadInput("u", 0.0),), metric_list)


def hand_frf(f, **changes):
    """(tyre force, suspension force) per unit road height [N/m], by the 2x2 solve written out:
    [[-w^2 m_s + Z_s, -Z_s], [-Z_s, -w^2 m_u + Z_s + Z_t]] (Z_s, Z_u) = (0, Z_t) U."""
    p = {**P, **changes}
    w = 2 * np.pi * f
    zs = p["k_s"] + 1j * w * p["c_s"] - w**2 * p["b_s"]
    zt = p["k_t"] + 1j * w * p["c_t"]
    a11, a12, a22 = -w**2 * p["m_s"] + zs, -zs, -w**2 * p["m_u"] + zs + zt
    det = a11 * a22 - a12 * a12
    body = -a12 * zt / det
    wheel = a11 * zt / det
    return zt * (wheel - 1.0), zs * (body - wheel)


def hand_rms(lo, hi, which=0, **changes):
    """RMS [N] of a hand FRF over lo-hi [Hz] on ROAD: Gd(n) = Gd(n0) (n/n0)^-2, n0 = 0.1
    cycles/m, Gd(f) = Gd(n) / V (ISO 8608 clause 5.3, eq. 3 and Annex C)."""
    assert ROAD.w == (2.0,) or ROAD.w == 2.0

    def psd(logf):
        f = np.exp(logf)
        n = f / V
        return abs(hand_frf(f, **changes)[which]) ** 2 * ROAD.gd0 * (n / 0.1) ** -2 / V * f

    ms, _ = quad(psd, np.log(lo), np.log(hi), epsabs=0, epsrel=1e-12, limit=500,
                 points=np.log([1.0, 3.0, 10.0, 30.0]))
    return np.sqrt(ms)


@pytest.mark.parametrize("engine", ["modal", "direct", "update"])
def test_tyre_and_suspension_force_rms_equal_the_closed_form(engine):
    ev = evaluate(quarter_car(), V, ROAD, tol=1e-9, engine=engine)
    assert ev.units["tyre_load_rms"] == "N"
    assert ev["tyre_load_rms"] == pytest.approx(hand_rms(0.01 * V, 10 * V, 0), rel=1e-6)
    assert ev["suspension_force_rms"] == pytest.approx(hand_rms(0.01 * V, 10 * V, 1), rel=1e-6)


@pytest.mark.parametrize("engine", ["modal", "direct", "update"])
def test_a_batch_over_k_t_gives_each_configuration_its_own_tyre_force(engine):
    # 70 configurations: two threads' parts for "modal"/"direct" (>= 32 each), so the gain of
    # each part's configurations must come from their place in the whole batch
    k_t = np.geomspace(1e5, 1e6, 70)
    batch = evaluate(quarter_car(k_t=k_t), V, ROAD, engine=engine, threads=2)
    for i in (0, 33, 69):
        one = evaluate(quarter_car(k_t=float(k_t[i])), V, ROAD, engine=engine)
        for name in ("tyre_load_rms", "suspension_force_rms", "body_vertical_wrms"):
            assert batch[name][i] == pytest.approx(one[name], rel=1e-9), (name, i)
        assert batch["tyre_load_rms"][i] == pytest.approx(
            hand_rms(0.01 * V, 10 * V, 0, k_t=k_t[i]), rel=1e-4)
    # the tyre load does depend on k_t (a gain shared by all would not)
    assert batch["tyre_load_rms"][-1] / batch["tyre_load_rms"][0] > 1.5


def test_frf_and_spectra_of_a_force_output_are_the_strut_force():
    f = np.geomspace(0.3, 200.0, 50)
    k_t = np.array([1.5e5, 3e5])
    model = quarter_car(k_t=k_t)
    Y = frf(model, f, V)
    for i, k in enumerate(k_t):
        tyre, susp = hand_frf(f, k_t=k)
        np.testing.assert_allclose(Y[i, :, model.output_names.index("tyre_load")], tyre,
                                   rtol=1e-10)
        np.testing.assert_allclose(Y[i, :, model.output_names.index("suspension_force")], susp,
                                   rtol=1e-10)
    sp = response_spectra(quarter_car(), V, ROAD, f)
    gd = ROAD.gd0 * (f / V / 0.1) ** -2 / V
    np.testing.assert_allclose(sp.psd["tyre_load_rms"], abs(hand_frf(f)[0]) ** 2 * gd,
                               rtol=1e-10)


def test_explicit_band_metric_integrates_its_own_band():
    band = (0.5, 20.0)
    ev = evaluate(quarter_car(band=band), V, ROAD, tol=1e-9)
    assert ev["tyre_load_rms"] == pytest.approx(hand_rms(*band, 0), rel=1e-6)
    assert "0.5-20Hz" in ev.grid.weights
    # a band reaching beyond comfort and road bands still lies on the grid
    wide = evaluate(quarter_car(band=(0.1, 400.0)), V, ROAD, tol=1e-9)
    assert wide["tyre_load_rms"] == pytest.approx(hand_rms(0.1, 400.0, 0), rel=1e-6)


@pytest.mark.parametrize("band, why", [((20.0, 0.5), "0 < lo < hi"), ((0.0, 1.0), "0 < lo"),
                                       ((1.0, np.inf), "finite"), ("octave", "'comfort'"),
                                       ((1.0,), "two numbers")])
def test_bad_bands_are_refused_in_one_line(band, why):
    with pytest.raises(RideComfortError, match=why) as exc:
        MetricSpec("m", "body", 0, None, band, "m", "m")
    assert "\n" not in str(exc.value) and "metric m" in str(exc.value)


def test_band_names_limits_and_the_grid_bands():
    assert metrics.band_name((0.5, 20)) == "0.5-20Hz"
    assert metrics.band_limits("road", 25.0) == pytest.approx((0.25, 250.0))
    assert metrics.band_limits("comfort", 25.0) == (0.5, 80.0)
    specs = quarter_car(band=(0.5, 20.0)).metrics
    assert metrics.bands_for(25.0, specs) == (("comfort", 0.5, 80.0),
                                              ("road", pytest.approx(0.25), 250.0),
                                              ("0.5-20Hz", 0.5, 20.0))


def test_vector_sums_once_for_both_engines():
    specs = (VectorSum("vs", {"a": 1.4, "b": 1.0}, "m/s^2", "d"),
             VectorSum("missing", {"a": 1.0, "c": 1.0}, "m/s^2", "d"))
    out = metrics.vector_sums(specs, {"a": 0.3, "b": np.array([0.4, 0.0])})
    assert set(out) == {"vs"}
    np.testing.assert_allclose(out["vs"], [np.hypot(0.42, 0.4), 0.42], rtol=1e-15)


def test_force_outputs_in_terms_or_without_their_strut_are_refused():
    model = quarter_car()
    bad_term = MetricSpec("x", "body", 2, None, "comfort", "m/s^2", "x",
                          terms=(("tyre_load", 0, 1.0),))
    from dataclasses import replace
    with pytest.raises(RideComfortError, match="cannot be combined"):
        evaluate(replace(model, metrics=(bad_term,)), V, ROAD)
    outputs = tuple(replace(o, element="wheel") if o.name == "tyre_load" else o
                    for o in model.outputs)
    with pytest.raises(RideComfortError, match="element = one of the struts"):
        evaluate(replace(model, outputs=outputs), V, ROAD)


@pytest.mark.parametrize("c_t", [0.0, P["c_t"]])
def test_time_engine_force_outputs_agree_with_the_frequency_engine(c_t):
    """2 km of class B at 90 km/h (seed 3), without and with tyre damping (road-rate forcing:
    the time engine's state carries it, x~ = x - B_1 u; the damped tyre's load takes the road's
    slope on each step). The road's harmonics have deterministic amplitudes,
    so the record's mean squares are the PSD's band integrals to the rectangle rule; the start at
    static equilibrium and ~80 s of record leave the measured ratios within 1 %; 2.5 % as for the
    truck (test_timedomain). The suspension force carries b_s d'', so the inerter's term is
    checked too; the explicit band 0.5-20 Hz is the band-passed record's."""
    from dataclasses import replace
    model = quarter_car(band=(0.5, 20.0), c_t=c_t)
    model = replace(model, metrics=model.metrics + (MetricSpec(
        "body_band_wrms", "body", 2, "Wk", (0.5, 20.0), "m/s^2", "body Wk, 0.5-20 Hz"),))
    freq = evaluate(model, V, ROAD)
    sim = timedomain.simulate(model, synthesize_profile(ROAD, 2000.0, seed=3), V)
    te = timedomain.evaluate_simulation(model, sim)
    names = ("tyre_load_rms", "suspension_force_rms", "suspension_deflection_rms",
             "body_band_wrms", "body_vertical_wrms")
    for name in names:
        assert te.metrics[name] == pytest.approx(freq[name], rel=0.025), name
    # the explicit band is applied: 0.5-20 Hz leaves out some of the 0.5-80 Hz body response
    assert te.metrics["body_band_wrms"] < 0.999 * te.metrics["body_vertical_wrms"]
    # the force histories: the suspension force k_s d + c_s d' + b_s d'' is what accelerates the
    # body, m_s z_s'' = -F_s (z_s'' exact from the state space); the tyre load is k_t (z_u - u)
    body_acc = sim.accelerations["body"]
    np.testing.assert_allclose(sim.outputs["suspension_force"], -P["m_s"] * body_acc,
                               rtol=0, atol=1e-9 * P["m_s"] * np.max(np.abs(body_acc)))
    road = sim.inputs[:, 0]
    rate = np.concatenate([[0.0], np.diff(road)]) * (1000.0 / 1.0)   # the step's slope, fs = 1 kHz
    wheel = _wheel(sim)
    if c_t:      # the wheel's velocity is not an output: the load is checked through its spring
        spring = sim.outputs["tyre_load"] - c_t * (np.gradient(wheel, sim.t) - rate)
        assert np.max(np.abs(spring - P["k_t"] * (wheel - road))) < 0.05 * np.std(
            sim.outputs["tyre_load"])
    else:
        np.testing.assert_allclose(sim.outputs["tyre_load"], P["k_t"] * (wheel - road),
                                   rtol=1e-9, atol=1e-9 * P["k_t"] * np.max(np.abs(road)))
    # the streamed run gives the same metrics as the whole record
    run = timedomain.simulate_road(model, synthesize_profile(ROAD, 2000.0, seed=3), V)
    for name in names:
        assert run.evaluation.metrics[name] == pytest.approx(te.metrics[name], rel=1e-9), name


def _wheel(sim):
    """The wheel's height z_u [m] = body - suspension deflection."""
    return sim.outputs["body"] - sim.outputs["suspension_deflection"]


def test_time_engine_refuses_what_it_cannot_compute_in_one_line():
    """A weighted derivative-0 metric (the frequency engine weights it; the time engine's
    weightings are digital filters for accelerations) and a tyre damper on the road."""
    from dataclasses import replace
    model = quarter_car(c_t=0.0)
    weighted = replace(model, metrics=(MetricSpec("x", "body", 0, "Wk", "comfort", "m", "x"),))
    with pytest.raises(RideComfortError, match="weighting .Wk. on an undifferentiated") as exc:
        timedomain.evaluate_simulation(weighted, timedomain.simulate(
            model, synthesize_profile(ROAD, 100.0, seed=1), V))
    assert "\n" not in str(exc.value)
    road_inerter = replace(model, struts=tuple(
        replace(s, b=2.0) if s.name == "tyre" else s for s in model.struts))
    with pytest.raises(RideComfortError, match="road's acceleration") as exc:
        timedomain.simulate(road_inerter, synthesize_profile(ROAD, 100.0, seed=1), V)
    assert "\n" not in str(exc.value)

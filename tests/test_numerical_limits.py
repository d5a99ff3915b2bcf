"""No silent wrong number, and limits up front (issue 11 items 1 and 2, evaluate).

Absurd inputs give one line on stderr and exit status 2 within the run, naming the real cause;
extreme but meaningful ones (a rigid seat, k_sz = 1e12 N/m; a damper of 1e12 N s/m) give the
right number, checked against the physical limit and a 50-digit reference of the FRFs.
"""
import json
import subprocess
import sys

import mpmath as mp
import numpy as np
import pytest

from ridecomfort import frequency, frf_engines, solve_accuracy
from ridecomfort.cli import main
from ridecomfort.errors import RideComfortError
from ridecomfort.iso8608 import Road
from ridecomfort.quadrature import panel_count, panel_edges
from ridecomfort.vehicles.tractor_semitrailer import default_parameters, tractor_semitrailer

ROAD = Road.iso("A")
TYRES_OFF = [a for i in range(1, 6) for a in ("--set", f"k_{i}=0")]

# argv of `ridecomfort evaluate` -> what its one line on stderr must say (exit status 2)
REFUSED = [
    (["--set", "k_sz=1e308"], ["k_sz = 1e+308 N/m", "singular in double precision",
                               "seat_vertical_deflection", "accurate up to ~1e+1"]),
    (["--set", "k_sz=1e15"], ["k_sz = 1e+15 N/m", "ill-conditioned (cond ~2e+11)",
                              "off by ~", "(limit 1e-05)"]),
    (["--set", "k_cfz=1e307"], ["k_cfz = 1e+307 N/m", "singular in double precision"]),
    (["--set", "c_sz=1e300"], ["c_sz = 1e+300 N s/m", "ill-conditioned"]),
    (["--set", "b_sz=1e300"], ["numerically singular", "b_sz = 1e+300 kg"]),
    (["--set", "m_s=1e300"], ["m_s = 1e+300", "physical range"]),
    (["--set", "m_c=1e-308"], ["m_c = 1e-308", "physical range"]),
    (["--speed-kmh", "1e308"], ["1e+308 km/h", "above 138.9 m/s (500 km/h)"]),
    (["--speed-kmh", "1e6"], ["1e+06 km/h", "above 138.9 m/s (500 km/h)"]),
    (["--speed-kmh", "0.001"], ["0.001 km/h", "below 0.05 m/s (0.18 km/h)",
                                "~6.6e+06 frequency nodes", "use >= 0.18 km/h"]),
    (["--road-gd0", "1e308"], ["road Gd(n0)", "up to 1 (ISO 8608 class H", "got 1e+308"]),
    (TYRES_OFF, ["not connected to the road", "tyre 1, tyre 2, tyre 3, tyre 4, tyre 5"]),
]


@pytest.mark.parametrize("argv,words", REFUSED, ids=[" ".join(a[:2]) for a, _ in REFUSED])
def test_absurd_input_is_one_line_exit_2_in_a_real_process(argv, words, tmp_path):
    p = subprocess.run([sys.executable, "-m", "ridecomfort", "evaluate", *argv],
                       capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert p.stdout == ""
    assert p.stderr.count("\n") == 1, p.stderr          # no traceback, no RuntimeWarning
    assert not p.stderr.rstrip().endswith("..."), p.stderr     # not cut at the CLI's 300
    assert p.stderr.startswith("ridecomfort evaluate: error: ")
    for w in words:
        assert w in p.stderr, (w, p.stderr)
    assert "nearly undamped" not in p.stderr


def _json(capsys, *argv):
    assert main(["evaluate", "--json", *argv]) == 0
    return json.loads(capsys.readouterr().out)


def test_rigid_seat_limit(capsys):
    """k_sz = 1e12 N/m is the rigid-seat limit: the accelerations and cab deflection of k_sz =
    1e9 within 1e-3, and the strut force k_sz * deflection the same (the deflection falls as
    1/k_sz, it does not vanish or jump)."""
    stiff, rigid = _json(capsys, "--set", "k_sz=1e9"), _json(capsys, "--set", "k_sz=1e12")
    for name in ("seat_fore_aft_wrms", "seat_vertical_wrms", "cab_deflection_rms",
                 "seat_fore_aft_deflection_rms"):
        assert rigid[name] == pytest.approx(stiff[name], rel=1e-3), name
    assert 1e12 * rigid["seat_vertical_deflection_rms"] == pytest.approx(
        1e9 * stiff["seat_vertical_deflection_rms"], rel=1e-3)
    assert rigid["seat_vertical_wrms"] == pytest.approx(0.19382, abs=1e-5)   # was 0 at 1e308


def test_huge_damper_modal_agrees_with_direct_on_every_metric():
    """c_sz = 1e12 N s/m: the modal engine was 2.3x off the direct solve on the seat
    deflection; now every metric agrees, and the deflection follows 1/c_sz."""
    model = tractor_semitrailer(c_sz=1e12)
    modal = frequency.evaluate(model, 25.0, ROAD)
    direct = frequency.evaluate(model, 25.0, ROAD, engine="direct")
    update = frequency.evaluate(tractor_semitrailer(c_sz=np.array([1e12, 788.0])), 25.0, ROAD,
                                engine="update")
    for name in modal.metrics:
        assert modal[name] == pytest.approx(direct[name], rel=1e-6), name
        assert update[name][0] == pytest.approx(direct[name], rel=1e-6), name
    softer = frequency.evaluate(tractor_semitrailer(c_sz=1e9), 25.0, ROAD, engine="direct")
    assert 1e12 * direct["seat_vertical_deflection_rms"] == pytest.approx(
        1e9 * softer["seat_vertical_deflection_rms"], rel=1e-3)


def _reference_errors(model, f):
    """True relative errors of the double-precision direct solve's output FRFs at f [Hz],
    per output (largest over road inputs), against a 50-digit solve of the same matrices."""
    mats = frf_engines._flatten(model.matrices())
    Cq, Cu = model.output_matrices()
    w = 2 * np.pi * f
    Z = (mats.K + 1j * w * mats.C - w**2 * mats.M)[0]
    G = (mats.Kf + 1j * w * mats.Cf - w**2 * mats.Mf)[0]
    Y = Cq @ np.linalg.solve(Z, G) + Cu
    with mp.workdps(50):
        Zm = mp.matrix([[mp.mpc(complex(z)) for z in row] for row in Z])
        Yr = np.empty_like(Y)
        for j in range(G.shape[1]):
            x = mp.lu_solve(Zm, mp.matrix([mp.mpc(complex(g)) for g in G[:, j]]))
            for o in range(Cq.shape[0]):
                Yr[o, j] = complex(mp.fsum(Cq[o, i] * x[i] for i in range(Z.shape[0]))) + Cu[o, j]
    return np.abs(Y - Yr).max(axis=-1) / np.abs(Yr).max(axis=-1)


@pytest.mark.parametrize("k_sz", [1e12, 1e15, 1e18])
def test_error_estimate_matches_a_50_digit_reference(k_sz):
    """The extended-precision residual estimate of each output's error is the true error
    within 40 %, so refusing k_sz = 1e15 (estimate 3e-4 > 1e-5) is not a false alarm."""
    model = tractor_semitrailer(k_sz=k_sz)
    mats = frf_engines._flatten(model.matrices())
    Cq, Cu = model.output_matrices()
    est, _, _ = solve_accuracy._output_errors(mats, np.array([2 * np.pi * 0.3]), Cq, Cu)
    true = _reference_errors(model, 0.3)
    worst = int(np.argmax(true))
    assert true[worst] > 1e-8
    assert est[0, 0, worst] == pytest.approx(true[worst], rel=0.4)


def test_batch_names_the_bad_configuration_and_parameter():
    model = tractor_semitrailer(k_sz=np.array([7960.0, 1e9, 1e308]))
    with pytest.raises(RideComfortError, match=r"k_sz = 1e\+308 N/m"):
        frequency.evaluate(model, 25.0, ROAD)


def test_lowest_speed_is_evaluated_and_below_it_refused():
    ev = frequency.evaluate(tractor_semitrailer(), frequency.MIN_SPEED, ROAD)
    assert 0 < ev["seat_vertical_wrms"] < 1
    with pytest.raises(RideComfortError, match="below 0.05 m/s"):
        frequency.evaluate(tractor_semitrailer(), 0.99 * frequency.MIN_SPEED, ROAD)
    with pytest.raises(RideComfortError, match="above 138.9 m/s"):
        frequency.evaluate(tractor_semitrailer(), 1.01 * frequency.MAX_SPEED, ROAD)


def test_grid_is_refused_before_it_is_built():
    """A grid over MAX_NODES is refused with its size, from a count, not by building it."""
    with pytest.raises(RideComfortError, match=r"would need 9e\+06 nodes \(limit 5e\+05\)"):
        frequency.integration_plan(tractor_semitrailer(), 25.0, ROAD, panels_per_decade=2e5)


def test_panel_count_is_the_number_of_panels():
    for V in (0.05, 1.0, 25.0, 138.0):
        bands = [0.5, 80.0, 0.01 * V, 10 * V]
        for ppd, width in ((8.0, 8 * V / 12.21), (16.0, 4 * V / 12.21), (8.0, np.inf)):
            edges = panel_edges(min(bands), max(bands), bands, ppd, width)
            assert panel_count(min(bands), max(bands), bands, ppd, width) == edges.size - 1


def test_undamped_vehicle_message_names_the_mode():
    """'did not converge' says why: here a mode with damping ratio 0 in the band."""
    undamped = {n: 0.0 for n in default_parameters() if n.startswith("c_")}
    with pytest.raises(RideComfortError, match=r"did not converge.*with damping ratio 0"):
        frequency.evaluate(tractor_semitrailer(**undamped), 25.0, ROAD, max_refinements=1)


def test_update_engine_results_of_badly_scaled_configurations_are_compared():
    """The update engine's check: its output FRFs at the check frequencies against the direct
    ones; they agree here, and a 1e-3 discrepancy is caught (no known input makes the update
    engine itself that far off, so the discrepancy is put into the reference)."""
    from ridecomfort import modification
    model = tractor_semitrailer(c_sz=np.array([1e12, 788.0]))
    mats = frf_engines._flatten(model.matrices())
    plan = frequency.integration_plan(model, 25.0, ROAD)
    suspect, reference = solve_accuracy._check_accuracy(model, mats, plan)
    assert suspect.tolist() == [True, False]
    mod = modification.modification_of(model)
    assert not frequency._update_disagrees(mod, plan, reference, suspect).any()
    assert frequency._update_disagrees(mod, plan, reference * 1.001, suspect).tolist() == \
        [True, False]


def test_not_converged_pickles_as_its_message():
    """A sweep's dask worker sends errors back pickled: the message must survive."""
    import pickle
    undamped = {n: 0.0 for n in default_parameters() if n.startswith("c_")}
    with pytest.raises(frequency.NotConverged) as info:
        frequency.evaluate(tractor_semitrailer(**undamped), 25.0, ROAD, max_refinements=0)
    again = pickle.loads(pickle.dumps(info.value))
    assert isinstance(again, RideComfortError) and str(again) == str(info.value)
    # callers re-raise with more words as type(exc)(message) (timedomain.frequency_reference)
    assert str(type(info.value)("more")) == "more"

"""ridecomfort.design and ``ridecomfort optimize``: the optimum of a two-variable problem against
a dense grid, fronts non-dominated and feasible, seeds reproducible, local processes and Dask
identical to this process, an infeasible problem said so, bad specs refused in one line."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import ridecomfort as rc
from ridecomfort import design
from ridecomfort.errors import RideComfortError
from ridecomfort.sweep.run import ChunkRunner
from ridecomfort.vehicles import load

QUARTER = """
vehicle = "quarter_car"
seed = 3
speeds_kmh = [60]
road_classes = ["A"]
generations = {generations}
[variables]
k_s = {{ min = 5000, max = 60000, log = true }}
c_s = {{ min = 300, max = 6000 }}
[objectives]
body_vertical_wrms = "min"
[constraints]
suspension_deflection_rms = {{ max = {travel} }}
"""

FRONT = """
vehicle = "quarter_car"
seed = 5
speeds_kmh = [60, 90]
road_classes = ["A", "B"]
population = 24
generations = 12
[variables]
k_s = { min = 5000, max = 60000, log = true }
c_s = { min = 300, max = 6000 }
[objectives]
body_vertical_wrms = "min"
suspension_deflection_rms = "min"
[constraints]
tyre_load_rms = { max = 900 }
"""


def _quarter(travel=0.004, generations=30):
    return design.parse_optimize_spec(QUARTER.format(travel=travel, generations=generations))


def _metrics(k_s, c_s, speed=60 / 3.6, road="A"):
    model = load("quarter_car").model(k_s=np.asarray(k_s, float), c_s=np.asarray(c_s, float))
    return rc.evaluate(model, speed, rc.Road.iso(road), engine="direct").metrics


def test_single_objective_optimum_agrees_with_a_dense_grid():
    """Two variables: the optimiser's design is feasible and at least as good as the best
    feasible point of a 60 x 60 grid over the same bounds (within the grid's resolution), and
    an independent evaluation (the direct engine, built here) confirms its metrics."""
    spec = _quarter()
    res = design.optimize(spec)
    assert res.feasible
    k, c = res.best["parameters"]["k_s"], res.best["parameters"]["c_s"]
    again = _metrics(k, c)
    assert float(again["body_vertical_wrms"]) == pytest.approx(
        res.best["metrics"]["body_vertical_wrms"], rel=1e-6)
    assert float(again["suspension_deflection_rms"]) <= 0.004 * (1 + 1e-6)
    K, C = np.meshgrid(np.geomspace(5000, 60000, 60), np.linspace(300, 6000, 60))
    grid = _metrics(K.ravel(), C.ravel())
    ok = grid["suspension_deflection_rms"] <= 0.004
    best_grid = float(np.min(grid["body_vertical_wrms"][ok]))
    assert res.best["metrics"]["body_vertical_wrms"] <= best_grid * (1 + 1e-3)
    assert res.best["metrics"]["body_vertical_wrms"] >= best_grid * 0.9     # the same optimum


def test_same_seed_same_result_and_processes_change_nothing():
    spec = _quarter(generations=8)
    a = design.optimize(spec)
    b = design.optimize(spec)
    c = design.optimize(spec, workers=2)
    assert a.best == b.best == c.best
    assert a.evaluations == b.evaluations == c.evaluations


def test_dask_cluster_gives_the_same_result():
    distributed = pytest.importorskip("dask.distributed")
    spec = _quarter(generations=5)
    serial = design.optimize(spec)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        dask = design.optimize(spec, scheduler=cluster.scheduler_address)
    assert dask.best == serial.best


def test_front_is_non_dominated_and_feasible():
    spec = design.parse_optimize_spec(FRONT)
    res = design.optimize(spec)
    assert res.feasible and len(res.front) > 3
    F = np.array([[d["metrics"]["body_vertical_wrms"], d["metrics"]["suspension_deflection_rms"]]
                  for d in res.front])
    for i in range(len(F)):
        dominated = np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1)
        assert not dominated.any(), i
    for d in res.front:
        assert d["violation"] == 0.0
        assert max(d["by_condition"]["tyre_load_rms"]) <= 900.0
    # the worst condition is what is combined: 90 km/h on class B here
    d = res.front[0]
    assert d["metrics"]["body_vertical_wrms"] == max(d["by_condition"]["body_vertical_wrms"])
    # the trade-off: comfort bought with travel
    assert np.all(np.diff(F[:, 0]) >= 0) and np.all(np.diff(F[:, 1]) <= 0)


def test_an_infeasible_problem_says_so_and_gives_the_least_violating_design():
    spec = _quarter(travel=0.0001, generations=5)
    res = design.optimize(spec)
    assert not res.feasible
    assert res.best["violation"] > 0
    # the least violating: the stiffest, most damped suspension travels least
    assert res.best["metrics"]["suspension_deflection_rms"] > 0.0001


def test_weights_combine_the_conditions():
    spec = design.parse_optimize_spec(FRONT.replace(
        'road_classes = ["A", "B"]', 'road_classes = ["A", "B"]\ncombine = { weights = [1, 0, 0, 0] }'))
    prob = design.DesignProblem(spec, ChunkRunner())
    x = np.array([[20000.0, 1500.0]])
    m = prob.metrics(x)
    assert prob.combined(m, "body_vertical_wrms", "min")[0] == pytest.approx(
        m["body_vertical_wrms"][0, 0, 0])                    # the first condition alone
    assert m["body_vertical_wrms"][0, 0, 0] == pytest.approx(
        float(_metrics(20000.0, 1500.0)["body_vertical_wrms"]), rel=1e-6)


# ------------------------------------------------------------------------------ command line
def _cli(*argv, cwd):
    return subprocess.run([sys.executable, "-m", "ridecomfort", "optimize", *argv],
                          capture_output=True, text=True, cwd=cwd)


def test_optimize_json_and_files(tmp_path):
    spec = tmp_path / "seat.toml"
    spec.write_text(QUARTER.format(travel=0.004, generations=10))
    p = _cli(str(spec), "--json", "--out", "res", "--no-progress", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["feasible"] is True and out["evaluations"] > 0
    assert set(out["best"]["parameters"]) == {"k_s", "c_s"}
    assert out["best"]["metrics"]["suspension_deflection_rms"] <= 0.004 * (1 + 1e-9)
    for name in ("designs.nc", "designs.csv", "pareto.png", "summary.md", "result.json"):
        assert (tmp_path / "res" / name).stat().st_size > 0, name
    assert "k_s [N/m]" in (tmp_path / "res" / "designs.csv").read_text()


BAD = [
    ("[variables]\nk_x = { min = 1, max = 2 }\n[objectives]\nbody_vertical_wrms = \"min\"\n",
     "unknown parameter 'k_x'"),
    ("[variables]\nk_s = { min = 2, max = 1 }\n[objectives]\nbody_vertical_wrms = \"min\"\n",
     "min = 2 must be < max = 1"),
    ("[variables]\nk_s = { min = 1000, max = 2000 }\n", "needs an [objectives] table"),
    ("[variables]\nk_s = { min = 1000, max = 2000 }\n[objectives]\nbody_wrms = \"min\"\n",
     "unknown metric 'body_wrms'"),
    ("[variables]\nk_s = { min = 1000, max = 2000 }\n[objectives]\nbody_vertical_wrms = \"min\"\n"
     "[constraints]\ntravel = { max = 1 }\n", "unknown metric 'travel'"),
    ("[variables]\nk_s = { min = 1000, max = 2000 }\n[fixed]\nk_s = 1500\n[objectives]\n"
     "body_vertical_wrms = \"min\"\n", "k_s is both swept and fixed"),
    ("[variables]\nk_s = { min = 1000, max = 2000 }\n[objectives]\nbody_vertical_wrms = \"lo\"\n",
     '"min" or "max"'),
    ("[variables]\nk_s = [1, 2]\n[objectives]\nbody_vertical_wrms = \"min\"\n",
     "give bounds"),
    ("[variables\n", "optimisation spec"),
    ('metrics = ["body_vertical_wrms"]\n[variables]\nk_s = { min = 1000, max = 2000 }\n'
     '[objectives]\nbody_vertical_wrms = "min"\n', "unknown key 'metrics'"),
]


@pytest.mark.parametrize("text,words", BAD, ids=[w for _, w in BAD])
def test_bad_specs_are_one_line_exit_2_nothing_written(text, words, tmp_path, capsys):
    from ridecomfort.cli import main

    spec = tmp_path / "bad.toml"
    spec.write_text('vehicle = "quarter_car"\n' + text)
    assert main(["optimize", str(spec), "--out", str(tmp_path / "res")]) == 2
    out, err = capsys.readouterr()
    assert err.count("\n") == 1 and out == "", err
    assert words in err, (words, err)
    assert not (tmp_path / "res").exists()


def test_a_bad_spec_in_a_real_process_is_one_line_without_traceback(tmp_path):
    spec = tmp_path / "bad.toml"
    spec.write_text('vehicle = "quarter_car"\n' + BAD[3][0])
    p = _cli(str(spec), cwd=tmp_path)
    assert p.returncode == 2 and p.stdout == "" and p.stderr.count("\n") == 1, p.stderr
    assert "unknown metric 'body_wrms'" in p.stderr


def test_library_refuses_bad_specs_with_ridecomfort_error():
    with pytest.raises(RideComfortError, match="needs a \\[variables\\] table"):
        design.parse_optimize_spec('[objectives]\nseat_vertical_wrms = "min"\n')


def test_a_constraint_holds_in_every_condition():
    """Two speeds and two road classes: the travel limit is active in the worst condition
    (90 km/h, class B) and holds in all four, whatever the objective combines."""
    spec = design.parse_optimize_spec(QUARTER.format(travel=0.012, generations=20).replace(
        "speeds_kmh = [60]\nroad_classes = [\"A\"]",
        "speeds_kmh = [60, 90]\nroad_classes = [\"A\", \"B\"]\ncombine = { weights = [1, 1, 1, 1] }"))
    res = design.optimize(spec)
    assert res.feasible
    travel = res.best["by_condition"]["suspension_deflection_rms"]
    assert max(travel) <= 0.012 * (1 + 1e-6)
    assert max(travel) > 0.012 * 0.98                  # active: comfort wants more travel
    assert min(travel) < 0.5 * max(travel)             # class A travels a quarter of B's


def test_the_memo_forgets_old_designs_but_not_those_asked_for():
    """A population that repeats designs already known, asked when the memo is full: every row
    is still answered, and each equals a fresh evaluation (the memo once dropped known rows)."""
    from ridecomfort.design.search import _Memo

    spec = _quarter(generations=1)
    memo = _Memo(design.DesignProblem(spec, ChunkRunner()), size=4)
    U1 = np.array([[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]])
    U2 = np.array([[0.3, 0.4], [0.7, 0.8], [0.9, 0.1]])       # one known, two new: over 4
    memo(U1)
    F, G = memo(U2)
    fresh = design.DesignProblem(spec, ChunkRunner())
    m = fresh.metrics(fresh.values(U2))
    np.testing.assert_allclose(F, fresh.objectives(m), rtol=1e-12)
    np.testing.assert_allclose(G, fresh.violations(m), rtol=1e-12)


def test_a_design_the_engine_cannot_evaluate_is_infeasible_not_the_end_of_the_search():
    """c_s = 0 leaves the quarter car's body mode undamped: its integration does not converge.
    In a population that design is unusable (NaN metrics, an infinite objective and violation);
    the others are evaluated as if it were not there."""
    from ridecomfort.design.problem import DesignProblem
    from ridecomfort.sweep.run import ChunkRunner
    with pytest.raises(rc.RideComfortError, match="did not converge"):
        rc.evaluate(load("quarter_car").model(c_s=0.0), 60 / 3.6, rc.Road.iso("A"))
    spec = design.parse_optimize_spec(QUARTER.format(travel=0.012, generations=10).replace(
        "c_s = { min = 300, max = 6000 }", "c_s = { min = 0, max = 6000 }"))
    with ChunkRunner(1) as runner:
        problem = DesignProblem(spec, runner)
        x = np.array([[20000.0, 0.0], [20000.0, 1500.0]])
        m = problem.metrics(x)
        assert problem.unusable == 1 and np.all(np.isnan(m["body_vertical_wrms"][0]))
        assert m["body_vertical_wrms"][1, 0, 0] == pytest.approx(
            _metrics(20000.0, 1500.0)["body_vertical_wrms"], rel=1e-9)
        assert problem.objectives(m)[0, 0] == np.inf and np.isfinite(problem.objectives(m)[1, 0])
        assert problem.violations(m)[0, 0] == np.inf
        with pytest.raises(rc.RideComfortError, match="did not converge"):
            problem.metrics(x[:1])                 # nothing usable: the engine's own error


def test_a_search_started_from_a_design_is_at_least_as_good_as_it():
    """x0 (e.g. the optimum of a layout this one contains) replaces a member of the first
    population: with one generation the result is no worse than it, and without x0 it is."""
    full = design.optimize(_quarter(travel=0.012, generations=30))
    x0 = [full.best["parameters"][n] for n in ("k_s", "c_s")]
    one = design.parse_optimize_spec(QUARTER.format(travel=0.012, generations=1).replace(
        "seed = 3", "seed = 4").replace("[variables]", "polish = false\n[variables]"))
    cold = design.optimize(one)
    warm = design.optimize(one, x0=x0)
    a = full.best["metrics"]["body_vertical_wrms"]
    assert warm.best["metrics"]["body_vertical_wrms"] <= a * (1 + 1e-12)
    assert cold.best["metrics"]["body_vertical_wrms"] > a * (1 + 1e-4)    # x0 made the difference


def test_the_search_computes_only_the_metrics_it_needs_and_reports_every_one():
    """The engine's work grows with the outputs its metrics need: the search evaluates the
    objective's and the constraints' metrics only (the tyre load is neither here); the result
    reports every metric, the needed ones exactly as the search saw them."""
    spec = _quarter(generations=2)
    prob = design.DesignProblem(spec, ChunkRunner())
    x = prob.values(np.array([[0.2, 0.3], [0.6, 0.7]]))
    needed = prob.metrics(x)
    assert set(needed) == {"body_vertical_wrms", "suspension_deflection_rms"}
    every = prob.metrics(x, every=True)
    assert list(every) == ["body_vertical_wrms", "suspension_deflection_rms", "tyre_load_rms"]
    for k, v in needed.items():
        np.testing.assert_array_equal(every[k], v)
    alone = _metrics(x[:, 0], x[:, 1])
    np.testing.assert_allclose(every["tyre_load_rms"][:, 0, 0], alone["tyre_load_rms"], rtol=1e-6)
    res = design.optimize(spec)
    assert set(res.best["metrics"]) == set(every) and res.best["metrics"]["tyre_load_rms"] > 0
    model = load("quarter_car").model()
    assert [m.name for m in model.with_metrics(["tyre_load_rms"]).metrics] == ["tyre_load_rms"]
    with pytest.raises(RideComfortError, match="no metric 'tyre_force'"):
        model.with_metrics(["tyre_force"])


def test_a_vector_sum_keeps_the_metrics_it_combines():
    from ridecomfort.vehicles.tractor_semitrailer import tractor_semitrailer

    model = tractor_semitrailer().with_metrics(["seat_combined_wrms"])
    assert [m.name for m in model.metrics] == ["seat_fore_aft_wrms", "seat_vertical_wrms"]
    ev = rc.evaluate(model, 25.0, rc.Road.iso("A"))
    full = rc.evaluate(tractor_semitrailer(), 25.0, rc.Road.iso("A"))
    assert set(ev.metrics) == {"seat_fore_aft_wrms", "seat_vertical_wrms", "seat_combined_wrms"}
    np.testing.assert_allclose(ev.metrics["seat_combined_wrms"],
                               full.metrics["seat_combined_wrms"], rtol=1e-5)

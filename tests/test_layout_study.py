"""Parameters a spec adds to a vehicle, and the layout study built on them (issue 15, part 3)."""
import subprocess
import sys

import numpy as np
import pytest

from ridecomfort import design, networks, sweep
from ridecomfort.errors import RideComfortError
from ridecomfort.frequency import evaluate
from ridecomfort.gravity import STANDARD_GRAVITY
from ridecomfort.iso8608 import Road, kmh
from ridecomfort.parameters import ParameterSpec
from ridecomfort.thesis import layout_study as study
from ridecomfort.vehicles.tractor_semitrailer import (default_parameters, tractor_semitrailer,
                                                      with_added)

K1 = ParameterSpec("k1_sz", 15000.0, "N/m", "stiffness", "centring spring")


def test_an_added_parameter_is_a_parameter_of_the_truck_a_network_may_name():
    p = with_added(default_parameters(), {"k1_sz": K1}).with_values(k1_sz=np.array([5e3, 15e3]))
    named = tractor_semitrailer(p, networks={"seat vertical": networks.smith_layout(
        "S5", k="k_sz", c="c_sz", b="b_sz", k1="k1_sz")})
    for i, k1 in enumerate((5e3, 15e3)):
        number = tractor_semitrailer(default_parameters(), networks={
            "seat vertical": networks.smith_layout("S5", k="k_sz", c="c_sz", b="b_sz", k1=k1)})
        a = evaluate(named, 25.0, Road.iso("A")).metrics["seat_vertical_wrms"][i]
        assert a == pytest.approx(evaluate(number, 25.0, Road.iso("A"))
                                  .metrics["seat_vertical_wrms"], rel=1e-12)
    with pytest.raises(RideComfortError, match="already has a parameter 'k_sz'"):
        with_added(default_parameters(), {"k_sz": K1})


SPEC = """
speeds_kmh = [90]
road_classes = ["A"]
[added_parameters]
k1_sz = { value = 15000, kind = "stiffness", description = "centring spring" }
[networks]
"seat vertical" = "parallel(spring(k_sz), series(parallel(damper(c_sz), spring(k1_sz)), parallel(inerter(b_sz), spring(k1_sz))))"
[parameters]
k1_sz = [5000, 15000]
"""


def test_a_sweep_varies_an_added_parameter():
    spec = sweep.parse_spec(SPEC)
    ds = sweep.run_sweep(spec, workers=1)
    got = np.ravel(ds["seat_vertical_wrms"].values)
    for k1, v in zip((5e3, 15e3), got):
        one = tractor_semitrailer(default_parameters(), networks={
            "seat vertical": networks.smith_layout("S5", k="k_sz", c="c_sz", b="b_sz", k1=k1)})
        assert v == pytest.approx(evaluate(one, kmh(90), Road.iso("A"))
                                  .metrics["seat_vertical_wrms"], rel=1e-9)


@pytest.mark.parametrize("entry, words", [
    ('k1_sz = { value = 15000, kind = "mass" }', "kind must be one of stiffness"),
    ('k1_sz = { value = -1, kind = "stiffness" }', "must be >= 0"),
    ('k1_sz = { value = "a", kind = "stiffness" }', "value must be a number"),
    ('k1_sz = { value = 1, kind = "stiffness", unit = "N/m" }', r"give \{ value = \.\.\., kind"),
    ('k_sz = { value = 1, kind = "stiffness" }', "already has a parameter 'k_sz'"),
])
def test_a_bad_added_parameter_is_one_line(entry, words):
    text = SPEC.replace('k1_sz = { value = 15000, kind = "stiffness", description = '
                        '"centring spring" }', entry)
    with pytest.raises(RideComfortError, match=words) as info:
        sweep.parse_spec(text)
    assert "\n" not in str(info.value)


def test_every_site_and_layout_is_a_valid_optimisation_spec():
    limits = {site: 0.01 for site in study.SITES}
    for site in study.SITES:
        for layout in study.LAYOUTS:
            spec = design.parse_optimize_spec(study.site_spec_text(site, layout, limits[site]))
            names = {d.name for d in spec.sweep.dimensions}
            s = study.SITES[site][0]
            assert {f"k_{s}", f"c_{s}"} <= names
            assert (f"b_{s}" in names) == (layout not in ("S1", "S2"))
            assert len(names) == 2 + (layout not in ("S1", "S2")) + len(study.LAYOUTS[layout])


def _worst(result, gravity):
    """The design's seat a_w and travel, worst over the study's conditions, by evaluate."""
    p = dict(result.parameters)
    added = {n: ParameterSpec(n, 1.0, "", "stiffness" if n[0] == "k" else
                              "damping" if n[0] == "c" else "inertance", "")
             for n in p if n not in default_parameters()}
    params = with_added(default_parameters(), added).with_values(**p)
    model = tractor_semitrailer(params, networks={
        result.site: study.network_text(result.site, result.layout)},
        gravity=STANDARD_GRAVITY if gravity else 0.0)
    a, d = 0.0, 0.0
    for v in study.SPEEDS_KMH:
        for c in study.ROAD_CLASSES:
            m = evaluate(model, kmh(v), Road.iso(c), engine="direct").metrics
            a = max(a, m[study.OBJECTIVE])
            d = max(d, m[study.SITES[result.site][1]])
    return a, d


def test_the_study_s_designs_meet_the_travel_limit_and_evaluate_confirms_them():
    results = study.run_layout_study(sites=("seat vertical",), layouts=("S1", "S3"),
                                     gravities=(False, True), population=12, generations=10)
    limits = study.travel_limits(False), study.travel_limits(True)
    by = {(r.layout, r.gravity): r for r in results}
    for r in results:
        assert r.feasible and r.limit == limits[r.gravity]["seat vertical"]
        a, d = _worst(r, r.gravity)          # an independent evaluation (direct engine)
        assert r.objective == pytest.approx(a, rel=1e-6)
        assert r.travel == pytest.approx(d, rel=1e-6) and d <= r.limit * (1 + 1e-6)
    for g in (False, True):
        assert by["S3", g].objective < by["S1", g].objective     # S3 holds S1 (b = 0)
    table = study.study_table(results, False)
    assert "| seat vertical | 8.38 |" in table and "| S3 |" in table


def test_study_layouts_refuses_what_does_not_apply_in_one_line(tmp_path):
    for argv, words in ((["--sites", "seat"], "unknown site 'seat'"),
                        (["--layouts", "S9"], "unknown layout 'S9'"),
                        (["--gravity"], "sets its own conditions")):
        run = subprocess.run([sys.executable, "-m", "ridecomfort", "study", "layouts", *argv,
                              "--out", str(tmp_path / "o")], capture_output=True, text=True)
        assert run.returncode == 2 and words in run.stderr, run.stderr
        assert len(run.stderr.strip().splitlines()) == 1 and "Traceback" not in run.stderr
        assert not (tmp_path / "o").exists()
    run = subprocess.run([sys.executable, "-m", "ridecomfort", "study", "case1", "--sites", "x"],
                         capture_output=True, text=True)
    assert run.returncode == 2 and "applies to 'study layouts'" in run.stderr


@pytest.mark.parametrize("outer, inner, rule", [
    (outer, inner, rule) for outer, pairs in study.CONTAINS.items() for inner, rule in pairs])
def test_a_layout_set_by_its_rule_is_the_layout_it_contains(outer, inner, rule):
    """CONTAINS: with the rule's values (a bound taken to its limit: 'lo' -> 1e-9 of the main
    spring, 'hi' -> 1e9 times it), the outer layout's Z(jw) is the inner one's (Ning's 1 g
    series inerter: to 1e-4 up to 500 rad/s)."""
    site = "seat vertical"
    rng = np.random.default_rng(2)
    values = {"k_sz": 8000.0, "c_sz": 900.0, "b_sz": 40.0, "k1_sz": rng.uniform(2e3, 2e4),
              "k2_sz": rng.uniform(2e3, 2e4), "k3_sz": rng.uniform(2e4, 9e4), "b2_sz": 25.0,
              "c2_sz": 600.0}
    limit = {"lo": 8000.0 * 1e-9, "hi": 8000.0 * 1e9, "mid": 700.0}
    for x, how in rule.items():
        values[f"{x}_sz"] = (limit[how] if how in limit else
                             values[f"{how}_sz"] if isinstance(how, str) else how)
    s = 1j * np.geomspace(0.5, 500.0, 60)
    z_out = networks.dynamic_stiffness(networks.parse_network(study.network_text(site, outer)),
                                       s, values)
    z_in = networks.dynamic_stiffness(networks.parse_network(study.network_text(site, inner)),
                                      s, values)
    np.testing.assert_allclose(z_out, z_in, rtol=1e-4)
    order = study.ORDER
    assert order.index(inner) < order.index(outer)          # optimised first, to start from


def test_ctrl_c_stops_the_study_and_its_workers_in_one_line_writing_nothing(tmp_path):
    import signal
    import time
    out = tmp_path / "o"
    proc = subprocess.Popen([sys.executable, "-m", "ridecomfort", "study", "layouts",
                             "--workers", "2", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(4)                               # the workers are optimising by now
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and err.strip() == "ridecomfort study: interrupted", err
    assert not out.exists()


def test_the_conclusions_name_the_layouts_that_meet_no_travel_limit():
    from ridecomfort.thesis.report.layouts import conclusions

    def result(site, layout, objective, feasible=True):
        return study.LayoutResult(site, layout, False, objective, 0.001, 0.002, feasible,
                                  {"k": 1.0}, 10)

    results = [result("seat vertical", "S1", 0.26), result("seat vertical", "S3", 0.19),
               result("cab rear vertical", "S1", 0.41),
               result("cab rear vertical", "S4", 0.45, feasible=False)]
    text = conclusions(results, {})
    assert "No design found meets the travel limit for S4 at the cab rear vertical" in text
    assert "S4 at cab rear vertical" not in text          # not ranked as a feasible design
    assert "No design found" not in conclusions(results[:3], {})


def test_a_tie_goes_to_the_conventional_or_simpler_layout():
    def result(layout, objective, feasible=True):
        return study.LayoutResult("cab front fore-aft", layout, False, objective, 1e-5, 1e-5,
                                  feasible, {"k": 1.0}, 10)

    by = {r.layout: r for r in (result("S1", 0.42251), result("S3", 0.42250),
                                result("S5", 0.42249), result("Ning", 0.41, feasible=False))}
    assert study.best_layout(by) == "S1"                     # within 0.1 %: S1
    by["S3"] = result("S3", 0.40)
    assert study.best_layout(by) == "S3"                     # 5 % lower: S3
    assert study.best_layout({"Ning": result("Ning", 0.41, feasible=False)}) is None

"""Network elements through every frequency engine (issue 14's acceptance).

The reference is written here without the engines' realisation of a network: the vehicle's
body-coordinate matrices with the network element left out, plus the element's dynamic
stiffness Z(jw) (networks.dynamic_stiffness, the series-parallel recursion) as Z a a^T, solved
densely at every frequency. The engines instead carry the network's internal nodes as DOFs
(second-order, velocity-only or first-order states, :mod:`ridecomfort.state_space`).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import ridecomfort as rc
from ridecomfort import frequency, iso2631, networks
from ridecomfort.errors import RideComfortError
from ridecomfort.spectra import road_phasors
from ridecomfort.vehicles import load

MAXWELL = "parallel(spring(20000), series(spring(40000), damper(2000)))"
NING = "parallel(spring(20000), damper(1500), inerter(10), series(inerter(40), damper(800)))"
SEAT_S4 = "parallel(spring(7961.6), damper(788), series(damper(500), inerter(60)))"

CASES = {
    "quarter car, Maxwell suspension": ("quarter_car", {"suspension": MAXWELL}),
    "quarter car, Ning's device": ("quarter_car", {"suspension": NING}),
    "quarter car, damped tyre and S4": (
        "quarter_car", {"tyre": "parallel(spring(200000), damper(2000))",
                        "suspension": "parallel(spring(20000), series(damper(1500), inerter(50)))"}),
    "truck, series inerter at the seat": ("tractor_semitrailer", {"seat vertical": SEAT_S4}),
}


def _model(case):
    name, nets = CASES[case]
    return load(name).with_networks(nets).model()


def _coefficients(model, mapping, names):
    row = np.zeros(len(names))
    for n, v in mapping.items():
        row[names.index(n)] = v
    return row


def dense_reference(model, f, speed):
    """Output FRFs [m/m, N/m] of ``model`` with each network element as Z(jw) a a^T on the body
    coordinates (no internal nodes), solved densely at each frequency ``f`` [Hz]."""
    links = {t.link_name(pair) for t in model.networks for pair, *_ in t.links}
    body = tuple(d for d in model.dofs if d not in model.internal_dofs)
    plain = replace(model, dofs=body, networks=(),
                    struts=tuple(s for s in model.struts if s.name not in links))
    mats = plain.matrices()
    inputs = [r.name for r in model.road_inputs]
    Cq, Cu = plain.output_matrices()
    E = road_phasors(model, f, speed)                                     # (nf, m)
    w = 2 * np.pi * np.asarray(f)
    terms = [(t, _coefficients(model, t.dofs, list(body)), _coefficients(model, t.road, inputs),
              networks.dynamic_stiffness(t.text, 1j * w)) for t in model.networks]
    n, m = len(body), len(inputs)
    M, C, K = (np.reshape(x, (-1, n, n))[0] for x in (mats.M, mats.C, mats.K))
    Kf, Cf, Mf = (np.reshape(x, (-1, n, m))[0] for x in (mats.Kf, mats.Cf, mats.Mf))
    D = K + 1j * w[:, None, None] * C - w[:, None, None] ** 2 * M         # (nf, n, n)
    F = Kf + 1j * w[:, None, None] * Cf - w[:, None, None] ** 2 * Mf      # (nf, n, m)
    for _, a, g, z in terms:                          # element force -Z d on d = a.q + g.u
        D = D + z[:, None, None] * np.outer(a, a)
        F = F - z[:, None, None] * np.outer(a, g)
    q = np.linalg.solve(D, (F @ E[:, :, None]))[..., 0]                  # (nf, n)
    out = q @ Cq.T + E @ Cu.T
    by_name = {t.name: (a, g, z) for t, a, g, z in terms}
    struts = {s.name: s for s in plain.struts}
    for j, o in enumerate(model.outputs):
        if o.kind != "force":
            continue
        if o.element in by_name:
            out[:, j] *= by_name[o.element][2]
        else:
            s = struts[o.element]
            out[:, j] *= s.k + 1j * w * s.c - w ** 2 * s.b
    return out


F_CHECK = np.geomspace(0.05, 200.0, 400)
F_DENSE = np.geomspace(0.5, 80.0, 60001)        # the Wk band, for dense trapezoid sums
ROAD = rc.Road.iso("A")


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("engine", ["direct", "modal"])
def test_frf_of_every_engine_is_the_dense_solve_of_z(case, engine):
    model = _model(case)
    assert model.networks
    speed = 60 / 3.6
    ref = dense_reference(model, F_CHECK, speed)
    got = frequency.frf(model, F_CHECK, speed, engine=engine)
    scale = np.max(np.abs(ref), axis=0)              # per output: relative to its peak
    err = np.max(np.abs(got - ref) / scale)
    assert err <= 1e-9, (case, engine, err)


def _dense_wrms(model, ref_frf, f, speed, road, output, weighting):
    w = 2 * np.pi * f
    a = -(w ** 2) * ref_frf[:, model.output_names.index(output)]
    S = np.abs(a * iso2631.weighting(weighting).magnitude(f)) ** 2 * road.temporal_psd(f, speed)
    return np.sqrt(np.sum(0.5 * (S[1:] + S[:-1]) * np.diff(f)))


@pytest.mark.parametrize("case,output,weighting,metric", [
    ("quarter car, Maxwell suspension", "body_vertical", "Wk", "body_vertical_wrms"),
    ("quarter car, Ning's device", "body_vertical", "Wk", "body_vertical_wrms"),
    ("quarter car, damped tyre and S4", "body_vertical", "Wk", "body_vertical_wrms"),
    ("truck, series inerter at the seat", "seat_vertical", "Wk", "seat_vertical_wrms"),
])
def test_evaluate_in_every_engine_is_the_dense_sum(case, output, weighting, metric):
    """The ride metric (ISO 2631-1 weighted RMS over 0.5-80 Hz) of evaluate's modal, direct and
    update engines against a dense trapezoid sum of the reference FRF, to 1e-6."""
    model, speed, road = _model(case), 60 / 3.6, ROAD
    assert metric in [spec.name for spec in model.metrics]
    f = F_DENSE
    dense = _dense_wrms(model, dense_reference(model, f, speed), f, speed, road, output,
                        weighting)
    for engine in ("modal", "direct", "update"):
        ev = rc.evaluate(model, speed, road, engine=engine, tol=1e-9)
        assert float(np.ravel(ev.metrics[metric])[0]) == pytest.approx(dense, rel=1e-6), engine


def test_update_engine_on_a_batch_of_network_parameters():
    """A batch over the inertance of a parametric series inerter (S4): the update engine takes
    every configuration as a rank-r update of the base (the network's links are struts) and
    agrees with the dense sum of each configuration."""
    net = {"suspension": "parallel(spring(k_s), series(damper(c_s), inerter(b_s)))"}
    vehicle = load("quarter_car").with_networks(net)
    b = np.array([20.0, 50.0, 80.0])
    batch = vehicle.model(b_s=b)
    speed = 60 / 3.6
    ev = rc.evaluate(batch, speed, ROAD, engine="update", tol=1e-9)
    assert ev.details["modified"].all()
    for i, bi in enumerate(b):
        one = load("quarter_car").with_networks(
            {"suspension": f"parallel(spring(20000), series(damper(1500), inerter({bi})))"}).model()
        dense = _dense_wrms(one, dense_reference(one, F_DENSE, speed), F_DENSE, speed, ROAD,
                            "body_vertical", "Wk")
        assert ev.metrics["body_vertical_wrms"][i] == pytest.approx(dense, rel=1e-6), bi


@pytest.mark.parametrize("case", ["quarter car, Maxwell suspension", "quarter car, Ning's device",
                                  "quarter car, damped tyre and S4",
                                  "truck, series inerter at the seat"])
def test_simulate_agrees_with_evaluate_over_20_km(case):
    """The time engine (exact first-order-hold discretisation of the network's first-order
    form, :func:`ridecomfort.state_space.smooth_input_system`) over 20 km of class A at
    60 km/h against the frequency engine: every metric within 2 % (weighted signals
    band-passed to 0.5-80 Hz, as ``simulate --compare``). A damped tyre's load has a damper
    force c (z_u' - u') that is white up to the road's top frequency (c^2 w^2 times a road PSD
    ~ w^-2), so it needs the road sampled finely: 0.01 m (the load's ratio is 0.90 at the
    default 0.05 m, 0.966 at 0.02 m, 0.992 at 0.01 m: the linear interpolation's slope loses
    the top of the band)."""
    from ridecomfort.iso8608_stream import StreamedProfile
    from ridecomfort.metrics import COMFORT_BAND
    from ridecomfort.timedomain import frequency_reference, simulate_road

    model, speed = _model(case), 60 / 3.6
    ev = frequency_reference(model, speed, ROAD)
    spacing = 0.01 if "tyre" in case else 0.05
    run = simulate_road(model, StreamedProfile(ROAD, 20000.0, spacing, seed=1), speed,
                        band=COMFORT_BAND, record_s=0.0)
    got = run.banded.metrics
    compared = [k for k in ev.metrics if k in got]
    assert len(compared) >= 3
    for k in compared:
        assert got[k] == pytest.approx(ev.metrics[k], rel=0.02), k


# ------------------------------------------------------------------------------ command line
def _cli(*argv, cwd=None):
    import subprocess
    import sys
    return subprocess.run([sys.executable, "-m", "ridecomfort", *argv], capture_output=True,
                          text=True, cwd=cwd)


def test_evaluate_network_option_is_the_library_result():
    import json
    p = _cli("evaluate", "--network", f"seat vertical={SEAT_S4}", "--json")
    assert p.returncode == 0, p.stderr
    printed = json.loads(p.stdout)
    ev = rc.evaluate(_model("truck, series inerter at the seat"), 90 / 3.6, rc.Road.iso("A"))
    for k, v in ev.metrics.items():
        assert printed[k] == pytest.approx(float(v), rel=1e-12), k
    plain = rc.evaluate(rc.tractor_semitrailer(), 90 / 3.6, rc.Road.iso("A")).metrics
    assert printed["seat_vertical_wrms"] < 0.9 * plain["seat_vertical_wrms"]   # it does act


@pytest.mark.parametrize("network,words", [
    ("suspension", ["--network needs ELEMENT=EXPR"]),
    ("suspensio=spring(1)", ["no element or tyre 'suspensio'", "did you mean suspension"]),
    ("suspension=parallel(spring(k_x), damper(1))", ["unknown parameter 'k_x'"]),
    ("suspension=series(inerter(1), inerter(2))", ["joined by inerters only"]),
    ("suspension=parallel(spring(-1), damper(1))", ["negative", "passive"]),
    ("suspension=series(spring(0), spring(1))", ["zero in series"]),
    ("suspension=__import__('os')", ["is not spring(...)"]),
    ("suspension=parallel(spring(k_s), series(damper(c_t), inerter(10)))",
     ["'suspension: node 2' is held only by inerters", "give it a spring or a damper"]),
])
@pytest.mark.parametrize("verb", ["evaluate", "simulate"])
def test_bad_networks_are_one_line_exit_2(verb, network, words, tmp_path, capsys,
                                          monkeypatch):
    from ridecomfort.cli import main

    monkeypatch.chdir(tmp_path)
    assert main([verb, "--vehicle", "quarter_car", "--network", network]) == 2
    out, err = capsys.readouterr()
    assert err.count("\n") == 1 and out == "", err
    for w in words:
        assert w in err, (w, err)
    assert not list(tmp_path.iterdir())


def test_a_bad_network_in_a_real_process_is_one_line_without_traceback(tmp_path):
    p = _cli("simulate", "--vehicle", "quarter_car", "--network",
             "suspension=series(inerter(1), inerter(2))", cwd=tmp_path)
    assert p.returncode == 2 and p.stdout == "" and p.stderr.count("\n") == 1, p.stderr
    assert p.stderr.startswith("ridecomfort simulate: error: network of suspension")


def test_verify_takes_a_maxwell_element_with_its_massless_node(tmp_path):
    """The twin realises the Maxwell element's node as a coordinate without mass; the linear
    run takes it as a first-order state: they agree within verify's limits."""
    pytest.importorskip("exudyn")
    import json
    p = _cli("verify", "--vehicle", "quarter_car", "--network", f"suspension={MAXWELL}",
             "--length-m", "50", "--seeds", "1", "--json", "--out", str(tmp_path / "v"))
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert set(out["outputs"]) == {"body_vertical", "suspension_deflection", "tyre_load"}
    for name, o in out["outputs"].items():
        assert o["within_limit"] and o["nrms_difference"] < 0.02, name
    lin = out["linearization_relative_difference"]
    assert lin["free_dofs"] == 3                # z_s, z_u and the Maxwell node
    assert lin["M"] < 1e-12 and lin["C"] < 1e-12 and lin["K"] < 1e-6


def test_sweep_over_a_network_parameter(tmp_path):
    """A sweep spec's [networks] table: the inertance of a series inerter (S4) at the truck's
    seat, swept; each value is evaluate's for the same network, and the dataset names it."""
    from ridecomfort import sweep

    net = "parallel(spring(k_sz), damper(c_sz), series(damper(500), inerter(b_sz)))"
    spec = sweep.parse_spec(f'speeds_kmh = [60]\nroad_classes = ["A"]\n[networks]\n'
                            f'"seat vertical" = "{net}"\n[parameters]\nb_sz = [20, 60]\n')
    ds = sweep.run_sweep(spec, workers=1, progress=False)
    assert "seat vertical" in ds.attrs["networks"]
    for b in (20.0, 60.0):
        one = rc.tractor_semitrailer(networks={"seat vertical": net}, b_sz=b)
        ev = rc.evaluate(one, 60 / 3.6, rc.Road.iso("A"))
        got = float(ds["seat_vertical_wrms"].sel(b_sz=b).squeeze())
        assert got == pytest.approx(float(ev.metrics["seat_vertical_wrms"]), rel=1e-6), b
    assert float(ds["seat_vertical_wrms"].sel(b_sz=20.0).squeeze()) != pytest.approx(
        float(ds["seat_vertical_wrms"].sel(b_sz=60.0).squeeze()), rel=1e-3)
    with pytest.raises(RideComfortError, match="no element or tyre 'seat'"):
        sweep.parse_spec('speeds_kmh = [60]\nroad_classes = ["A"]\n[networks]\n'
                         'seat = "spring(1)"\n[parameters]\nb_sz = [20, 60]\n')
    with pytest.raises(RideComfortError, match=r"\[networks\] must be a table"):
        sweep.parse_spec('speeds_kmh = [60]\nroad_classes = ["A"]\nnetworks = 3\n'
                         '[parameters]\nb_sz = [20, 60]\n')


@pytest.mark.parametrize("layout", ["S4", "S5", "S7"])
def test_update_engine_condenses_a_varied_network_to_its_impedance(layout):
    """A batch varying a network's values: the update engine takes the element as one rank-1
    modification D = Z(jw) on a base without its internal nodes (modification.py), whatever the
    number of links; every configuration equals its own direct evaluation."""
    from ridecomfort import modification
    from ridecomfort.vehicles.tractor_semitrailer import tractor_semitrailer

    net = {"seat vertical": networks.smith_layout(layout, k="k_sz", c="c_sz", b="b_sz",
                                                  k1=15000.0, k2=8000.0, k3=40000.0)}
    values = {"k_sz": np.array([6e3, 9e3, 12e3]), "b_sz": np.array([30.0, 60.0, 100.0])}
    batch = tractor_semitrailer(networks=net, **values)
    mod = modification.modification_of(batch)
    assert len(mod.impedances) == 1 and mod.A.shape[1] == 1
    assert mod.keep is not None and len(mod.keep) == 14            # the body coordinates
    speed = 90 / 3.6
    up = rc.evaluate(batch, speed, ROAD, engine="update")
    assert up.details["modified"].all()
    for i in range(3):
        one = tractor_semitrailer(networks=net, **{k: v[i] for k, v in values.items()})
        ref = rc.evaluate(one, speed, ROAD, engine="direct")
        for k, v in ref.metrics.items():
            assert up.metrics[k][i] == pytest.approx(v, rel=1e-6), (layout, i, k)


# ------------------------------------------------------------------------------ vehicle files
def _quarter_car_file(tmp_path, element_lines: str) -> str:
    text = load("quarter_car").description.text
    head, rest = text.split("[elements.suspension]", 1)
    tail = rest[rest.index("\n[", 1):] if "\n[" in rest[1:] else ""
    path = tmp_path / "car.toml"
    path.write_text(head + "[elements.suspension]\n" + element_lines + "\n" + tail)
    return str(path)


def test_a_network_key_in_a_vehicle_file_is_the_network(tmp_path):
    import json
    lines = ('between = ["body", "wheel"]\ndirection = "vertical"\n'
             f'network = "{MAXWELL}"\n')
    p = _cli("evaluate", "--vehicle", _quarter_car_file(tmp_path, lines), "--json")
    assert p.returncode == 0, p.stderr
    ev = rc.evaluate(_model("quarter car, Maxwell suspension"), 90 / 3.6, rc.Road.iso("A"))
    for k, v in ev.metrics.items():
        assert json.loads(p.stdout)[k] == pytest.approx(float(v), rel=1e-12), k


@pytest.mark.parametrize("lines,words", [
    ('between = ["body", "wheel"]\ndirection = "vertical"\nk = "k_s"\n'
     f'network = "{MAXWELL}"\n', ["network", "k"]),
    ('between = ["body", "wheel"]\ndirection = "vertical"\nnetwork = "parallel(spring(k_q), '
     'damper(1))"\n', ["k_q"]),
    ('between = ["body", "wheel"]\ndirection = "vertical"\nnetwork = 3\n', ["network"]),
    ('between = ["body", "wheel"]\ndirection = "vertical"\nnetwork = "series(spring(1)"\n',
     ["network"]),
])
def test_a_bad_network_key_is_one_line_naming_the_file(tmp_path, lines, words, capsys):
    from ridecomfort.cli import main

    path = _quarter_car_file(tmp_path, lines)
    assert main(["evaluate", "--vehicle", path]) == 2
    out, err = capsys.readouterr()
    assert err.count("\n") == 1 and out == "", err
    assert "car.toml" in err and "suspension" in err, err
    for w in words:
        assert w in err, (w, err)

"""Network elements in the Exudyn twin: internal nodes as ODE2 coordinates (massless ones
included), links as spring-dampers and two-node inerter masses. Its linearisation is the linear
model's M, C, K with the nodes; its time runs follow the linear model; its static links carry
the element's static force; its force readout balances the body it pushes."""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("exudyn")

from ridecomfort import gravity, multibody as mb, state_space, timedomain  # noqa: E402
from ridecomfort import verification  # noqa: E402
from ridecomfort.errors import RideComfortError  # noqa: E402
from ridecomfort.vehicles import builtin_text, load  # noqa: E402

NING = "parallel(spring(20000), damper(1500), inerter(10), series(inerter(40), damper(800)))"
MAXWELL = "parallel(spring(20000), series(spring(40000), damper(2000)))"
SEAT = "parallel(spring(7961.6), damper(788), series(damper(500), inerter(60)))"
CASES = {"ning": ("quarter_car", {"suspension": NING}),
         "maxwell": ("quarter_car", {"suspension": MAXWELL}),
         "truck_seat": ("tractor_semitrailer", {"seat vertical": SEAT})}
# a seat strut along the body's turning axes, written from the body to the seat (its marker
# measures -d), with two internal nodes (spring, damper and inerter in series)
HALF_CAR = {"half_car_carriage": (Path(__file__).parent / "data" / "half_car_seat.toml", {
    "seat_fore_aft": "parallel(spring(3000), series(spring(6000), damper(300), inerter(5)))"})}


def _vehicle(case):
    name, networks = {**CASES, **HALF_CAR}[case]
    return load(name).with_networks(networks)


def _rel(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


@pytest.mark.parametrize("case", [*CASES, *HALF_CAR])
def test_linearisation_includes_the_network_nodes(case):
    """The twin's M, C, K in model.dofs (the internal node last) equal the linear model's: M and
    C to round-off, K to the numerical Jacobian's accuracy. The Maxwell node is massless (a
    zero row of M, realised as an ODE2 coordinate without mass)."""
    v = _vehicle(case)
    model = v.model()
    mats = model.matrices()
    lin = mb.linearize(v, v.parameters())
    assert lin.coordinates == model.dofs and lin.free_dofs == len(model.dofs)
    assert model.dofs[-1].endswith(": node 3" if case in HALF_CAR else ": node 2")
    assert _rel(lin.M, mats.M) < 1e-10
    assert _rel(lin.C, mats.C) < 1e-10
    assert _rel(lin.K, mats.K) < 1e-6
    assert _rel(lin.Kf, mats.Kf) < 1e-9
    if case == "maxwell":
        assert not np.any(mats.M[-1]) and np.abs(lin.M[-1]).max() == 0.0


@pytest.mark.parametrize("case", ["ning", "maxwell", "truck_seat"])
def test_design_preload_puts_the_nodes_at_rest_and_the_links_carry_the_static_force(case):
    """Under gravity the twin rests at the design position with every network node at its static
    position (coordinate 0), and its link springs' forces add up, at node 0, to the element's
    static force of the linear model (gravity.static_strut_forces)."""
    import exudyn as exu

    v = _vehicle(case)
    p = v.parameters()
    model = v.model(p)
    twin = mb.build(v, p)
    q = twin.selection() @ mb.static_equilibrium(twin)
    assert np.abs(q).max() < 1e-9
    (term,) = model.networks
    forces = gravity.static_strut_forces(model, v.gravity_load(p, mb.STANDARD_GRAVITY))
    at_node0 = 0.0
    for pair, *_ in term.links:
        name = term.link_name(pair)
        if name in twin.springs and 0 in pair:
            obj, sign = twin.springs[name]
            f = float(np.atleast_1d(twin.mbs.GetObjectOutput(obj, exu.OutputVariableType.Force))[0])
            assert sign * f == pytest.approx(forces[name], rel=1e-9, abs=1e-9)
            at_node0 += sign * f if pair[0] == 0 else -sign * f
    assert abs(forces[term.name]) > 100.0                      # it does carry weight
    assert at_node0 == pytest.approx(forces[term.name], rel=1e-9)


@pytest.mark.parametrize("case", list(CASES))
def test_a_run_at_rest_stays_at_rest_and_the_tyres_carry_the_weight(case):
    """On a flat road the network twin stays in its static equilibrium (the step residuals are
    the round-off of the preloaded springs' forces) and its tyres carry the whole weight."""
    v = _vehicle(case)
    p = v.parameters()
    geo = v.geometry(p)
    g = mb.STANDARD_GRAVITY
    weight = g * sum(float(geo.mass[b]) for b in v.description.bodies)
    m = len(v.description.tyres)
    run = mb.simulate(v, p, np.arange(11) / 1000.0, np.zeros((11, m)), gravity=g)
    assert sum(run.static_tyre_loads.values()) == pytest.approx(weight, rel=1e-9)
    assert max(np.abs(y).max() for y in run.outputs.values()) < 1e-9


@pytest.mark.parametrize("case, gravity_", [("ning", mb.STANDARD_GRAVITY),
                                            ("truck_seat", 0.0)])
def test_time_run_follows_the_linear_model_as_well_as_the_plain_vehicle(case, gravity_):
    """verify's comparison (linear time engine against the twin on a class A road) for the
    network vehicle is as close as for the vehicle without the network (the truck without
    gravity, whose fore-aft outputs otherwise differ by gravity's stiffness)."""
    name, _ = CASES[case]
    runs = {}
    for label, v in (("plain", load(name)), ("network", _vehicle(case))):
        runs[label] = verification.verify(v.model(), "A", 12.0 if name == "quarter_car" else 25.0,
                                          50 / 3.6, vehicle=v,
                                          diagnose=False, gravity=gravity_).metrics
    for out, plain in runs["plain"].items():
        net = runs["network"][out]["nrms_difference"]
        assert net <= 1.5 * plain["nrms_difference"] + 1e-4, out
        assert net < (2e-3 if name == "quarter_car" else 0.03), out


def test_massless_node_time_run_matches_the_exact_first_order_form():
    """The Maxwell element's node has no mass: the twin integrates its zero-mass ODE2 coordinate
    with the implicit trapezoidal rule (its force balance c z' = k (d - z) at each step's end).
    Its response to a smooth bump equals the linear model's exact first-order form
    (state_space.first_order_system, the node a first-order state) to the integrator's error,
    which a fake node mass of 0.01 kg would exceed fivefold."""
    v = _vehicle("maxwell")
    model = v.model()
    fs = 8000.0
    t = np.arange(int(0.8 * fs) + 1) / fs
    u = (0.02 * np.sin(np.pi * np.clip(t / 0.3, 0, 1)) ** 2)[:, None]   # a 0.3 s bump [m]
    run = mb.simulate(v, None, t, u, gravity=mb.STANDARD_GRAVITY)
    mats = model.matrices()
    flat = replace(mats, **{k: getattr(mats, k)[None] for k in ("M", "C", "K", "Kf", "Cf", "Mf")})
    kinds = state_space.node_kinds(model, flat.M, flat.C, flat.K)
    assert kinds[0, 0] == state_space.FIRST
    names = ["body_vertical", "suspension_deflection"]
    Cq, Cu = model.output_matrices()
    rows = [model.output_names.index(n) for n in names]
    sys_ = state_space.first_order_system(model, flat, kinds[0], Cq[rows], Cu[rows])
    Phi, G0, G1 = timedomain.discretize_foh(sys_.A[0], sys_.B[0][0], 1 / fs)
    X = timedomain.propagate(Phi, u[:-1] @ G0.T + u[1:] @ G1.T, np.zeros(sys_.A.shape[-1]))
    Y = X @ sys_.Cx[0].T + u @ sys_.Cu[0].T
    for i, name in enumerate(names):
        assert np.abs(Y[:, i]).max() > 1e-3, name
        # trapezoidal error at 8 kHz: 4e-7 (body), 6e-6 (deflection); a 0.01 kg node: 3e-5
        assert verification.difference_metrics(Y[:, i], run.outputs[name])[
            "nrms_difference"] < 1.5e-5, name


def test_network_force_readout_balances_the_sprung_mass(tmp_path):
    """A force output of the network element (the sum of its links' forces at node 0, internal
    node coordinates and inerter accelerations included) is what accelerates the sprung mass:
    m_s z_s'' = -F, read from the twin's run."""
    text = builtin_text("quarter_car") + '\n[outputs.suspension_force]\nforce = "suspension"\n'
    path = tmp_path / "qc_force.toml"
    path.write_text(text)
    v = load(path).with_networks({"suspension": NING})
    fs = 2000.0
    t = np.arange(int(0.6 * fs) + 1) / fs
    u = (0.01 * np.sin(2 * np.pi * 3.0 * t) * np.clip(t / 0.1, 0, 1))[:, None]
    run = mb.simulate(v, None, t, u, gravity=0.0)
    F = run.outputs["suspension_force"]
    inertia = v.parameters()["m_s"] * mb.sampled_derivative(run.outputs["body_vertical"], fs, 2)
    assert np.abs(F).max() > 50.0
    inner = slice(2, -2)
    assert np.abs(F[inner] + inertia[inner]).max() < 1e-3 * np.abs(F).max()


def test_network_force_sums_the_links_at_node_0():
    """network_force on hand-made signals: k d + c d' of the parallel link, the inerter and
    damper in series through node 2 (link 0-2 counts b (d - x)'', link 1-2 does not act at 0)."""
    (term,) = _vehicle("ning").model().networks
    fs = 1000.0
    t = np.arange(200) / fs
    d = 1e-3 * t ** 2
    x = 2e-3 * t ** 3
    got = mb.network_force(term, d, {"suspension: node 2": x}, fs)
    expect = (20000 * d + 1500 * 2e-3 * t + 10 * 2e-3) + 40 * (2e-3 - 12e-3 * t)
    assert np.abs(got[1:-1] - expect[1:-1]).max() < 1e-9 * np.abs(expect).max()


def test_a_tyre_network_is_refused_in_one_line():
    tyre = "parallel(spring(150000), series(spring(100000), damper(500)))"
    v = load("quarter_car").with_networks({"tyre": tyre})
    with pytest.raises(RideComfortError, match=r"tyre 'tyre': the twin realises networks on "
                                               r"elements, not on tyres"):
        mb.build(v)

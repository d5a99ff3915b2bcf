"""Network elements in the symbolic derivation: each internal node of a network element or tyre
is a generalised coordinate and each link a parallel k-c-b strut in T, V and R, so the derived
matrices equal the numeric model's (compared as in ``tests/test_symbolic_vehicles.py``);
``ridecomfort derive`` prints each network's Z(s) and takes ``--network``; and
networks.transmissibility of the 1-DOF isolator against thesis eq. 8."""
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from ridecomfort import networks, symbolic
from ridecomfort.cli import main
from ridecomfort.vehicles import load
from test_network_engines import MAXWELL, NING, SEAT_S4 as SEAT      # issue 14's acceptance
from test_symbolic_vehicles import _assert_equal, _random_parameters

S4 = "parallel(spring(k_s), series(damper(c_s), inerter(b_s)))"
TYRE = "parallel(spring(k_t), damper(300))"
CASES = {
    "quarter car, Maxwell suspension": ("quarter_car", {"suspension": MAXWELL}),
    "quarter car, Ning's device": ("quarter_car", {"suspension": NING}),
    "quarter car, parametric S4": ("quarter_car", {"suspension": S4}),
    "quarter car, tyre network": ("quarter_car", {"tyre": TYRE}),
    "quarter car, S4 and tyre network": ("quarter_car", {"suspension": S4, "tyre": TYRE}),
    "quarter car, tyre with a node on the road side": (
        "quarter_car", {"tyre": "parallel(spring(k_t), series(damper(300), spring(3e5)))"}),
    "truck, seat network": ("tractor_semitrailer", {"seat vertical": SEAT}),
}


@pytest.mark.parametrize("case", CASES)
def test_derivation_with_networks_equals_the_numeric_model(case):
    name, nets = CASES[case]
    vehicle = load(name).with_networks(nets)
    model = vehicle.model()
    sm = symbolic.derive(vehicle)
    assert model.networks
    assert sm.coordinates == model.dofs             # nodes named and ordered as the model's
    assert list(sm.networks) == [t.name for t in model.networks]
    _assert_equal(vehicle, vehicle.parameters(b_s=30.0) if "b_s" in vehicle.specs
                  else vehicle.parameters())
    rng = np.random.default_rng(7)
    for _ in range(3 if name == "tractor_semitrailer" else 10):
        # inertances > 0: S4's inerter is in series (0 leaves its node held by nothing)
        _assert_equal(vehicle, _random_parameters(vehicle, rng, inertance=(1.0, 50.0)))


def test_tyre_network_case_has_no_internal_node_but_road_damping():
    sm = symbolic.derive(load("quarter_car").with_networks({"tyre": TYRE}))
    i, u = sm.coordinates.index, sm.inputs.index
    assert sm.coordinates == ("z_s", "z_u") and sm.networks["tyre"].nodes == ()
    assert sm.Cf[i("z_u"), u("u")] == 300 and sm.Kf[i("z_u"), u("u")] == sp.Symbol("k_t")


def test_s4_matrices_by_hand():
    """S4 on the quarter car: the damper c_s spans d = z_s - z_u to the node x, the inerter
    b_s spans x to the wheel (x_1 = 0): T gets 1/2 b_s x'^2, R 1/2 c_s (d' - x')^2."""
    sm = symbolic.derive(load("quarter_car").with_networks({"suspension": S4}))
    ms, mu, ks, cs, bs, kt, ct = sp.symbols("m_s m_u k_s c_s b_s k_t c_t")
    assert sm.coordinates == ("z_s", "z_u", "suspension: node 2")
    assert sm.M == sp.diag(ms, mu, bs)
    assert sm.C == sp.Matrix([[cs, -cs, -cs], [-cs, cs + ct, cs], [-cs, cs, cs]])
    assert sm.K == sp.Matrix([[ks, -ks, 0], [-ks, ks + kt, 0], [0, 0, 0]])


def test_a_network_key_in_a_vehicle_file_derives_and_is_cached_apart(tmp_path):
    text = (Path(symbolic.__file__).parent / "data" / "vehicles" / "quarter_car.toml").read_text()
    law = 'k = "k_s"\nc = "c_s"\nb = "b_s"\n'
    assert law in text
    path = tmp_path / "s4_car.toml"
    path.write_text(text.replace(law, f'network = "{S4}"\n', 1))
    vehicle = load(str(path))
    sm = symbolic.derive(vehicle)
    assert sm.coordinates[-1] == "suspension: node 2"
    _assert_equal(vehicle, vehicle.parameters(b_s=12.0))
    # with_networks keeps the file text: the caches must not hand back the plain derivation
    plain = load("quarter_car")
    assert len(symbolic.derive(plain).coordinates) == 2
    assert len(symbolic.derive(plain.with_networks({"suspension": S4})).coordinates) == 3
    assert len(symbolic.derive(plain.with_networks({"suspension": MAXWELL})).coordinates) == 3
    _assert_equal(plain.with_networks({"suspension": MAXWELL}), plain.parameters())
    assert symbolic.derive(plain.with_networks({"suspension": S4})) is symbolic.derive(
        plain.with_networks({"suspension": S4}))


def _printed_z(out: str, element: str) -> str:
    lines = [ln for ln in out.splitlines() if ln.strip().startswith(f"Z[{element}](s) = ")]
    assert len(lines) == 1, out
    return lines[0].split("=", 1)[1]


def test_derive_prints_s4s_dynamic_stiffness_as_its_closed_form(capsys):
    assert main(["derive", "--vehicle", "quarter_car", "--network", f"suspension={S4}"]) == 0
    out = capsys.readouterr().out
    assert "q = (z_s, z_u, suspension: node 2)" in out
    k, c, b, s = sp.symbols("k_s c_s b_s s")
    printed = sp.sympify(_printed_z(out, "suspension"), locals={"k_s": k, "c_s": c, "b_s": b,
                                                                "s": s})
    # by hand: a damper is c s, an inerter b s^2 (force per displacement); in series
    # 1/Z = 1/(c s) + 1/(b s^2), so Z = c b s^2 / (c + b s); the spring k in parallel adds
    closed = k + c * b * s**2 / (c + b * s)
    assert sp.simplify(printed - closed) == 0
    num, den = sp.fraction(printed)                # printed as one fraction N(s)/D(s)
    assert sp.Poly(num, s).degree() == 2 and sp.Poly(den, s).degree() == 1


def test_derive_prints_a_numeric_network_and_a_tyre_network(capsys):
    assert main(["derive", "--vehicle", "quarter_car", "--network", f"suspension={NING}",
                 "--network", f"tyre = {TYRE}"]) == 0
    out = capsys.readouterr().out
    s = sp.Symbol("s")
    ning = sp.sympify(_printed_z(out, "suspension"), locals={"s": s})
    series = 1 / (1 / (40 * s**2) + 1 / (800 * s))
    assert sp.simplify(ning - (20000 + 1500 * s + 10 * s**2 + series)) == 0
    tyre = sp.sympify(_printed_z(out, "tyre"), locals={"k_t": sp.Symbol("k_t"), "s": s})
    assert sp.expand(tyre - (sp.Symbol("k_t") + 300 * s)) == 0
    assert "Cf[z_u, u] = 300" in out


def test_latex_shows_the_networks_and_their_nodes(tmp_path, capsys):
    target = tmp_path / "s4.tex"
    assert main(["derive", "--vehicle", "quarter_car", "--network", f"suspension={S4}",
                 "--latex", str(target)]) == 0
    assert "3 DOF" in capsys.readouterr().out
    tex = target.read_text()
    assert "x_{\\text{suspension},2}" in tex and "Z_{\\text{suspension}}(s) = \\frac{" in tex
    assert "\\texttt{parallel(spring(k\\_s)" in tex and "_f_" not in tex


@pytest.mark.parametrize("option, message", [
    ("suspension", "--network needs ELEMENT=EXPR"),
    ("=spring(1)", "--network needs ELEMENT=EXPR"),
    ("suspension=", "--network needs ELEMENT=EXPR"),
    ("suspenson=spring(1)", "no element or tyre 'suspenson'"),
    ("suspension=parallel(spring(k_x), damper(1))", "unknown parameter 'k_x'"),
    ("suspension=series(spring(1))", "at least two branches"),
    ("suspension=parallel(spring(1), eval(2))", "is not spring(...)"),
])
def test_a_bad_network_option_is_one_line_and_exit_2(option, message, capsys, tmp_path):
    target = tmp_path / "bad.tex"
    assert main(["derive", "--vehicle", "quarter_car", "--network", option,
                 "--latex", str(target)]) == 2
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert message in err and "\n" not in err and not captured.out
    assert not target.exists()


def test_a_network_option_given_twice_is_refused(capsys):
    assert main(["derive", "--vehicle", "quarter_car", "--network", "suspension=spring(1)",
                 "--network", "suspension=spring(2)"]) == 2
    err = capsys.readouterr().err.strip()
    assert "'suspension' is given twice" in err and "\n" not in err


# ------------------------------------------------------------------------ transmissibility
def test_transmissibility_of_s3_is_thesis_eq_8():
    """Kuhnert et al.'s isolator (thesis eq. 6-8): m x'' = -b (x''-x0'') - c (x'-x0') -
    k (x-x0), so X/X0 = (k + j w c - w^2 b) / (k + j w c - w^2 (m + b))."""
    m, k, c, b = 120.0, 3.0e4, 450.0, 35.0
    w = np.linspace(0.1, 200.0, 301)
    eq8 = (k + 1j * w * c - w**2 * b) / (k + 1j * w * c - w**2 * (m + b))
    got = networks.transmissibility(networks.smith_layout("S3"), m, w,
                                    {"k": k, "c": c, "b": b})
    np.testing.assert_allclose(got, eq8, rtol=1e-12)
    got = networks.transmissibility(f"parallel(spring({k}), damper({c}), inerter({b}))", m, w)
    np.testing.assert_allclose(got, eq8, rtol=1e-12)


def test_transmissibility_where_z_is_infinite_is_one():
    """A spring k in series with an inerter b resonates losslessly at w^2 = k/b: 1/Z = 1/k -
    1/(b w^2) = 0, Z is infinite and the mass follows the base."""
    net = "series(spring(100), inerter(1))"
    z = networks.dynamic_stiffness(net, 10j)
    assert np.isinf(z)
    got = networks.transmissibility(net, 5.0, np.array([10.0, 3.0]))
    assert got[0] == 1.0
    # away from the resonance it is Z / (Z - m w^2) with Z = 1/(1/k - 1/(b w^2))
    z3 = 1 / (1 / 100 - 1 / 9)
    assert got[1] == pytest.approx(z3 / (z3 - 5.0 * 9))

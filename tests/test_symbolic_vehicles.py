"""The symbolic Lagrange derivation of any vehicle description equals the builder's linear model
(M, C, K, Kf, Cf, Mf), for every built-in vehicle and a vehicle written only as a test file."""
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from ridecomfort import symbolic
from ridecomfort.cli import main
from ridecomfort.kinematics import exact_kinematics, rotation
from ridecomfort.vehicles import VehicleFileError, builtin_names, load

FILES = Path(__file__).parent / "data" / "vehicles"
CHECK = FILES / "symbolic_check.toml"
#: every built-in vehicle and every description file of the tests
VEHICLES = (*builtin_names(), *(str(p) for p in sorted(FILES.glob("*.toml"))))
NAMES = ("M", "C", "K", "Kf", "Cf", "Mf")


def _random_parameters(vehicle, rng, inertance=(0.0, 50.0)):
    """Valid random values of the independent parameters: positive kinds scaled by 0.5-2,
    inertances in ``inertance`` [kg] (0-50), lengths moved by up to 0.5 m."""
    values = {}
    for name, spec in vehicle.specs.items():
        if spec.kind == "length":
            values[name] = spec.default + rng.uniform(-0.5, 0.5)
        elif spec.kind == "inertance":
            values[name] = rng.uniform(*inertance)
        elif spec.kind == "ratio":
            values[name] = spec.default
        else:
            values[name] = spec.default * rng.uniform(0.5, 2.0)
    return vehicle.parameters(**values)


def _assert_equal(vehicle, params):
    mats = vehicle.model(params).matrices()
    for name, sym in zip(NAMES, symbolic.numeric(params, vehicle)):
        num = getattr(mats, name)
        scale = max(np.abs(num).max(), 1e-300)
        np.testing.assert_allclose(sym, num, rtol=1e-12, atol=1e-12 * scale, err_msg=name)


@pytest.mark.parametrize("name", VEHICLES)
def test_derivation_equals_the_builder_at_default_and_random_parameters(name):
    try:
        vehicle = load(name)
    except VehicleFileError as exc:          # a fixture of a bad file: nothing to derive
        pytest.skip(f"not a valid vehicle: {exc}")
    _assert_equal(vehicle, vehicle.parameters())
    rng = np.random.default_rng(13)
    for _ in range(20):
        _assert_equal(vehicle, _random_parameters(vehicle, rng))


def test_the_test_vehicle_exercises_road_rates_and_every_body_kind():
    sm = symbolic.derive(str(CHECK))
    assert not sm.Cf.is_zero_matrix and not sm.Mf.is_zero_matrix   # tyre damper and inerter
    i, u = sm.coordinates.index, sm.inputs.index
    p = sm.params
    assert sm.Mf[i("z_f"), u("u_f")] == p["b_t"] and sm.Cf[i("z_f"), u("u_f")] == p["c_t"]
    # a derived parameter is substituted by its expression: k_sz = m_s (2 pi f_s)^2 (eq. 64)
    assert sp.simplify(sm.K[i("z_s"), i("z_s")] - p["m_s"] * (2 * sp.pi * p["f_s"])**2) == 0
    assert "k_sz" not in sm.params and "wheelbase" not in sm.params


def test_quarter_car_matrices_by_hand():
    """Smith & Wang's quarter car: z_s on k_s, c_s, b_s over z_u on the tyre k_t, c_t."""
    sm = symbolic.derive("quarter_car")
    ms, mu, ks, cs, bs, kt, ct = sp.symbols("m_s m_u k_s c_s b_s k_t c_t")
    assert sm.M == sp.Matrix([[ms + bs, -bs], [-bs, mu + bs]])
    assert sm.C == sp.Matrix([[cs, -cs], [-cs, cs + ct]])
    assert sm.K == sp.Matrix([[ks, -ks], [-ks, ks + kt]])
    assert sm.Kf == sp.Matrix([[0], [kt]]) and sm.Cf == sp.Matrix([[0], [ct]])
    assert sm.Mf.is_zero_matrix


def test_exact_kinematics_rotate_nose_down_and_hang_pins_on_the_parent():
    kin = exact_kinematics(load("tractor_semitrailer").description)
    q = {s.name: s for s in kin.coordinates}
    s = sp.Symbol
    # R(theta) for nose-down theta: a point ahead of the centre goes down
    assert rotation(q["theta_tr"]) * sp.Matrix([1, 0]) == sp.Matrix(
        [sp.cos(q["theta_tr"]), -sp.sin(q["theta_tr"])])
    # the trailer's centre: the fifth wheel's exact position plus the trailer's turned offset
    fifth = sp.Matrix([q["x_tr"], q["z_tr"]]) + rotation(q["theta_tr"]) * sp.Matrix(
        [s("l_tr5"), s("h_tr5")])
    expected = fifth + rotation(q["theta_st"]) * sp.Matrix([s("l_5st"), s("h_5st")])
    assert sp.simplify(kin.cg["trailer"] - expected) == sp.zeros(2, 1)
    # held coordinates: an axle neither pitches nor moves fore-aft
    assert kin.pitch["axle_1"] == 0 and kin.cg["axle_1"][0].free_symbols.isdisjoint(q.values())
    # every coordinate is zero at the design position
    assert all(kin.at_design(d) == 0 for d in kin.strokes.values())


def test_derivation_is_cached_per_description_text():
    a = symbolic.derive(str(CHECK))
    assert symbolic.derive(load(str(CHECK))) is a          # another Vehicle, the same text
    assert symbolic.derive() is symbolic.derive("tractor_semitrailer")


def test_latex_of_any_vehicle(tmp_path):
    tex = symbolic.latex_document(str(CHECK))
    assert tex.startswith("\\documentclass") and tex.rstrip().endswith("\\end{document}")
    assert "symbolic\\_check (10 DOF)" in tex
    assert "K_f u + C_f \\dot u + M_f \\ddot u" in tex and "\\theta_{a}" in tex
    assert "K_{f,1} = " in tex and "M_{f,2} = " in tex and "C_{f,1} = " in tex and "M_{5} = " in tex
    assert "_f_" not in tex                     # no double subscripts


def test_cli_derive_takes_a_vehicle(capsys, tmp_path):
    assert main(["derive", "--vehicle", "quarter_car"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("quarter_car (2 DOF)")
    assert "M[z_s, z_s] = b_s + m_s" in out and "Cf[z_u, u] = c_t" in out
    assert "Mf" not in out                                     # no inerter to the road
    assert main(["derive", "--vehicle", str(CHECK), "--latex", str(tmp_path / "c.tex")]) == 0
    assert "wrote" in capsys.readouterr().out and (tmp_path / "c.tex").read_text().count("pmatrix")
    assert main(["derive", "--vehicle", "bus_x"]) == 2
    err = capsys.readouterr().err.strip()
    assert "unknown vehicle 'bus_x'" in err and "\n" not in err
    assert main(["derive", "--vehicle", str(tmp_path / "none.toml"),
                 "--latex", str(tmp_path / "n.tex")]) == 2
    assert not (tmp_path / "n.tex").exists()


MASS_ON_SPRING = """
[vehicle]
name = "names"
[parameters.I]
value = 10.0
unit = "kg"
kind = "mass"
[parameters.t]
value = 100.0
unit = "N/m"
kind = "stiffness"
[bodies.mass]
mass = "I"
coordinates = {{ z = "z" }}
[tyres.spring]
point = "mass"
input = "{road}"
k = "t"
b = "t"
"""


def test_parameter_names_sympy_might_misread_and_a_name_used_twice(tmp_path):
    """A parameter may be called t (time is a Dummy) or I (a plain symbol, not sqrt(-1)); a
    road input with a coordinate's name is one line (the builder keeps them apart, sympy could
    not)."""
    path = tmp_path / "names.toml"
    path.write_text(MASS_ON_SPRING.format(road="u"))
    vehicle = load(str(path))
    M, C, K, Kf, Cf, Mf = symbolic.numeric(vehicle.parameters(), vehicle)
    assert (M[0, 0], K[0, 0], Kf[0, 0], Mf[0, 0]) == (110.0, 100.0, 100.0, 100.0)
    assert not C.any() and not Cf.any()      # d/dt of an inerter's b = t is not 1
    path.write_text(MASS_ON_SPRING.format(road="z"))
    with pytest.raises(VehicleFileError, match="road input 'z' has the name of a coordinate"):
        symbolic.derive(load(str(path)))


def test_linearising_the_exact_lagrange_equations_gives_the_same_matrices():
    """derive() applies Lagrange's equation to the energies of the first-order kinematics; here
    it is applied to the exact, nonlinear T, V, R (finite rotations, a pinned arm, a seat in the
    body's frame, tyre damper and inerter), and the equations are linearised afterwards:
    d/d eps of the equations at q, q', q'', u, u', u'' scaled by eps, at eps = 0."""
    vehicle = load(str(FILES / "symbolic_mini.toml"))
    kin = exact_kinematics(vehicle.description)
    motion = symbolic.Motion(kin, first_order=False)
    T, V, R = symbolic.energies(kin, motion)
    assert any(T.has(f) for f in (sp.cos, sp.sin))            # nonlinear indeed
    equations = symbolic.lagrange(T, V, R, motion)
    t = motion.time
    def rates(functions, order):                 # q'(t) or q''(t) -> plain symbols
        return {x.diff(t, order): sp.Dummy(f"{x.func.__name__}_{order}") for x in functions}

    q_d, q_dd, u_d, u_dd = (rates(f, k) for f in (motion.q, motion.u) for k in (1, 2))
    plain = {**q_dd, **q_d, **u_dd, **u_d,
             **dict(zip((*motion.q, *motion.u), (*kin.coordinates, *kin.inputs)))}
    eps = sp.Dummy("eps")
    scaled = {s: eps * s for s in plain.values()}
    linear = [sp.expand(sp.diff(e.xreplace(plain).xreplace(scaled), eps).xreplace({eps: 0}))
              for e in equations]
    sm = symbolic.derive(vehicle)

    def coefficients(symbols):
        return sp.Matrix([[sp.diff(e, s) for s in symbols] for e in linear])

    for name, mat in (("M", coefficients(q_dd.values())), ("C", coefficients(q_d.values())),
                      ("K", coefficients(kin.coordinates)), ("Kf", -coefficients(kin.inputs)),
                      ("Cf", -coefficients(u_d.values())), ("Mf", -coefficients(u_dd.values()))):
        assert (mat - getattr(sm, name)).applyfunc(sp.expand).is_zero_matrix, name
    assert not sm.Cf.is_zero_matrix and not sm.Mf.is_zero_matrix

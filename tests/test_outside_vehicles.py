"""Vehicle files written from the format's documentation alone (issue 13 hold-out rehearsal).

tests/data/vehicles: shaker_seat (a seat and seated person on a shaker; tyre damping and a
3-deep chain of derived parameters), city_bus (inclined rear struts in the body's frame, a
vector sum), offset_car (the body origin away from its centre of gravity, a ``between`` output
in the body frame, an explicit band), tractor_trailer_reversed (a pinned trailer declared before
its tractor). Each is checked against numbers worked out by hand from its parameters.
"""
import math
from pathlib import Path

import numpy as np
import pytest

from ridecomfort import frequency, iso8608, timedomain, verification
from ridecomfort.vehicles import catalog
from ridecomfort.vehicles.builder import Vehicle
from ridecomfort.vehicles.reader import parse_description

DATA = Path(__file__).parent / "data" / "vehicles"
FILES = ("shaker_seat", "city_bus", "offset_car", "tractor_trailer_reversed")


def _load(name):
    return catalog.load(str(DATA / f"{name}.toml"))


@pytest.mark.parametrize("name", FILES)
def test_outside_files_evaluate_to_finite_positive_metrics(name):
    vehicle = _load(name)
    ev = frequency.evaluate(vehicle.model(), 25.0, iso8608.Road.iso("A"))
    assert set(ev.metrics) >= set(vehicle.description.metrics)
    assert all(np.isfinite(v) and v > 0 for v in ev.metrics.values())


def test_shaker_seat_natural_frequencies_match_the_two_mass_chain_by_hand():
    """Undamped modes of table -k_c- m_0 -k_h- m_h: m_0 m_h w^4 - (m_h (k_c + k_h) + m_0 k_h) w^2
    + k_c k_h = 0, with m_h = 0.7 * 75 kg, k_h = m_h (2 pi 5 Hz)^2 (the derived chain)."""
    mats = _load("shaker_seat").model().matrices()
    m_h, m_0, k_c = 52.5, 22.5, 120000.0
    k_h = m_h * (2 * math.pi * 5.0) ** 2
    w2 = np.roots([m_0 * m_h, -(m_h * (k_c + k_h) + m_0 * k_h), k_c * k_h])
    w2_model = np.linalg.eigvals(np.linalg.solve(mats.M, mats.K)).real
    np.testing.assert_allclose(np.sort(w2_model), np.sort(w2), rtol=1e-12)
    c_h = 2 * 0.475 * math.sqrt(k_h * m_h)
    np.testing.assert_allclose(mats.C, [[800.0 + c_h, -c_h], [-c_h, c_h]], rtol=1e-12)
    np.testing.assert_allclose(mats.Cf[:, 0], [800.0, 0.0])       # the cushion's damping


def test_offset_car_pitch_terms_are_about_the_centre_of_gravity_not_the_origin():
    """Origin at the front wheel centre, cg = [-a, h]: the front strut is a = 1.215 m ahead of
    the centre of gravity, the rear 2.7 - a behind; the inertia is m_b a b (radius sqrt(a b))."""
    mats = _load("offset_car").model().matrices()
    a, b = 2.7 * 0.45, 2.7 * 0.55
    k_f, k_r = 20000.0, 17000.0
    assert mats.M[1, 1] == pytest.approx(700.0 * a * b, rel=1e-12)
    assert mats.K[0, 1] == pytest.approx(-k_f * a + k_r * b, rel=1e-12)
    assert mats.K[1, 1] == pytest.approx(k_f * a**2 + k_r * b**2, rel=1e-12)


def test_trailer_declared_before_or_after_its_tractor_builds_the_same_model():
    text = (DATA / "tractor_trailer_reversed.toml").read_text()
    start = text.index("[bodies.trailer]")
    end = text.index("[bodies.tractor]")
    after = text.index("[bodies.trailer_axle]")
    reordered = text[:start] + text[end:after] + text[start:end] + text[after:]
    assert reordered.index("[bodies.tractor]") < reordered.index("[bodies.trailer]")
    first, second = (Vehicle(parse_description(t, n)) for t, n in ((text, "a"), (reordered, "b")))
    order = [first.description.dofs.index(d) for d in second.description.dofs]
    assert sorted(order) != order                     # the coordinates really come in another order
    m1, m2 = first.model().matrices(), second.model().matrices()
    for key in ("M", "C", "K", "Kf"):
        A, B = getattr(m1, key), getattr(m2, key)
        A = A[np.ix_(order, order)] if key != "Kf" else A[order]
        np.testing.assert_allclose(B, A, rtol=1e-13, atol=1e-9, err_msg=key)


def test_city_bus_inclined_strut_stiffness_is_k_sin_squared():
    mats = _load("city_bus").model().matrices()
    dofs = _load("city_bus").description.dofs
    i = dofs.index("z_r")
    assert mats.K[i, i] == pytest.approx(520000.0 * math.sin(math.radians(80.0)) ** 2
                                         + 4 * 900000.0, rel=1e-12)


def test_simulate_takes_tyre_damping_and_agrees_with_evaluate():
    """The offset car's damped tyres force it through the road's rate: the time engine carries
    it in its state (x~ = x - B1 u) and agrees with the frequency engine over 5 km (2 %)."""
    from ridecomfort.iso8608_stream import StreamedProfile
    from ridecomfort.metrics import COMFORT_BAND

    model = _load("offset_car").model()
    assert np.any(model.matrices().Cf)
    road = iso8608.Road.iso("A")
    ev = timedomain.frequency_reference(model, 25.0, road)
    run = timedomain.simulate_road(model, StreamedProfile(road, 5000.0, 0.01, seed=2), 25.0,
                                   band=COMFORT_BAND, record_s=0.0)
    compared = [k for k in ev.metrics if k in run.banded.metrics]
    assert compared
    for k in compared:
        assert run.banded.metrics[k] == pytest.approx(ev.metrics[k], rel=0.02), k


def test_verify_stationary_force_metric_equals_evaluate():
    """A force metric (the cushion's dynamic force) once times its strut's impedance, not twice."""
    vehicle = _load("shaker_seat")
    model = vehicle.model(c_c=0.0)
    road = iso8608.Road.iso("A")
    stationary = verification.stationary_metrics(model, 60 / 3.6, road)
    expected = frequency.evaluate(model, 60 / 3.6, road).metrics
    for name in ("seat_force_rms", "seat_wrms", "cushion_deflection_rms"):
        assert stationary[name] == pytest.approx(float(expected[name]), rel=1e-6), name


def test_offset_car_static_loads_under_gravity_split_by_the_centre_of_gravity():
    """Body weight on the front strut b/L = 55 % (the file's front_share), the rest on the rear;
    each tyre adds its wheel: the centre of gravity, not the origin, sets the split."""
    from ridecomfort.gravity import static_strut_forces
    vehicle = _load("offset_car")
    model = vehicle.model()
    g = 9.80665
    forces = static_strut_forces(model, vehicle.gravity_load(vehicle.parameters(), g))
    w = 700.0 * g
    assert abs(float(forces["front_suspension"])) == pytest.approx(0.55 * w, rel=1e-9)
    assert abs(float(forces["rear_suspension"])) == pytest.approx(0.45 * w, rel=1e-9)
    assert abs(float(forces["front_tyre"])) == pytest.approx(0.55 * w + 40.0 * g, rel=1e-9)
    assert abs(float(forces["rear_tyre"])) == pytest.approx(0.45 * w + 35.0 * g, rel=1e-9)


def _positions(text, name="t"):
    return [r.position for r in Vehicle(parse_description(text, name)).model().road_inputs]


def test_omitted_tyre_position_is_the_design_distance_behind_the_first_tyre():
    """Omitting position no longer puts every tyre at 0 m (all wheels in phase, silently)."""
    text = (DATA / "tractor_trailer_reversed.toml").read_text()
    typed = _positions(text)
    assert typed == pytest.approx([0.0, 3.6, 13.3], abs=1e-12)          # l_f + l_r, l_f + l_5 + l_ta
    untyped = "\n".join(line for line in text.splitlines()        # the tyres' only
                         if not line.startswith(("position = 0.0", 'position = "l_')))
    assert untyped.count("position =") == 3                             # the outputs' remain
    assert _positions(untyped) == pytest.approx(typed, abs=1e-12)


def test_a_tyre_ahead_of_the_first_is_refused_in_every_verb():
    from ridecomfort.vehicles.description import VehicleFileError
    text = (DATA / "offset_car.toml").read_text().replace('position = "wheelbase"',
                                                          "position = -1.0")
    with pytest.raises(VehicleFileError, match=r"\[tyres\.rear_tyre\] position: -1 m is ahead "
                                               r"of the first tyre \(front_tyre\)"):
        _positions(text)
    swapped = (DATA / "offset_car.toml").read_text().replace('position = "wheelbase"\n', "")
    a, b = swapped.index("[tyres.front_tyre]"), swapped.index("[tyres.rear_tyre]")
    end = swapped.index("[outputs.")
    swapped = swapped[:a] + swapped[b:end] + "\n" + swapped[a:b] + swapped[end:]
    with pytest.raises(VehicleFileError, match=r"\[tyres\.front_tyre\] position: -2\.7 m is "
                                               r"ahead of the first tyre \(rear_tyre\)"):
        _positions(swapped)


def test_a_derived_value_out_of_range_names_its_expression_and_what_it_is_made_of():
    from ridecomfort.vehicles.description import VehicleFileError
    vehicle = _load("shaker_seat")
    with pytest.raises(VehicleFileError, match=r"\[parameters\.m_0\] expression: m_0 = m_p - m_h: "
                                               r"mass m_0 must be > 0 \[kg\], got -37\.5; check "
                                               r"the parameters it is made of \(m_h, m_p\)"):
        vehicle.model(share_h=1.5)


def test_vehicles_show_of_a_file_says_it_takes_a_built_in():
    from ridecomfort.vehicles.description import VehicleFileError
    with pytest.raises(VehicleFileError, match=r"'my_car\.toml' is a file, not a built-in"):
        catalog.builtin_text("my_car.toml")
    assert "[vehicle]" in catalog.builtin_text("quarter_car")


def test_the_declared_rigid_body_mode_must_be_the_free_motion():
    """The tractor surges freely: declaring "vertical" instead of "fore-aft" is a mistake."""
    from ridecomfort.vehicles.description import VehicleFileError
    text = (DATA / "tractor_trailer_reversed.toml").read_text()
    wrong = text.replace('rigid_body_modes = ["fore-aft"]', 'rigid_body_modes = ["vertical"]')
    assert wrong != text
    with pytest.raises(VehicleFileError, match=r"declares \['vertical'\] but the free motion is "
                                               r"fore-aft \(mainly x_t\)"):
        Vehicle(parse_description(wrong, "t"))
    Vehicle(parse_description(text, "t"))                     # the right declaration builds

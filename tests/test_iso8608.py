"""ISO 8608 classes, PSD and speed conversion."""
import numpy as np
import pytest
from scipy import integrate

from ridecomfort.errors import RideComfortError
from ridecomfort.iso8608 import (Road, band_approximations, classes, classify, road_class, spatial_psd,
                                  temporal_psd)


def test_classes_geometric_means_and_bounds():
    gd0 = [rc.gd0 for rc in classes()]
    np.testing.assert_allclose(gd0, 16e-6 * 4.0 ** np.arange(8))
    assert road_class("a").gd0 == 16e-6 and road_class("H").gd0 == pytest.approx(262144e-6)
    assert road_class("C").lower == pytest.approx(128e-6) and road_class("C").upper == pytest.approx(512e-6)
    for rc in classes():
        assert classify(rc.gd0) == rc.name
        assert rc.lower < rc.gd0 < rc.upper
    with pytest.raises(RideComfortError, match="unknown ISO 8608 road class"):
        road_class("Z")


def test_spatial_psd_at_reference_and_slope():
    assert spatial_psd(0.1, 16e-6) == pytest.approx(16e-6)
    assert spatial_psd(1.0, 16e-6) == pytest.approx(16e-8)          # w = 2: two decades down


@pytest.mark.parametrize("speed", [5.0, 25.0, 33.0])
def test_speed_conversion_preserves_variance(speed):
    """Gd(f) df = Gd(n) dn with f = n V (eq. 2): band variance is speed-independent."""
    road = Road.iso("B", w=2.3)
    n_var, _ = integrate.quad(road.spatial_psd, 0.05, 5.0, limit=200)
    f_var, _ = integrate.quad(lambda f: road.temporal_psd(f, speed), 0.05 * speed, 5.0 * speed,
                              limit=200)
    assert f_var == pytest.approx(n_var, rel=1e-10)
    # thesis form for w = 2: Gd(n0) n0^2 V / f^2
    assert temporal_psd(10.0, speed, 16e-6) == pytest.approx(16e-6 * 0.01 * speed / 100.0)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf])
def test_bad_speed_and_road(bad):
    with pytest.raises(RideComfortError):
        temporal_psd(1.0, bad, 16e-6)
    with pytest.raises(RideComfortError):
        Road(bad if bad != 0.0 else -1.0)


# ------------------------------------------------------------------------ multi-band roads
N = np.geomspace(0.005, 20.0, 401)


@pytest.mark.parametrize("w", [2.0, 2.3, 1.5])
def test_one_band_road_is_bit_identical_to_the_single_waviness_formula(w):
    """Tables 4.1-4.3 rest on the one-band PSD: it must not change by a single bit."""
    expected = 16e-6 * (N / 0.1) ** (-w)
    for road in (Road(16e-6, w), Road(16e-6, [w]), Road(16e-6, (w,), breaks=())):
        np.testing.assert_array_equal(road.spatial_psd(N), expected)
        f = N * 25.0
        np.testing.assert_array_equal(road.temporal_psd(f, 25.0),
                                      16e-6 * (f / 25.0 / 0.1) ** (-w) / 25.0)
        assert road.w == w and road.wavinesses == (w,) and road.waviness_text == f"{w:g}"


@pytest.mark.parametrize("w, breaks", [
    ((2.0, 1.5), (0.1,)),                  # the ISO draft's two bands, split at n0
    ((2.0, 1.5), (1 / (2 * np.pi),)),      # ... split at the draft's own n0 = 1/(2 pi)
    ((3.0, 2.0, 1.5), (0.05, 0.5)),        # n0 in the middle band
    ((2.5, 1.8, 1.2), (0.2, 1.0)),         # n0 in the first band
    ((3.2, 2.4, 1.7), (0.02, 0.07)),       # n0 in the last band
])
def test_multi_band_psd_slopes_continuity_and_anchor(w, breaks):
    road = Road(16e-6, w, breaks=breaks)
    g = road.spatial_psd(N)
    assert road.spatial_psd(0.1) == pytest.approx(16e-6, rel=1e-14)      # through Gd(n0)
    edges = (0.0, *breaks, np.inf)
    slope = np.diff(np.log(g)) / np.diff(np.log(N))
    mid = np.sqrt(N[1:] * N[:-1])
    for wi, lo, hi in zip(w, edges[:-1], edges[1:]):
        inside = (N[:-1] > lo) & (N[1:] < hi)          # segments wholly inside the band
        assert inside.sum() > 3
        np.testing.assert_allclose(slope[inside], -wi, rtol=1e-9)
    for b in breaks:                                    # continuous at each break
        below, above = road.spatial_psd([b * (1 - 1e-9), b * (1 + 1e-9)])
        assert above == pytest.approx(below, rel=1e-7)
    assert np.all(np.diff(g) < 0) and mid.size


def test_two_band_band_integral_against_its_closed_form():
    """Variance 0.01-10 cycles/m of Gd(n0) (n/n0)^-2 below n0, (n/n0)^-1.5 above, written out."""
    gd0, n0, a, b = 16e-6, 0.1, 0.01, 10.0
    expected = (gd0 * n0**2 * (1 / a - 1 / n0)
                + gd0 * n0**1.5 * (n0**-0.5 - b**-0.5) / 0.5)
    road = Road(gd0, (2.0, 1.5), breaks=(0.1,))
    got, _ = integrate.quad(road.spatial_psd, a, b, points=[0.1], limit=200)
    assert got == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("speed", [5.0, 25.0])
def test_speed_conversion_preserves_variance_of_a_three_band_road(speed):
    road = Road.iso("C", (3.0, 2.0, 1.5), breaks=(0.05, 0.5))
    n_var, _ = integrate.quad(road.spatial_psd, 0.01, 10.0, points=[0.05, 0.5], limit=200)
    f_var, _ = integrate.quad(lambda f: road.temporal_psd(f, speed), 0.01 * speed, 10.0 * speed,
                              points=[0.05 * speed, 0.5 * speed], limit=200)
    assert f_var == pytest.approx(n_var, rel=1e-10)
    assert road.waviness_text == "3 up to 0.05, 2 up to 0.5 cycles/m, 1.5 above"


@pytest.mark.parametrize("kwargs, message", [
    (dict(w=(2.0, 1.5)), "^2 wavinesses need 1 break .cycles/m. between the bands, got 0 breaks$"),
    (dict(w=(2.0, 1.5), breaks=(0.1, 1.0)), "2 wavinesses need 1 break .*, got 2 breaks$"),
    (dict(w=(2.0, 1.5, 1.2), breaks=(0.1,)), "3 wavinesses need 2 breaks .*, got 1 break$"),
    (dict(w=2.0, breaks=(0.1,)), "^1 waviness needs 0 breaks .*, got 1 break$"),
    (dict(w=(2.0, 1.5), breaks=(0.0,)), "breaks must be positive"),
    (dict(w=(2.0, 1.5), breaks=(-0.1,)), "breaks must be positive"),
    (dict(w=(2.0, 1.5), breaks=(np.inf,)), "breaks must be positive"),
    (dict(w=(2.0, 1.5, 1.2), breaks=(1.0, 0.1)), "strictly increasing"),
    (dict(w=(2.0, 1.5, 1.2), breaks=(0.1, 0.1)), "strictly increasing"),
    (dict(w=0.0), "within 0.5-5"),
    (dict(w=-2.0), "within 0.5-5"),
    (dict(w=(2.0, 6.0), breaks=(0.1,)), "within 0.5-5"),
    (dict(w=np.nan), "within 0.5-5"),
    (dict(w="2"), "must be a number"),
    (dict(w=True), "must be a number"),
])
def test_bad_bands_are_refused_in_one_line(kwargs, message):
    with pytest.raises(RideComfortError, match=message) as info:
        Road(16e-6, **kwargs)
    assert "\n" not in str(info.value)
    with pytest.raises(RideComfortError, match=message):
        spatial_psd(1.0, 16e-6, kwargs["w"], kwargs.get("breaks", ()))


# ------------------------------------------------------------ the road of every verb and Fig. 2.2
def _cli(capsys, *argv):
    from ridecomfort.cli import main
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _evaluate(road):
    from ridecomfort.frequency import evaluate
    from ridecomfort.vehicles.tractor_semitrailer import default_parameters, tractor_semitrailer
    return evaluate(tractor_semitrailer(default_parameters()), 25.0, road).metrics


def test_frequency_engine_follows_the_bands():
    """Bands outside 0.01-10 cycles/m change nothing; a band inside changes the metrics."""
    one = _evaluate(Road.iso("A"))
    # a break below the road band: all of 0.01-10 cycles/m lies in the w = 2 band through Gd(n0)
    hidden = _evaluate(Road.iso("A", (3.0, 2.0), breaks=(1e-4,)))
    same = _evaluate(Road.iso("A", (2.0, 2.0), breaks=(0.1,)))
    two = _evaluate(Road.iso("A", (2.0, 1.5), breaks=(0.1,)))
    for k in one:
        assert hidden[k] == pytest.approx(one[k], rel=1e-12)
        assert same[k] == pytest.approx(one[k], rel=1e-12)
    # w2 = 1.5 above n0 = 0.1 cycles/m (2.5 Hz at 90 km/h) adds short-wave power (+0.39 %
    # measured on the seat vertical, which the seat isolates there), w2 = 2.5 removes some
    steeper = _evaluate(Road.iso("A", (2.0, 2.5), breaks=(0.1,)))
    for k in ("seat_vertical_wrms", "cab_deflection_rms"):
        assert two[k] > one[k] * 1.001 and steeper[k] < one[k] * 0.999, k


def test_evaluate_cli_takes_bands_and_w_2_is_the_default_to_the_bit(capsys):
    import json
    default = json.loads(_cli(capsys, "evaluate", "--json")[1])
    explicit = json.loads(_cli(capsys, "evaluate", "--json", "--road-w", "2")[1])
    assert explicit == default
    code, out, err = _cli(capsys, "evaluate", "--json", "--road-w", "2, 1.5", "--road-breaks", "0.1")
    assert code == 0 and err == ""
    data = json.loads(out)
    assert data["road_w"] == [2.0, 1.5] and data["road_breaks_cycles_per_m"] == [0.1]
    expected = _evaluate(Road.iso("A", (2.0, 1.5), breaks=(0.1,)))
    assert data["seat_vertical_wrms"] == pytest.approx(expected["seat_vertical_wrms"], rel=1e-12)
    assert data["seat_vertical_wrms"] != default["seat_vertical_wrms"]
    code, out, _ = _cli(capsys, "evaluate", "--road-w", "2,1.5", "--road-breaks", "0.1")
    assert out.splitlines()[0].endswith("(Gd(n0) = 1.6e-05 m^3, w = 2 up to 0.1 cycles/m, 1.5 above)")


def test_simulate_cli_synthesizes_the_multi_band_road(capsys):
    import json
    argv = ("simulate", "--json", "--length-m", "300", "--seed", "2", "--road-w", "3,2,1.5",
            "--road-breaks", "0.05,0.5")
    code, out, err = _cli(capsys, *argv)
    assert code == 0 and err == ""
    data = json.loads(out)
    assert data["road_w"] == [3.0, 2.0, 1.5] and data["road_breaks_cycles_per_m"] == [0.05, 0.5]
    one = json.loads(_cli(capsys, "simulate", "--json", "--length-m", "300", "--seed", "2")[1])
    assert data["cab_deflection_rms"] != one["cab_deflection_rms"]


@pytest.mark.parametrize("argv, message", [
    (("--road-w", "2,1.5"), "2 wavinesses need 1 break"),
    (("--road-breaks", "0.1"), "1 waviness needs 0 breaks"),
    (("--road-w", "2,x", "--road-breaks", "0.1"), "--road-w: 'x' is not a number"),
    (("--road-w", "2,1.5", "--road-breaks", "-0.1"), "breaks must be positive"),
    (("--road-w", "2,1.5,1.2", "--road-breaks", "1,0.1"), "strictly increasing"),
    (("--road-w", "0"), "within 0.5-5"),
    (("--road-w", "12,2", "--road-breaks", "0.1"), "within 0.5-5"),
])
@pytest.mark.parametrize("verb", ["evaluate", "simulate"])
def test_bad_bands_on_the_command_line_one_line_exit_2(capsys, tmp_path, verb, argv, message):
    out_dir = tmp_path / "out"
    extra = ("--out", str(out_dir)) if verb == "simulate" else ()
    code, out, err = _cli(capsys, verb, *argv, *extra)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and message in err and "Traceback" not in err
    assert not out_dir.exists()


SPEC = """
speeds_kmh = [90]
road_classes = ["A", "C"]
{road}
[parameters]
b_cfz = [0.0, 300.0]
"""


def test_sweep_spec_takes_bands_and_agrees_with_evaluate():
    from ridecomfort import sweep
    from ridecomfort.frequency import evaluate
    from ridecomfort.vehicles.tractor_semitrailer import default_parameters, tractor_semitrailer
    spec = sweep.parse_spec(SPEC.format(road="road_waviness = [2.0, 1.5]\nroad_breaks = [0.1]"))
    assert spec.road_waviness == (2.0, 1.5) and spec.road_breaks == (0.1,)
    ds = sweep.run_sweep(spec, workers=1)
    assert ds.attrs["road_breaks_cycles_per_m"] == [0.1]
    model = tractor_semitrailer(default_parameters(b_cfz=300.0))
    for cls in ("A", "C"):
        expected = evaluate(model, 25.0, Road.iso(cls, (2.0, 1.5), breaks=(0.1,))).metrics
        got = ds["seat_vertical_wrms"].sel(b_cfz=300.0, speed_kmh=90.0, road_class=cls)
        assert float(got) == pytest.approx(expected["seat_vertical_wrms"], rel=1e-9)
    one = sweep.parse_spec(SPEC.format(road=""))
    assert one.road_waviness == 2.0 and one.road_breaks == ()


@pytest.mark.parametrize("road, message", [
    ("road_waviness = [2.0, 1.5]", "2 wavinesses need 1 break"),
    ("road_waviness = [2.0, 1.5]\nroad_breaks = [0.5, 0.1]", "strictly increasing"),
    ("road_waviness = [2.0, 1.5, 1.0]\nroad_breaks = [0.5, 0.1]", "strictly increasing"),
    ("road_waviness = [2.0, 1.5]\nroad_breaks = [0.0]", "breaks must be positive"),
    ("road_waviness = 7", "within 0.5-5"),
    ("road_waviness = [2.0, 1.5]\nroad_breaks = ['x']", "road_breaks must be a finite number"),
    ("road_breaks = [0.1]", "1 waviness needs 0 breaks"),
])
def test_bad_bands_in_a_sweep_spec(road, message):
    from ridecomfort import sweep
    with pytest.raises(RideComfortError, match=message) as info:
        sweep.parse_spec(SPEC.format(road=road))
    assert "\n" not in str(info.value)


def test_fig_2_2_is_drawn_from_the_road_model():
    from ridecomfort.thesis import plots
    from ridecomfort.thesis.report import data as report
    road = Road.iso("B")
    n, panels, one_band, sources = report.road_band_data(road)
    assert [len(ws) for _, _, _, ws in panels] == [1, 2, 3] and len(sources) == 3
    for (_, g, breaks, ws), (r, _) in zip(panels, band_approximations(road.gd0).values()):
        np.testing.assert_array_equal(g, Road(road.gd0, ws, breaks=breaks).spatial_psd(n))
        assert set(breaks) | {0.1} <= set(n)              # the kinks are on the drawn grid
        assert g[n == 0.1][0] == pytest.approx(road.gd0, rel=1e-12)
    assert panels[1][2] == (0.1,) and panels[1][3] == (2.0, 1.5)      # the ISO draft's form
    fig = plots.road_band_psds(n, panels, one_band, 0.1)
    assert len(fig.axes) == 3
    for ax, (_, g, breaks, ws) in zip(fig.axes, panels):
        assert "[cycles/m]" in ax.get_xlabel()
        black = [ln for ln in ax.get_lines() if ln.get_color() == "black"]
        np.testing.assert_array_equal(black[0].get_ydata(), g)
        verticals = sorted(ln.get_xdata()[0] for ln in ax.get_lines()
                           if ln.get_linestyle() == ":")
        assert verticals == list(breaks)
        assert sorted(t.get_text() for t in ax.texts) == sorted(f"w = {w:g}" for w in ws)
    assert fig.axes[0].get_ylabel() == "displacement PSD Gd(n) [m³]"

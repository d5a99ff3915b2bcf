"""``ridecomfort verify`` on a short road: the thesis's comparison and its explanation (3.2.6)."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("exudyn")

from ridecomfort.cli import main  # noqa: E402
from ridecomfort.cli import verify as verify_cli  # noqa: E402
from ridecomfort.outputs import file_mode  # noqa: E402
from ridecomfort.vehicles import load  # noqa: E402


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """The thesis's verification (class A, 60 km/h, thesis inerters) on 30 m roads, two seeds;
    the progress bar forced on (it normally waits PROGRESS_DELAY seconds)."""
    out = tmp_path_factory.mktemp("verify")
    import contextlib
    import io

    buf, err = io.StringIO(), io.StringIO()
    delay, verify_cli.PROGRESS_DELAY = verify_cli.PROGRESS_DELAY, 0.0
    try:
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
            code = main(["verify", "--length-m", "30", "--seeds", "2", "--out", str(out),
                         "--json"])
    finally:
        verify_cli.PROGRESS_DELAY = delay
    assert code == 0
    data = json.loads(buf.getvalue())
    data["_stderr"] = err.getvalue()
    return data, out


#: The truck's Table 3.5 outputs by direction (thesis section 3.2.6).
VERTICAL = ("seat_vertical", "seat_vertical_deflection", "cab_deflection")
FORE_AFT = ("seat_fore_aft", "seat_fore_aft_deflection")
#: Not in Table 3.5: each cab mount's own stroke.
CAB_MOUNTS = ("cab_front_fore_aft_deflection", "cab_front_vertical_deflection",
              "cab_rear_vertical_deflection")
HALF_CAR = Path(__file__).parent / "data" / "half_car_seat.toml"


def test_vertical_outputs_agree(short_run):
    data, _ = short_run
    for name in VERTICAL:
        assert data["outputs"][name]["limit"] == 0.02, name
        assert data["outputs"][name]["nrms_difference"] <= 0.02, name
        assert data["outputs"][name]["correlation"] > 0.999, name


def test_fore_aft_gap_is_gravity_geometric_stiffness(short_run):
    """The fore-aft outputs miss the 0.10 bound against the thesis's linear model: its eq. 46 has
    no gravity, so it lacks the g-theta terms of the seat slide and cab pitch (K_g). With gravity
    off the twin agrees, and so does the linear model once the twin's K_g is added."""
    data, _ = short_run
    diag = data["diagnosis_nrms"]
    for name in FORE_AFT:
        assert data["outputs"][name]["limit"] == 0.10, name
        assert data["outputs"][name]["nrms_difference"] > 0.10, name        # the known gap
        assert diag["twin_without_gravity"][name] <= 0.10, name
        assert diag["linear_with_gravity_stiffness"][name] <= 0.10, name
    for name in VERTICAL:
        assert diag["linear_with_gravity_stiffness"][name] <= 0.02, name
    assert diag["gravity_stiffness_source"] == "model"
    top = {(e["row"], e["col"]) for e in diag["gravity_stiffness"]}
    assert ("x_s", "theta_c") in top and ("theta_c", "theta_c") in top
    # the twin has gravity: every output is judged against the gravity model, within its limit
    # (the cab's pitch too: 6 % off the thesis model, 0.2 % off the gravity model)
    assert set(data["outputs"]) == {*VERTICAL, *FORE_AFT, *CAB_MOUNTS, "cab_pitch"}
    for name, o in data["outputs"].items():
        assert o["judged_against"] == "gravity model" and o["within_limit"], name
        assert o["nrms_difference_vs_gravity_model"] == diag["linear_with_gravity_stiffness"][name]


def test_linearization_and_files(short_run):
    data, out = short_run
    lin = data["linearization_relative_difference"]
    assert max(lin["M"], lin["C"], lin["K"], lin["Kf"]) <= 1e-3 and lin["free_dofs"] == 14
    assert lin["K_with_gravity_vs_gravity_model"] <= 1e-6      # the twin's K = --gravity's K
    names = {p.name for p in out.iterdir()}
    assert {"verify_inputs.png", "verify_seat_fore_aft.png", "verify_cab_deflection.png",
            "verify_timeseries.csv", "verify.json"} <= names
    assert not any(n.endswith(".tmp") for n in names)
    assert (out / "verify_inputs.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    header = (out / "verify_timeseries.csv").read_text().splitlines()[0]
    assert header.startswith("t_s,u_1_m") and "cab_deflection_twin_m" in header
    assert data["duration_s"] > 1.0 and data["road"]["length_m"] == 30.0


def test_record_differences_come_with_record_length_and_spread(short_run):
    """A weighted-RMS difference on one record is given with the record's duration and its spread
    over the seeds (the record is one of them), next to gravity's stationary effect."""
    data, _ = short_run
    assert data["seeds"] == [1, 2] and 1.0 < data["duration_s"] < 30 / (60 / 3.6)
    assert set(data["record_metrics"]) >= {"seat_fore_aft_wrms", "seat_vertical_wrms",
                                           "seat_combined_wrms", "cab_deflection_rms"}
    for name, w in data["record_metrics"].items():
        sp = w["relative_difference_over_seeds"]
        assert sp["n"] == 2 and sp["min"] <= w["relative_difference"] <= sp["max"], name
        assert sp["max"] > sp["min"], name                      # two roads, two values
    for name, o in data["outputs"].items():
        sp = o["nrms_difference_over_seeds"]
        assert sp["min"] <= o["nrms_difference"] <= sp["max"], name
    effect = data["stationary_gravity_effect"]
    assert abs(effect["seat_vertical_wrms"]["relative_difference"]) < 0.01
    fa = effect["seat_fore_aft_wrms"]
    assert fa["relative_difference"] == pytest.approx(
        fa["with_gravity_stiffness"] / fa["linear"] - 1, rel=1e-12)


def test_table_states_record_length_spread_and_stationary_effect(short_run, capsys):
    data, _ = short_run
    verify_cli._print_table(data)
    text = capsys.readouterr().out
    assert f"on 30 m records ({data['duration_s']:.2f} s)" in text
    assert "2 seeds" in text and "sd " in text
    assert "stationary (frequency domain, 60 km/h" in text
    one = {**data, "seeds": [1]}
    verify_cli._print_table(one)
    assert "one record is one sample of a record-to-record spread" in capsys.readouterr().out


def test_progress_bar_on_stderr(short_run):
    data, _ = short_run
    err = data["_stderr"]
    total = 3 * data["duration_s"]               # two seeds and the twin without gravity
    assert "verify (twin runs)" in err and f"{total:.1f}/{total:.1f} s simulated" in err


def test_files_share_one_mode_and_no_temporaries(short_run):
    _, out = short_run
    modes = {p.name: p.stat().st_mode & 0o777 for p in out.iterdir()}
    assert len(modes) == 12 and set(modes.values()) == {file_mode()}, modes   # 9 outputs


def test_sigterm_while_writing_leaves_no_temporary_file(tmp_path):
    """SIGTERM arriving while the files are written: the run ends with status 143 and the
    directory holds no temporary file (nor any output: none had been renamed into place)."""
    out = tmp_path / "out"
    script = (
        "import os, signal, sys\n"
        "real = os.replace\n"
        "def replace(src, dst):\n"
        f"    if str(dst).startswith({str(out)!r}):\n"
        "        os.kill(os.getpid(), signal.SIGTERM)\n"
        "    real(src, dst)\n"
        "os.replace = replace\n"
        "from ridecomfort.cli import main\n"
        f"sys.exit(main(['verify', '--length-m', '25', '--seeds', '1', '--out', {str(out)!r}]))\n")
    src = str(Path(verify_cli.__file__).resolve().parents[2])
    env = {**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          env=env, timeout=300)
    assert proc.returncode == 143, proc.stderr[-2000:]
    assert out.is_dir() and list(out.iterdir()) == []


@pytest.mark.parametrize("vehicle, outputs", [
    ("quarter_car", {"body_vertical": 0.002, "suspension_deflection": 0.002, "tyre_load": 0.002}),
    ("half_car", {"seat_vertical": 0.002, "body_vertical": 0.002, "body_pitch": 0.002,
                  "seat_deflection": 0.002, "front_suspension_deflection": 0.002,
                  "rear_suspension_deflection": 0.002, "front_tyre_load": 0.005,
                  "rear_tyre_load": 0.005}),
    (str(HALF_CAR), {"seat_vertical": 0.02, "seat_vertical_deflection": 0.02,
                     "front_suspension_deflection": 0.02, "rear_tyre_load": 0.02,
                     "body_pitch": 0.1, "seat_fore_aft": 0.3}),
])
def test_verify_any_vehicle(capsys, vehicle, outputs):
    """verify --vehicle: the vehicle's own outputs and metrics, twin and linear model agreeing.
    The quarter car does not rotate and the built-in half car's struts are vertical at the
    centre of gravity's height, so only the integrators differ; the test half car's pitch and
    seat fore-aft motion feel gravity's stiffness (its seat slide tilts with the body), which the
    gravity model takes up to < 1 %."""
    assert main(["verify", "--vehicle", vehicle, "--length-m", "25", "--seeds", "1",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["outputs"]) == set(outputs)
    for name, bound in outputs.items():
        o = data["outputs"][name]
        assert o["nrms_difference"] < bound, (name, o["nrms_difference"])
        assert data["diagnosis_nrms"]["linear_with_gravity_stiffness"][name] < 0.01, name
        assert o["within_limit"], name
    lin = data["linearization_relative_difference"]
    assert max(lin["M"], lin["C"], lin["K"], lin["Kf"]) < 1e-6
    v = load(vehicle)
    assert set(data["record_metrics"]) == {*v.description.metrics, *v.description.vector_sums}
    assert data["vehicle"]["dofs"] == list(v.dofs)
    for name, m in data["record_metrics"].items():     # the metrics agree as the outputs do
        assert abs(m["relative_difference"]) < (0.2 if "fore_aft" in name else 0.02), name


@pytest.mark.parametrize("argv, message", [
    (["--vehicle", "no_such_car"], "unknown vehicle 'no_such_car'"),
    (["--vehicle", "quarter_car", "--axle-positions", "geometric"],
     "--axle-positions is for the built-in tractor_semitrailer only"),
    (["--vehicle", "quarter_car", "--set", "c_t=100"], "tyre with damping or inertance"),
    (["--length-m", "0"], "--length-m must be > 0"),
    (["--classes", "Q"], "unknown ISO 8608 road class"),
    (["--gravity", "-1"], "--gravity must be >= 0"),
    (["--seeds", "0"], "--seeds must be >= 1"),
    (["--set", "m_s=-3"], "must be > 0"),
])
def test_bad_input_is_one_line_exit_2(capsys, tmp_path, argv, message):
    out = tmp_path / "never"
    assert main(["verify", "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not out.exists()            # nothing written (not even the directory) on bad input


def test_stationary_metrics_of_force_outputs_equal_evaluate():
    """The stationary (frequency-domain) metrics verify prints are evaluate's, force outputs
    included (a tyre load's impedance applied once, not twice)."""
    from ridecomfort import verification
    from ridecomfort.frequency import evaluate
    from ridecomfort.iso8608 import Road
    from ridecomfort.vehicles import load

    model = load("quarter_car").model(c_t=50.0)
    road = Road.iso("B")
    stationary = verification.stationary_metrics(model, 60 / 3.6, road)
    reference = evaluate(model, 60 / 3.6, road).metrics
    for name, value in stationary.items():
        assert value == pytest.approx(float(reference[name]), rel=1e-6), name

"""Files the study and assess verbs write: one header convention, one file mode."""
from pathlib import Path

import pandas as pd

from ridecomfort.cli import main
from ridecomfort.outputs import csv_header, file_mode

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "seat_measurement.csv"


def test_csv_header_convention():
    assert csv_header("seat_vertical_wrms", "m/s^2") == "seat_vertical_wrms [m/s^2]"
    assert csv_header("b_cfz", "kg") == "b_cfz [kg]"
    assert csv_header("speed_kmh", "km/h") == "speed [km/h]"
    assert csv_header("cab_damping_ratio", "1") == "cab_damping_ratio [-]"
    assert csv_header("road_class", None) == "road_class"


def test_study_grid_is_numeric_with_units_and_the_usual_mode(capsys, tmp_path):
    assert main(["study", "case1", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    grid = pd.read_csv(tmp_path / "case1_grid.csv")
    assert grid.shape == (3 * 3 * 16, 13)
    assert list(grid.columns[:3]) == ["w_n [Hz]", "zeta [-]", "b [kg]"]
    assert "cab_deflection_rms [m]" in grid.columns and "J [-]" in grid.columns
    assert all(pd.api.types.is_numeric_dtype(grid[c]) for c in grid.columns)
    for name in ("case1_grid.csv", "case1_table.md"):
        assert (tmp_path / name).stat().st_mode & 0o777 == file_mode()


def test_assess_report_files_have_the_usual_mode(capsys, tmp_path):
    assert main(["assess", str(EXAMPLE), "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    for name in ("seat_measurement_report.md", "seat_measurement_report.png"):
        assert (tmp_path / name).stat().st_mode & 0o777 == file_mode()


def _interrupted_at(n, fn):
    """Run ``fn`` with a KeyboardInterrupt raised at its n-th line event inside
    ridecomfort.outputs (as a Ctrl-C between two statements would); True if it was raised."""
    import sys

    import ridecomfort.outputs as outputs
    count = [0]

    def tracer(frame, event, arg):
        if frame.f_code.co_filename != outputs.__file__:
            return None
        if event == "line":
            count[0] += 1
            if count[0] == n:
                raise KeyboardInterrupt
        return tracer

    sys.settrace(tracer)
    try:
        fn()
    except KeyboardInterrupt:
        return True
    finally:
        sys.settrace(None)
    return False


def test_an_interrupt_at_any_statement_leaves_no_temporary_file(tmp_path):
    """Ctrl-C between any two statements of the atomic writers: the target is the old or the
    new content, and no temporary file is left (CI once found a manifest's .tmp orphaned)."""
    from ridecomfort.outputs import atomic_path, write_files_atomic

    a, b = tmp_path / "a.txt", tmp_path / "b.txt"

    def several():
        write_files_atomic({a: "new a", b: "new b"})

    def by_name():
        with atomic_path(a) as tmp:
            tmp.write_text("new a")

    for fn in (several, by_name):
        n = 1
        while True:
            a.write_text("old a")
            b.write_text("old b")
            interrupted = _interrupted_at(n, fn)
            assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"], (fn, n)
            assert a.read_text() in ("old a", "new a") and b.read_text() in ("old b", "new b")
            if not interrupted:
                break
            n += 1
        assert n > 5, (fn, n)          # the writer was interrupted at each of its statements

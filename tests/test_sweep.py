"""Sweeps: spec parsing, designs, files, local vs Dask, and bad specs."""
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from ridecomfort import sweep
from ridecomfort.sweep import run as sweep_run
from ridecomfort.cli import main
from ridecomfort.errors import RideComfortError
from ridecomfort.frequency import evaluate
from ridecomfort.iso8608 import Road
from ridecomfort.suspension import cab_suspension
from ridecomfort.thesis.cases import run_case
from ridecomfort.vehicles.tractor_semitrailer import default_parameters, tractor_semitrailer

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sweep_cab.toml"

SMALL_LHS = """
design = "lhs"
samples = 24
seed = 7
chunk_size = 5
speeds_kmh = [70, 90]
road_classes = ["A", "C"]
[parameters]
b_crz = { min = 0, max = 300 }
seat_natural_frequency = { min = 1.0, max = 2.0 }
k_cfz = { min = 10000, max = 40000, log = true }
[fixed]
seat_damping_ratio = 0.3
"""


def spec_of(text):
    return sweep.parse_spec(textwrap.dedent(text))


def test_example_spec_parses():
    spec = sweep.load_spec(EXAMPLE)
    assert spec.design == "grid"
    assert [d.name for d in spec.dimensions] == ["cab_natural_frequency", "cab_damping_ratio",
                                                  "b_cfz", "b_crz"]
    np.testing.assert_array_equal(spec.dimensions[2].values, [0, 100, 200, 300])   # stop included
    np.testing.assert_allclose(spec.dimensions[3].values, [0, 100, 200, 300])
    assert spec.grid_shape == (3, 3, 4, 4) and spec.n_configurations == 144
    assert spec.speeds_kmh == (60.0, 90.0) and spec.road_classes == ("A", "B")
    assert spec.fixed == {"b_cfx": 0.0}


def test_ranges_lists_and_log_ranges():
    spec = spec_of("""
        [parameters]
        b_cfz = { start = 0, stop = 300, step = 20 }
        k_sz = { start = 1000, stop = 100000, num = 3, log = true }
        b_sx = [0, 5.5]
        b_sz = { start = 0, stop = 1, step = 0.3 }
    """)
    values = {d.name: d.values for d in spec.dimensions}
    np.testing.assert_array_equal(values["b_cfz"], np.arange(0, 301, 20))
    np.testing.assert_allclose(values["k_sz"], [1e3, 1e4, 1e5])
    np.testing.assert_array_equal(values["b_sx"], [0, 5.5])
    np.testing.assert_allclose(values["b_sz"], [0, 0.3, 0.6, 0.9])
    assert spec.speeds_kmh == (90.0,) and spec.road_classes == ("A",)
    assert spec.n_configurations == 16 * 3 * 2 * 4


def test_derived_parameters_follow_eq_64_65():
    spec = spec_of("""
        [parameters]
        cab_natural_frequency = [0.8, 1.6]
        cab_damping_ratio = [0.2, 0.4]
    """)
    points = sweep.design_points(spec)
    np.testing.assert_array_equal(points["cab_natural_frequency"], [0.8, 0.8, 1.6, 1.6])
    values = sweep.parameter_values(spec, points)
    k, c = cab_suspension(points["cab_natural_frequency"], points["cab_damping_ratio"], 650.0)
    np.testing.assert_array_equal(values["k_cfz"], k)
    np.testing.assert_array_equal(values["k_crz"], k)
    np.testing.assert_array_equal(values["c_crz"], c)
    assert "cab_natural_frequency" not in values


def test_grid_sweep_reproduces_thesis_case1():
    ds = sweep.run_sweep(spec_of("""
        [parameters]
        cab_natural_frequency = [0.8, 1.2, 1.6]
        cab_damping_ratio = [0.2, 0.4, 0.8]
        b_cfz = { start = 0, stop = 300, step = 20 }
        [fixed]
        b_cfx = 0.0
    """), workers=1, progress=False)
    assert ds.seat_combined_wrms.dims == ("cab_natural_frequency", "cab_damping_ratio", "b_cfz",
                                          "speed_kmh", "road_class")
    grid = run_case("case1").grid
    ours = ds.seat_combined_wrms.sel(speed_kmh=90, road_class="A").values.ravel()
    np.testing.assert_allclose(ours, grid.seat_combined_wrms.values, rtol=1e-12)
    np.testing.assert_allclose(ds.cab_deflection_rms.sel(road_class="A").values.ravel(),
                               grid.cab_deflection_rms.values, rtol=1e-12)
    assert ds.k_cfz.dims == ("cab_natural_frequency", "cab_damping_ratio", "b_cfz")
    assert float(ds.quadrature_error.max()) <= 1e-4


def test_lhs_design_is_stratified_reproducible_and_evaluated_correctly():
    spec = spec_of(SMALL_LHS)
    pts = sweep.design_points(spec)
    for name, (lo, hi) in (("b_crz", (0, 300)), ("seat_natural_frequency", (1.0, 2.0))):
        strata = np.floor((pts[name] - lo) / (hi - lo) * 24).astype(int)
        assert sorted(strata) == list(range(24)), name          # one sample per stratum
    u = np.log(pts["k_cfz"] / 1e4) / np.log(4)                  # log-uniform between the bounds
    assert sorted(np.floor(u * 24).astype(int)) == list(range(24))
    again = sweep.design_points(spec_of(SMALL_LHS))
    np.testing.assert_array_equal(pts["b_crz"], again["b_crz"])
    other = sweep.design_points(spec_of(SMALL_LHS.replace("seed = 7", "seed = 8")))
    assert not np.array_equal(pts["b_crz"], other["b_crz"])

    ds = sweep.run_sweep(spec, workers=1, progress=False)
    assert ds.seat_vertical_wrms.dims == ("sample", "speed_kmh", "road_class")
    assert ds.b_crz.dims == ("sample",) and ds.k_sz.dims == ("sample",)
    i = 13
    model = tractor_semitrailer(default_parameters(**{
        k: float(ds[k][i]) for k in ("b_crz", "k_cfz", "k_sx", "k_sz", "c_sx", "c_sz")}))
    ev = evaluate(model, 70 / 3.6, Road.iso("C"))
    for name in ("seat_vertical_wrms", "cab_deflection_rms", "seat_fore_aft_deflection_rms"):
        assert float(ds[name].sel(speed_kmh=70, road_class="C")[i]) == pytest.approx(
            ev.metrics[name], rel=1e-12)
    # roads are exact rescalings: class C has 16x the Gd(n0) of A
    np.testing.assert_array_equal(ds.seat_vertical_wrms.sel(road_class="C"),
                                  4 * ds.seat_vertical_wrms.sel(road_class="A"))


def test_sobol_design_within_bounds():
    spec = spec_of(SMALL_LHS.replace('"lhs"', '"sobol"').replace("samples = 24", "samples = 16"))
    pts = sweep.design_points(spec)
    assert pts["b_crz"].shape == (16,)
    assert pts["b_crz"].min() >= 0 and pts["b_crz"].max() <= 300
    assert len(np.unique(pts["b_crz"])) == 16


@pytest.mark.parametrize("suffix", [".nc", ".csv"])
def test_file_round_trip(tmp_path, suffix):
    for text in (SMALL_LHS, 'road_classes = ["B", "A"]\n[parameters]\n'
                            "cab_natural_frequency = [1.0, 1.5]\ncab_damping_ratio = [0.3]\n"
                            "b_sz = [0, 10, 20]\n"):
        ds = sweep.run_sweep(spec_of(text), workers=1, progress=False)
        path = sweep.write_results(ds, tmp_path / f"out{suffix}")
        back = sweep.read_results(path)
        xr.testing.assert_identical(back, ds)


def test_local_processes_give_identical_results():
    spec = spec_of(SMALL_LHS)
    serial = sweep.run_sweep(spec, workers=1, progress=False)
    pool = sweep.run_sweep(spec, workers=2, progress=False)
    xr.testing.assert_identical(pool, serial)


@pytest.mark.parametrize("guarded", [True, False])
def test_a_script_without_a_main_guard_gets_told_how_to_fix_it(tmp_path, guarded):
    """Process pools import the main script in every worker, which runs an unguarded
    run_sweep() again there: the script must end on one line that says what to do."""
    call = f"ds = sweep.run_sweep(sweep.parse_spec({SMALL_LHS!r}), workers=2, progress=False)"
    body = (f"if __name__ == '__main__':\n    {call}\n    print(ds.sizes['sample'])" if guarded
            else f"{call}\nprint(ds.sizes['sample'])")
    script = tmp_path / "study.py"
    script.write_text(f"from ridecomfort import sweep\n{body}\n")
    run = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         timeout=120, cwd=tmp_path)
    if guarded:
        assert run.returncode == 0, run.stderr
        assert run.stdout.split() == ["24"]
    else:
        assert run.returncode != 0
        last = run.stderr.strip().splitlines()[-1]
        assert last.startswith("ridecomfort.errors.RideComfortError: a sweep worker process died")
        assert "if __name__ == \"__main__\":" in last and "workers=1" in last


@pytest.mark.parametrize("processes", [False, True])
def test_dask_cluster_gives_identical_results(processes):
    distributed = pytest.importorskip("dask.distributed")
    spec = spec_of(SMALL_LHS)
    serial = sweep.run_sweep(spec, workers=1, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=processes,
                                  dashboard_address=None) as cluster:
        dask = sweep.run_sweep(spec, scheduler=cluster.scheduler_address, progress=False)
        with distributed.Client(cluster) as client:          # a Client object works too
            again = sweep.run_sweep(spec, scheduler=client, progress=False)
    xr.testing.assert_identical(dask, serial)
    xr.testing.assert_identical(again, serial)


def test_unreachable_scheduler_is_a_clear_error():
    pytest.importorskip("dask.distributed")
    with pytest.raises(RideComfortError, match="cannot reach the Dask scheduler"):
        sweep.run_sweep(spec_of(SMALL_LHS), scheduler="tcp://127.0.0.1:9", scheduler_timeout=1,
                        progress=False)


def test_cli_writes_the_file_and_shows_progress(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(SMALL_LHS)
    out = tmp_path / "r.csv"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1"]) == 0
    captured = capsys.readouterr()
    assert "24 configurations x 2 speeds x 2 roads (lhs)" in captured.out
    assert "config" in captured.err and "24/24" in captured.err          # tqdm on stderr
    assert out.read_text().startswith("sample,speed [km/h],road_class,")   # no comment line
    assert len(out.read_text().splitlines()) == 1 + 24 * 2 * 2
    assert sweep.sidecar_path(out).is_file()
    assert captured.out.splitlines()[-1] == f"wrote {out} and its sidecar r.csv.json"


GRID = 'road_classes = ["B", "A"]\nspeeds_kmh = [60, 90]\n[parameters]\nb_cfz = [0, 150, 300]\n' \
       "cab_natural_frequency = [1.0, 1.5]\ncab_damping_ratio = [0.3]\n"


@pytest.fixture(scope="module")
def grid_sweep():
    return sweep.run_sweep(spec_of(GRID), workers=1, progress=False)


def test_a_sweep_computes_the_metrics_its_spec_names(grid_sweep):
    """metrics = [...]: those (a vector sum with the metrics it combines) and no others, equal
    to the full sweep's to within the quadrature tolerance."""
    ds = sweep.run_sweep(spec_of('metrics = ["seat_combined_wrms", "cab_deflection_rms"]\n'
                                 + GRID), workers=1, progress=False)
    assert sorted(k for k in ds.data_vars if k != "quadrature_error") == [
        "cab_deflection_rms", "seat_combined_wrms", "seat_fore_aft_wrms", "seat_vertical_wrms"]
    for name in ds.data_vars:
        if name != "quadrature_error":
            np.testing.assert_allclose(ds[name].values, grid_sweep[name].values, rtol=1e-5)


def test_csv_is_a_plain_table_with_units_in_its_headers(tmp_path, grid_sweep):
    """pandas.read_csv alone: one row per configuration x speed x road, numeric metrics."""
    import pandas as pd

    path = sweep.write_results(grid_sweep, tmp_path / "grid.csv")
    frame = pd.read_csv(path)
    assert frame.shape[0] == 3 * 2 * 1 * 2 * 2
    for header in ("b_cfz [kg]", "cab_natural_frequency [Hz]", "cab_damping_ratio [-]",
                   "speed [km/h]", "road_class", "k_cfz [N/m]", "seat_vertical_wrms [m/s^2]",
                   "cab_deflection_rms [m]", "quadrature_error [-]"):
        assert header in frame.columns, header
    metrics = [c for c in frame.columns if c != "road_class"]
    assert all(pd.api.types.is_float_dtype(frame[c]) for c in metrics)
    row = frame[(frame["b_cfz [kg]"] == 300) & (frame["cab_natural_frequency [Hz]"] == 1.5)
                & (frame["speed [km/h]"] == 90) & (frame["road_class"] == "A")]
    assert len(row) == 1
    expected = grid_sweep.seat_vertical_wrms.sel(b_cfz=300, cab_natural_frequency=1.5,
                                                 cab_damping_ratio=0.3, speed_kmh=90,
                                                 road_class="A")
    assert row["seat_vertical_wrms [m/s^2]"].item() == float(expected)      # exact


def test_csv_and_sidecar_are_written_together_with_the_usual_mode(tmp_path, grid_sweep):
    from ridecomfort.outputs import file_mode

    path = sweep.write_results(grid_sweep, tmp_path / "grid.csv")
    side = tmp_path / "grid.csv.json"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid.csv", "grid.csv.json"]
    for f in (path, side):
        assert f.stat().st_mode & 0o777 == file_mode()
    assert json.loads(side.read_text())["dims"] == ["b_cfz", "cab_natural_frequency",
                                                    "cab_damping_ratio", "speed_kmh",
                                                    "road_class"]


def test_a_failed_csv_write_leaves_neither_file(tmp_path, grid_sweep, monkeypatch):
    """Disk full while the second file (the sidecar) is written: no CSV without its sidecar."""
    from ridecomfort import outputs

    opened = []

    def open_then_fail(path, mode="r", *args, **kwargs):
        opened.append(path)
        if len(opened) == 2:
            raise OSError(28, "No space left on device")
        return open(path, mode, *args, **kwargs)

    monkeypatch.setattr(outputs, "open", open_then_fail, raising=False)
    with pytest.raises(RideComfortError, match="No space left"):
        sweep.write_results(grid_sweep, tmp_path / "grid.csv")
    assert len(opened) == 2
    assert list(tmp_path.iterdir()) == []          # no CSV, no sidecar, no temporaries


def test_csv_without_its_sidecar_is_a_clear_error_but_still_a_table(tmp_path, grid_sweep):
    import pandas as pd

    path = sweep.write_results(grid_sweep, tmp_path / "grid.csv")
    (tmp_path / "grid.csv.json").unlink()
    with pytest.raises(RideComfortError, match=r"no sidecar grid\.csv\.json.*pandas\.read_csv"):
        sweep.read_results(path)
    n_columns = len(grid_sweep.variables)        # every dimension, coordinate and variable
    assert pd.read_csv(path).shape == (24, n_columns)


def test_csv_that_does_not_match_its_sidecar_is_refused(tmp_path, grid_sweep):
    path = sweep.write_results(grid_sweep, tmp_path / "grid.csv")
    lines = path.read_text().splitlines(keepends=True)
    path.write_text(lines[0].replace("b_cfz [kg]", "b_cfz [g]") + "".join(lines[1:]))
    with pytest.raises(RideComfortError, match="do not match its sidecar"):
        sweep.read_results(path)


BAD = [
    ("[parameters]\nk_cfzz = [1, 2]\n", "did you mean k_cfz"),
    ("[parameters]\ncab_natural_freqency = [1, 2]\n", "did you mean cab_natural_frequency"),
    ("[parameters]\nb_cfz = { start = 300, stop = 0, step = 20 }\n", "empty range"),
    ("[parameters]\nb_cfz = []\n", "empty list"),
    ("[parameters]\nb_cfz = { start = 0, stop = 1, num = 0 }\n", "empty range"),
    ('design = "lhs"\nsamples = 4\n[parameters]\nb_cfz = { min = 5, max = 5 }\n', "empty range"),
    ("[parameters]\nk_sz = [-100, 1000]\n", "must be >= 0"),
    ("[parameters]\nb_cfz = [0, 1]\n[fixed]\nk_sx = -5\n", "must be >= 0"),
    ('road_classes = ["A", "Q"]\n[parameters]\nb_cfz = [0, 1]\n', "unknown ISO 8608 road class"),
    ("[parameters\nb_cfz = [0, 1]\n", "not valid TOML"),
    ("design = 'grid'\n[parameters]\ncab_natural_frequency = [1, 2]\n", "needs cab_damping_ratio"),
    ("[parameters]\ncab_natural_frequency = [1]\ncab_damping_ratio = [0.3]\nk_cfz = [1, 2]\n",
     "do not also give k_cfz"),
    ('design = "latin"\n[parameters]\nb_cfz = [0, 1]\n', "design must be one of"),
    ('design = "lhs"\n[parameters]\nb_cfz = { min = 0, max = 1 }\n', "needs samples"),
    ("speeds_kmh = [0]\n[parameters]\nb_cfz = [0, 1]\n", "speeds_kmh must be > 0"),
    ("[parameters]\nb_cfz = { start = 0, stop = 1, stepp = 0.1 }\n", "did you mean step"),
    ("", "[parameters]"),
    ("[parameters]\nb_cfz = [0, 1]\nspeeds_kmh = [90]\n", "top-level key"),
    ('metrics = ["seat_combined"]\n[parameters]\nb_cfz = [0, 1]\n',
     "no metric 'seat_combined' (did you mean seat_combined_wrms?)"),
    ('metrics = "seat_vertical_wrms"\n[parameters]\nb_cfz = [0, 1]\n', "must be a list"),
    ('metrics = ["cab_deflection_rms", "cab_deflection_rms"]\n[parameters]\nb_cfz = [0, 1]\n',
     "twice"),
]


@pytest.mark.parametrize("text,message", BAD)
def test_bad_specs_exit_2_with_one_line_and_write_nothing(tmp_path, capsys, text, message):
    spec = tmp_path / "bad.toml"
    spec.write_text(text)
    out = tmp_path / "never.nc"
    assert main(["sweep", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("ridecomfort sweep: error:"), err
    assert message in err
    assert list(tmp_path.iterdir()) == [spec]


def test_bad_output_path_and_options(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text("[parameters]\nb_cfz = [0, 1]\n")
    for argv, message in ((["--out", str(tmp_path / "r.xlsx")], "must end in .nc"),
                          (["--out", str(tmp_path / "no" / "r.nc")], "does not exist"),
                          (["--workers", "0"], "--workers: must be an integer >= 1")):
        assert main(["sweep", str(spec), *argv]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err
    assert main(["sweep", str(tmp_path / "missing.toml")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_chunks_are_generated_lazily_and_bounded():
    spec = spec_of(SMALL_LHS)
    tasks = sweep_run._tasks(spec, sweep_run._unit_samples(spec))
    first = next(tasks)
    assert first["stop"] - first["start"] == 5 and first["values"]["b_crz"].shape == (5,)
    assert sum(1 for _ in tasks) == 4

"""``ridecomfort simulate``: drive a vehicle (default the thesis's tractor-semitrailer) over a
synthesized ISO 8608 road."""
from __future__ import annotations

import contextlib
import io
import json
import math
import sys
from pathlib import Path

import numpy as np

from ..errors import RideComfortError, positive_number
from ..iso2631 import digital_weighting
from ..iso8608_stream import StreamedProfile
from ..metrics import COMFORT_BAND
from ..outputs import figure_png
from ..vehicles.builder import metric_unit
from ..time_metrics import frequency_reference
from ..timedomain import estimated_run_time, recorded_samples, run_plan, simulate_road
from .common import (add_road_options, add_run_options, add_vehicle_options, display_unit,
                     prepare_out_dir, print_json, road_from_args, speed_from_args, to_jsonable,
                     vehicle_and_model, vehicle_title, write_files_atomic)

__all__ = ["KEYS", "RECORD_S", "MAX_MINUTES", "PROGRESS_AFTER_S", "register", "run"]

#: JSON keys printed first for the tractor-semitrailer (the issue's contract), then every other
#: metric; another vehicle's metrics come in its file's order.
KEYS = ("seat_fore_aft_wrms", "seat_vertical_wrms", "seat_fore_aft_vdv", "seat_vertical_vdv",
        "seat_fore_aft_mtvv", "seat_vertical_mtvv", "seat_fore_aft_crest_factor",
        "seat_vertical_crest_factor", "cab_deflection_rms")
#: Default window of time histories kept for simulation.csv and simulation.png [s].
RECORD_S = 120.0
#: Default limit on the estimated run time [min].
MAX_MINUTES = 10.0
#: Runs estimated to take longer than this show a progress bar on a terminal's stderr [s].
PROGRESS_AFTER_S = 2.0


def register(sub) -> None:
    """Add this verb's subparser and its options to ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The verbs' subparsers of :func:`ridecomfort.cli.build_parser`.
    """
    p = sub.add_parser(
        "simulate", help="time-domain run over a synthesized road (ISO 2631-1 time metrics)",
        description="Synthesize an ISO 8608 road profile (sum of harmonics with random phases, "
                    "0.01-10 cycles/m; roads over 50 km in cross-faded 50 km blocks), drive the "
                    "vehicle (--vehicle; default the 14-DOF tractor-semitrailer) over it at "
                    "constant speed (axle delays l_n/V, exact first-order-hold discretisation, "
                    "start at static equilibrium) and report its file's metrics: each weighted "
                    "acceleration (digital ISO 2631-1 filters, e.g. the truck's seat Wd "
                    "fore-aft and Wk vertical) as a_w, VDV, MTVV and crest factor, the RMS "
                    "deflections and forces. The metrics are computed block by "
                    "block as the run goes, so memory does not grow with the road (300 km: "
                    "~0.4 GB). A vehicle that 'ridecomfort evaluate' refuses (e.g. undamped) is "
                    "refused. With --out, writes the time histories of the first --record-s "
                    "seconds (simulation.csv, units in the header; the whole run if it is "
                    "shorter), a plot of the weighted seat accelerations over that window with a "
                    "zoomed panel (simulation.png, cf. thesis Fig. 4.4) and the metrics of the "
                    "whole run (metrics.json).",
        epilog="example: ridecomfort simulate --set b_cfz=300 --speed-kmh 90 --road-class A "
               "--length-m 2000 --seed 1 --out out/sim --json")
    add_vehicle_options(p, vehicle=True)
    add_road_options(p)
    g = add_run_options(p, 2000.0, "the run lasts (length - axle span) / speed")
    g.add_argument("--spacing-m", type=float, default=0.05, metavar="M",
                   help="road sample spacing [m] (default 0.05, Nyquist 10 cycles/m; a damped "
                        "tyre's load wants 0.01: its damper force is white up to the road's top "
                        "frequency, and the straight lines between samples lose the top)")
    g.add_argument("--max-minutes", type=float, default=MAX_MINUTES, metavar="MIN",
                   help="refuse a run whose estimated time exceeds this [min] (default "
                        f"{MAX_MINUTES:g}; about 0.4 min per 100 km at 90 km/h and 1000 Hz)")
    g.add_argument("--zoom-s", default=None, metavar="T0,T1",
                   help="time window [s] of the plot's zoom panel, inside the recorded window "
                        "(default: 5 s in its middle)")
    p.add_argument("--compare", action="store_true",
                   help="also compute the frequency-domain values (ridecomfort evaluate) and "
                        "print the time/frequency ratios (weighted signals band-passed to "
                        "0.5-80 Hz for the ratio, as the frequency engine integrates; ideal FFT "
                        "band-pass over the run, or over each 131 s segment of a longer one)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="write simulation.csv, simulation.png and metrics.json to DIR")
    p.add_argument("--record-s", type=float, default=RECORD_S, metavar="S",
                   help=f"time histories kept for simulation.csv and simulation.png: the first S "
                        f"seconds of the run [s] (default {RECORD_S:g}, i.e. 3 km at 90 km/h; "
                        "the CSV holds ~180 kB per second at 1000 Hz); the metrics always "
                        "cover the whole run")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (SI units: m/s^2, m/s^1.75, m, N) instead of a "
                        "table")
    p.set_defaults(func=run)


def _zoom(text, window):
    """The zoom panel's (T0, T1) [s] inside the recorded ``window`` [s] (0: nothing recorded,
    only the form of --zoom-s is checked)."""
    if text is None:
        mid = window / 2
        half = min(2.5, window / 2)
        return mid - half, mid + half
    parts = text.split(",")
    try:
        t0, t1 = (float(x) for x in parts)
    except ValueError:
        raise RideComfortError(f"--zoom-s needs T0,T1 in seconds, got {text!r}") from None
    if window and not (0 <= t0 < t1 <= window):
        raise RideComfortError(f"--zoom-s {text}: need 0 <= T0 < T1 <= {window:.4g} s "
                               "(the recorded window: the run, at most --record-s)")
    return t0, t1


def run(args) -> int:
    """Run the verb; returns its exit status (0 on success).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    vehicle, model = vehicle_and_model(args)
    title = vehicle_title(vehicle, args.gravity)
    speed = speed_from_args(args)
    road = road_from_args(args)
    length = positive_number("--length-m", args.length_m)
    spacing = positive_number("--spacing-m", args.spacing_m)
    fs = positive_number("--fs", args.fs)
    max_minutes = positive_number("--max-minutes", args.max_minutes)
    record_s = args.record_s
    if not (record_s is not None and np.isfinite(record_s) and record_s >= 0):
        raise RideComfortError(f"--record-s must be >= 0 s, got {record_s!r}")
    for m in model.metrics:              # refuse a too-low rate before simulating anything
        if m.weighting:
            digital_weighting(m.weighting, fs)
    profile = StreamedProfile(road, length, spacing, seed=args.seed)
    _, _, nt = run_plan(model, profile, speed, fs)
    estimate = estimated_run_time(nt)
    if estimate > 60 * max_minutes:
        raise RideComfortError(f"a {length:g} m run is {nt / fs:.4g} s of driving, {nt:.3g} "
                               f"samples at {fs:g} Hz: estimated {estimate / 60:.3g} min, over "
                               f"--max-minutes {max_minutes:g}; give --max-minutes "
                               f"{math.ceil(estimate / 60 * 1.2)} to run it")
    recorded = recorded_samples(nt, fs, record_s)
    zoom = _zoom(args.zoom_s, recorded / fs)       # checked before the run
    ev = frequency_reference(model, speed, road)     # refuses what evaluate refuses
    with _progress(nt, estimate) as bar:
        result = simulate_road(model, profile, speed, fs, record_s=record_s,
                               band=COMFORT_BAND if args.compare else None,
                               progress=bar.update if bar is not None else None)
    te, sim = result.evaluation, result.record
    duration = result.duration
    metrics = {k: te.metrics[k] for k in KEYS if k in te.metrics}
    metrics.update({k: v for k, v in te.metrics.items() if k not in metrics})
    info = {"speed_m_per_s": speed, "road_gd0_m3": road.gd0, "road_w": road.w,
            "road_breaks_cycles_per_m": list(road.breaks),
            "length_m": profile.x_end, "spacing_m": profile.spacing, "seed": args.seed,
            "fs_hz": fs, "duration_s": duration,
            "recorded_s": recorded / fs}
    comparison = None
    if args.compare:
        banded = result.banded
        comparison = {k: {"frequency_domain": ev.metrics[k], "time_domain": banded.metrics[k],
                          "ratio": banded.metrics[k] / ev.metrics[k]}
                      for k in ev.metrics if k in banded.metrics}
    summary = dict(metrics, **info)
    if comparison is not None:
        summary["comparison"] = comparison
    if args.out is not None:
        files = {"metrics.json": json.dumps(to_jsonable(summary), indent=2) + "\n"}
        if sim is not None:
            files = {"simulation.csv": _csv(model, sim, te),
                     "simulation.png": _plot(model, sim, te, zoom, title, speed, road, duration),
                     **files}
        out = prepare_out_dir(args.out)
        write_files_atomic({out / name: data for name, data in files.items()})
    if args.json:
        print_json(summary)
        return 0
    window = "" if sim is None or sim.duration >= duration else \
        f" (files: first {sim.duration:g} s)"
    print(f"{title} at {args.speed_kmh:g} km/h on {road.name} (Gd(n0) = {road.gd0:.3g} "
          f"m^3, w = {road.waviness_text}): {profile.x_end:g} m road, seed {args.seed}, "
          f"{duration:.1f} s at {fs:g} Hz{window}")
    width = max(len(n) for n in metrics)
    shown = {n: display_unit(te.units[n]) for n in metrics}
    u_width = max(8, *(len(u) for _, u in shown.values()))
    for name, value in metrics.items():
        scale, unit = shown[name]
        print(f"  {name:<{width}}  {value * scale:10.5g} {unit:<{u_width}} "
              f"{te.descriptions[name]}")
    if comparison:
        print("  time / frequency domain (weighted signals band-passed to 0.5-80 Hz):")
        for name, c in comparison.items():
            print(f"    {name:<{width}}  {c['ratio']:.4f}")
    if args.out is not None:
        names = "simulation.csv, simulation.png and metrics.json" if sim is not None \
            else "metrics.json"
        print(f"wrote {Path(args.out) / names}")
    return 0


@contextlib.contextmanager
def _progress(total: int, estimate: float):
    """A tqdm bar on stderr [samples] for runs estimated to take seconds, shown only when stderr
    is a terminal; None otherwise."""
    if estimate < PROGRESS_AFTER_S:
        yield None
        return
    from tqdm import tqdm

    with tqdm(total=total, unit="sample", unit_scale=True, file=sys.stderr, disable=None,
              desc="simulate", leave=False) as bar:
        yield bar


def _csv(model, sim, te) -> str:
    """Time histories with units in the header: t, road heights, outputs, accelerations."""
    cols = [("t [s]", sim.t, "%.6f")]
    cols += [(f"{n} road height [m]", sim.inputs[:, i], "%.7g")
             for i, n in enumerate(sim.input_names)]
    cols += [(f"{n} [{model.output(n).unit}]", y, "%.7g") for n, y in sim.outputs.items()]
    cols += [(f"{n} acceleration [{metric_unit(model.output(n).unit, 2)}]", a, "%.7g")
             for n, a in sim.accelerations.items()]
    cols += [(f"{n} weighted {te.weightings[n]} [{_weighted_unit(model, te, n)}]", a, "%.7g")
             for n, a in te.weighted.items()]
    buf = io.StringIO()
    buf.write(",".join(c[0] for c in cols) + "\n")
    np.savetxt(buf, np.column_stack([c[1] for c in cols]), delimiter=",",
               fmt=[c[2] for c in cols])
    return buf.getvalue()


def _weighted_unit(model, te, name: str) -> str:
    """Unit of a weighted signal ``name`` of ``te.weighted``: an output's acceleration [m/s^2, or
    rad/s^2 for an angle], or the unit of the metric whose stem it is (a combined signal)."""
    if name in model.output_names:
        return metric_unit(model.output(name).unit, 2)
    return te.units.get(f"{name}_wrms", "m/s^2")


def _plot(model, sim, te, zoom, title, speed, road, duration) -> bytes:
    """PNG of each weighted seat acceleration vs time over the recorded window and a zoom
    (thesis Fig. 4.4); a_w and VDV in the titles are those of the whole run of ``duration``
    [s]."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(te.weighted)
    if not names:                # a vehicle whose file declares no weighted acceleration
        fig, ax = plt.subplots(figsize=(8, 2))
        ax.axis("off")
        ax.text(0.5, 0.5, "no weighted acceleration among the vehicle's metrics",
                ha="center", va="center")
        fig.suptitle(f"{title}, {speed * 3.6:g} km/h, {road.name}")
        return _png(fig)
    fig, axes = plt.subplots(len(names), 2, figsize=(12, 3.2 * len(names)), squeeze=False,
                             gridspec_kw={"width_ratios": [2.2, 1]})
    sel = (sim.t >= zoom[0]) & (sim.t <= zoom[1])
    for row, name in zip(axes, names):
        a_w = te.weighted[name]
        w = te.weightings[name]
        unit = _weighted_unit(model, te, name)
        u_acc, u_vdv = unit.replace("^2", "²"), unit.replace("/s^2", "/s^1.75")
        stem = f"{name}"
        full, part = row
        full.plot(sim.t, a_w, lw=0.5, color="C0")
        full.axvspan(*zoom, color="C1", alpha=0.15, lw=0)
        wr = te.metrics.get(f"{stem}_wrms", float(np.sqrt(np.mean(a_w**2))))
        full.axhline(wr, color="k", lw=0.8, ls="--")
        full.axhline(-wr, color="k", lw=0.8, ls="--")
        full.set_title(f"{name.replace('_', ' ')}, {w}-weighted: a_w = {wr:.4g} {u_acc}, "
                       f"VDV = {te.metrics.get(stem + '_vdv', float('nan')):.4g} {u_vdv}")
        full.set_xlabel("time [s]")
        full.set_ylabel(f"weighted acceleration [{u_acc}]")
        full.set_xlim(sim.t[0], sim.t[-1])
        part.plot(sim.t[sel], a_w[sel], lw=0.8, color="C1")
        part.set_title(f"zoom {zoom[0]:.4g}-{zoom[1]:.4g} s")
        part.set_xlabel("time [s]")
        part.set_ylabel(f"weighted acceleration [{u_acc}]")
        for ax in row:
            ax.grid(True, lw=0.3)
    shown = "" if sim.t.size / sim.fs >= duration else \
        f"; first {sim.duration:.4g} s of a {duration:.5g} s run shown (a_w, VDV: whole run)"
    fig.suptitle(f"{title}, {speed * 3.6:g} km/h, {road.name}{shown}")
    fig.tight_layout()
    return _png(fig)


def _png(fig) -> bytes:
    """The figure as PNG bytes (110 dpi), closed."""
    import matplotlib.pyplot as plt

    try:
        return figure_png(fig, dpi=110)
    finally:
        plt.close(fig)

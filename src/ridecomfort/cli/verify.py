"""``ridecomfort verify``: the linear model against the nonlinear Exudyn twin (thesis 3.2.6)."""
from __future__ import annotations

import contextlib
import json
import math
import sys
from pathlib import Path

import numpy as np

from ..errors import RideComfortError, positive_number
from ..outputs import figure_png, write_files_atomic
from ..parameters import read_parameter_file
from .common import (add_road_options, add_run_options, add_vehicle_options, parse_assignments,
                     parse_networks,
                     prepare_out_dir, print_json, road_from_args, speed_from_args, to_jsonable)

__all__ = ["PROGRESS_DELAY", "register", "run"]

#: Seconds a run must last before its progress bar appears on stderr [s].
PROGRESS_DELAY = 2.0

#: How an output of each unit is shown: (factor from SI, unit shown).
_SHOWN = {"m": (1000.0, "mm"), "rad": (1000.0, "mrad"), "N": (1.0, "N")}


def _shown(unit: str) -> tuple:
    return _SHOWN.get(unit, (1.0, unit))


def register(sub) -> None:
    """Add this verb's subparser and its options to ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The verbs' subparsers of :func:`ridecomfort.cli.build_parser`.
    """
    from ..vehicles import DEFAULT_VEHICLE, builtin_names

    p = sub.add_parser(
        "verify", help="linear model against a nonlinear multibody twin (Exudyn) on one road",
        description="The thesis's model verification (section 3.2.6), for any vehicle: the "
                    "linear model and a nonlinear Exudyn twin built from the same vehicle "
                    "description (finite rotations, gravity from static equilibrium, physical "
                    "inerters) driven by the same tyre inputs; compares the vehicle's outputs "
                    "(static offset removed) by nrms difference and correlation, and its "
                    "metrics on both records. Defaults are the thesis's run: the "
                    f"{DEFAULT_VEHICLE} on a 100 m ISO 8608 class-A road at 60 km/h, 30 kg seat "
                    "inerters, 300 kg cab vertical inerters, none at the cab front fore-aft. "
                    "Also runs the twin without gravity and the linear model with gravity's "
                    "geometric stiffness, which show where a difference comes from. A "
                    "difference measured on one short record is one sample of a "
                    "record-to-record spread: the comparison is repeated on --seeds roads of "
                    "the same length and their range is reported, beside gravity's stationary "
                    "effect on the metrics (frequency domain), which long records converge to. "
                    "The cost is linear in the road length (5 km at 90 km/h is ~200 s of "
                    "simulated time per twin run); a progress bar on stderr shows long runs. "
                    "Needs Exudyn: pip install '.[multibody]' from a checkout.",
        epilog="example: ridecomfort verify --vehicle quarter_car --out verify --json")
    p.add_argument("--vehicle", default=DEFAULT_VEHICLE, metavar="NAME|FILE.toml",
                   help=f"the vehicle: a built-in ({', '.join(builtin_names())}; default "
                        f"{DEFAULT_VEHICLE}, the thesis's, with its verification inertances) "
                        "or a vehicle description file")
    add_vehicle_options(p, gravity=False)
    add_road_options(p, speed_default=60.0)
    g = add_run_options(p, 100.0, "the run ends when the front axle reaches its end, so every "
                                  "axle is on the road throughout", title="run")
    g.add_argument("--seeds", type=int, default=5, metavar="N",
                   help="compare on N road records of the same length (seeds SEED ... "
                        "SEED+N-1; default 5) and report the spread of the differences: one "
                        "short record's difference is a sample of it, not a property of the "
                        "model. Plots, CSV and the diagnosis are of the first (SEED)")
    g.add_argument("--substeps", type=int, default=1, metavar="N",
                   help="twin integration steps per sample (default 1: the twin's trapezoidal "
                        "rule at 1 ms already agrees with finer steps to < 1e-4)")
    g.add_argument("--gravity", type=float, default=None, metavar="M/S2",
                   help="acceleration of gravity of the twin [m/s^2] (default 9.80665; 0 turns "
                        "it off)")
    g.add_argument("--preload", choices=("design", "none"), default="design",
                   help="design: springs preloaded so that the static equilibrium is the "
                        "design geometry of the vehicle file (default); none: springs "
                        "unstressed there, the vehicle sags")
    g.add_argument("--classes", nargs="+", metavar="CLASS", default=(),
                   help="also compare on these ISO 8608 classes (e.g. C E): where linearity "
                        "stops being a good assumption")
    p.add_argument("--out", metavar="DIR",
                   help="write PNG plots of each output (like Figs. 3.7-3.12), the time "
                        "histories (CSV, SI units) and the summary (JSON) into DIR")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (SI units) instead of a table")
    p.set_defaults(func=run)


def _vehicle(args):
    """(vehicle, linear model) of --vehicle with --params and --set; the thesis's truck with its
    verification inertances (section 3.2.6) under them and its --axle-positions."""
    from .. import verification
    from ..vehicles import DEFAULT_VEHICLE, load
    from ..vehicles.tractor_semitrailer import tractor_semitrailer

    networks = parse_networks(args.network)
    vehicle = load(args.vehicle)
    if networks:
        vehicle = vehicle.with_networks(networks)
    truck = args.vehicle == DEFAULT_VEHICLE
    values = dict(verification.VERIFICATION_INERTANCES) if truck else {}
    if args.params:
        values.update(read_parameter_file(args.params))
    values.update(parse_assignments(args.set))
    params = vehicle.parameters(**values)
    if truck:
        return vehicle, tractor_semitrailer(params, axle_positions=args.axle_positions,
                                            networks=networks)
    if args.axle_positions != "thesis":
        raise RideComfortError(f"--axle-positions is for the built-in {DEFAULT_VEHICLE} only; "
                               f"the tyres of {vehicle.name} are where its file puts them")
    return vehicle, vehicle.model(params)


def _validate(args) -> dict:
    from .. import iso8608, multibody

    length = positive_number("--length-m", args.length_m)
    positive_number("--fs", args.fs)
    if args.substeps < 1:
        raise RideComfortError(f"--substeps must be >= 1, got {args.substeps}")
    if args.seeds < 1:
        raise RideComfortError(f"--seeds must be >= 1, got {args.seeds}")
    gravity = multibody.STANDARD_GRAVITY if args.gravity is None else args.gravity
    if not math.isfinite(gravity) or gravity < 0:
        raise RideComfortError(f"--gravity must be >= 0 m/s^2, got {gravity:g}")
    classes = [iso8608.road_class(c).name for c in args.classes]
    return {"length": length, "gravity": gravity, "classes": classes}


@contextlib.contextmanager
def _progress_bar():
    """A tqdm bar on stderr over the twin's simulated seconds, shown once a run lasts
    :data:`PROGRESS_DELAY` seconds; yields the ``progress(seconds, total)`` callback."""
    from tqdm import tqdm

    bars = []

    def progress(seconds, total):
        if not bars:      # the total is known at the first call
            bars.append(tqdm(total=total, file=sys.stderr, desc="verify (twin runs)",
                             delay=PROGRESS_DELAY, dynamic_ncols=True,
                             bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s simulated "
                                        "[{elapsed}<{remaining}]"))
        bar = bars[0]
        bar.update(min(seconds, total - bar.n))      # round-off must not pass the total

    try:
        yield progress
    finally:
        for bar in bars:
            bar.close()


def run(args) -> int:
    """Run the verb; returns its exit status (0 on success).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from .. import verification

    opts = _validate(args)
    vehicle, model = _vehicle(args)
    verification.checked_vehicle(model, vehicle)       # before anything is written
    speed = speed_from_args(args)
    road = road_from_args(args)
    out_dir = prepare_out_dir(args.out) if args.out else None
    kw = dict(fs=args.fs, gravity=opts["gravity"], preload=args.preload, substeps=args.substeps,
              vehicle=vehicle)
    with _progress_bar() as progress:
        v = verification.verify(model, road, opts["length"], speed, args.seed, seeds=args.seeds,
                                progress=progress, **kw)
    linearization = verification.linearization_check(vehicle, model, opts["gravity"],
                                                     v.tangent_stiffness)
    roughness = None
    if opts["classes"]:
        roughness = verification.roughness_table(model, opts["classes"], opts["length"], speed,
                                                 args.seed, seeds=args.seeds,
                                                 **kw).to_dict(orient="records")
    summary = _summary(v, vehicle, model, road, speed, args, opts, linearization, roughness)
    if out_dir is not None:
        summary["files"] = _write_files(out_dir, v, model, summary)
    if args.json:
        print_json(summary)
        return 0
    _print_table(summary)
    return 0


def _summary(v, vehicle, model, road, speed, args, opts, linearization, roughness) -> dict:
    from .. import verification

    spread = v.spread.summary()
    heavy = v.diagnosis.get("linear_with_gravity_stiffness", {})
    verdict = verification.judgement(v)
    outputs = {}
    for k in model.output_names:
        a, b = v.linear.outputs[k], v.twin.outputs[k]
        outputs[k] = {**v.metrics[k], **verdict[k],
                      "nrms_difference_vs_gravity_model":
                          heavy[k]["nrms_difference"] if heavy else None,
                      "nrms_difference_over_seeds": spread[k],
                      "rms_linear": float(np.sqrt(np.mean(a**2))),
                      "rms_twin": float(np.sqrt(np.mean(b**2))), "unit": model.output(k).unit,
                      "description": model.output(k).description}
    diag = {k: ({o: m["nrms_difference"] for o, m in d.items()} if isinstance(d, dict) else d)
            for k, d in v.diagnosis.items()}
    metrics = {k: {**w, "relative_difference_over_seeds": spread[k]}
               for k, w in v.record_metrics.items()}
    units = {m.name: m.unit for m in (*model.metrics, *model.vector_sums)}
    for k, w in metrics.items():
        w["unit"] = units[k]
    inertances = {n: float(model.params[n]) for n, e in vehicle.description.parameters.items()
                  if e.kind == "inertance" and not e.derived}
    out = {
        "vehicle": {"name": vehicle.name, "dofs": list(vehicle.dofs),
                    "source": vehicle.description.source},
        "outputs": outputs,
        "speed_m_per_s": speed,
        "road": {"name": road.name, **road.summary(), "length_m": opts["length"],
                 "seed": args.seed},
        "duration_s": float(v.linear.t[-1]), "samples": int(v.linear.t.size),
        "seeds": list(v.spread.seeds),
        "inertances_kg": inertances,
        "twin": {"gravity_m_per_s2": opts["gravity"], "preload": args.preload,
                 "substeps": args.substeps, "cpu_seconds": v.twin.cpu_seconds},
        "record_metrics": metrics,
        "stationary_gravity_effect": v.stationary,
        "diagnosis_nrms": diag,
        "min_tyre_load_ratio": v.tyre_load_ratio,
        "linearization_relative_difference": linearization,
    }
    if roughness is not None:
        out["roughness"] = roughness
    return out


def _range(stats: dict) -> str:
    return f"{stats['min']:.4f}..{stats['max']:.4f}"


def _print_table(s: dict) -> None:
    r, n = s["road"], len(s["seeds"])
    print(f"{s['vehicle']['name']}: linear model vs Exudyn twin: {r['length_m']:g} m {r['name']} "
          f"road (seed {r['seed']}) at {s['speed_m_per_s'] * 3.6:g} km/h, {s['duration_s']:.2f} "
          f"s; twin gravity {s['twin']['gravity_m_per_s2']:g} m/s^2, preload "
          f"{s['twin']['preload']}")
    diag = s["diagnosis_nrms"]
    heavy = "linear_with_gravity_stiffness" in diag
    width = max(26, *(len(k) for k in s["outputs"]))
    head = f"  {'output':<{width}} {'nrms diff':>9} {'corr':>8}"
    if heavy:
        head += f" {'--gravity':>9}"
    head += f" {'limit':>6}  {'':5}"
    if n > 1:
        head += f" {f'{n} seeds':>15}"
    if "twin_without_gravity" in diag:
        head += f" {'g = 0':>8}"
    print(head + "   rms linear")
    for k, o in s["outputs"].items():
        line = f"  {k:<{width}} {o['nrms_difference']:9.4f} {o['correlation']:8.5f}"
        if heavy:
            line += f" {o['nrms_difference_vs_gravity_model']:9.4f}"
        mark = "*" if o["judged_against"] == "gravity model" else " "
        line += f" {o['limit']:6.2f}  {('ok' if o['within_limit'] else 'OVER') + mark:5}"
        if n > 1:
            line += f" {_range(o['nrms_difference_over_seeds']):>15}"
        if "twin_without_gravity" in diag:
            line += f" {diag['twin_without_gravity'][k]:8.4f}"
        factor, unit = _shown(o["unit"])
        print(line + f"   {o['rms_linear'] * factor:8.4f} {unit}")
    print(f"  (nrms diff, corr: twin vs the linear model, seed {r['seed']}"
          + ("; --gravity: twin vs the linear model with gravity's geometric stiffness (from "
             "the library's)" if heavy else "")
          + "; ok/OVER against the limit, * judged on --gravity (the twin has gravity)"
          + (f"; {n} seeds: range of nrms diff over seeds {s['seeds'][0]}-{s['seeds'][-1]}"
             if n > 1 else "")
          + "; g = 0: twin without gravity vs the linear model)")
    if diag.get("gravity_stiffness"):
        print("  gravity's geometric stiffness at the design position (--gravity K - K):")
        for e in diag["gravity_stiffness"][:5]:
            print(f"    K[{e['row']}, {e['col']}]: {e['change']:+.1f} (linear {e['linear']:.1f})")
    lin = s["linearization_relative_difference"]
    text = ", ".join(f"{k} {_frobenius(lin[k], floor)}"
                     for k, floor in (("M", 1e-14), ("C", 1e-14), ("K", 1e-7), ("Kf", 1e-7)))
    print(f"  twin linearization (g = 0) vs the linear model's M, C, K, Kf (relative Frobenius): "
          f"{text}; {lin['free_dofs']} DOFs from {lin['n_ode2']} coordinates, "
          f"{lin['n_constraints']} constraints")
    if "K_with_gravity" in lin:
        vs_model = lin["K_with_gravity_vs_gravity_model"]
        print(f"  with gravity: twin K differs from the model's K by "
              f"{_frobenius(lin['K_with_gravity'], 1e-7)}, from the --gravity model's by "
              f"{_frobenius(vs_model, 1e-7)}")
    _print_metrics(s)
    ratios = s["min_tyre_load_ratio"]
    if ratios:
        print(f"  smallest tyre load / static load: {min(ratios.values()):.3f}"
              + ("  (< 0: a real tyre would lift off)" if min(ratios.values()) < 0 else ""))
    for row in s.get("roughness", []):
        seeds = (f" ({row['seeds']} seeds {row['nrms_min_over_seeds']:.4f}.."
                 f"{row['nrms_max_over_seeds']:.4f})" if row["seeds"] > 1 else "")
        print(f"  class {row['road_class']} {row['output']:<{width}} nrms "
              f"{row['nrms_difference']:.4f}{seeds}  g=0 {row['nrms_without_gravity']:.4f}  K+Kg "
              f"{row['nrms_vs_gravity_linearization']:.4f}  tyre load ratio "
              f"{row['min_tyre_load_ratio']:.2f}")
    for f in s.get("files", []):
        print(f"  wrote {f}")


def _print_metrics(s: dict) -> None:
    """The vehicle's metrics, twin vs linear: on the record, with its length and the spread over
    seeds; then gravity's stationary effect, which long records converge to."""
    r, n = s["road"], len(s["seeds"])
    print(f"  the vehicle's metrics, twin vs linear, on {r['length_m']:g} m records "
          f"({s['duration_s']:.2f} s):")
    for k, w in s["record_metrics"].items():
        sp = w["relative_difference_over_seeds"]
        line = (f"    {k}: seed {r['seed']} linear {w['linear']:.4g}, twin {w['twin']:.4g} "
                f"{w['unit']} ({w['relative_difference']:+.1%})")
        if n > 1:
            line += (f"; {n} seeds {sp['min']:+.1%} .. {sp['max']:+.1%} (mean "
                     f"{sp['mean']:+.1%}, sd {sp['std']:.2%})")
        print(line)
    if n == 1:
        print("    (one record is one sample of a record-to-record spread; --seeds N measures it)")
    stationary = s["stationary_gravity_effect"]
    if stationary:
        print(f"  stationary (frequency domain, {s['speed_m_per_s'] * 3.6:g} km/h; long records "
              "converge to it): gravity's geometric stiffness changes the linear model's "
              + ", ".join(f"{k} by {e['relative_difference']:+.1%} ({e['linear']:.4g} -> "
                          f"{e['with_gravity_stiffness']:.4g} {s['record_metrics'][k]['unit']})"
                          for k, e in stationary.items()))


# ---------------------------------------------------------------------------------- files
def _figure(width=9.0, height=3.6):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _write_files(out: Path, v, model, summary) -> list[str]:
    """Render every file in memory, then write them all at once (:func:`write_files_atomic`):
    none is ever half-written, all get the same mode, an interrupt leaves no temporary file."""
    t = v.linear.t
    contents = {}
    fig = _figure()
    ax = fig.add_subplot()
    names = v.linear.input_names
    ax.plot(t, v.linear.inputs[:, 0] * 1000, color="black", lw=1.0,
            label=f"first tyre ({names[0]})")
    if len(names) > 1:
        ax.plot(t, v.linear.inputs[:, -1] * 1000, color="tab:red", lw=1.0,
                label=f"last tyre ({names[-1]}), {model.input_positions[-1]:g} m behind")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("road height under the tyre [mm]")
    ax.set_title(f"Inputs (Fig. 3.7): {summary['road']['name']} road at "
                 f"{summary['speed_m_per_s'] * 3.6:g} km/h")
    ax.grid(alpha=0.35)
    ax.legend(loc="upper right", fontsize=8)
    contents[out / "verify_inputs.png"] = figure_png(fig)
    K_g = v.responses.get("linear_with_gravity_stiffness")
    for k in model.output_names:
        m = summary["outputs"][k]
        factor, unit = _shown(m["unit"])
        fig = _figure()
        ax = fig.add_subplot()
        ax.plot(t, v.linear.outputs[k] * factor, color="black", lw=1.3,
                label="linear (state space)")
        ax.plot(t, v.twin.outputs[k] * factor, color="tab:red", lw=1.0, ls="--",
                label="nonlinear twin (Exudyn)")
        if K_g is not None:
            ax.plot(t, K_g[k] * factor, color="tab:blue", lw=0.8,
                    ls=":", label="linear with gravity's stiffness")
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{k.replace('_', ' ')} [{unit}]")
        ax.set_title(f"{m['description']}: nrms difference {m['nrms_difference']:.3f}, "
                     f"correlation {m['correlation']:.4f}")
        ax.grid(alpha=0.35)
        ax.legend(loc="upper right", fontsize=8)
        contents[out / f"verify_{k}.png"] = figure_png(fig)
    header = ["t_s", *(f"{n}_m" for n in names)]
    cols = [t, *v.linear.inputs.T]
    for k in model.output_names:
        unit = summary["outputs"][k]["unit"]
        header += [f"{k}_linear_{unit}", f"{k}_twin_{unit}"]
        cols += [v.linear.outputs[k], v.twin.outputs[k]]
    table = np.column_stack(cols)
    lines = [",".join(header)] + [",".join(f"{x:.9g}" for x in row) for row in table]
    contents[out / "verify_timeseries.csv"] = "\n".join(lines) + "\n"
    files = [str(path) for path in contents] + [str(out / "verify.json")]
    contents[out / "verify.json"] = json.dumps(to_jsonable({**summary, "files": files}),
                                               indent=2) + "\n"
    write_files_atomic(contents)
    return files


def _frobenius(value: float, floor: float) -> str:
    """A relative difference [-] as printed, "<floor" below the floor its digits are noise at:
    round-off (1e-14) for M and C, the twin's numerical differentiation (1e-7) for K."""
    return "0" if value == 0 else f"<{floor:.0e}" if value < floor else f"{value:.1e}"

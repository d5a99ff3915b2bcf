"""``ridecomfort optimize``: constrained single- and multi-objective design of a vehicle's
parameters from a TOML spec (:mod:`ridecomfort.design`)."""
from __future__ import annotations

import time

from .common import display_unit, positive_int, prepare_out_dir, print_json

__all__ = ["register", "run"]


def register(sub) -> None:
    """Add this verb's subparser and its options to ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The verbs' subparsers of :func:`ridecomfort.cli.build_parser`.
    """
    p = sub.add_parser(
        "optimize", help="find the best parameters (one objective) or the Pareto front "
                         "(several) under constraints, from a TOML spec",
        description="Optimise a vehicle's parameters (any of its parameters, network values "
                    "included; bounds in SI units, log-uniform with log = true) for its "
                    "metrics: one objective by differential evolution (scipy) with a local "
                    "polish, several by NSGA-II (pymoo), each generation evaluated as one batch "
                    "of the frequency engine at every speed [km/h] and ISO 8608 road class of "
                    "the spec. Constraints bound metrics in every condition (feasibility rules, "
                    "no penalty: an infeasible result says so and is the least violating "
                    "design). Same spec and seed, same result. Prints the best design; --json "
                    "the whole result (SI units); --out DIR writes designs.nc, designs.csv, "
                    "pareto.png, summary.md and result.json.",
        epilog="example: ridecomfort optimize examples/optimize_seat.toml --out seat_design")
    p.add_argument("spec", metavar="SPEC.toml",
                   help="the optimisation spec (see examples/optimize_seat.toml)")
    p.add_argument("--out", metavar="DIR", help="write the designs, a Pareto plot and a summary")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=positive_int, metavar="N", default=1,
                   help="local worker processes for each generation's chunks (default 1: this "
                        "process; the engine is vectorised, so more pay only for populations "
                        "of thousands)")
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the chunks on an existing Dask distributed scheduler, e.g. "
                        "tcp://HOST:8786 (the cluster runs pickles: use one you trust)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the verb; returns its exit status (0 on success).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from .. import design
    from ..design.report import result_json, write_outputs
    from ..design.spec import spec_units

    spec = design.load_optimize_spec(args.spec)          # a bad spec: one line, nothing run
    if args.out:
        prepare_out_dir(args.out)            # before the work: a bad directory is one line
    started = time.perf_counter()
    result = design.optimize(spec, workers=args.workers, scheduler=args.scheduler,
                             progress=not args.no_progress)
    elapsed = time.perf_counter() - started
    units = spec_units(spec)
    paths = write_outputs(args.out, spec, result, units) if args.out else []
    if args.json:
        print_json({**result_json(spec, result, units), "seconds": elapsed,
                    "files": [str(p) for p in paths]})
        return 0
    state = "feasible" if result.feasible else "INFEASIBLE: no design met every constraint"
    print(f"{spec.sweep.vehicle.name}: {result.method}; {result.evaluations} designs in "
          f"{elapsed:.1f} s ({result.evaluations / elapsed:.0f}/s); {state}")
    head = "best design" if result.feasible else "least violating design"
    print(f"  {head}:")
    dims = {d.name: d.unit for d in spec.sweep.dimensions}
    width = max(28, *(len(k) for k in (*result.best["parameters"], *result.best["metrics"])))
    for k, v in result.best["parameters"].items():
        print(f"    {k:<{width}s} {v:12.6g} {dims[k]}")
    senses = {m: s for m, s, _ in spec.objectives}
    bounds = {c.metric: c for c in spec.constraints}
    for k, v in result.best["metrics"].items():
        scale, unit = display_unit(units.get(k, ""))      # lengths in mm, as evaluate shows them
        note = (f"  ({senses[k]})" if k in senses else
                f"  (<= {scale * bounds[k].hi:g} {unit})".rstrip() if k in bounds
                and bounds[k].hi < float("inf") else
                f"  (>= {scale * bounds[k].lo:g} {unit})".rstrip() if k in bounds else "")
        print(f"    {k:<{width}s} {scale * v:12.6g} {unit}{note}")
    if len(result.front) > 1:
        print(f"  front: {len(result.front)} non-dominated designs"
              + ("" if args.out else " (--out DIR writes them)"))
    for p in paths:
        print(f"wrote {p}")
    return 0

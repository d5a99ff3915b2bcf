"""``ridecomfort study``: one of the thesis's parametric cases, compared with its published table,
or the layout study beyond it (``study layouts``: the best of Smith's S1-S8 and Ning's device at
every inerter site, :mod:`ridecomfort.thesis.layout_study`)."""
from __future__ import annotations

from ..errors import RideComfortError
from ..parameters import suggest
from ..thesis.cases import CASES, THESIS_ROAD_CLASS, THESIS_SPEED_KMH, grid_csv, run_case
from ..thesis.tables import comparison_markdown
from .common import (add_gravity_option, add_thesis_condition_options, positive_int,
                     prepare_out_dir, thesis_condition, write_files_atomic)

__all__ = ["register", "run"]


def register(sub) -> None:
    """Add this verb's subparser and its options to ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The verbs' subparsers of :func:`ridecomfort.cli.build_parser`.
    """
    lines = "; ".join(f"{k}: {c.title} (Table {c.table})" for k, c in CASES.items())
    p = sub.add_parser(
        "study", help="run a thesis case (1-4) and compare with its published table",
        description="Run one of the thesis's parametric studies, by default at its 90 km/h "
                    f"on an ISO 8608 class A road (--speed-kmh, --road-class): {lines}. Writes DIR/<case>_grid.csv (one row per "
                    "configuration; headers 'name [unit]': w_n [Hz], zeta [-], b [kg], the "
                    "six metrics in SI units (m/s^2, m), J1, J2, J [-]) and DIR/<case>_table.md "
                    "(the thesis table with the published value, ours and the difference side "
                    "by side).")
    p.add_argument("case", choices=[*sorted(CASES), "layouts"],
                   help="which case, or 'layouts': for each inerter site (seat vertical, seat "
                        "fore-aft, cab front vertical, cab rear vertical, cab front fore-aft) and "
                        "each of Smith's layouts S1-S8 and Ning's device, the values that "
                        "minimise the seat's a_w (seat_combined_wrms, worst over 60 and 90 km/h "
                        "on classes A and B) with the site's RMS travel (its own element's "
                        "stroke) at most the thesis "
                        "suspension's, without and with gravity; writes DIR/layouts.json, "
                        "layouts.csv and layouts.md (90 optimisations: minutes; --workers)")
    p.add_argument("--out", default="out", metavar="DIR", help="output directory (default: out)")
    p.add_argument("--j-form", choices=("ratio", "squared"), default="ratio",
                   help="J1 = a/a0, J2 = d/d0 as the thesis code computes them (default), or "
                        "the squares of the text's eq. 66-67")
    p.add_argument("--axle-positions", choices=("thesis", "geometric"), default="thesis",
                   help="axle positions: the thesis code's wl (default) or the geometry's")
    add_gravity_option(p)
    add_thesis_condition_options(p)
    g = p.add_argument_group("the layout study (study layouts)")
    g.add_argument("--sites", metavar="LIST",
                   help="comma-separated sites (default all five), e.g. 'seat vertical'")
    g.add_argument("--layouts", metavar="LIST",
                   help="comma-separated layouts (default S1,...,S8,Ning)")
    g.add_argument("--population", type=positive_int, default=32, metavar="N",
                   help="differential evolution's population per optimisation (default 32)")
    g.add_argument("--generations", type=positive_int, default=40, metavar="N",
                   help="its generations (default 40)")
    g.add_argument("--seed", type=int, default=15, help="its seed (default 15)")
    g.add_argument("--workers", type=positive_int, default=1, metavar="N",
                   help="local processes, one optimisation each (default 1)")
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the verb; returns its exit status (0 on success).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    if args.case == "layouts":
        return _run_layouts(args)
    given = [o for o in ("sites", "layouts") if getattr(args, o)]
    if given:
        raise RideComfortError(f"--{given[0]} applies to 'study layouts', not to {args.case}")
    speed, road, note = thesis_condition(args)
    result = run_case(args.case, speed=speed, road=road, j_form=args.j_form,
                      axle_positions=args.axle_positions, gravity=args.gravity)
    table = comparison_markdown(result)
    out = prepare_out_dir(args.out)
    write_files_atomic({out / f"{args.case}_grid.csv": grid_csv(result),
                        out / f"{args.case}_table.md": table})
    best = result.best
    print(f"{args.case}: {len(result.grid)} configurations; best (min J) w_n = {best.w_n:g} Hz, "
          f"zeta = {best.zeta:g}, b = {best.b:g} kg, J = {best.J:.4f}")
    print(table.splitlines()[2])
    if note:
        print(note)
    print(f"wrote {out / (args.case + '_grid.csv')} and {out / (args.case + '_table.md')}")
    return 0


def _choices(text, known, what: str) -> tuple:
    """The comma-separated ``text`` as known names (all of ``known`` if None)."""
    if text is None:
        return tuple(known)
    names = tuple(t.strip() for t in text.split(",") if t.strip())
    for n in names:
        if n not in known:
            raise RideComfortError(f"unknown {what} {n!r}{suggest(n, known)}; "
                                   f"the {what}s are {', '.join(known)}")
    if not names:
        raise RideComfortError(f"--{what}s needs at least one {what}")
    return names


def _run_layouts(args) -> int:
    import sys

    from tqdm import tqdm

    from ..thesis import layout_study as study
    if args.gravity or args.speed_kmh != THESIS_SPEED_KMH or args.road_class != THESIS_ROAD_CLASS:
        raise RideComfortError("study layouts sets its own conditions (60 and 90 km/h, classes "
                               "A and B, without and with gravity); drop --gravity, --speed-kmh "
                               "and --road-class")
    sites = _choices(args.sites, study.SITES, "site")
    layouts = _choices(args.layouts, study.LAYOUTS, "layout")
    total = 2 * len(sites) * len(layouts)
    with tqdm(total=total, unit="optimisation", file=sys.stderr, disable=None,
              desc="study layouts", dynamic_ncols=True) as bar:
        results = study.run_layout_study(
            sites=sites, layouts=layouts, population=args.population,
            generations=args.generations, seed=args.seed, workers=args.workers,
            progress=lambda done: bar.update(done - bar.n))
        bar.set_description("comfort-vs-travel fronts")
        fronts = study.study_fronts(results, seed=args.seed)
    tables = study.study_markdown(results)
    out = prepare_out_dir(args.out)          # after the minutes of work: Ctrl-C leaves nothing
    text = study.study_json(results, fronts, population=args.population,
                            generations=args.generations, seed=args.seed)
    write_files_atomic({out / "layouts.json": text,
                        out / "layouts.csv": study.results_csv(results),
                        out / "layouts.md": tables})
    print(tables, end="")
    print(f"wrote {out / 'layouts.json'}, {out / 'layouts.csv'} and {out / 'layouts.md'}")
    return 0

"""``ridecomfort reproduce``: the thesis's figures and tables recomputed into one report."""
from __future__ import annotations

from ..thesis.cases import CASES
from ..thesis.report.build import (DEFAULT_FS, DEFAULT_ROAD_LENGTH, ReportOptions, build_report,
                                   check_options, expected_files, min_road_length)
from ..thesis.report.out_dir import check_out_dir
from .common import add_gravity_option, add_thesis_condition_options, thesis_condition

__all__ = ["register", "run"]


def register(sub) -> None:
    """Add this verb's subparser and its options to ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The verbs' subparsers of :func:`ridecomfort.cli.build_parser`.
    """
    p = sub.add_parser(
        "reproduce", help="rebuild every thesis figure and table into a report (HTML + Markdown)",
        description="Recompute the thesis's figures (ISO 2631 weightings, ISO 8608 roads, the "
                    "inerter isolator, the RMS and J maps, response PSDs and time histories of "
                    "cases 1-4) and compare every printed value of Tables 4.1-4.4 with ours. "
                    "Writes DIR/index.html (and DIR/report.md) with the figures in DIR/figures/ "
                    "(PNG and SVG), the grids in DIR/data/ and, when a Chromium binary is found, "
                    "DIR/screenshot.png. Figures first, tables second, notes last. The report is "
                    "built beside DIR and moved in at the end; only files an earlier report "
                    "wrote (listed in DIR/.ridecomfort-report.json) are replaced or removed, "
                    "and an interrupted run leaves the earlier report as it was.",
        epilog="example: ridecomfort reproduce --out report --cases case1 case4")
    p.add_argument("--out", default="report", metavar="DIR",
                   help="output directory (default: report)")
    p.add_argument("--format", choices=("html", "md"), default="html", dest="fmt",
                   help="html: index.html and report.md (default); md: report.md only")
    p.add_argument("--cases", nargs="+", choices=sorted(CASES), default=list(CASES),
                   metavar="CASE", help="thesis cases to run (default: all of "
                                        f"{', '.join(CASES)})")
    p.add_argument("--road-length", type=float, default=DEFAULT_ROAD_LENGTH, metavar="M",
                   help="length of the synthesized road (of --road-class) of the time histories [m] "
                        f"(default {DEFAULT_ROAD_LENGTH:g}; at least {min_road_length():g} m, so "
                        "that the run "
                        "covers the 4-6 s zoom window)")
    p.add_argument("--seed", type=int, default=ReportOptions.seed,
                   help="random seed of the synthesized road (default %(default)s)")
    p.add_argument("--fs", type=float, default=DEFAULT_FS, metavar="HZ",
                   help=f"sampling rate of the time-domain simulations [Hz] (default {DEFAULT_FS:g})")
    p.add_argument("--no-time-domain", action="store_true",
                   help="skip the synthesized road and the time histories")
    p.add_argument("--no-verification", action="store_true",
                   help="skip the multibody verification figures (3.7-3.12)")
    p.add_argument("--no-screenshot", action="store_true",
                   help="do not save DIR/screenshot.png even if a Chromium binary is found")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--layouts", metavar="FILE",
                   help="layouts.json of 'ridecomfort study layouts': adds the chapter beyond "
                        "the thesis on Smith's layouts S1-S8 and Ning's device at every inerter "
                        "site (its tables, comfort-vs-travel fronts and conclusions); 'make "
                        "reproduce' makes out/layouts/layouts.json and passes it")
    add_gravity_option(p)
    add_thesis_condition_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the verb; returns its exit status (0 on success).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    cases = tuple(dict.fromkeys(args.cases))      # keep order, drop repeats
    speed, _, note = thesis_condition(args)       # a bad speed or class: one line, nothing done
    options = ReportOptions(cases=cases, road_length=args.road_length, seed=args.seed, fs=args.fs,
                            time_domain=not args.no_time_domain,
                            verification=not args.no_verification, fmt=args.fmt,
                            progress=False if args.no_progress else None,
                            screenshot=not args.no_screenshot, gravity=args.gravity,
                            speed=speed, road_class=args.road_class.strip().upper(),
                            layouts=args.layouts)
    check_options(options)                        # before anything is written
    check_out_dir(args.out, expected_files(options))
    # SIGTERM and Ctrl-C raise in the main thread (ridecomfort.cli.main): the build directory
    # beside OUT is removed on the way out and the earlier report stays as it was
    report = build_report(args.out, options)
    main = report.index if report.index is not None else report.markdown
    print(f"wrote {main} ({len(report.figures)} figures, {len(report.tables)} tables) "
          f"in {report.elapsed:.1f} s")
    if report.screenshot is not None:
        print(f"wrote {report.screenshot}")
    for item in report.omitted:
        print(f"  left out: {item.what}: {item.why}")
    if note:
        print(note)
    return 0

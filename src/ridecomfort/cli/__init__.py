"""The ``ridecomfort`` command line.

Each verb lives in its own module in this package and exposes ``register(subparsers)``, which adds
its sub-parser and sets ``func`` to a function ``(args) -> int``. Bad input raises
:class:`ridecomfort.errors.RideComfortError` (or a subclass); :func:`main` turns it into one line on
stderr and exit status 2, without a traceback. Anything else that escapes a verb (a LAPACK error,
a full disk, a Dask failure) is one line and exit status 1; SIGTERM and Ctrl-C end a verb cleanly
(temporary files removed, worker processes stopped) with 143 and 130.
"""
from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import traceback
import warnings

from .. import __version__
from ..errors import RideComfortError, RunError
from .signals import Terminated, interrupts_delivered

__all__ = ["TRACEBACK_ENV", "VERBS", "build_parser", "Terminated", "traceback_wanted", "main", "run"]

#: Set to 1 to see the traceback (and the warnings) behind an error line.
TRACEBACK_ENV = "RIDECOMFORT_TRACEBACK"

#: Verb modules, in the order ``--help`` lists them.
VERBS = ("reproduce", "evaluate", "study", "sweep", "optimize", "simulate", "assess", "verify",
         "derive", "parameters", "vehicles")


class _Parser(argparse.ArgumentParser):
    """argparse that exits with status 2 and a one-line message (its default) on usage errors."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="ridecomfort",
        description="Ride-comfort analysis of road vehicles with inerter-based suspensions: "
                    "ISO 8608 road roughness, ISO 2631-1 weighted accelerations, any vehicle "
                    "from a description file (--vehicle; 'ridecomfort vehicles' lists the "
                    "built-in ones), the 14-DOF tractor-semitrailer of the thesis and its "
                    "parametric studies. SI units "
                    "throughout, except where an option says km/h or mm.",
        epilog="Exit status: 0 done; 2 bad input (one line on stderr saying what to fix, "
               "nothing written); 1 any other failure (one line; set "
               f"{TRACEBACK_ENV}=1 for the traceback and the warnings behind it); 130 Ctrl-C; "
               "143 SIGTERM (temporary files removed, worker processes stopped). 'ridecomfort "
               "VERB --help' describes each verb.")
    parser.add_argument("--version", action="version", version=f"ridecomfort {__version__}")
    sub = parser.add_subparsers(dest="verb", metavar="VERB", parser_class=_Parser)
    for name in VERBS:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def traceback_wanted() -> bool:
    """Is ``RIDECOMFORT_TRACEBACK`` set (to anything but '' or '0')?"""
    return os.environ.get(TRACEBACK_ENV, "") not in ("", "0")


def _one_line(text: str, limit: int = 300) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _interrupt(exc: BaseException) -> BaseException | None:
    """The Ctrl-C or SIGTERM an exception was raised while handling, if any.

    Cleanup code (a library's ``finally``, a closing file) can fail as an interrupt unwinds it,
    e.g. ``OSError: Bad file descriptor``; the run ended because of the interrupt, so that is what
    the user is told, not the secondary error.
    """
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, (KeyboardInterrupt, Terminated)):
            return exc
        seen.add(id(exc))
        exc = exc.__context__
    return None


def _failure(exc: BaseException) -> tuple[int, str]:
    """Exit status and the one line (after 'ridecomfort VERB: ') for an exception."""
    exc = _interrupt(exc) or exc
    if isinstance(exc, RideComfortError):
        return 2, f"error: {_one_line(exc)}"
    if isinstance(exc, RunError):
        return 1, f"error: {_one_line(exc)}"
    if isinstance(exc, KeyboardInterrupt):
        return 130, "interrupted"
    if isinstance(exc, Terminated):
        return 143, "terminated"
    if isinstance(exc, MemoryError):
        return 1, ("error: out of memory; make the problem smaller (a shorter road, a coarser "
                   "sweep, fewer --workers)")
    if isinstance(exc, OSError) and exc.strerror:
        where = f"{exc.filename}: " if exc.filename else ""
        return 1, f"error: {where}{exc.strerror}"
    detail = _one_line(exc)
    return 1, (f"internal error: {type(exc).__name__}{': ' + detail if detail else ''} "
               f"(set {TRACEBACK_ENV}=1 for the traceback)")


def _show_warnings(verb: str, caught) -> None:
    """Each distinct warning once, one line each, on stderr."""
    seen = set()
    for w in caught:
        line = f"ridecomfort {verb}: warning: {w.category.__name__}: {_one_line(w.message)}"
        if line not in seen:
            seen.add(line)
            print(line, file=sys.stderr)


def main(argv=None) -> int:
    """Run one verb; the exit status is 0 on success, 2 for bad input, 1 for anything else.

    Every failure is one line on stderr (``ridecomfort VERB: error: ...``); warnings raised
    while the verb runs are printed after its output, or after the error line only with
    ``RIDECOMFORT_TRACEBACK=1``, which also prints the traceback.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after ``ridecomfort`` (default: ``sys.argv[1:]``).
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:       # --help, --version and usage errors (status 2)
        return int(exc.code or 0)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    verbose = traceback_wanted()
    with warnings.catch_warnings(record=True) as caught:
        try:
            with interrupts_delivered():
                code = int(args.func(args) or 0)
        except BrokenPipeError:     # e.g. `ridecomfort parameters | head`
            # no traceback; point stdout at devnull so the final flush does not fail again, and
            # exit as a tool killed by SIGPIPE would (128 + 13): the verb may not have finished
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 141
        except (Exception, KeyboardInterrupt, Terminated) as exc:
            code, line = _failure(exc)
            print(f"ridecomfort {args.verb}: {line}", file=sys.stderr)
            if verbose:
                _show_warnings(args.verb, caught)
                traceback.print_exc()
            return code
    _show_warnings(args.verb, caught)
    return code


def run() -> None:
    """The console entry point (``ridecomfort``, ``python -m ridecomfort``): :func:`main`, then
    exit with its status.

    Once :func:`main` has returned, the outcome is decided and printed; a Ctrl-C or SIGTERM
    arriving while the interpreter shuts down is then ignored, so that it can neither print a
    traceback from inside an exit handler nor turn a finished run's status into a kill. A
    Ctrl-C before a verb starts (while the command line and its modules load) is one line too.
    """
    try:
        code = main()
    except KeyboardInterrupt:       # before main's handlers: loading the verbs' modules
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        print("ridecomfort: interrupted", file=sys.stderr)
        code = 130
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    sys.exit(code)


if __name__ == "__main__":  # pragma: no cover
    run()

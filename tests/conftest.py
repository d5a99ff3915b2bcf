import contextlib
import io
import os

import pytest

# Plots are written without a display.
os.environ.setdefault("MPLBACKEND", "Agg")

#: Extras the tests skip without (pyproject's [test] extra installs Exudyn and Dask, .ci/run
#: installs Chromium). On a developer's machine a missing one is a skip that says so; in CI it is
#: a failure, or the suite would pass with whole engines untested.
NEEDED_EXTRAS = ("exudyn", "dask", "chromium")


def running_in_ci(environ=None) -> bool:
    """True where the CI variable is set to a true value (CI services set CI=true)."""
    value = (os.environ if environ is None else environ).get("CI", "")
    return value.strip().lower() in ("1", "true", "yes", "on")


def missing_extra(reason: str) -> str | None:
    """The needed extra a skip's reason names, or None."""
    text = str(reason).lower()
    return next((extra for extra in NEEDED_EXTRAS if extra in text), None)


def _skip_reason(longrepr) -> str:
    # a skip's longrepr is (path, line, "Skipped: reason") for tests and collectors alike
    return str(longrepr[2]) if isinstance(longrepr, tuple) and len(longrepr) == 3 else str(longrepr)


def fail_missing_extra_in_ci(report, environ=None) -> None:
    """Turn ``report`` (a skipped test or module) into a failure if CI lacks a needed extra."""
    if not (report.skipped and running_in_ci(environ)):
        return
    reason = _skip_reason(report.longrepr)
    extra = missing_extra(reason)
    if extra is not None:
        report.outcome = "failed"
        report.longrepr = (f"CI must have {extra} (see pyproject [test] and .ci/run), but the "
                           f"test was skipped: {reason}")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    fail_missing_extra_in_ci(outcome.get_result())


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    # a module-level pytest.importorskip skips at collection
    outcome = yield
    fail_missing_extra_in_ci(outcome.get_result())


def small_layout_study() -> str:
    """layouts.json of a small real layout study (the seat's vertical element, S1 and S3, a
    small budget) with one comfort-vs-travel front, as ``study layouts`` writes it."""
    from ridecomfort.thesis import layout_study as study
    results = study.run_layout_study(sites=("seat vertical",), layouts=("S1", "S3"),
                                     population=8, generations=4)
    front = study.comfort_travel_front("seat vertical", "S3", population=8, generations=4)
    return study.study_json(results, [{"site": "seat vertical", "layout": "S3", "points": front}],
                            population=8, generations=4, seed=15)


@pytest.fixture(scope="session")
def report_build(tmp_path_factory):
    """One reduced ``reproduce`` build shared by the report tests (case 1, a 250 m road, the
    multibody verification and, when Chromium is found, the screenshot): (out dir, stdout)."""
    from ridecomfort.cli import main

    out = tmp_path_factory.mktemp("report-build") / "report"
    layouts = out.parent / "layouts.json"
    layouts.write_text(small_layout_study())
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        code = main(["reproduce", "--out", str(out), "--cases", "case1", "--road-length", "250",
                     "--no-progress", "--layouts", str(layouts)])
    assert code == 0, stdout.getvalue()
    return out, stdout.getvalue()


_STUCK_POOLS: list = []
_POOLS = __import__("weakref").WeakSet()


def _record_pools() -> None:
    """Remember which test created each process pool, to name it if it outlives the tests."""
    import concurrent.futures.process as cfp

    original = cfp.ProcessPoolExecutor.__init__
    if getattr(original, "_records", False):
        return

    def init(self, *args, **kwargs):
        original(self, *args, **kwargs)
        self._created_by = os.environ.get("PYTEST_CURRENT_TEST", "?")
        _POOLS.add(self)

    init._records = True
    cfp.ProcessPoolExecutor.__init__ = init


_record_pools()


def pytest_sessionfinish(session, exitstatus):
    """No process pool may outlive the tests: a pool left running is woken and joined here for
    up to 10 s. One whose manager thread still waits (CPython 3.11 can leave it blocked in a
    read of a half-written result; CI saw a finished run hang at exit once) is reported, and
    the run then ends in :func:`pytest_unconfigure` with its own status instead of hanging in
    the interpreter's exit, which joins every such thread."""
    import concurrent.futures.process as cfp

    alive = [getattr(p, "_created_by", "?") for p in list(_POOLS)
             if getattr(p, "_executor_manager_thread", None) is not None
             and p._executor_manager_thread.is_alive()]              # noqa: SLF001
    if alive:
        import sys
        print(f"\nconftest: process pools still running at the end, created by {alive}",
              file=sys.stderr)
    for thread, wakeup in list(cfp._threads_wakeups.items()):      # noqa: SLF001
        with contextlib.suppress(Exception):
            wakeup.wakeup()
        thread.join(10.0)
        if thread.is_alive():
            _STUCK_POOLS.append(exitstatus)
            creators = [getattr(p, "_created_by", "?") for p in list(_POOLS)
                        if getattr(p, "_executor_manager_thread", None) is thread]
            import sys
            print(f"\nconftest: a process pool created by {creators or ['?']} outlived the "
                  "tests with its manager thread blocked; ending the run without joining it",
                  file=sys.stderr)


def pytest_unconfigure(config):
    if _STUCK_POOLS:
        import sys
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(int(_STUCK_POOLS[0]))

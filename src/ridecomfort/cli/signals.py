"""Ctrl-C and SIGTERM while a verb runs: each ends the verb through the normal cleanup (temporary
files removed, worker processes stopped) and is never lost.

Python raises the exception of a signal handler (``KeyboardInterrupt`` for Ctrl-C; here
:class:`Terminated` for SIGTERM) at whatever bytecode runs next in the main thread. When that is a
finaliser (a ``__del__``, a weakref callback run by the garbage collector) the interpreter cannot
propagate it: it prints "Exception ignored in ..." with a traceback and carries on, so the
interrupt is swallowed and the run goes on as if it had never come. :func:`interrupts_delivered`
catches such a swallowed interrupt (``sys.unraisablehook``) and raises it again a millisecond later
from a timer signal, in ordinary code, where it unwinds the verb as it should.
"""
from __future__ import annotations

import contextlib
import signal
import sys
import threading

__all__ = ["Terminated", "interrupts_delivered"]

#: Delay before a swallowed interrupt is raised again [s].
_REDELIVERY_S = 1e-3


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that cleanup runs (temporary files, worker
    processes) and the command ends with one line and status 143 (128 + SIGTERM)."""


@contextlib.contextmanager
def interrupts_delivered():
    """While the block runs (main thread only): SIGTERM raises :class:`Terminated`, and an
    interrupt swallowed by a finaliser is raised again (see the module docstring)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending = []                    # the exception type to raise again, at most one

    def terminate(signum, frame):
        raise Terminated()

    def redeliver(signum, frame):
        if pending:
            raise pending.pop()()

    def hook(unraisable):
        if unraisable.exc_type is not None and issubclass(unraisable.exc_type,
                                                          (KeyboardInterrupt, Terminated)):
            pending[:] = [unraisable.exc_type]
            signal.setitimer(signal.ITIMER_REAL, _REDELIVERY_S)
        else:
            previous_hook(unraisable)

    previous_term = signal.signal(signal.SIGTERM, terminate)
    previous_alarm = signal.signal(signal.SIGALRM, redeliver)
    previous_hook, sys.unraisablehook = sys.unraisablehook, hook
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        sys.unraisablehook = previous_hook
        signal.signal(signal.SIGALRM, previous_alarm)
        signal.signal(signal.SIGTERM, previous_term)

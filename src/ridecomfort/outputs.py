"""Writing output files so that none is ever half-written: the one home for it in the package.

Every writer (CLI verbs, the sweep, the report) goes through these functions. A file is written to
a temporary name in its target directory and renamed into place only when complete (``os.replace``
is atomic on POSIX), with the mode an ordinary ``open(..., "w")`` would give under the current
umask. On any failure or interrupt the temporary files are removed: a temporary's name is
recorded before the file is made, so there is no instant at which an interrupt could orphan it.
"""
from __future__ import annotations

import contextlib
import os
import secrets
from pathlib import Path

from .errors import RideComfortError

__all__ = ["file_mode", "atomic_path", "write_files_atomic", "write_atomic", "figure_png",
           "csv_header", "probe_writable"]


def file_mode() -> int:
    """The permission bits a new regular file gets under the current umask (e.g. 0o644)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _temporary(path: Path, temps: list) -> str:
    """Create an empty temporary file beside ``path`` and append its name to ``temps``.

    The name is appended *before* the file is created (``O_EXCL``, mode 0o666 under the umask),
    so an interrupt arriving at any instant leaves no file that ``temps`` does not list: the
    cleanup then removes it, or finds nothing there.
    """
    parent = path.parent if str(path.parent) else Path(".")
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    while True:
        tmp = str(parent / f".{path.name}.{secrets.token_hex(4)}.tmp")
        temps.append(tmp)
        try:
            os.close(os.open(tmp, flags, 0o666))
            return tmp
        except FileExistsError:     # another writer's (2**-32 a try): not ours to remove
            temps.pop()
        except OSError:             # not made (e.g. the name is too long)
            temps.pop()
            raise


def _remove(paths) -> None:
    """Best-effort cleanup: a name that was never made, or cannot be removed, is passed over so
    that the error being reported is the one that stopped the writer."""
    for tmp in paths:
        with contextlib.suppress(OSError):
            os.unlink(tmp)


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it onto ``path`` if the block succeeds.

    For writers that want a file name (``Dataset.to_netcdf``, ``Figure.savefig``)::

        with atomic_path(out / "sweep.nc") as tmp:
            ds.to_netcdf(tmp, engine="scipy")

    An ``OSError`` becomes a one-line :class:`RideComfortError`; the temporary file is removed
    on any failure, ``KeyboardInterrupt`` included.

    Parameters
    ----------
    path : str or Path
        The file to write.
    """
    path = Path(path)
    temps = []
    try:
        tmp = _temporary(path, temps)
        yield Path(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        _remove(temps)
        raise RideComfortError(f"cannot write {path}: {exc.strerror or exc}") from None
    except BaseException:
        _remove(temps)
        raise


def write_files_atomic(files: dict) -> None:
    """Write several files (``{path: str | bytes}``) so that none is ever half-written.

    Every file goes to a temporary name in its target directory first; only when all are
    written are they renamed into place. On any failure the temporaries are removed.

    Parameters
    ----------
    files : dict of Path to str or bytes
        What to write where.
    """
    temps, names = [], []           # (temporary, target) pairs; every temporary name made
    try:
        for path, data in files.items():
            path = Path(path)
            tmp = _temporary(path, names)
            temps.append((tmp, path))
            payload = data.encode("utf-8") if isinstance(data, str) else data
            with open(tmp, "wb") as fh:
                fh.write(payload)
        for tmp, path in temps:
            os.replace(tmp, path)
    except OSError as exc:
        _remove(names)
        raise RideComfortError(f"cannot write output: {exc.strerror or exc}") from None
    except BaseException:
        _remove(names)
        raise


def write_atomic(path, text: str) -> None:
    """Write one text file so that it is never half-written (see :func:`write_files_atomic`).

    Parameters
    ----------
    path : str or Path
        The file to write.
    text : str
        Its content.
    """
    write_files_atomic({Path(path): text})


def figure_png(fig, dpi: float = 110) -> bytes:
    """A matplotlib figure rendered to PNG bytes (to hand to :func:`write_files_atomic`).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    dpi : float
        Resolution [dots per inch].
    """
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


#: Variable names that already say their unit, and the unit they say (``speed_kmh`` -> ``speed``).
_NAMED_UNITS = {"_kmh": "km/h"}


def csv_header(name: str, unit: str | None) -> str:
    """The package's one convention for a CSV column header: ``name [unit]``.

    ``seat_vertical_wrms [m/s^2]``, ``b_cfz [kg]``, ``cab_damping_ratio [-]`` (unit "1" is
    written "-"), ``speed [km/h]`` (a name ending in its own unit drops it); a column without a
    unit (``road_class``) keeps its bare name. The in-memory names are unchanged: only files
    carry the units in their headers.

    Parameters
    ----------
    name : str
        Column name.
    unit : str or None
        Its unit, ``"1"`` for dimensionless, None for none.
    """
    if not unit:
        return name
    unit = "-" if unit == "1" else unit
    for suffix, named in _NAMED_UNITS.items():
        if name.endswith(suffix) and unit == named:
            name = name[: -len(suffix)]
    return f"{name} [{unit}]"


def probe_writable(path, size: int = 0) -> Path:
    """Check, before any work, that :func:`atomic_path` will be able to write ``path``.

    One-line :class:`RideComfortError` if the target is a directory or a read-only file, its
    directory is missing, its name is longer than the file system allows (NAME_MAX), the
    temporary file beside it cannot be created (it is created and removed again), or the file
    system has less than ``size`` bytes free (an estimate of the output; 0 skips that check).
    Returns ``path``; nothing is left behind.

    Parameters
    ----------
    path : str or Path
        The file to be written.
    size : int
        Estimated size of the output [bytes]; 0 skips the free-space check.
    """
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise RideComfortError(f"output directory {parent} does not exist")
    try:
        name_max = os.pathconf(parent, "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    if len(os.fsencode(path.name)) > name_max:
        raise RideComfortError(f"output file name is {len(os.fsencode(path.name))} bytes long; "
                               f"the file system allows {name_max}")
    if path.is_dir():
        raise RideComfortError(f"{path} is a directory; give a file name")
    if path.exists() and (not os.access(path, os.W_OK) or not path.stat().st_mode & 0o222):
        raise RideComfortError(f"{path} is read-only; remove it or choose another name")
    temps = []
    try:
        _temporary(path, temps)
    except OSError as exc:
        raise RideComfortError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        _remove(temps)
    if size:
        st = os.statvfs(parent)
        free = st.f_bavail * st.f_frsize
        if size > free:
            raise RideComfortError(f"cannot write {path}: it needs ~{size / (1 << 20):.3g} MiB "
                                   f"and the file system has {free / (1 << 20):.3g} MiB free")
    return path

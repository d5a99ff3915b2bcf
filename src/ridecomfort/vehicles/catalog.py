"""The built-in vehicles (description files shipped in ``ridecomfort/data/vehicles``) and
:func:`load`, which takes a built-in's name or the path of a user's file."""
from __future__ import annotations

from functools import lru_cache
from importlib import resources
from pathlib import Path

from ..parameters import suggest
from .builder import Vehicle
from .description import VehicleFileError
from .reader import parse_description, read_description

__all__ = ["builtin_names", "builtin_text", "load", "DEFAULT_VEHICLE"]

#: The vehicle the verbs use when no --vehicle is given (the thesis's).
DEFAULT_VEHICLE = "tractor_semitrailer"


def _folder():
    return resources.files("ridecomfort.data").joinpath("vehicles")


def builtin_names() -> tuple[str, ...]:
    """Names of the built-in vehicles, sorted."""
    return tuple(sorted(p.name[:-5] for p in _folder().iterdir() if p.name.endswith(".toml")))


def builtin_text(name: str) -> str:
    """The description file of built-in vehicle ``name`` (TOML text to copy and edit).

    Parameters
    ----------
    name : str
        A built-in vehicle's name (:func:`builtin_names`).
    """
    if name not in builtin_names() and (name.endswith(".toml") or "/" in name or "\\" in name):
        raise VehicleFileError(f"{name!r} is a file, not a built-in vehicle: 'vehicles show' "
                               f"prints a built-in's file ({', '.join(builtin_names())}); "
                               "give the file itself to --vehicle")
    if name not in builtin_names():
        raise VehicleFileError(f"unknown vehicle {name!r}{suggest(name, builtin_names())}; "
                               f"built-in: {', '.join(builtin_names())} (or give a FILE.toml)")
    return _folder().joinpath(f"{name}.toml").read_text(encoding="utf-8")


@lru_cache(maxsize=None)
def _builtin(name: str) -> Vehicle:
    return Vehicle(parse_description(builtin_text(name), f"{name} (built-in)"))


def load(vehicle: "str | Path | Vehicle") -> Vehicle:
    """A :class:`Vehicle` from a built-in name (``"quarter_car"``) or a description file path.

    Parameters
    ----------
    vehicle : str, Path or Vehicle
        A name of :func:`builtin_names`, or the path of a ``.toml`` description file (anything
        with a ``.toml`` suffix or a path separator is read as a file).

    Returns
    -------
    Vehicle
    """
    if isinstance(vehicle, Vehicle):
        return vehicle
    text = str(vehicle)
    if isinstance(vehicle, Path) or text.endswith(".toml") or "/" in text or "\\" in text:
        return Vehicle(read_description(Path(text)))
    return _builtin(text)

"""Options and helpers shared by several verbs: vehicle parameters, speed, road, output."""
from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path

from ..errors import ParameterError, RideComfortError, RunError, positive_number
from ..outputs import write_atomic, write_files_atomic  # noqa: F401  (re-exported for the verbs)
from ..gravity import STANDARD_GRAVITY
# every input file the CLI reads goes through read_text_capped (measurement CSVs: CSV_LIMIT)
from ..inputs import CSV_LIMIT, TEXT_LIMIT, read_text_capped  # noqa: F401  (for the verbs)
from ..iso8608 import Road, kmh
from ..parameters import read_parameter_file, suggest
from ..model import LinearModel
from ..thesis.cases import THESIS_ROAD_CLASS, THESIS_SPEED_KMH
from ..timedomain import DEFAULT_FS
from ..vehicles import DEFAULT_VEHICLE, Vehicle, load as load_vehicle
from ..vehicles.tractor_semitrailer import tractor_semitrailer

__all__ = [
    "non_negative_int", "positive_int", "fraction", "add_vehicle_options", "add_gravity_option",
    "parse_networks",
    "add_road_options", "add_run_options", "parse_assignments", "chosen_vehicle",
    "vehicle_from_args", "vehicle_and_model", "dof_count", "vehicle_title",
    "speed_from_args", "road_from_args", "number_list", "to_jsonable", "strict_json", "print_json",
    "prepare_out_dir", "add_thesis_condition_options", "thesis_condition", "display_unit",
]

#: How the console shows a metric of an SI unit: (factor, unit). Deflections read in mm, as
#: suspension travel is quoted; files and --json keep SI.
_DISPLAY = {"m": (1000.0, "mm")}


def display_unit(unit: str) -> tuple[float, str]:
    """(factor, unit) to print a value of SI ``unit`` with on the console (m -> mm).

    Parameters
    ----------
    unit : str
        The SI unit, e.g. ``"m"`` or ``"m/s^2"``.
    """
    return _DISPLAY.get(unit, (1.0, unit))


# --------------------------------------------------------------- argparse value types
# A bad value is argparse's one-line usage error (status 2) naming the option:
#   ridecomfort simulate: error: argument --seed: must be an integer >= 0, got '-1'

def _integer_at_least(text: str, minimum: int) -> int:
    try:
        value = int(float(text)) if "e" in text.lower() and float(text).is_integer() else int(text)
    except (ValueError, OverflowError):
        value = minimum - 1
    if value < minimum:
        raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {text!r}")
    return value


def non_negative_int(text: str) -> int:
    """An integer >= 0 (seeds: numpy's generators refuse negative ones).

    Parameters
    ----------
    text : str
        The option's value as typed.
    """
    return _integer_at_least(text, 0)


def positive_int(text: str) -> int:
    """An integer >= 1 (counts: workers, evaluations; 1e8 is accepted for 100000000).

    Parameters
    ----------
    text : str
        The option's value as typed.
    """
    return _integer_at_least(text, 1)


def fraction(text: str) -> float:
    """A number in [0, 1) (tolerances given as fractions; NaN would switch a check off).

    Parameters
    ----------
    text : str
        The option's value as typed.
    """
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0 <= value < 1:
        raise argparse.ArgumentTypeError(f"must be a number in [0, 1), got {text!r}")
    return value


def add_vehicle_options(p, gravity: bool = True, vehicle: bool = False) -> None:
    """The vehicle group: --vehicle, --set, --network, --params, --axle-positions (and
    --gravity).

    :func:`vehicle_from_args` builds the model from them.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The verb's parser (or an argument group).
    gravity : bool
        Also add --gravity.
    vehicle : bool
        Also add --vehicle (and leave --axle-positions unset by default, so that giving it for
        another vehicle than the built-in truck can be refused).
    """
    g = p.add_argument_group("vehicle")
    if vehicle:
        g.add_argument("--vehicle", default=DEFAULT_VEHICLE, metavar="NAME|FILE.toml",
                       help=f"a built-in vehicle ('ridecomfort vehicles' lists them; default "
                            f"{DEFAULT_VEHICLE}, the thesis's) or a vehicle description file "
                            "('ridecomfort vehicles show NAME' prints one to copy and edit)")
    g.add_argument("--set", metavar="NAME=VALUE", action="append", default=[],
                   help="override a parameter of the vehicle by name, in SI units "
                        "(e.g. --set b_cfz=300 for 300 kg); repeatable. "
                        "'ridecomfort parameters [--vehicle NAME]' lists them")
    g.add_argument("--network", metavar='"ELEMENT=EXPR"', action="append", default=[],
                   help="make an element or tyre a network of springs, dampers and inerters "
                        "(values [N/m, N s/m, kg] or the vehicle's parameter names), e.g. "
                        "--network \"seat vertical=parallel(spring(k_sz), series(damper(c_sz), "
                        "inerter(b_sz)))\" (Smith's series inerter S4); the forms are "
                        "spring(x), damper(x), inerter(x), parallel(...), series(...); "
                        "repeatable, one per element")
    g.add_argument("--params", metavar="FILE.toml",
                   help="TOML file of parameter overrides (NAME = value, or the layout of "
                        "'ridecomfort parameters --toml'); --set wins over it")
    g.add_argument("--axle-positions", choices=("thesis", "geometric"),
                   default=None if vehicle else "thesis",
                   help=f"road input positions of the built-in {DEFAULT_VEHICLE} only: the "
                        "thesis code's wl = 0, 3.8, 9.59, 10.9, 12.21 m (default; the published "
                        "tables rest on it) or those implied by the geometry (0, 3.8, 9.16, "
                        "10.47, 11.78 m). Other vehicles' tyres sit where their file puts them")
    if gravity:
        add_gravity_option(g)


def add_gravity_option(p) -> None:
    """--gravity: gravity's geometric stiffness in the linear model (default off).

    Parameters
    ----------
    p : argparse.ArgumentParser
        The verb's parser (or an argument group).
    """
    p.add_argument("--gravity", action="store_const", const=STANDARD_GRAVITY, default=0.0,
                   help="add gravity's geometric stiffness at the static equilibrium (g = "
                        f"{STANDARD_GRAVITY} m/s^2): preloaded struts tilt with the bodies. The "
                        "thesis's linear model has none, so it is off by default")




def add_thesis_condition_options(p) -> None:
    """--speed-kmh and --road-class of the thesis's verbs (``study``, ``reproduce``), by default
    the thesis's operating point.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The verb's parser.
    """
    g = p.add_argument_group("operating condition")
    g.add_argument("--speed-kmh", type=float, default=THESIS_SPEED_KMH, metavar="KMH",
                   help=f"vehicle speed [km/h] (default {THESIS_SPEED_KMH:g}, the thesis's; the "
                        "published tables are compared as printed, so at another speed or road "
                        "their differences show the operating point's effect)")
    g.add_argument("--road-class", default=THESIS_ROAD_CLASS, metavar="A-H",
                   help=f"ISO 8608 road class, geometric-mean Gd(n0) (default "
                        f"{THESIS_ROAD_CLASS}, the thesis's: 16e-6 m^3)")


def thesis_condition(args) -> tuple[float, Road, str]:
    """(speed [m/s], road, note) of :func:`add_thesis_condition_options`; the note is "" at the
    thesis's operating point, else one line saying that the published values are not for it.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    speed = speed_from_args(args)
    road = Road.iso(args.road_class)
    if args.speed_kmh == THESIS_SPEED_KMH and road.name == Road.iso(THESIS_ROAD_CLASS).name:
        return speed, road, ""
    return speed, road, (f"note: the published values are for {THESIS_SPEED_KMH:g} km/h on "
                         f"{Road.iso(THESIS_ROAD_CLASS).name}; at {args.speed_kmh:g} km/h on "
                         f"{road.name} their differences show the operating point, not the "
                         "reproduction")


def add_road_options(p, speed_default: float | None = 90.0) -> None:
    """--speed-kmh and the road options (--road-class / --road-gd0, --road-w, --road-breaks).

    Parameters
    ----------
    p : argparse.ArgumentParser
        The verb's parser (or an argument group).
    speed_default : float or None
        Default of --speed-kmh [km/h]; None: no --speed-kmh.
    """
    g = p.add_argument_group("operating condition")
    g.add_argument("--speed-kmh", type=float, default=speed_default, metavar="KMH",
                   help=f"vehicle speed [km/h] (default {speed_default:g})" if speed_default
                   else "vehicle speed [km/h]")
    r = g.add_mutually_exclusive_group()
    r.add_argument("--road-class", default=None, metavar="A-H",
                   help="ISO 8608 road class, geometric-mean Gd(n0) (default A = 16e-6 m^3)")
    r.add_argument("--road-gd0", type=float, default=None, metavar="M3",
                   help="degree of roughness Gd(n0) at n0 = 0.1 cycles/m [m^3]")
    g.add_argument("--road-w", default="2", metavar="W[,W...]",
                   help="waviness exponent w of the road PSD [-] (default 2), or one per band "
                        "from low to high spatial frequency with --road-breaks, e.g. 2,1.5 "
                        "(the ISO draft's two-band form)")
    g.add_argument("--road-breaks", default="", metavar="N[,N...]",
                   help="spatial frequencies [cycles/m] where the waviness changes, increasing, "
                        "one fewer than the --road-w values (e.g. 0.1); the PSD is continuous "
                        "there and passes through Gd(n0) at n0 = 0.1 cycles/m (default: none)")


def add_run_options(p, length_m: float, length_help: str, title: str = "road profile and run"):
    """--length-m, --seed and --fs of a time-domain run (simulate, verify); returns the group.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The verb's parser (or an argument group).
    length_m : float
        Default road length [m].
    length_help : str
        Help text of --length-m.
    title : str
        Title of the argument group.
    """
    g = p.add_argument_group(title)
    g.add_argument("--length-m", type=float, default=length_m, metavar="M",
                   help=f"length of the synthesized road [m] (default {length_m:g}; {length_help})")
    g.add_argument("--seed", type=non_negative_int, default=1,
                   help="seed of the road's random phases (default 1: runs are reproducible)")
    g.add_argument("--fs", type=float, default=DEFAULT_FS, metavar="HZ",
                   help=f"sample rate [Hz] (default {DEFAULT_FS:g}; >= 200 for the 80 Hz band)")
    return g


def parse_networks(items) -> dict:
    """``{ELEMENT: network text}`` of the --network items (``ELEMENT=EXPR``, split at the first
    ``=``); one line naming a malformed or repeated one. The texts are parsed by
    :meth:`Vehicle.with_networks`.

    Parameters
    ----------
    items : list of str
        The --network values as typed.
    """
    out = {}
    for item in items or ():
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name or not text.strip():
            raise ParameterError(f"--network needs ELEMENT=EXPR, e.g. \"suspension=parallel("
                                 f"spring(20000), damper(1500))\", got {item!r}")
        if name in out:
            raise ParameterError(f"--network {name!r} is given twice; give each element once")
        out[name] = text.strip()
    return out


def parse_assignments(items) -> dict:
    """``{NAME: value}`` of the --set items (``NAME=VALUE``); one line naming a malformed one.

    Parameters
    ----------
    items : list of str
        The --set values as typed.
    """
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ParameterError(f"--set needs NAME=VALUE, got {item!r}")
        try:
            out[name] = float(value)
        except ValueError:
            raise ParameterError(f"--set {name}: {value!r} is not a number") from None
        if not math.isfinite(out[name]):
            raise ParameterError(f"--set {name}: value must be finite, got {value!r}")
    return out


def chosen_vehicle(args) -> Vehicle:
    """The :class:`~ridecomfort.vehicles.Vehicle` of --vehicle (a built-in name or a description
    file; the thesis's truck without the option). A bad file is a one-line VehicleFileError.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    vehicle = load_vehicle(getattr(args, "vehicle", None) or DEFAULT_VEHICLE)
    networks = parse_networks(getattr(args, "network", None))
    return vehicle.with_networks(networks) if networks else vehicle


def vehicle_from_args(args, **extra) -> LinearModel:
    """The linear model of --vehicle with --params, then --set, then ``extra`` [SI] applied
    (validated against the vehicle's own parameters), and --gravity's geometric stiffness.

    The built-in tractor-semitrailer is built by
    :func:`~ridecomfort.vehicles.tractor_semitrailer.tractor_semitrailer` (its
    --axle-positions choice and its twin-exact gravity stiffness); any other vehicle by
    :meth:`Vehicle.model`, and --axle-positions is refused for it.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    **extra : keyword arguments
        Further parameter values by name [SI units of each parameter].
    """
    return vehicle_and_model(args, **extra)[1]


def vehicle_and_model(args, **extra) -> tuple[Vehicle, LinearModel]:
    """(:func:`chosen_vehicle`, :func:`vehicle_from_args`) in one reading of the file.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    **extra : keyword arguments
        Further parameter values by name [SI units of each parameter].
    """
    vehicle = chosen_vehicle(args)
    values = {}
    if getattr(args, "params", None):
        values.update(read_parameter_file(args.params))
    values.update(parse_assignments(getattr(args, "set", [])))
    values.update(extra)
    if not _is_builtin_truck(args):       # name the listing of this vehicle's parameters
        known = vehicle.description.parameters
        for name in values:
            if name not in known:
                raise ParameterError(f"unknown parameter {name!r}{suggest(name, known)} of "
                                     f"{vehicle.name}; 'ridecomfort parameters --vehicle "
                                     f"{args.vehicle}' lists them")
    params = vehicle.parameters(**values)
    gravity = getattr(args, "gravity", 0.0) or 0.0
    axles = getattr(args, "axle_positions", None)
    if _is_builtin_truck(args):
        return vehicle, tractor_semitrailer(params, axle_positions=axles or "thesis",
                                            gravity=gravity,
                                            networks=parse_networks(getattr(args, "network",
                                                                            None)))
    if axles is not None:
        raise RideComfortError(f"--axle-positions is for the built-in {DEFAULT_VEHICLE} only; "
                               f"the tyres of {vehicle.name} are where its file puts them "
                               "([tyres.NAME] position): drop the option or edit the file")
    return vehicle, vehicle.model(params, gravity=gravity)


def _is_builtin_truck(args) -> bool:
    return (getattr(args, "vehicle", None) or DEFAULT_VEHICLE) == DEFAULT_VEHICLE


def dof_count(vehicle: Vehicle) -> str:
    """``"1 DOF"``, ``"14 DOFs"``: the vehicle's number of generalised coordinates.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    """
    n = len(vehicle.dofs)
    return f"{n} DOF" if n == 1 else f"{n} DOFs"


def vehicle_title(vehicle: Vehicle, gravity: float = 0.0) -> str:
    """How the verbs name the vehicle in their first line: its file's name and DOF count, its
    network elements, and gravity's stiffness when included (e.g. ``quarter_car (2 DOFs)``).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    gravity : float
        Acceleration of gravity whose geometric stiffness the model includes [m/s^2]; 0: none.
    """
    title = f"{vehicle.name} ({dof_count(vehicle)})"
    d = vehicle.description
    nets = [f"{name} = {e.network}" for table in (d.elements, d.tyres)
            for name, e in table.items() if getattr(e, "network", None) is not None]
    if nets:
        title += " with network " + "; ".join(nets)
    if gravity:
        title += f" with gravity stiffness (g = {gravity:g} m/s^2)"
    return title


def speed_from_args(args) -> float:
    """--speed-kmh in m/s (validated).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    return kmh(positive_number("--speed-kmh", args.speed_kmh))


def road_from_args(args) -> Road:
    """The road of --road-class / --road-gd0 with --road-w and --road-breaks (validated).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    w = number_list("--road-w", args.road_w)
    breaks = number_list("--road-breaks", getattr(args, "road_breaks", ""))
    if args.road_gd0 is not None:
        return Road(args.road_gd0, w, f"Gd(n0) = {args.road_gd0:g} m^3", breaks)
    return Road.iso("A" if args.road_class is None else args.road_class, w, breaks)


def number_list(option: str, text) -> tuple:
    """Comma-separated numbers of a command-line option ("2,1.5") as floats; () if empty.

    Parameters
    ----------
    option : str
        The option's name, for messages.
    text : str
        Its value as typed.
    """
    if isinstance(text, (int, float)):
        return (float(text),)
    items = [item.strip() for item in str(text).split(",")] if str(text).strip() else []
    out = []
    for item in items:
        try:
            out.append(float(item))
        except ValueError:
            raise RideComfortError(f"{option}: {item!r} is not a number (give comma-separated "
                                   f"numbers, e.g. {option} 2,1.5)") from None
    return tuple(out)


def to_jsonable(obj):
    """Numbers and arrays to plain JSON types.

    Parameters
    ----------
    obj : object
        Numbers, arrays, dicts and lists.
    """
    import numpy as np
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return obj


def strict_json(obj, where: str = ""):
    """``obj`` (plain JSON types) with NaN as null (an undefined value, e.g. the spread of one
    record); an infinite number is a :class:`RunError` naming its key: JSON has no Infinity,
    and an infinite result is a failure, not a value.

    Parameters
    ----------
    obj : object
        Plain JSON types.
    where : str
        Key path of ``obj``, for messages.
    """
    if isinstance(obj, dict):
        return {k: strict_json(v, f"{where}.{k}" if where else str(k)) for k, v in obj.items()}
    if isinstance(obj, list):
        return [strict_json(v, f"{where}[{i}]") for i, v in enumerate(obj)]
    if isinstance(obj, float) and not math.isfinite(obj):
        if math.isnan(obj):
            return None
        raise RunError(f"{where or 'the result'} is infinite; nothing printed")
    return obj


def print_json(obj) -> None:
    """Print ``obj`` as strict JSON (no NaN or Infinity: see :func:`strict_json`).

    Parameters
    ----------
    obj : object
        Plain JSON types.
    """
    print(json.dumps(strict_json(to_jsonable(obj)), indent=2, allow_nan=False))


def prepare_out_dir(path) -> Path:
    """Create the output directory (parents too); a clear error if it cannot be.

    Parameters
    ----------
    path : str or Path
        The directory.
    """
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RideComfortError(f"cannot create output directory {out}: {exc.strerror}") from None
    if not os.access(out, os.W_OK):
        raise RideComfortError(f"output directory {out} is not writable")
    return out

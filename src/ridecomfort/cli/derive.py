"""``ridecomfort derive``: the symbolic M, C, K, Kf (Cf, Mf) of any vehicle description by
Lagrange's equation (eq. 11), from its exact kinematics linearised about the design position."""
from __future__ import annotations

from pathlib import Path

from ..outputs import probe_writable
from ..vehicles import DEFAULT_VEHICLE, builtin_names, load
from .common import parse_networks, write_atomic

__all__ = ["register", "run"]


def register(sub) -> None:
    """Add this verb's subparser and its options to ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The verbs' subparsers of :func:`ridecomfort.cli.build_parser`.
    """
    p = sub.add_parser(
        "derive", help="symbolic equations of motion (M, C, K, Kf) by Lagrange's equation",
        description="Derive the mass, damping, stiffness and road-forcing matrices of a vehicle "
                    "symbolically (sympy): Lagrange's equation (thesis eq. 11) with the kinetic, "
                    "potential and dissipation functions of the description's exact kinematics "
                    "(finite rotations, pins), linearised about the design position, "
                    "independently of the numeric assembly. Prints every non-zero entry in the "
                    "file's parameter symbols (SI units), or writes them as a LaTeX document. "
                    "An element that is a network of springs, dampers and inerters (a 'network' "
                    "key in the file, or --network) adds its internal nodes as coordinates, and "
                    "its dynamic stiffness Z(s) is printed as a rational function of s.",
        epilog="examples: ridecomfort derive --vehicle quarter_car --latex matrices.tex; "
               "ridecomfort derive --vehicle quarter_car --network "
               "\"suspension=parallel(spring(k_s), series(damper(c_s), inerter(b_s)))\"")
    p.add_argument("--vehicle", metavar="NAME|FILE.toml", default=DEFAULT_VEHICLE,
                   help=f"a built-in vehicle ({', '.join(builtin_names())}) or a vehicle "
                        f"description file (default {DEFAULT_VEHICLE}, the thesis's 14-DOF "
                        "truck)")
    p.add_argument("--network", metavar="ELEMENT=EXPR", action="append", default=[],
                   help="replace an element or tyre by a network of springs, dampers and "
                        "inerters, e.g. --network \"suspension=parallel(spring(k_s), "
                        "series(damper(c_s), inerter(b_s)))\" (values in SI units or the "
                        "vehicle's parameters; repeatable): its internal nodes become "
                        "coordinates and its dynamic stiffness Z(s) is printed")
    p.add_argument("--latex", metavar="FILE.tex",
                   help="write a standalone LaTeX document with q, u, M, C, K and Kf (Cf, Mf "
                        "where the vehicle has them) instead of printing the entries")
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the verb; returns its exit status (0 on success).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from .. import symbolic

    vehicle = load(args.vehicle)          # a bad name or file: one line, nothing written
    if args.network:
        vehicle = vehicle.with_networks(parse_networks(args.network))
    target = probe_writable(Path(args.latex)) if args.latex else None
    if target is None:
        print(symbolic.text_report(vehicle), end="")
        return 0
    text = symbolic.latex_document(vehicle)
    write_atomic(target, text)            # one line (RideComfortError) if it fails
    sm = symbolic.derive(vehicle)
    print(f"wrote {target} (the matrices of {sm.name}, {len(sm.coordinates)} DOF, in LaTeX)")
    return 0

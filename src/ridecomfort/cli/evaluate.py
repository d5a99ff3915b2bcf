"""``ridecomfort evaluate``: the comfort metrics of one vehicle at one speed on one road."""
from __future__ import annotations

from ..frequency import evaluate
from .common import (add_road_options, add_vehicle_options, display_unit, print_json,
                     road_from_args, speed_from_args, vehicle_and_model, vehicle_title)

__all__ = ["register", "run"]


def register(sub) -> None:
    """Add this verb's subparser and its options to ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The verbs' subparsers of :func:`ridecomfort.cli.build_parser`.
    """
    p = sub.add_parser(
        "evaluate", help="comfort metrics of one configuration (frequency domain)",
        description="The metrics a vehicle's file declares, then its vector sums, on an "
                    "ISO 8608 road, by the thesis's frequency-domain method (eq. 57-63); for "
                    "the default 14-DOF tractor-semitrailer the weighted RMS seat "
                    "accelerations (ISO 2631-1 Wd fore-aft, Wk vertical, 0.5-80 Hz) and RMS "
                    "suspension deflections (0.01V-10V Hz). Every RMS value is integrated to an estimated relative "
                    "error <= 1e-4. Limits, refused up front with the reason: speeds 0.18-500 "
                    "km/h (below 0.18 km/h the road band 0.01V-10V Hz ends under the 0.5 Hz "
                    "comfort band and the axle-delay ripple needs millions of frequency nodes), "
                    "grids of at most 5e5 nodes, masses 1 g - 1e4 t; a stiffness, damping or "
                    "inertance so large that double precision cannot solve the dynamic "
                    "stiffness to 1e-5 (e.g. k_sz > ~1e13 N/m, already rigid in the band) is "
                    "refused naming the value up to which it is accurate.",
        epilog="example: ridecomfort evaluate --set b_cfz=300 --set b_crz=300 --speed-kmh 90 "
               "--road-class A --json")
    add_vehicle_options(p, vehicle=True)
    add_road_options(p)
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (SI units: m/s^2, m, N) instead of a table")
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the verb; returns its exit status (0 on success).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    vehicle, model = vehicle_and_model(args)
    speed = speed_from_args(args)
    road = road_from_args(args)
    ev = evaluate(model, speed, road)        # the vehicle's metrics, then its vector sums
    if args.json:
        out = dict(ev.metrics)
        out["speed_m_per_s"] = speed
        out["road_gd0_m3"] = road.gd0
        out["road_w"] = road.w
        out["road_breaks_cycles_per_m"] = list(road.breaks)
        out["max_quadrature_error"] = max(ev.quadrature_error.values())
        print_json(out)
        return 0
    print(f"{vehicle_title(vehicle, args.gravity)} at {args.speed_kmh:g} km/h on {road.name} "
          f"(Gd(n0) = {road.gd0:.3g} m^3, w = {road.waviness_text})")
    width = max(len(n) for n in ev.metrics)
    shown = {n: display_unit(u) for n, u in ev.units.items()}
    u_width = max(6, *(len(u) for _, u in shown.values()))
    for name, value in ev.metrics.items():
        scale, unit = shown[name]
        print(f"  {name:<{width}}  {value * scale:10.5g} {unit:<{u_width}} "
              f"{ev.descriptions[name]}")
    print(f"  (quadrature error <= {max(ev.quadrature_error.values()):.1e} relative, "
          f"{ev.grid.size} frequencies)")
    return 0

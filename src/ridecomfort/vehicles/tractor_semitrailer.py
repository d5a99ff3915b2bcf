"""The 14-DOF pitch-plane tractor-semitrailer with seat-human, cab and five inerter sites.

Thesis section 3.2 (Fig. 3.4), energy functions eq. 12-30, coordinates eq. 31 / Table 3.4,
outputs Table 3.5. The vehicle is the built-in description file
``ridecomfort/data/vehicles/tractor_semitrailer.toml`` (bodies, points, the fifth-wheel pin,
elements, tyres, outputs, metrics); this module adds what is particular to the thesis's use of
it: the axle-position choice (the code's ``wl`` or the geometry's) and gravity's stiffness
(the generic one, :func:`ridecomfort.gravity.with_gravity`, for a model with either choice).
The kinematics are the thesis code's (Appendix 2, ``main.m``): a point at (l, h) from a body's
centre moves by (x + h theta, z - l theta); the trailer pivots on
the fifth wheel, so its centre moves by (x_tr + h_tr5 theta_tr + h_5st theta_st,
z_tr - l_tr5 theta_tr - l_5st theta_st) (eq. 17).
"""
from __future__ import annotations

from dataclasses import replace
from functools import partial
from typing import Mapping

from ..model import LinearModel, with_inputs
from ..parameters import ParameterSet
from .catalog import load

__all__ = ["DOFS", "THESIS_AXLE_POSITIONS", "SPECS", "default_parameters", "with_added",
           "geometric_axle_positions", "tractor_semitrailer", "gravity_load", "with_gravity",
           "vehicle"]


def vehicle():
    """The built-in description of the thesis vehicle (:class:`~ridecomfort.vehicles.Vehicle`)."""
    return load("tractor_semitrailer")


DOFS = vehicle().dofs

#: Axle positions behind the tractor front axle used by the thesis code (``wl`` in main.m) [m].
THESIS_AXLE_POSITIONS = (0.0, 3.8, 9.59, 10.9, 12.21)

SPECS = vehicle().specs


def with_added(params: ParameterSet, specs) -> ParameterSet:
    """``params`` with the parameters ``specs`` (name to :class:`ParameterSpec`) added at their
    defaults, for a network to name (e.g. Smith's S5-S8 centring springs at the seat).

    Parameters
    ----------
    params : ParameterSet
        The truck's parameters (:func:`default_parameters`).
    specs : Mapping of str to ParameterSpec
        The added parameters; a name the truck has is refused.
    """
    truck = vehicle().with_parameters(specs)         # refuses a name the truck has
    return ParameterSet({**params.specs, **{n: truck.specs[n] for n in specs}},
                        params.changed())


def default_parameters(**overrides) -> ParameterSet:
    """The thesis parameter set (Tables 3.1-3.3, k_trr from main.m), with validated overrides.

    Parameters
    ----------
    **overrides : float or array_like
        Parameter name to its value [the parameter's SI unit, see ``ridecomfort parameters``];
        arrays make a batch.
    """
    return ParameterSet(SPECS, overrides)


def geometric_axle_positions(p) -> tuple:
    """Axle positions behind the front axle implied by the model's own geometry [m].

    Tractor rear: l_trfa - l_trra; trailer axle i: l_trfa - (l_tr5 + l_st_i). With the thesis
    parameters this gives 0, 3.80, 9.16, 10.47, 11.78 m, whereas the thesis code's ``wl`` has
    9.59, 10.90, 12.21 for the trailer (it shifted l_trfa by -0.43 m but not ``wl``).

    Parameters
    ----------
    p : ParameterSet
        The truck's parameters (:func:`default_parameters`).
    """
    return (0.0, p["l_trfa"] - p["l_trra"],
            *(p["l_trfa"] - (p["l_tr5"] + p[f"l_st{i}"]) for i in (1, 2, 3)))


def tractor_semitrailer(params: ParameterSet | None = None, *, axle_positions="thesis",
                        gravity: float = 0.0, networks: Mapping | None = None,
                        **overrides) -> LinearModel:
    """Build the thesis vehicle.

    Parameters
    ----------
    params : ParameterSet, optional
        Parameter values; defaults to :func:`default_parameters`. Parameters the truck does not
        have (a set made with more specs, :func:`with_added`) are added to it, for networks to
        name.
    axle_positions : "thesis", "geometric" or sequence of 5 floats
        Road input positions behind the tractor front axle [m]. ``"thesis"`` uses the code's
        ``wl`` = (0, 3.8, 9.59, 10.9, 12.21), on which the published tables rest; ``"geometric"``
        derives them from the geometry (see :func:`geometric_axle_positions`).
    gravity : float
        Acceleration of gravity [m/s^2] whose geometric stiffness is added to K (0, the default,
        is the thesis's model; :data:`ridecomfort.gravity.STANDARD_GRAVITY` = 9.80665 the
        vehicle at rest under its weight, see :mod:`ridecomfort.gravity`).
    networks : Mapping of str to str, optional
        Elements or tyres made networks of springs, dampers and inerters (element name to its
        text, values [N/m, N s/m, kg] or parameter names; :meth:`Vehicle.with_networks`), e.g.
        ``{"seat vertical": "parallel(spring(k_sz), series(damper(c_sz), inerter(b_sz)))"}``.
    **overrides
        Parameter values by thesis symbol, e.g. ``b_cfz=300.0`` [SI units of each parameter].

    Returns
    -------
    LinearModel
    """
    p = params if params is not None else default_parameters()
    if overrides:
        p = p.with_values(**overrides)
    if isinstance(axle_positions, str):
        if axle_positions == "thesis":
            positions = THESIS_AXLE_POSITIONS
        elif axle_positions == "geometric":
            positions = geometric_axle_positions(p)
        else:
            raise ValueError(f"axle_positions must be 'thesis', 'geometric' or 5 numbers, "
                             f"got {axle_positions!r}")
    else:
        positions = tuple(float(x) for x in axle_positions)
        if len(positions) != 5:
            raise ValueError("axle_positions needs 5 values [m behind the front axle]")
    networks = dict(networks or {})
    truck = vehicle()
    added = {n: sp for n, sp in p.specs.items() if n not in SPECS}   # e.g. a layout's springs
    if added:
        truck = truck.with_parameters(added)
    model = (truck.with_networks(networks) if networks else truck).model(p)
    if not (isinstance(axle_positions, str) and axle_positions == "thesis"):
        model = with_inputs(model, positions)
    model = replace(model, name="tractor-semitrailer 14-DOF",
                    builder=partial(tractor_semitrailer, axle_positions=axle_positions,
                                    gravity=gravity, networks=networks or None))
    return with_gravity(model, gravity) if gravity else model


def gravity_load(p, g: float):
    """Generalised static loads of the weights on the coordinates (eq. 31) [N, N m], shape
    batch + (14,). First-order kinematics of the centres (eq. 12-18); inerters carry no weight.

    Parameters
    ----------
    p : ParameterSet
        The truck's parameters (:func:`default_parameters`).
    g : float
        Acceleration of gravity [m/s^2].
    """
    return vehicle().gravity_load(p, g)


def with_gravity(model: LinearModel, gravity: float) -> LinearModel:
    """``model`` with gravity's geometric stiffness at its static equilibrium (K + K_g).

    The generic :func:`ridecomfort.gravity.with_gravity` with this vehicle's description: the
    struts' static forces from the model's own equilibrium under ``gravity`` [m/s^2], the
    Hessians of their exact coordinates and of the bodies' heights from the description's
    exact kinematics (those of the multibody twin: finite rotations, the trailer on the fifth
    wheel), so that this model is the twin's linearisation about its rest position.

    Parameters
    ----------
    model : LinearModel
        The truck (from :func:`tractor_semitrailer`).
    gravity : float
        Acceleration of gravity [m/s^2].
    """
    from ..gravity import with_gravity as generic
    return generic(model, gravity, vehicle())

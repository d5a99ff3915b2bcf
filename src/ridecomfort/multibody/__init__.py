"""Nonlinear multibody twin of any vehicle description in Exudyn (thesis 3.2.6, generalised).

The thesis verified its linear model against a nonlinear Simscape model; this package builds the
same vehicle -- any :class:`~ridecomfort.vehicles.Vehicle`, from its description file -- as planar
rigid bodies in Exudyn, with finite rotations, gravity and physical inerters, its static
equilibrium, simulation and linearisation; :mod:`ridecomfort.verification` compares it with the
linear model on the same road.

The package, one job per module:

* :mod:`.twin` -- the twin: bodies, joints, exact elements, inerters, tyres, gravity (:func:`build`,
  :func:`static_deflections`; the construction is described there);
* :mod:`.solve` -- Exudyn's solver settings, the static equilibrium (:func:`static_equilibrium`);
* :mod:`.readout` -- the vehicle's outputs read exactly from the twin's coordinates
  (:func:`element_force`, :func:`network_force`, :func:`sampled_derivative`,
  :func:`output_angle`);
* :mod:`.simulation` -- the time run on a prescribed road (:func:`simulate`);
* :mod:`.linearisation` -- linearisation and tangent stiffness (:func:`linearize`,
  :func:`tangent_stiffness`).

Exudyn is optional (``pip install '.[multibody]'`` from a checkout); it is imported inside the
functions.
"""
from .linearisation import Linearization, linearize, tangent_stiffness
from .readout import element_force, network_force, output_angle, sampled_derivative
from .simulation import PROGRESS_EVERY, TwinSimulation, first_order_hold, simulate
from .solve import _quiet, _settings, static_equilibrium  # noqa: F401  (_quiet, _settings: tests)
from .twin import PRELOADS, STANDARD_GRAVITY, Twin, build, static_deflections

__all__ = ["STANDARD_GRAVITY", "PRELOADS", "Twin", "TwinSimulation", "Linearization", "build",
           "static_deflections", "static_equilibrium", "simulate", "linearize",
           "tangent_stiffness", "first_order_hold", "sampled_derivative", "element_force",
           "network_force",
           "output_angle", "PROGRESS_EVERY"]

"""Road-to-output FRFs with axle delays and the response PSDs plotted from them.

For a road profile that every axle meets in turn, input n sees the profile delayed by
tau_n = l_n / V (thesis eq. 58), so the FRF of an output to the road is the delayed sum of its
FRFs to each input (eq. 57): H(j w) = sum_n H_n(j w) exp(-j w tau_n), the phasors of
:func:`road_phasors`, formed on the forcing side by the solvers of
:mod:`ridecomfort.frf_engines` (:func:`frf`). :func:`response_spectra` gives the response PSDs
S_r = |W H|^2 Gd(f) of every metric (eq. 60, 62, 63; thesis Figs. 4.3, 4.6, ...) on any
frequency axis; their band integrals are :mod:`ridecomfort.integration`'s.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import iso8608, metrics as metric_defs
from .errors import RideComfortError
from .frf_engines import _flatten, _forms, _response, _validate
from .iso8608 import Road
from .metrics import COMFORT_BAND
from .model import LinearModel, Matrices

__all__ = ["ENGINES", "road_phasors", "frf", "Spectra", "response_spectra"]

#: Engines of :func:`frf` and :func:`response_spectra`.
ENGINES = ("modal", "direct")


def road_phasors(model: LinearModel, f, speed: float) -> np.ndarray:
    """exp(-j 2 pi f tau_n) for every frequency f [Hz] and road input n; shape (nf, m).

    Parameters
    ----------
    model : LinearModel
        The vehicle; array-valued parameters make a batch.
    f : array_like
        Frequencies [Hz].
    speed : float
        Vehicle speed [m/s].
    """
    tau = model.delays(iso8608.check_speed(speed))
    return np.exp(-2j * np.pi * np.asarray(f, dtype=float)[:, None] * tau[None, :])


def _check_engine(engine: str, engines: tuple = ENGINES) -> str:
    if engine not in engines:
        raise RideComfortError(f"unknown engine {engine!r}; use one of {', '.join(engines)}")
    return engine


def frf(model: LinearModel, f, speed: float, mats: Matrices | None = None, *,
        engine: str = "direct") -> np.ndarray:
    """Displacement FRFs of every model output to the road profile [m/m].

    Parameters
    ----------
    model : LinearModel
        The vehicle (possibly a batch of configurations).
    f : array_like
        Frequencies [Hz], > 0.
    speed : float
        Vehicle speed [m/s] (sets the axle delays).
    mats : Matrices, optional
        Pre-assembled matrices of ``model``.
    engine : "direct" or "modal"
        ``"direct"`` (default) solves at every frequency: each value is accurate to round-off
        relative to itself. ``"modal"`` is accurate to round-off relative to the largest response,
        so values far below it (a seat's motion at 200 Hz, 1e-9 of its peak) carry relative
        errors up to ~1e-7 -- immaterial for band RMS values, visible on a log plot's floor.

    Returns
    -------
    ndarray, complex, shape ``batch + (nf, n_outputs)``
        Output per unit road height at the first axle, axle delays included (eq. 57) [m/m, or
        N/m for a force output: its strut's Z(jw) = k + j w c - w^2 b of each configuration
        times its coordinate's FRF].

    Raises
    ------
    UnstableModelError
        If the model is not a passive mechanical system (e.g. a negative stiffness, or a mass
        matrix that is singular): its "FRF" would be a number without meaning.
    """
    _check_engine(engine)
    speed = iso8608.check_speed(speed)
    f = np.asarray(f, dtype=float)
    if not np.all(np.isfinite(f) & (f > 0)):
        raise RideComfortError("frequencies [Hz] must be finite and > 0")
    mats = mats if mats is not None else model.matrices()
    batch = mats.M.shape[:-2]
    flat = _flatten(mats)
    _validate(model, flat)
    Cq, Cu = model.output_matrices()
    E = road_phasors(model, f, speed).T                            # (m, nf)
    out = np.empty((flat.M.shape[0], Cq.shape[0], f.size), dtype=complex)
    for form in _forms(model, flat, Cq, engine):
        out[form.idx] = _response(form, np.arange(form.idx.size), 2 * np.pi * f, E, Cq, Cu)
    for name, law in metric_defs.force_elements(model).items():
        out[:, model.output_names.index(name)] *= law.impedance(2 * np.pi * f)
    return np.swapaxes(out, -1, -2).reshape(batch + (f.size, Cq.shape[0]))

@dataclass(frozen=True)
class Spectra:
    """Response PSDs of a model's metrics on a frequency axis.

    ``psd[name]`` is the one-sided PSD [unit^2/Hz] of metric ``name``'s quantity (weighted
    acceleration for acceleration metrics, deflection for deflection metrics) at ``f`` [Hz].

    Attributes
    ----------
    f : ndarray
        Frequencies [Hz].
    psd : dict of str to ndarray
        Metric name to its one-sided PSD [unit^2/Hz].
    units : dict of str to str
        Metric name to the unit of its quantity.
    """

    f: np.ndarray
    psd: dict
    units: dict


def response_spectra(model: LinearModel, speed: float, road: Road, f=None, *,
                     engine: str = "direct") -> Spectra:
    """Weighted-acceleration and deflection PSDs for plotting (thesis Figs. 4.3, 4.6, ...).

    ``f`` defaults to 2000 log-spaced points over 0.01 V - 10 V Hz; ``engine`` as in :func:`frf`.

    Parameters
    ----------
    model : LinearModel
        The vehicle; array-valued parameters make a batch.
    speed : float
        Vehicle speed [m/s].
    road : Road
        ISO 8608 road (displacement PSD).
    f : array_like, optional
        Frequencies [Hz] (default: 2000 log-spaced over 0.01 V - 10 V Hz).
    engine : {"direct", "modal"}
        As in :func:`frf`.
    """
    speed = iso8608.check_speed(speed)
    if f is None:
        lo, hi = iso8608.temporal_band(speed)
        f = np.geomspace(min(lo, COMFORT_BAND[0]), max(hi, COMFORT_BAND[1]), 2000)
    f = np.asarray(f, dtype=float)
    metric_defs.check_terms(model.metrics, metric_defs.force_elements(model))
    Y = frf(model, f, speed, engine=engine)
    gd = road.temporal_psd(f, speed)
    psd, units = {}, {}
    jw = 2j * np.pi * f
    for metric in model.metrics:
        H = Y[..., model.output_names.index(metric.output)]
        for output, d, factor in metric_defs.relative_terms(metric):
            H = H + factor * jw ** d * Y[..., model.output_names.index(output)]
        psd[metric.name] = np.abs(H) ** 2 * metric_defs.frequency_gain(metric, f) * gd
        units[metric.name] = f"({metric.unit})^2/Hz"
    return Spectra(f, psd, units)

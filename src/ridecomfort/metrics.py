"""What a comfort metric means, in one place, for the frequency and the time engine.

A metric (:class:`MetricSpec`) reduces one signal over one frequency band:

* the **signal** is an output's ``derivative``-th time derivative plus further outputs'
  derivatives times factors (:func:`signal`, :func:`relative_terms`), e.g. a seat-pad sensor's
  x_s'' - g theta_c;
* its **weighting** is an ISO 2631-1 frequency weighting (Wk, Wd, ...; clause 6.4, Annex A) or
  none; in the frequency domain the derivative and the weighting together are the real gain
  |(j w)^d W(f)|^2 on the output's PSD (:func:`frequency_gain`, thesis eq. 60-63), in the time
  domain a digital filter (:func:`weighting_filter`);
* its **band** (:func:`band_limits`) is ``"comfort"``, 0.5-80 Hz (ISO 2631-1 clause 6.4.1.1,
  thesis section 4), ``"road"``, 0.01 V - 10 V Hz (the ISO 8608 spatial band 0.01-10 cycles/m
  met at speed V, thesis section 2.3 and 4), or explicit limits ``(lo, hi)`` [Hz];
* its **reduction** is the RMS value (:func:`from_mean_square`, thesis eq. 61; ISO 2631-1
  clause 6.1, eq. 1), the one both engines compute.

Vector sums of metrics (:class:`VectorSum`, ISO 2631-1 clause 8.2, eq. 9 with k-factors) are
formed once, for both engines, by :func:`vector_sums`.

A ``kind="force"`` output names a strut (``Output.element``) and is that strut's force
F = k d + c d' + b d'' on its coordinate d = a.q + g.u (thesis eq. 13, 15, 20-29); in the
frequency domain F(jw) = Z(jw) D(jw) with the impedance Z = k + j w c - w^2 b
(:func:`impedance`, :func:`impedance_power`, :func:`force_elements`); for an element that is a
network (:class:`~ridecomfort.model.NetworkTerm`) Z(jw) is the network's dynamic stiffness.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from . import iso8608
from .errors import RideComfortError

__all__ = ["COMFORT_BAND", "NAMED_BANDS", "REDUCTIONS", "MetricSpec", "VectorSum",
           "explicit_band", "band_name", "band_limits", "bands_for", "frequency_gain",
           "weighting_filter", "relative_terms", "signal", "from_mean_square", "vector_sums",
           "impedance", "impedance_power", "StrutLaw", "NetworkLaw", "force_elements",
           "check_terms"]

#: ISO 2631-1 comfort band for weighted accelerations [Hz] (clause 6.4.1.1; thesis section 4).
COMFORT_BAND = (0.5, 80.0)
#: Bands named by word: "comfort" (COMFORT_BAND) and "road" (0.01 V - 10 V Hz, ISO 8608).
NAMED_BANDS = ("comfort", "road")
#: Reductions both engines compute: the RMS value (ISO 2631-1 clause 6.1, eq. 1; thesis eq. 61).
REDUCTIONS = ("rms",)


def explicit_band(band) -> tuple:
    """(lo, hi) [Hz] of an explicit band, checked: finite, 0 < lo < hi; else a one-line
    :class:`RideComfortError` saying so.

    Parameters
    ----------
    band : (float, float)
        (lo, hi) [Hz].
    """
    try:
        lo, hi = (float(v) for v in band)
    except (TypeError, ValueError):
        raise RideComfortError(f"band {band!r} must be 'comfort', 'road' or two numbers "
                               "(lo, hi) in Hz") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise RideComfortError(f"band ({lo:g}, {hi:g}) Hz must have 0 < lo < hi, both finite")
    return lo, hi


@dataclass(frozen=True)
class MetricSpec:
    """A scalar comfort metric: the RMS of one output's response over a frequency band.

    ``derivative`` 2 makes it an acceleration ((j omega)^2 times the output); ``weighting`` names an
    ISO 2631-1 weighting (``"Wk"``, ``"Wd"``, ...) or is None; ``band`` is ``"comfort"`` (0.5-80 Hz,
    ISO 2631-1 clause 6.4.1.1 / thesis section 4), ``"road"`` (0.01 V ... 10 V Hz, the ISO 8608
    spatial band 0.01-10 cycles/m at speed V; thesis section 4) or explicit limits ``(lo, hi)``
    [Hz] (checked: finite, 0 < lo < hi).

    ``terms`` adds further outputs to the signal, each ``(output, derivative, factor)``: the
    signal is ``d^n y / dt^n + sum factor d^m y_k / dt^m``. A seat-pad accelerometer that pitches
    with the cab reads ``x_s'' - g theta_c`` (metric on ``seat_fore_aft`` with the term
    ``("cab_pitch", 0, -g)``). ``reduction`` is ``"rms"`` (the only one both engines compute).

    Attributes
    ----------
    name : str
        Identifier.
    output : str
        Name of the :class:`~ridecomfort.model.Output` measured.
    derivative : int
        Time derivative of the output: 0 position, 2 acceleration.
    weighting : str or None
        ISO 2631-1 weighting name (``"Wk"``, ``"Wd"``, ...), or None.
    band : str or (float, float)
        ``"comfort"``, ``"road"`` or explicit limits (lo, hi) [Hz].
    unit : str
        Unit of the metric, e.g. ``"m/s^2"``.
    description : str
        One line for tables and the CLI.
    terms : tuple of (str, int, float)
        Further outputs added to the signal, each (output, derivative, factor); the factor's unit
        [unit of the metric per unit of the term's signal] makes the sum consistent (e.g. -g [m/s^2
        per rad]).
    reduction : {"rms"}
        How the signal is reduced to a number (:data:`REDUCTIONS`).
    """

    name: str
    output: str
    derivative: int
    weighting: str | None
    band: object
    unit: str
    description: str
    terms: tuple = ()
    reduction: str = "rms"

    def __post_init__(self):
        if isinstance(self.band, str):
            if self.band not in NAMED_BANDS:
                raise RideComfortError(f"metric {self.name}: band {self.band!r} must be "
                                       "'comfort', 'road' or (lo, hi) in Hz")
        else:
            try:
                object.__setattr__(self, "band", explicit_band(self.band))
            except RideComfortError as exc:
                raise RideComfortError(f"metric {self.name}: {exc}") from None
        if self.reduction not in REDUCTIONS:
            raise RideComfortError(f"metric {self.name}: reduction {self.reduction!r} is not "
                                   f"one of {', '.join(REDUCTIONS)}")

    @property
    def outputs(self) -> tuple:
        """Every output the metric's signal uses: its own, then those of ``terms``."""
        return (self.output, *(t[0] for t in self.terms))


@dataclass(frozen=True)
class VectorSum:
    """A vector sum of metrics, ``sqrt(sum (k_i m_i)^2)`` (ISO 2631-1 eq. 9 with k-factors).

    Attributes
    ----------
    name : str
        Identifier.
    factors : Mapping of str to float
        Metric name to its k-factor [-] (ISO 2631-1 clause 7.2.3, 8.2.3).
    unit : str
        Unit of the sum (that of its metrics).
    description : str
        One line for tables and the CLI.
    """

    name: str
    factors: Mapping[str, float]
    unit: str
    description: str


# ------------------------------------------------------------------------------------ bands
def band_name(band) -> str:
    """The name of a metric's band in an integration grid: ``"comfort"``, ``"road"`` or, for
    explicit limits, e.g. ``"0.5-20Hz"``.

    Parameters
    ----------
    band : str or (float, float)
        ``"comfort"``, ``"road"`` or explicit limits (lo, hi) [Hz].
    """
    if isinstance(band, str):
        return band
    lo, hi = explicit_band(band)
    return f"{lo:g}-{hi:g}Hz"


def band_limits(band, speed: float) -> tuple:
    """(lo, hi) [Hz] of ``band`` at ``speed`` [m/s]: COMFORT_BAND for ``"comfort"``,
    0.01 V - 10 V for ``"road"`` (ISO 8608 spatial band, :func:`iso8608.temporal_band`),
    the limits themselves otherwise.

    Parameters
    ----------
    band : str or (float, float)
        ``"comfort"``, ``"road"`` or explicit limits (lo, hi) [Hz].
    speed : float
        Vehicle speed [m/s].
    """
    if band == "comfort":
        return COMFORT_BAND
    if band == "road":
        return iso8608.temporal_band(speed)
    return explicit_band(band)


def bands_for(speed: float, metrics=()) -> tuple:
    """((name, lo, hi), ...) [Hz] of the bands an integration at ``speed`` [m/s] covers: the
    comfort band and the road band always (the grid's break points), then each explicit band of
    ``metrics`` (MetricSpec) once.

    Parameters
    ----------
    speed : float
        Vehicle speed [m/s].
    metrics : sequence of MetricSpec
        Metrics whose explicit bands are added.
    """
    out = [("comfort",) + COMFORT_BAND, ("road",) + tuple(iso8608.temporal_band(speed))]
    for m in metrics:
        name = band_name(m.band)
        if name not in (b[0] for b in out):
            out.append((name,) + band_limits(m.band, speed))
    return tuple(out)


# ---------------------------------------------------------------------- signal and weighting
def frequency_gain(metric: MetricSpec, f) -> np.ndarray:
    """|(j w)^d W(f)|^2 of a metric at ``f`` [Hz], w = 2 pi f: its derivative order d and its
    ISO 2631-1 weighting W (Annex A; thesis eq. 60-63) [-, or (rad/s)^(2d)].

    Parameters
    ----------
    metric : MetricSpec
        The metric.
    f : float or array_like
        Frequency [Hz].
    """
    from .iso2631 import weighting

    gain = (2 * np.pi * f) ** (2 * metric.derivative)
    if metric.weighting:
        gain = gain * weighting(metric.weighting).magnitude(f) ** 2
    return gain


def weighting_filter(metric: MetricSpec, fs: float):
    """The verified digital ISO 2631-1 weighting of a metric at sample rate ``fs`` [Hz]
    (:func:`iso2631.digital_weighting`), or None if it is unweighted.

    Parameters
    ----------
    metric : MetricSpec
        The metric.
    fs : float
        Sample rate [Hz].
    """
    from .iso2631 import digital_weighting

    return digital_weighting(metric.weighting, fs) if metric.weighting else None


def relative_terms(metric: MetricSpec) -> tuple:
    """The metric's terms as ``(output, d_k - d, factor)``: in the frequency domain the signal is
    (j w)^d [Y + sum factor (j w)^(d_k - d) Y_k], the (j w)^d going into :func:`frequency_gain`.

    Parameters
    ----------
    metric : MetricSpec
        The metric.
    """
    return tuple((o, int(d) - metric.derivative, float(c)) for o, d, c in metric.terms)


def signal(metric: MetricSpec, part: Callable) -> np.ndarray:
    """The metric's (unweighted) signal ``d^n y/dt^n + sum factor d^m y_k/dt^m`` from
    ``part(output, derivative)`` (the time history of that derivative of that output).

    Parameters
    ----------
    metric : MetricSpec
        The metric.
    part : callable
        ``part(output, derivative)``: that derivative's time history [SI unit of the output per
        s^derivative].
    """
    a = part(metric.output, metric.derivative)
    for output, d, factor in metric.terms:
        a = a + factor * part(output, d)
    return a


def from_mean_square(metric: MetricSpec, mean_square):
    """The metric's value from its signal's mean square over its band: the RMS value
    sqrt(ms) [unit of the metric] (thesis eq. 61; ISO 2631-1 clause 6.1, eq. 1).

    Parameters
    ----------
    metric : MetricSpec
        The metric.
    mean_square : float or ndarray
        The signal's mean square over the band [unit of the metric ^2].
    """
    return np.sqrt(mean_square)


def vector_sums(model_or_specs, values: Mapping) -> dict:
    """{name: sqrt(sum (k_i m_i)^2)} of every :class:`VectorSum` (of a model, or the specs
    themselves) whose metrics are all in ``values`` (ISO 2631-1 clause 8.2, eq. 9 with the
    k-factors) [unit of its metrics]; values may be floats or arrays (a batch).

    Parameters
    ----------
    model_or_specs : LinearModel or iterable of VectorSum
        A model (its vector sums) or the specs themselves.
    values : Mapping of str to float or ndarray
        Metric name to its value [unit of the metric].
    """
    specs = getattr(model_or_specs, "vector_sums", model_or_specs)
    return {vs.name: np.sqrt(sum((k * values[n]) ** 2 for n, k in vs.factors.items()))
            for vs in specs if all(n in values for n in vs.factors)}


# --------------------------------------------------------------------------- force outputs
def impedance(k, c, b, w) -> np.ndarray:
    """Z(j w) = k + j w c - w^2 b [N/m] of a strut (k [N/m], c [N s/m], b [kg]) at ``w``
    [rad/s]: its force per unit of its coordinate, F = Z D. Shapes broadcast.

    Parameters
    ----------
    k : float or array_like
        Stiffness [N/m].
    c : float or array_like
        Damping [N s/m].
    b : float or array_like
        Inertance [kg].
    w : float or array_like
        Angular frequency [rad/s].
    """
    return k + 1j * w * c - w**2 * b


def impedance_power(k, c, b, w) -> np.ndarray:
    """|Z(j w)|^2 = (k - w^2 b)^2 + (w c)^2 [(N/m)^2], the gain of a strut force's PSD over its
    coordinate's PSD (:func:`impedance`).

    Parameters
    ----------
    k : float or array_like
        Stiffness [N/m].
    c : float or array_like
        Damping [N s/m].
    b : float or array_like
        Inertance [kg].
    w : float or array_like
        Angular frequency [rad/s].
    """
    return (k - w**2 * b) ** 2 + (w * c) ** 2


class _ForceLaw:
    """What both force laws share: |Z(j w)|^2 from :meth:`impedance`."""

    def impedance_power(self, w, configs=None) -> np.ndarray:
        """|Z(j w)|^2 [(N/m)^2], shape (b, nf) (or (len(configs), nf)).

        Parameters
        ----------
        w : ndarray
            Angular frequencies [rad/s], (nf,).
        configs : array_like of int, optional
            Configurations of the flattened batch (default all).
        """
        Z = self.impedance(w, configs)
        return Z.real ** 2 + Z.imag ** 2


@dataclass(frozen=True)
class StrutLaw(_ForceLaw):
    """The force law of a parallel strut, flattened over the model's batch.

    Attributes
    ----------
    k : ndarray
        Stiffness [N/m], shape (b,).
    c : ndarray
        Damping [N s/m], shape (b,).
    b : ndarray
        Inertance [kg], shape (b,).
    """

    k: np.ndarray
    c: np.ndarray
    b: np.ndarray

    def impedance(self, w, configs=None) -> np.ndarray:
        """Z(j w) [N/m], shape (b, nf) (or (len(configs), nf)).

        Parameters
        ----------
        w : ndarray
            Angular frequencies [rad/s], (nf,).
        configs : array_like of int, optional
            Configurations of the flattened batch (default all).
        """
        sel = slice(None) if configs is None else np.asarray(configs)
        return impedance(self.k[sel, None], self.c[sel, None], self.b[sel, None], w)


@dataclass(frozen=True)
class NetworkLaw(_ForceLaw):
    """The force law of a network element: F = Z(j w) D with Z its dynamic stiffness, the
    Schur complement of its internal nodes (:meth:`ridecomfort.model.NetworkTerm.impedance`).

    Attributes
    ----------
    term : NetworkTerm
        The element.
    batch : tuple of int
        The model's batch shape.
    """

    term: object
    batch: tuple

    def impedance(self, w, configs=None) -> np.ndarray:
        """Z(j w) [N/m], shape (b, nf) (or (len(configs), nf)).

        Parameters
        ----------
        w : ndarray
            Angular frequencies [rad/s], (nf,).
        configs : array_like of int, optional
            Configurations of the flattened batch (default all).
        """
        w = np.asarray(w, dtype=float)
        Z = self.term.impedance(w, self.batch).reshape(-1, w.size)
        return Z if configs is None else Z[np.asarray(configs)]


def force_elements(model) -> dict:
    """{output name: law} of the model's ``kind="force"`` outputs: a :class:`StrutLaw` for the
    strut named by its ``element`` (k [N/m], c [N s/m], b [kg], flattened over the model's
    batch, shape (b,)), a :class:`NetworkLaw` for a network element; a one-line
    :class:`RideComfortError` if an output's kind and element do not fit.

    Parameters
    ----------
    model : LinearModel
        The model.
    """
    networks = {t.name: t for t in getattr(model, "networks", ())}
    struts = {s.name: s for s in model.struts}
    batch = model.batch_shape
    out = {}
    for o in model.outputs:
        element = getattr(o, "element", None)
        if o.kind != "force":
            if element is not None:
                raise RideComfortError(f"output {o.name}: element {element!r} is for "
                                       f"kind='force' outputs; this one is {o.kind!r}")
            continue
        if element in networks:
            out[o.name] = NetworkLaw(networks[element], batch)
            continue
        if element not in struts:
            raise RideComfortError(f"output {o.name}: kind='force' needs element = one of the "
                                   f"struts ({', '.join(struts)}), got {element!r}")
        s = struts[element]
        out[o.name] = StrutLaw(*(np.broadcast_to(np.asarray(v, dtype=float), batch).reshape(-1)
                                 for v in (s.k, s.c, s.b)))
    return out


def check_terms(metrics, forces: Mapping) -> None:
    """Refuse a metric that combines outputs (``terms``) when one of them is a force output:
    the engines' combined signals carry no per-configuration impedance.

    Parameters
    ----------
    metrics : iterable of MetricSpec
        The model's metrics.
    forces : Mapping of str to StrutLaw or NetworkLaw
        Force output name to its element's law, from :func:`force_elements`.
    """
    for m in metrics:
        if m.terms and any(o in forces for o in m.outputs):
            raise RideComfortError(f"metric {m.name}: a force output cannot be combined with "
                                   "other outputs in 'terms'; make it a metric of its own")

"""Composite Gauss-Kronrod (G7-K15) quadrature on frequency panels, with an error estimate.

Every band integral of a response PSD (thesis eq. 61) is computed on panels whose edges include
the band limits, so a band is an exact union of panels. Each panel carries the 15-point Kronrod
rule and its embedded 7-point Gauss rule; ``|K15 - G7|`` bounds the error of the Gauss value and is
a very conservative bound of the Kronrod value's error (QUADPACK, Piessens et al. 1983). The
engine refines the panels until that bound is below the requested tolerance, so accuracy is a
checked property of every result rather than a hope.

Panels are spaced logarithmically (``panels_per_decade``) and are also no wider than
``max_width`` [Hz]; the latter resolves the ripple that axle delays put on the combined FRF
(period 1/tau_max in frequency, thesis eq. 57).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = [
    "PanelGrid", "panel_count", "panel_edges", "panel_grid", "refined_grid", "refined_node_count",
]

# Kronrod 15-point nodes on [-1, 1] (non-negative half) and weights; Gauss 7-point weights at
# the odd-indexed Kronrod nodes. Values from QUADPACK's dqk15.
_XGK = np.array([
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.000000000000000000000000000000000])
_WGK = np.array([
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714])
_WG = np.array([
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327])


def _rule():
    """Full 15 nodes on [-1, 1] with Kronrod weights and Gauss weights (0 off the Gauss nodes)."""
    x = np.concatenate([-_XGK[:-1], _XGK[::-1]])
    wk = np.concatenate([_WGK[:-1], _WGK[::-1]])
    wg_half = np.zeros(8)
    wg_half[1::2] = _WG            # Gauss nodes are XGK[1], XGK[3], XGK[5], XGK[7] = 0
    wg = np.concatenate([wg_half[:-1], wg_half[::-1]])
    return x, wk, wg


NODES, KRONROD_WEIGHTS, GAUSS_WEIGHTS = _rule()


@dataclass(frozen=True)
class PanelGrid:
    """Quadrature nodes ``f`` [Hz] and, per band, Kronrod and Gauss weight vectors [Hz].

    ``weights[band] @ S`` is the integral of S over that band; ``gauss[band] @ S`` its 7-point
    companion for the error estimate.

    Attributes
    ----------
    f : ndarray
        Quadrature nodes [Hz].
    weights : dict of str to ndarray
        Band name to its Kronrod weights [Hz].
    gauss : dict of str to ndarray
        Band name to its Gauss weights [Hz].
    edges : ndarray
        Panel edges [Hz].
    """

    f: np.ndarray
    weights: dict
    gauss: dict
    edges: np.ndarray

    @property
    def size(self) -> int:
        return self.f.size


def _log_pieces(lo: float, hi: float, breaks, panels_per_decade: float):
    """Log-spaced piece edges on [lo, hi] [Hz] with ``breaks``: a list of arrays, one per gap."""
    edges = np.unique([lo, hi, *[b for b in breaks if lo < b < hi]])
    pieces = []
    for a, b in zip(edges[:-1], edges[1:]):
        n = max(1, int(np.ceil(max(np.log10(b / a) * panels_per_decade, 1e-12))))
        pieces.append(np.geomspace(a, b, n + 1))
    return pieces


def _splits(pts: np.ndarray, max_width: float) -> np.ndarray:
    """How many uniform panels each log piece between ``pts`` needs to be <= ``max_width``."""
    if not np.isfinite(max_width):
        return np.ones(pts.size - 1, dtype=np.int64)
    return np.maximum(1, np.ceil(np.diff(pts) / max_width)).astype(np.int64)


def panel_count(lo: float, hi: float, breaks, panels_per_decade: float, max_width: float) -> int:
    """Number of panels :func:`panel_edges` makes, computed without making them (15 nodes each).

    Lets a caller refuse a grid that would not fit in memory before building it.

    Parameters
    ----------
    lo : float
        Lower band edge [Hz], > 0.
    hi : float
        Upper band edge [Hz].
    breaks : sequence of float
        Frequencies that must be panel edges [Hz] (band limits inside [lo, hi]).
    panels_per_decade : float
        Log panel density [panels per decade of frequency].
    max_width : float
        Widest panel [Hz].
    """
    with np.errstate(over="ignore", invalid="ignore"):
        total = sum(float(np.sum(np.maximum(1.0, np.ceil(np.diff(pts) / max_width))))
                    if np.isfinite(max_width) else pts.size - 1
                    for pts in _log_pieces(lo, hi, breaks, panels_per_decade))
    return int(min(total, 2**62))


def panel_edges(lo: float, hi: float, breaks, panels_per_decade: float, max_width: float) -> np.ndarray:
    """Panel edges on [lo, hi] [Hz]: log-spaced, no wider than ``max_width``, with ``breaks``.

    Parameters
    ----------
    lo : float
        Lower band edge [Hz], > 0.
    hi : float
        Upper band edge [Hz].
    breaks : sequence of float
        Frequencies that must be panel edges [Hz] (band limits inside [lo, hi]).
    panels_per_decade : float
        Log panel density [panels per decade of frequency].
    max_width : float
        Widest panel [Hz].
    """
    out = [lo]
    for pts in _log_pieces(lo, hi, breaks, panels_per_decade):
        # split any panel still wider than max_width uniformly
        for p0, p1, m in zip(pts[:-1], pts[1:], _splits(pts, max_width)):
            out.extend(np.linspace(p0, p1, m + 1)[1:])
    return np.array(out)


@lru_cache(maxsize=64)
def panel_grid(bands: tuple, panels_per_decade: float, max_width: float) -> PanelGrid:
    """The grid covering ``bands`` = ((name, lo, hi), ...) [Hz] with the given panel density."""
    return _grid_on(panel_edges(*_span(bands), panels_per_decade, max_width), tuple(bands))


def _span(bands) -> tuple:
    """(lo, hi, breaks) [Hz] of ``bands``: the whole range and every band limit."""
    return (min(b[1] for b in bands), max(b[2] for b in bands),
            sorted({v for b in bands for v in b[1:]}))


def _grid_on(edges: np.ndarray, bands: tuple) -> PanelGrid:
    """The Gauss-Kronrod grid on panels ``edges`` [Hz], with each band's weights."""
    a, b = edges[:-1, None], edges[1:, None]
    half = (b - a) / 2
    f = ((a + b) / 2 + half * NODES).ravel()
    wk = (half * KRONROD_WEIGHTS).ravel()
    wg = (half * GAUSS_WEIGHTS).ravel()
    centre = ((a + b) / 2).repeat(NODES.size, axis=1).ravel()
    weights, gauss = {}, {}
    for name, blo, bhi in bands:
        inside = (centre > blo) & (centre < bhi)
        weights[name] = np.where(inside, wk, 0.0)
        gauss[name] = np.where(inside, wg, 0.0)
    f.setflags(write=False)
    return PanelGrid(f, weights, gauss, edges)


@lru_cache(maxsize=64)
def refined_grid(bands: tuple, panels_per_decade: float, max_width: float, level: int) -> PanelGrid:
    """Level ``level`` of the refinement sequence [Hz]: every level-0 panel split into
    ``2**level`` equal panels, in order.

    Level 0 (:func:`panel_grid`) has ``panels_per_decade`` log panels no wider than
    ``max_width``; an equal split of a panel is then no wider than ``max_width / 2**level`` and
    at least as dense as ``panels_per_decade * 2**level`` per decade, so the Gauss-Kronrod error
    estimate falls by ~2^14 per level on smooth parts. The ``2**level`` panels of level-0 panel
    ``p`` are panels ``p 2**level ... (p + 1) 2**level - 1`` of the level: a panel can be refined
    on its own (:meth:`~ridecomfort.integration.IntegrationPlan.integrate`).

    Parameters
    ----------
    bands : tuple of (str, float, float)
        (name, lo, hi) of each band [Hz].
    panels_per_decade : float
        Log panel density [panels per decade of frequency].
    max_width : float
        Widest panel [Hz].
    level : int
        Refinement level, 0 = coarsest.
    """
    coarse = panel_grid(tuple(bands), panels_per_decade, max_width)
    if not level:
        return coarse
    e = coarse.edges
    split = 2 ** int(level)
    edges = e[:-1, None] + np.diff(e)[:, None] * (np.arange(split) / split)
    return _grid_on(np.append(edges.ravel(), e[-1]), tuple(bands))


def refined_node_count(bands: tuple, panels_per_decade: float, max_width: float,
                       level: int) -> int:
    """Nodes of :func:`refined_grid` ``(bands, ..., level)``, counted without building it [-].

    Parameters
    ----------
    bands : tuple of (str, float, float)
        (name, lo, hi) of each band [Hz].
    panels_per_decade : float
        Log panel density [panels per decade of frequency].
    max_width : float
        Widest panel [Hz].
    level : int
        Refinement level, 0 = coarsest.
    """
    return NODES.size * panel_count(*_span(bands), panels_per_decade, max_width) * 2 ** int(level)

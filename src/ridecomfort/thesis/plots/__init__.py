"""Figures of the thesis, drawn from computed results (no computing happens here).

Every function takes results that were computed elsewhere (:mod:`ridecomfort.thesis.report`, the engines
and the standards modules) and returns a :class:`matplotlib.figure.Figure`; :func:`save` writes it
as PNG (for the browser) and SVG (vector, for print). Figures are built on the object API with the
Agg canvas, never through ``pyplot``, so nothing depends on a display or on global figure state.

One module per kind of figure, all re-exported here (``from ridecomfort.thesis import plots``):

* :mod:`.style`: rcParams, colours, the pair and trace conventions, figure creation and saving;
* :mod:`.standards`: ISO 2631-1 weightings (Fig. 2.7), ISO 8608 road PSDs (Figs. 2.2, 2.8, 2.9),
  a synthesized profile and its PSD (Figs. 3.1, 3.2);
* :mod:`.isolator`: the 1-DOF isolator with an inerter (Figs. 2.13, 2.15, 2.16, 2.18; eqs. 8, 9) and
  on Smith's layouts;
* :mod:`.maps`: the RMS and J1-J2 maps of the case grids (Figs. 3.13-3.16, Chapter 4);
* :mod:`.responses`: overlaid time histories (Figs. 3.7-3.12), the pairs' PSDs and time histories
  (Chapter 4) and gravity's effect against speed;
* :mod:`.vehicle`: the 14-DOF tractor-semitrailer diagram (Fig. 3.4);
* :mod:`.checks`: data points hidden under a legend.

The conventions follow the thesis's MATLAB code (Appendix 3) so that a reader recognises each
figure: in the Chapter 4 RMS maps each (w_n, zeta) pair starts at a black dot (b = 0) and moves
along a red path as the inertance grows, dashed black lines join the b = 0 points of constant w_n
and of constant zeta; in the J1-J2 maps the best J is a blue dashed line from the origin; in the
PSD and time-history figures the lowest pair is black, the highest red, solid without and dashed
with the inerter.
"""
from __future__ import annotations

from .checks import legend_overlaps
from .isolator import (bode_construction, equivalent_inertance, layout_transmissibility,
                       transmissibility)
from .maps import j_paths, methodology, rms_paths
from .responses import gravity_speed_effect, overlays, pair_psds, time_histories
from .standards import (profile_psd, road_band_psds, road_class_psds, road_profile,
                        road_speed_psds, weighting_curves)
# _new_figure: for the tests that draw on a bare figure (plots._new_figure)
from .style import (BEST_COLOUR, OMEGA_N, PAIR_COLOURS, PATH_COLOUR, PNG_DPI, STYLE, Trace,
                    _new_figure, decade_label, pair_label, pair_trace, save)  # noqa: F401
from .vehicle import ELEMENT_COLOURS, vehicle_diagram

__all__ = [
    "STYLE", "OMEGA_N", "PNG_DPI", "PAIR_COLOURS", "PATH_COLOUR", "BEST_COLOUR", "Trace",
    "pair_trace", "pair_label", "decade_label", "save", "weighting_curves", "road_class_psds",
    "road_band_psds", "road_speed_psds", "transmissibility", "bode_construction",
    "equivalent_inertance", "layout_transmissibility", "road_profile", "profile_psd", "overlays", "rms_paths", "methodology",
    "j_paths", "pair_psds", "time_histories", "ELEMENT_COLOURS", "vehicle_diagram",
    "legend_overlaps", "gravity_speed_effect",
]

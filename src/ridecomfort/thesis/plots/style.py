"""The figures' shared style: rcParams, colours, the pair and trace conventions, figure creation,
log-axis ticks, legends placed outside the data, and saving.

Figures are built on the object API with the Agg canvas (:func:`_new_figure`), never through
``pyplot``, so nothing depends on a display or on global figure state; :func:`_styled` builds a
figure under :data:`STYLE`, and :func:`save` writes it as PNG (for the browser) and SVG (vector,
for print) without creation dates, so the same results give the same files.

The colours follow the thesis's MATLAB code (Appendix 3): in the PSD and time-history figures the
lowest pair is black, the highest red, solid without and dashed with the inerter
(:func:`pair_trace`); the RMS maps' paths are red and the best J is blue.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = [
    "STYLE", "OMEGA_N", "PNG_DPI", "PAIR_COLOURS", "PATH_COLOUR", "BEST_COLOUR", "Trace",
    "pair_trace", "pair_label", "decade_label", "save",
]


#: Style applied while a figure is built and saved. SVG text stays text (small files, searchable).
STYLE = {
    "font.size": 9.5,
    "axes.titlesize": 10,
    "axes.labelsize": 9.5,
    "legend.fontsize": 8,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.6,
    "axes.grid.which": "major",
    "lines.linewidth": 1.3,
    "svg.fonttype": "none",
}

#: Natural frequency symbol; plain Unicode (no mathtext) keeps labels fast to lay out.
OMEGA_N = "ωₙ"

#: PNG resolution [dots per inch]; ~1000 px wide for the default 9-inch figures.
PNG_DPI = 110

#: Colours of the thesis's PSD and time-history figures: lowest pair black, highest pair red.
PAIR_COLOURS = {"lowest": "black", "highest": "tab:red"}
PATH_COLOUR = "tab:red"
BEST_COLOUR = "tab:blue"


@dataclass(frozen=True)
class Trace:
    """One line of a figure: x, y and how to draw it.

    Attributes
    ----------
    x : ndarray
        Abscissae [unit of the axis].
    y : ndarray
        Ordinates [unit of the axis].
    label : str
        Legend text.
    color : str
        Matplotlib colour.
    linestyle : str
        Matplotlib line style.
    linewidth : float
        Line width [pt].
    """

    x: np.ndarray
    y: np.ndarray
    label: str
    color: str = "black"
    linestyle: str = "-"
    linewidth: float = 1.3


def pair_trace(x, y, pair: str, inerter: bool, label: str) -> Trace:
    """A trace in the thesis's pair style: colour by pair, dashed with the inerter.

    Parameters
    ----------
    x : array_like
        Abscissae [unit of the axis].
    y : array_like
        Ordinates [unit of the axis].
    pair : {"lowest", "highest"}
        Which pair (sets the colour).
    inerter : bool
        With the inerter (dashed).
    label : str
        Legend text.
    """
    return Trace(np.asarray(x), np.asarray(y), label, PAIR_COLOURS[pair],
                 "--" if inerter else "-", 1.1 if inerter else 1.4)


def pair_label(w_n: float, zeta: float, b: float) -> str:
    """Legend text of one configuration, as in the thesis: w_n [Hz], zeta [-], b [kg].

    Parameters
    ----------
    w_n : float
        Natural frequency [Hz].
    zeta : float
        Damping ratio [-].
    b : float
        Inertance [kg].
    """
    return f"{OMEGA_N} = {w_n:g} Hz, ζ = {zeta:g}, b = {b:g} kg"


def _new_figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def decade_label(value: float, pos=None) -> str:
    """Tick text of a log axis: plain numbers from 0.001 to 10000, else 10 with a Unicode
    superscript (not mathtext, whose parsing dominates the time to draw a log axis).

    Parameters
    ----------
    value : float
        Tick value.
    pos : int, optional
        Tick position (matplotlib's formatter argument; unused).
    """
    if value <= 0 or not np.isfinite(value):
        return ""
    if 1e-3 <= value <= 1e4:
        return f"{value:g}"
    return "10" + str(int(round(np.log10(value)))).translate(_SUPERSCRIPT)


def _log_ticks(fig: Figure) -> None:
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_scale() == "log":
                axis.set_major_locator(LogLocator(base=10, numticks=12))
                axis.set_major_formatter(FuncFormatter(decade_label))
                axis.set_minor_formatter(NullFormatter())


def _styled(func):
    """Build the figure under :data:`STYLE` (rcParams are read when artists are created)."""
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with matplotlib.rc_context(STYLE):
            fig = func(*args, **kwargs)
            _log_ticks(fig)
            return fig
    return wrapper


def save(fig: Figure, directory, stem: str, formats: Sequence[str] = ("png", "svg")) -> dict:
    """Write ``fig`` as ``directory/stem.<fmt>`` for each format; return {fmt: Path}.

    Parameters
    ----------
    fig : Figure
        The figure.
    directory : str or Path
        Where to write.
    stem : str
        File name without suffix.
    formats : sequence of str
        File formats (``"png"``, ``"svg"``).
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    out = {}
    engine = fig.get_layout_engine()
    with matplotlib.rc_context(STYLE):
        try:
            for i, fmt in enumerate(formats):
                path = directory / f"{stem}.{fmt}"
                fig.savefig(path, dpi=PNG_DPI if fmt == "png" else None, format=fmt,
                            metadata=_metadata(fmt))
                out[fmt] = path
                if i == 0 and engine is not None:
                    # the constrained layout is solved once (in figure-relative coordinates,
                    # the same for every format): each further format only draws, ~2x faster
                    fig.set_layout_engine("none")
        finally:
            if engine is not None:
                fig.set_layout_engine(engine)
    return out


def _metadata(fmt: str) -> dict | None:
    # No creation dates: the same results give the same files, so re-runs diff cleanly.
    if fmt == "svg":
        return {"Date": None}
    if fmt == "png":
        return {"Software": None}
    return None


def _draw(ax, trace: Trace, **kw):
    return ax.plot(trace.x, trace.y, color=trace.color, linestyle=trace.linestyle,
                   linewidth=trace.linewidth, label=trace.label, **kw)


def _legend_below(ax, handles=None, labels=None, ncol: int = 1) -> None:
    """The axes' legend under its x label, outside the data area (constrained layout makes
    room for it)."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=ncol)


def _figure_legend(fig: Figure, axes, ncol: int = 4) -> None:
    """One legend below all axes (outside them: the traces fill every panel), one entry per
    distinct label."""
    handles = {}
    for ax in np.ravel(axes):
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    fig.legend(list(handles.values()), list(handles), loc="outside lower center",
               ncol=min(ncol, len(handles)))

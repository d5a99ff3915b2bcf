"""Figures of the 1-DOF isolator with an inerter (Chapter 2): its transmissibility (Fig. 2.13,
eq. 8), the Bode construction of eq. 8 from numerator and denominator (Figs. 2.15, 2.16) and the
frequency-dependent equivalent inertance of Ning's device (Fig. 2.18, eq. 9), and the isolator
on each of Smith's layouts S1-S8 and on Ning's device (beyond the thesis).
"""
from __future__ import annotations

from typing import Mapping, Sequence

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from .style import OMEGA_N, _new_figure, _styled

__all__ = [
    "transmissibility", "bode_construction", "equivalent_inertance", "layout_transmissibility",
]


@_styled
def transmissibility(omega, magnitudes_db: Mapping[str, np.ndarray]) -> Figure:
    """Fig. 2.13: transmissibility |X/X0| [dB] of the 1-DOF isolator against Omega.

    Parameters
    ----------
    omega : array_like
        Frequency ratio Omega = omega / omega_n [-].
    magnitudes_db : mapping label -> array
        20 log10 |Q(Omega)| [dB] per system (eq. 8).
    """
    fig = _new_figure(8.0, 4.6)
    ax = fig.add_subplot()
    styles = (("black", "-"), ("tab:red", "--"), ("tab:blue", "-."))
    for (label, db), (colour, ls) in zip(magnitudes_db.items(), styles):
        ax.semilogx(omega, db, color=colour, linestyle=ls, label=label)
    ax.axhline(0.0, color="0.3", linewidth=0.7)
    ax.set_xlim(np.min(omega), np.max(omega))
    ax.set_xlabel(f"frequency ratio Ω = ω/{OMEGA_N} [-]")
    ax.set_ylabel("transmissibility |X/X₀| [dB]")
    ax.set_title("1-DOF isolator with and without a parallel inerter (eq. 8)")
    ax.legend(loc="lower left")
    return fig


@_styled
def bode_construction(omega, panels: Sequence[tuple]) -> Figure:
    """Figs. 2.15 and 2.16: numerator, denominator and total of eq. 8 drawn separately.

    Parameters
    ----------
    omega : array_like
        Frequency ratio [-].
    panels : sequence of (title, numerator_db, inverse_denominator_db, total_db)
        Per system: 20 log10 |numerator| [dB], -20 log10 |denominator| [dB] (the denominator's
        contribution to the total) and their sum [dB].
    """
    fig = _new_figure(9.0, 4.2)
    axes = fig.subplots(1, len(panels), sharey=True)
    for ax, (title, num, den, total) in zip(np.atleast_1d(axes), panels):
        ax.semilogx(omega, num, color="tab:red", linestyle="--", label="numerator term")
        ax.semilogx(omega, den, color="tab:blue", linestyle="--", label="denominator term")
        ax.semilogx(omega, total, color="black", label="total response")
        ax.set_xlim(np.min(omega), np.max(omega))
        ax.set_ylim(-120, 90)
        ax.set_xlabel("frequency ratio Ω [-]")
        ax.set_title(title)
        ax.legend(loc="lower left")
    np.atleast_1d(axes)[0].set_ylabel("magnitude [dB]")
    return fig


@_styled
def equivalent_inertance(f, curves: Mapping[float, np.ndarray], b1: float, b2: float,
                         markers: Mapping[float, np.ndarray] | None = None,
                         every: int = 30) -> Figure:
    """Fig. 2.18: frequency-dependent equivalent inertance of Ning's device (eq. 9).

    Parameters
    ----------
    f : array_like
        Frequency [Hz].
    curves : mapping damping c [N s/m] -> b_eq [kg]
        Equivalent inertance per damper setting, drawn as lines (the network model).
    b1, b2 : float
        Fixed and switchable inertance of the device [kg] (shown as limits).
    markers : mapping damping c [N s/m] -> b_eq [kg], optional
        The same on ``f`` from another source (eq. 9 in closed form), drawn as markers on
        every ``every``-th frequency in the colour of the line.
    every : int
        Marker spacing in grid points.
    """
    fig = _new_figure(8.0, 4.4)
    ax = fig.add_subplot()
    colours = matplotlib.colormaps["plasma"](np.linspace(0.0, 0.8, len(curves)))
    f = np.asarray(f)
    for (c, b), colour in zip(curves.items(), colours):
        ax.semilogx(f, b, color=colour, label=f"c = {c:g} N s/m")
        if markers is not None:
            ax.semilogx(f[::every], np.asarray(markers[c])[::every], color=colour,
                        linestyle="none", marker="o", markersize=4, markerfacecolor="none")
    if markers is not None:
        ax.plot([], [], color="0.3", linestyle="none", marker="o", markerfacecolor="none",
                label="eq. 9 (closed form)")
    for value, text in ((b1, "b₁ (damper free)"), (b1 + b2, "b₁ + b₂ (damper locked)")):
        ax.axhline(value, color="0.4", linewidth=0.8, linestyle=":")
        ax.annotate(f"{text} = {value:g} kg", (f[0], value), xytext=(3, 3),
                    textcoords="offset points", fontsize=8, color="0.3")
    ax.set_xlim(np.min(f), np.max(f))
    ax.set_ylim(0, (b1 + b2) * 1.12)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("equivalent inertance b_eqv [kg]")
    ax.set_title(f"b_eqv = b₁ + b₂c² / (c² + b₂²ω²) with b₁ = {b1:g} kg, b₂ = {b2:g} kg")
    ax.legend(loc="center left")
    return fig


@_styled
def layout_transmissibility(f, panels: Sequence[tuple]) -> Figure:
    """|X/X0| [dB] of one isolator mass on several networks (Smith's layouts, Ning's device).

    Parameters
    ----------
    f : array_like
        Frequency [Hz].
    panels : sequence of (title, {label: magnitude [dB]})
        One axes per panel, one line per network; a label starting with "S1" (the
        conventional strut, for reference) is drawn thin and grey.
    """
    fig = _new_figure(11.0, 4.4)
    axes = np.atleast_1d(fig.subplots(1, len(panels), sharey=True))
    styles = ("-", "--", "-.", ":")
    for ax, (title, curves) in zip(axes, panels):
        colours = matplotlib.colormaps["tab10"](np.arange(len(curves)))
        for i, ((label, db), colour) in enumerate(zip(curves.items(), colours)):
            if label.startswith("S1"):
                ax.semilogx(f, db, color="0.55", linewidth=0.9, label=label)
            else:
                ax.semilogx(f, db, color=colour, linestyle=styles[i % len(styles)], label=label)
        ax.axhline(0.0, color="0.3", linewidth=0.7)
        ax.set_xlim(np.min(f), np.max(f))
        ax.set_xlabel("frequency [Hz]")
        ax.set_title(title)
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
    axes[0].set_ylabel("transmissibility |X/X₀| [dB]")
    return fig

"""What every figure shares: the controller colours (plot styling as data) and the PNG writer.

Each figure module draws a ``matplotlib.figure.Figure`` with the Agg canvas (no display, no
pyplot state) in a ``*_figure`` function, which tests inspect, and writes it with
:func:`save_png` in a ``plot_*`` function, which the studies and the CLI call.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

DPI = 120
"""Resolution of the written PNGs [dots per inch]."""
CONTROLLER_STYLE: dict[str, dict] = {
    "lqr": {"color": "tab:blue", "label": "LQR"},
    "constant": {"color": "tab:orange", "label": "constant MPC"},
    "dynamic": {"color": "tab:green", "label": "dynamic MPC"},
}
"""Colour and legend label per controller; the same in every panel of every figure."""
EXTRA_COLOURS: tuple[str, ...] = ("tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")
"""Colours of controllers not in :data:`CONTROLLER_STYLE`, in order of appearance."""


def controller_styles(controllers: list[str]) -> dict[str, dict]:
    """Colour and label of each controller: :data:`CONTROLLER_STYLE`, else the next extra colour."""
    styles: dict[str, dict] = {}
    extra = iter(EXTRA_COLOURS * (1 + len(controllers) // len(EXTRA_COLOURS)))
    for name in controllers:
        styles[name] = CONTROLLER_STYLE.get(name) or {"color": next(extra), "label": name}
    return styles


def note(axes, text: str) -> None:
    """Grey text in the middle of an empty panel (what is missing)."""
    axes.text(0.5, 0.5, text, transform=axes.transAxes, ha="center", va="center", color="0.4")


def save_png(figure: Figure, path: str | Path) -> Path:
    """Write ``figure`` as a PNG to ``path`` (parent folders created) and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=DPI, format="png")
    return path

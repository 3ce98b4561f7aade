"""Creating and saving figures without pyplot."""

from __future__ import annotations

import io
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..io.files import atomic_write_bytes

FORMATS = ("png", "svg")
DPI = 130

#: One colour per placement or method, in a fixed order (colour-blind-safe, Okabe–Ito).
COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442")
MARKERS = ("*", "o", "s", "^", "v", "D", "P", "X")


def new_figure(width: float, height: float) -> Figure:
    """A figure on its own Agg canvas (no pyplot, no global backend)."""
    figure = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def save(figure: Figure, folder: str | Path, stem: str, formats: tuple[str, ...] = FORMATS) -> list[str]:
    """Write ``folder/stem.png`` and ``folder/stem.svg``, each atomically (an interrupted run
    leaves the old file or none). Returns the paths written."""
    written = []
    for fmt in formats:
        buffer = io.BytesIO()
        figure.savefig(buffer, format=fmt, dpi=DPI)
        written.append(str(atomic_write_bytes(Path(folder) / f"{stem}.{fmt}", buffer.getvalue())))
    return written

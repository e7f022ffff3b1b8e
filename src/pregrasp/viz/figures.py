"""Figures through matplotlib's object API: no pyplot, so importing or drawing never switches the
user's backend or touches pyplot's global figure list; files written atomically."""

from __future__ import annotations

import os
from pathlib import Path

from matplotlib.figure import Figure

from ..io import move_into_place, temp_beside


def new_figure(rows: int = 1, cols: int = 1, figsize=(6.5, 5.0)):
    """A figure (Agg canvas) and its axes (one Axes, or an array for rows x cols > 1)."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(rows, cols)


def save_figure(fig: Figure, path: str | Path, dpi: int = 110) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix) via a temporary file beside it and a
    rename (:func:`pregrasp.io.temp_beside`: the umask's permissions, the path named on error)."""
    path = Path(path)
    fd, tmp = temp_beside(path)
    os.close(fd)
    try:
        fig.savefig(tmp, format=path.suffix.lstrip(".") or "png", dpi=dpi, bbox_inches="tight")
        move_into_place(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)
    return path

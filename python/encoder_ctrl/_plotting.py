"""The figures of the library, drawn without pyplot.

Every figure the library writes (identification, reproduction, comparison,
sweep plots) is a :class:`matplotlib.figure.Figure` made here directly, not
through :mod:`matplotlib.pyplot`: it is not registered with pyplot, needs no
``close``, and leaves the backend the user chose (a Jupyter notebook's, say)
as it was. PNG files are written by the figure's own canvas. matplotlib is
imported only when a figure is made.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["palette", "save", "subplots"]

#: Keyword arguments of ``subplots`` that go to :meth:`Figure.subplots`;
#: the others go to :class:`~matplotlib.figure.Figure`.
_GRID_KEYS = frozenset(
    {"sharex", "sharey", "squeeze", "width_ratios", "height_ratios", "subplot_kw", "gridspec_kw"}
)
_UNIT = re.compile(r"\[[^\]]+\]")


def subplots(nrows: int = 1, ncols: int = 1, **kwargs: Any) -> tuple[Figure, Any]:
    """A new figure and its axes, as :func:`matplotlib.pyplot.subplots` takes
    them (``figsize``, ``layout``, ``sharex``, ...), without pyplot."""
    from matplotlib.figure import Figure

    grid = {k: v for k, v in kwargs.items() if k in _GRID_KEYS}
    fig = Figure(**{k: v for k, v in kwargs.items() if k not in _GRID_KEYS})
    return fig, fig.subplots(nrows, ncols, **grid)


def save(fig: Figure, path: Path) -> Path:
    """Lay out ``fig`` and write it to ``path`` (PNG, 110 dpi).

    Raises ``ValueError`` (and writes nothing) if an axis label has no unit
    in brackets or the figure labels no x or no y axis.
    """
    axes = [a for ax in fig.axes for a in (ax, *ax.child_axes)]
    labels = [(a.get_xlabel(), a.get_ylabel()) for a in axes]
    missing = [s for pair in labels for s in pair if s and not _UNIT.search(s)]
    if missing or not any(x for x, _ in labels) or not any(y for _, y in labels):
        raise ValueError(f"{path.name}: every axis needs a label with a [unit], got {labels}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def palette(names: Sequence[str]) -> dict[str, Any]:
    """One colour of the ``tab10`` cycle per name, in order."""
    import matplotlib

    cmap = matplotlib.colormaps["tab10"]
    return {n: cmap(i % 10) for i, n in enumerate(names)}

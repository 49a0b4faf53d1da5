"""Sweep files for ``encoder-ctrl sweep``: a base configuration and a grid,
samples or a random design in one TOML file, and the plot of a 1-D or 2-D
grid (the sweep itself is :func:`encoder_ctrl.sweep`)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from encoder_ctrl.config import SimConfig
from encoder_ctrl.sweeps import metric_names, random_design, sweep

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["SweepSpec", "load_sweep", "plot_sweep"]


# ---------------------------------------------------------------- sweep files

_FILE_KEYS = ("base", "base_file", "grid", "samples", "design", "seeds", "metric")


def _flatten(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"controller": {"error_pole": [...]}}`` as ``{"controller.error_pole": [...]}``."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(_flatten(value, f"{name}."))
        else:
            out[name] = value
    return out


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """A sweep read from a ``SWEEP.toml`` (see :func:`load_sweep`)."""

    base: SimConfig
    grid: dict[str, list[Any]] | None
    samples: list[dict[str, Any]] | None
    seeds: int | list[int] | None
    metric: str

    def run(self, **kwargs: Any) -> pd.DataFrame:
        """:func:`sweep` of this spec (``executor``, ``threads``, ``progress``)."""
        return sweep(self.base, self.grid, self.samples, self.seeds, **kwargs)


def load_sweep(path: Any) -> SweepSpec:
    """Read a sweep file: a base configuration and a grid or design.

    Keys (all optional): ``[base]`` (a :class:`SimConfig` table; default the
    paper preset) or ``base_file`` (a configuration TOML, relative to the
    sweep file); ``[grid]`` (``"controller.error_pole" = [...]`` or nested
    tables); ``[[samples]]`` (one table per run); ``[design]`` (a
    :func:`random_design`: ``n``, ``seed``, ``log``, ``[design.ranges]``);
    ``seeds`` (an int or a list); ``metric`` (the plotted metric, default
    ``rms_error_counts``). Unknown keys are refused by name.
    """
    import sys
    from pathlib import Path

    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib

    path = Path(path)
    try:
        with path.open("rb") as f:
            data = tomllib.load(f)
    except OSError as e:
        raise ValueError(f"sweep file {str(path)!r}: cannot read: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"sweep file {str(path)!r}: not valid TOML: {e}") from None
    unknown = [k for k in data if k not in _FILE_KEYS]
    if unknown:
        raise ValueError(
            f"sweep file {str(path)!r}: unknown key {unknown[0]!r} (keys: {', '.join(_FILE_KEYS)})"
        )
    if "base" in data and "base_file" in data:
        raise ValueError(f"sweep file {str(path)!r}: give base or base_file, not both")
    if "base_file" in data:
        base = SimConfig.from_toml(path.parent / str(data["base_file"]))
    elif "base" in data:
        if not isinstance(data["base"], Mapping):
            raise ValueError(f"sweep file {str(path)!r}: base must be a table")
        base = SimConfig.from_dict(data["base"])
    else:
        base = SimConfig.paper()
    grid = _flatten(data["grid"]) if isinstance(data.get("grid"), Mapping) else data.get("grid")
    samples = data.get("samples")
    if isinstance(samples, list):
        samples = [_flatten(s) if isinstance(s, Mapping) else s for s in samples]
    if "design" in data:
        design = data["design"]
        if not isinstance(design, Mapping):
            raise ValueError(f"sweep file {str(path)!r}: design must be a table")
        extra = [k for k in design if k not in ("n", "seed", "log", "ranges")]
        if extra:
            raise ValueError(
                f"sweep file {str(path)!r}: unknown key design.{extra[0]} (n, seed, log, ranges)"
            )
        if samples is not None:
            raise ValueError(f"sweep file {str(path)!r}: give samples or design, not both")
        samples = random_design(
            _flatten(design.get("ranges", {})),
            design.get("n", 0),
            seed=design.get("seed", 0),
            log=design.get("log", ()),
        )
    metric = data.get("metric", "rms_error_counts")
    if metric not in metric_names():
        raise ValueError(
            f"sweep file {str(path)!r}: metric must be one of {', '.join(metric_names())}, "
            f"got {metric!r}"
        )
    return SweepSpec(base, grid, samples, data.get("seeds"), metric)


def plot_sweep(frame: pd.DataFrame, grid: Sequence[str], metric: str, path: Any) -> bool:
    """A line plot (one grid field) or heat map (two) of ``metric``, averaged
    over seeds, saved to ``path``; ``False`` (nothing written) otherwise."""
    if len(grid) not in (1, 2):
        return False
    from encoder_ctrl._plotting import subplots

    mean = frame.groupby(list(grid), sort=False)[metric].mean()
    fig, ax = subplots(figsize=(6, 4.5), layout="constrained")
    if len(grid) == 1:
        ax.plot(mean.index, mean.to_numpy(), marker="o")
        ax.set_xlabel(grid[0])
        ax.set_ylabel(metric)
    else:
        table = mean.unstack(grid[1])
        image = ax.imshow(table.to_numpy(), origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(table.shape[1]), [f"{v:g}" for v in table.columns])
        ax.set_yticks(range(table.shape[0]), [f"{v:g}" for v in table.index])
        ax.set_xlabel(grid[1])
        ax.set_ylabel(grid[0])
        fig.colorbar(image, ax=ax, label=metric)
    ax.set_title(f"{metric} over {' x '.join(grid)}", fontsize=9)
    fig.savefig(path, dpi=120)
    return True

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


def _flatten(table: Mapping[str, Any], prefix: str = "", where: str = "") -> dict[str, Any]:
    """``{"controller": {"error_pole": [...]}}`` as ``{"controller.error_pole": [...]}``.

    A field set twice, by a dotted key and by a nested table
    (``"controller.error_pole" = [1.0]`` beside ``[grid.controller]
    error_pole = [2.0]``), is refused naming it."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        items = (
            _flatten(value, f"{name}.", where).items()
            if isinstance(value, Mapping)
            else [(name, value)]
        )
        for field, v in items:
            if field in out:
                raise ValueError(
                    f"{where}{field} is set twice (a dotted key and a nested table); give it once"
                )
            out[field] = v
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

    from encoder_ctrl.config import _read_side_file

    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise ValueError(f"sweep file {str(path)!r}: cannot read: {e.strerror}") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        raise ValueError(
            f"sweep file {str(path)!r}: not UTF-8 text (byte 0x{raw[e.start]:02x} on line {line})"
        ) from None
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"sweep file {str(path)!r}: not valid TOML: {e}") from None
    except RecursionError:
        raise ValueError(f"sweep file {str(path)!r}: nested too deeply") from None
    unknown = [k for k in data if k not in _FILE_KEYS]
    if unknown:
        raise ValueError(
            f"sweep file {str(path)!r}: unknown key {unknown[0]!r} (keys: {', '.join(_FILE_KEYS)})"
        )
    where = f"sweep file {str(path)!r}: "
    if "base" in data and "base_file" in data:
        raise ValueError(
            f"{where}give base or base_file, not both (to change a setting of the base "
            "file's configuration, give it one value in [grid])"
        )
    if isinstance(data.get("base"), Mapping) and "base_file" in data["base"]:
        raise ValueError(
            f"{where}base.base_file: base_file is a key of the sweep file itself, written "
            "above any table, in place of [base] (to change a setting of its "
            "configuration, give it one value in [grid])"
        )
    if "base_file" in data:
        name = data["base_file"]
        if not isinstance(name, str) or not name:
            raise ValueError(f"{where}base_file must be a file name, got {name!r}")
        try:
            base = SimConfig.from_toml(path.parent / name)
        except OSError as e:
            import os

            reason = os.strerror(e.errno) if e.errno else str(e)
            raise ValueError(
                f"{where}base_file {name!r}: cannot read {str(path.parent / name)!r}: {reason}"
            ) from None
        except (ValueError, TypeError) as e:
            raise type(e)(f"{where}base_file {name!r}: {e}") from None
    elif "base" in data:
        if not isinstance(data["base"], Mapping):
            raise ValueError(f"{where}base must be a table")
        try:  # a sampled reference's side file, relative to the sweep file
            base = SimConfig.from_dict(_read_side_file(dict(data["base"]), path.parent))
        except (ValueError, TypeError) as e:
            raise type(e)(f"{where}base.{e}") from None
    else:
        base = SimConfig.paper()
    grid = (
        _flatten(data["grid"], where=f"{where}grid.")
        if isinstance(data.get("grid"), Mapping)
        else data.get("grid")
    )
    samples = data.get("samples")
    if isinstance(samples, list):
        samples = [
            _flatten(s, where=f"{where}samples[{i}].") if isinstance(s, Mapping) else s
            for i, s in enumerate(samples)
        ]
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
            _flatten(design.get("ranges", {}), where=f"{where}design.ranges."),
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


def _label(value: Any) -> str:
    """A grid value as a tick label: numbers ``%g``, anything else as written."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return f"{value:g}"
    return str(value)


def plot_sweep(frame: pd.DataFrame, grid: Sequence[str], metric: str, path: Any) -> bool:
    """A line plot (one grid field) or heat map (two) of ``metric``, averaged
    over seeds, saved to ``path``; ``False`` (nothing written) otherwise.

    A grid of numbers is plotted against its values; a grid of anything else
    (kinds, lists) against its points in order, labelled with the values."""
    if len(grid) not in (1, 2):
        return False
    from encoder_ctrl._plotting import subplots

    def numeric(name: str) -> bool:
        return all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in frame[name].tolist()
        )

    # Values that are not hashable (lists) are grouped by their text.
    keys = frame[list(grid)].apply(
        lambda col: col.map(lambda v: repr(v) if isinstance(v, (list, dict)) else v)
    )
    table_frame = keys.assign(**{metric: frame[metric]})
    mean = table_frame.groupby(list(grid), sort=False)[metric].mean()
    fig, ax = subplots(figsize=(6, 4.5), layout="constrained")
    if len(grid) == 1:
        if numeric(grid[0]):
            ax.plot(mean.index, mean.to_numpy(), marker="o")
        else:
            ax.plot(range(mean.size), mean.to_numpy(), marker="o")
            ax.set_xticks(range(mean.size), [_label(v) for v in mean.index])
        ax.set_xlabel(grid[0])
        ax.set_ylabel(metric)
    else:
        table = mean.unstack(grid[1])
        image = ax.imshow(table.to_numpy(), origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(table.shape[1]), [_label(v) for v in table.columns])
        ax.set_yticks(range(table.shape[0]), [_label(v) for v in table.index])
        ax.set_xlabel(grid[1])
        ax.set_ylabel(grid[0])
        fig.colorbar(image, ax=ax, label=metric)
    ax.set_title(f"{metric} over {' x '.join(grid)}", fontsize=9)
    fig.savefig(path, dpi=120)
    return True

"""The whole identification: fits of the experiments, report, TOML and Stribeck plot."""

from __future__ import annotations

import dataclasses as dc
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from encoder_ctrl.identify._common import Array, IdentificationWarning
from encoder_ctrl.identify.dynamics import InertiaFit, RippleFit, fit_inertia
from encoder_ctrl.identify.experiments import IdentificationData
from encoder_ctrl.identify.friction import (
    PARAM_NAMES,
    FrictionFit,
    fit_friction,
    standstill_threshold,
)
from encoder_ctrl.identify.presliding import PreslidingFit, fit_presliding

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from encoder_ctrl.config import SimConfig

__all__ = ["Identification", "identify", "stribeck_figure"]

#: Files :meth:`Identification.write` puts in its directory.
OUTPUTS = ("nominal.toml", "stribeck.png", "report.txt")
_TABLE = ("inertia", *PARAM_NAMES)
_LABELS = {
    "inertia": "M [kg m^2]",
    "viscous": "B [N m s/rad]",
    "coulomb": "Fc [N m]",
    "static": "Fs [N m]",
    "stribeck": "Ft [s^2/rad^2]",
}


@dc.dataclass(frozen=True)
class Identification:
    """Friction (with ``M`` attached when measured), ripple and inertia fits,
    and the ``(velocity, torque)`` samples the friction was fitted to; from
    experiments also the commanded velocities of the ``runs`` and those
    ``dropped`` as not smooth, and ``setup``: the estimator, speeds and
    torque limit they ran with, in words."""

    friction: FrictionFit
    velocity: Array
    torque: Array
    ripple: RippleFit | None = None
    inertia: InertiaFit | None = None
    breakaway: Array = dc.field(default_factory=lambda: np.empty(0))
    truth: dict[str, float] | None = None
    dropped: Array = dc.field(default_factory=lambda: np.empty(0))
    runs: int = 0
    setup: str = ""
    presliding: PreslidingFit | None = None

    @property
    def kind(self) -> str:
        """The friction kind identified: ``"lugre"`` with a presliding fit, else ``"static"``."""
        return "static" if self.presliding is None else "lugre"

    def to_toml(self) -> str:
        """The controller's nominal parameters (``FrictionFit.to_toml``); with
        a presliding fit ``[controller.nominal]`` is of kind ``"lugre"`` and
        carries ``bristle_stiffness`` and ``bristle_damping`` (the controller
        uses the static part; the section describes the joint whole)."""
        if self.presliding is None:
            return self.friction.to_toml()
        import tomli_w

        controller: dict[str, Any] = {}
        if self.friction.inertia is not None:
            controller["inertia"] = self.friction.inertia
        controller["nominal"] = {
            "kind": "lugre",
            **self.friction.values(),
            **self.presliding.values(),
        }
        return tomli_w.dumps({"controller": controller})

    def apply(self, config: SimConfig) -> SimConfig:
        """``config`` with the identified controller model.

        ``controller.nominal`` takes the fitted ``viscous, coulomb, static,
        stribeck`` (the section's other fields, its kind included, are kept;
        a configuration without one gets a ``"static"`` section), and
        ``controller.inertia`` the fitted ``M`` when it was measured.
        Everything else of ``config`` (plant, encoder, estimator, reference,
        period, the controller's gains and limits) is unchanged.
        """
        from encoder_ctrl.config import FrictionConfig, SimConfig

        if not isinstance(config, SimConfig):
            raise TypeError(
                f"Identification.apply: config must be a SimConfig, got {type(config).__name__}"
            )
        base = config.controller.nominal
        if base is None:
            base = FrictionConfig(kind="static")
        nominal = base.replace(**self.friction.values())
        changes: dict[str, Any] = {"nominal": nominal}
        if self.friction.inertia is not None:
            changes["inertia"] = self.friction.inertia
        result: SimConfig = config.replace(controller=config.controller.replace(**changes))
        return result

    def values(self) -> dict[str, float]:
        """``inertia`` (when measured), the four friction coefficients and,
        with a presliding fit, ``bristle_stiffness`` and ``bristle_damping``."""
        out = self.friction.values()
        if self.friction.inertia is not None:
            out = {"inertia": self.friction.inertia, **out}
        if self.presliding is not None:
            out.update(self.presliding.values())
        return out

    def relative_errors(self, truth: dict[str, float] | None = None) -> dict[str, float]:
        """``fitted / true - 1`` of each value present in both."""
        truth = self.truth if truth is None else truth
        if truth is None:
            raise ValueError("Identification.relative_errors: the true values are not known")
        return {k: v / truth[k] - 1 for k, v in self.values().items() if truth.get(k)}

    def table(self, paper: dict[str, float] | None = None) -> list[tuple[str, ...]]:
        """Rows ``(name, fitted, +-stderr[, true][, paper])`` as strings."""
        rows = []
        for k in _TABLE:
            if k == "inertia":
                if self.inertia is None:
                    continue
                value, err = self.inertia.inertia, self.inertia.stderr
            else:
                value, err = getattr(self.friction.params, k), self.friction.stderr[k]
            row = [_LABELS[k], f"{value:.4g}", f"{err:.2g}"]
            if self.truth is not None:
                row.append(f"{self.truth[k]:.4g}")
            if paper is not None:
                row.append(f"{paper[k]:.4g}")
            rows.append(tuple(row))
        return rows

    def report(self) -> str:
        """A short plain-text report: the fits, their errors, the warnings."""
        parts = [f"friction kind: {self.kind}", self.friction.report()]
        if self.presliding is not None:
            parts.append(self.presliding.report())
        if self.setup:
            parts.append(self.setup)
        if self.runs:
            line = f"constant-velocity runs: {self.runs - self.dropped.size} of {self.runs} smooth"
            if self.dropped.size:
                line += (
                    "; dropped (the velocity loop stick-slips): "
                    + ", ".join(f"{v:.3g}" for v in self.dropped)
                    + " rad/s"
                )
            parts.append(line)
        if self.breakaway.size:
            b = np.abs(self.breakaway[np.isfinite(self.breakaway)])
            if b.size:
                parts.append(
                    f"breakaway: mean |tau| {np.mean(b):.4g} N m over {b.size} ramps "
                    f"(fit Fc + Fs = {self.friction.params.breakaway:.4g} N m)"
                )
        if self.inertia is not None:
            parts.append(self.inertia.report())
        if self.ripple is not None:
            parts.append(self.ripple.report())
        if self.truth is not None:
            errs = self.relative_errors()
            parts.append(
                "against the simulated plant: "
                + ", ".join(f"{k} {100 * e:+.2f} %" for k, e in errs.items())
            )
        return "\n".join(parts) + "\n"

    def write(self, out_dir: str | Path) -> list[Path]:
        """Write ``nominal.toml``, ``stribeck.png`` and ``report.txt`` into ``out_dir``.

        Each is written whole to a temporary file there first and the three
        are renamed into place only when all are written: a failure (a full
        disk) leaves none of them behind, and raises its ``OSError``.
        """
        import os
        import tempfile

        from encoder_ctrl._plotting import save

        if isinstance(out_dir, str) and not out_dir:
            raise ValueError("Identification.write: out_dir must be a directory name, got ''")
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = [out / name for name in OUTPUTS]
        temps: list[Path] = []
        try:
            for path in paths:
                fd, name = tempfile.mkstemp(
                    dir=out, prefix=f".{path.stem}.tmp-", suffix=path.suffix
                )
                os.close(fd)
                temps.append(Path(name))
            temps[0].write_text(self.to_toml(), encoding="utf-8")
            save(stribeck_figure(self), temps[1])
            temps[2].write_text(self.report(), encoding="utf-8")
            umask = os.umask(0)
            os.umask(umask)
            for tmp, path in zip(temps, paths):
                os.chmod(tmp, 0o666 & ~umask)
                os.replace(tmp, path)
        finally:
            for tmp in temps:
                if tmp.exists():
                    tmp.unlink()
        return paths


def identify(data: IdentificationData, *, separate: bool = True) -> Identification:
    """Fit friction (the breakaway torques as samples of its limit at
    ``v -> 0``), inertia and ripple to ``data``, and the bristles
    (:func:`fit_presliding`) when ``data`` carry presliding experiments. A
    torque-step experiment that cannot be fitted leaves the friction fit
    standing, with a warning; a presliding fit that is refused (no
    presliding: a static-friction joint) is an :class:`IdentificationWarning`
    naming the reason, and the identification stays of the static kind."""
    used = data.fit_breakaway
    brk = used[np.isfinite(used)]
    if used.size and brk.size < used.size:
        warnings.warn(
            f"identify: {used.size - brk.size} breakaway ramps never moved the joint",
            IdentificationWarning,
            stacklevel=2,
        )
    if data.velocity.size == 0:
        est = data.config.estimator
        hint = "another estimator"
        if est.kind == "kalman":
            cfg = data.config
            hint = (
                "another estimator, or a Kalman filter sized for this joint: "
                f"suggest_kalman(2 * pi / {cfg.encoder.pulses_per_rev}, {cfg.period:g})"
                ".config() "
                f"(accel_noise here is {est.accel_noise:g}, sized for the paper's joint)"
            )
        raise ValueError(
            f"identify: none of the {data.command.size} constant-velocity runs was smooth (the "
            "velocity loop stick-slips or oscillates at every speed with the loop's estimator, "
            f"estimator.kind = {est.kind!r}): there is no sliding friction to fit; try other "
            f"speeds (speeds=, min_speed=) or {hint}"
        )
    # The four ramps per direction start a quarter ripple period apart, so
    # the ripple cancels in their mean; the ramp's detection lag is ~1e-3.
    fit = fit_friction(data.velocity, data.torque, breakaway=brk, separate=separate)
    inertia = None
    if data.step_position:
        try:
            inertia = fit_inertia(data.step_position, data.step_torque, data.period, fit.params)
        except ValueError as e:
            warnings.warn(
                f"identify: the inertia is not identified ({e}); the friction fit stands, "
                "controller.inertia keeps its value",
                IdentificationWarning,
                stacklevel=2,
            )
        else:
            fit = fit.with_inertia(inertia.inertia)
    ripple = data.ripple
    if ripple is not None and not ripple.detected:
        warnings.warn(
            "identify: the ripple (position-dependent friction) is not identified: "
            + ripple.report(),
            IdentificationWarning,
            stacklevel=2,
        )
    presliding = None
    if data.presliding is not None:
        try:
            presliding = fit_presliding(
                data.presliding,
                fit.params,
                fit.inertia if fit.inertia is not None else data.config.plant.inertia,
                ripple=ripple if ripple is not None and ripple.detected else None,
            )
        except ValueError as err:
            warnings.warn(
                f"identify: the presliding (LuGre bristles) is not identified: {err}",
                IdentificationWarning,
                stacklevel=2,
            )
    return Identification(
        friction=fit,
        velocity=data.velocity,
        torque=data.torque,
        ripple=ripple,
        inertia=inertia,
        breakaway=data.breakaway,
        truth=dict(data.truth),
        dropped=data.command[~data.smooth],
        runs=int(data.command.size),
        presliding=presliding,
        setup="\n".join(x for x in (_setup(data), data.breakaway_note) if x),
    )


def _setup(data: IdentificationData) -> str:
    """The experiments' estimator, speeds and torque limit, in words."""
    cfg = data.config
    est = cfg.estimator
    keep = ("min_pulses", "rel_accuracy", "max_steps") if est.kind == "backward" else None
    fields = {
        k: v
        for k, v in est.to_dict().items()
        if k != "kind" and v is not None and (keep is None or k in keep)
    }
    shown = ", ".join(f"{k} = {v}" for k, v in fields.items())
    speeds = np.abs(data.command)
    limit = cfg.controller.torque_limit
    line = (
        f"experiments: the loop's estimator estimator.kind = {est.kind!r} ({shown}) at "
        f"T = {cfg.period:g} s, R = 2 pi / {cfg.encoder.pulses_per_rev}; speeds "
        f"{float(np.min(speeds)):.4g} to {float(np.max(speeds)):.4g} rad/s; torque limit "
        + ("none" if limit is None else f"{limit:g} N m")
    )
    if data.unmeasurable.size:
        line += (
            "; the estimator does not measure "
            + ", ".join(f"{v:.3g}" for v in data.unmeasurable)
            + " rad/s"
        )
    return line


def draw_stribeck(ax: Axes, ident: Identification, *, max_points: int = 5000) -> None:
    """Data and fit of both directions on ``ax``: ``|tau|`` against ``|v|``, log speed."""
    v, tau = ident.velocity, ident.torque
    moving = v != 0
    v, tau = v[moving], tau[moving]
    if v.size > max_points:
        pick = np.linspace(0, v.size - 1, max_points).astype(int)
        v, tau = v[pick], tau[pick]
    u = np.abs(v)
    lo, hi = max(float(np.min(u)), 1e-9) / 2, float(np.max(u)) * 1.5
    grid = np.geomspace(lo, hi, 300)
    for sign, name, colour, mark in ((1.0, "positive", "C0", "o"), (-1.0, "negative", "C1", "x")):
        sel = np.sign(v) == sign
        if np.any(sel):
            ax.plot(
                u[sel], sign * tau[sel], mark, ms=5, mfc="none", color=colour, label=f"data, {name}"
            )
        sub = ident.friction.by_direction.get(name)
        if sub is not None:
            ax.plot(
                grid,
                sign * sub.predict(sign * grid),
                "--",
                lw=1,
                color=colour,
                label=f"fit, {name} only",
            )
    ax.plot(grid, ident.friction.predict(grid), "-", color="k", lw=1.5, label="fit, both")
    brk = np.abs(ident.breakaway[np.isfinite(ident.breakaway)])
    if brk.size:
        ax.plot(np.full(brk.size, lo), brk, "k^", ms=5, label="breakaway (at left edge)")
    ax.set_xscale("log")
    ax.set(xlabel="speed |v| [rad/s]", ylabel="friction torque |tau| [N m]")
    ax.legend(fontsize=8)


def stribeck_figure(ident: Identification, title: str | None = None) -> Figure:
    """The Stribeck plot of an identification, as a matplotlib figure."""
    from encoder_ctrl._plotting import subplots

    fig, ax = subplots(figsize=(7, 4.5))
    draw_stribeck(ax, ident)
    p = ident.friction.params
    ax.set_title(
        title
        or f"Stribeck map: B = {p.viscous:.3g}, Fc = {p.coulomb:.3g}, Fs = {p.static:.3g}, "
        f"Ft = {p.stribeck:.3g}"
    )
    return fig


#: :func:`from_samples`: samples per block mean, by default ...
BLOCK = 50
#: ... for a log of at least this many samples (a shorter one is taken as
#: samples of the map, one per speed: no blocks, standstill only at v = 0).
MIN_LOG = 20 * BLOCK
#: ... and a block is steady when its velocity's standard deviation is at
#: most this fraction of its mean (a block across a change of speed is not).
BLOCK_STEADY = 0.1


def block_means(
    velocity: Any, torque: Any, block: int, standstill: float
) -> tuple[Array, Array, int]:
    """Means of ``velocity`` and ``torque`` over consecutive blocks of
    ``block`` samples, keeping the blocks wholly above ``standstill`` in one
    direction and steady (``BLOCK_STEADY``). Returns the means and the
    number of samples in dropped blocks."""
    from encoder_ctrl.identify._common import finite_array

    v = finite_array(velocity, "from_samples", "velocity")
    tau = finite_array(torque, "from_samples", "torque")
    if v.size != tau.size:
        raise ValueError(
            f"from_samples: velocity and torque must have the same length, got {v.size} "
            f"and {tau.size}"
        )
    n = (v.size // block) * block
    vb, tb = v[:n].reshape(-1, block), tau[:n].reshape(-1, block)
    mv = vb.mean(axis=1)
    one_way = np.all(np.abs(vb) > standstill, axis=1) & (
        np.all(vb > 0, axis=1) | np.all(vb < 0, axis=1)
    )
    steady = vb.std(axis=1) <= BLOCK_STEADY * np.abs(mv)
    keep = one_way & steady
    return mv[keep], tb.mean(axis=1)[keep], int(v.size - block * np.count_nonzero(keep))


def from_samples(
    velocity: Any,
    torque: Any,
    *,
    separate: bool = True,
    standstill: float | None = None,
    breakaway: Any = None,
    block: int | None = None,
) -> Identification:
    """Identification of friction alone from raw samples of a log (in time order).

    ``standstill`` [rad/s]: samples with ``|v|`` at most this are taken as
    standstill and left out; default ``standstill_threshold`` of the
    velocity (five times its noise; 0 for a noiseless velocity). The report
    states the threshold used. ``block``: the fit takes the means of
    consecutive blocks of this many samples (default ``BLOCK``), each
    wholly sliding one way and steady (velocity spread within
    ``BLOCK_STEADY`` of its mean): the noise averages down, a vibration
    faster than a block averages out, the blocks are nearly independent (so
    the standard errors hold) and the samples of a change of speed, where
    inertia and not friction takes the torque, are left out; 1
    fits the samples themselves. A log shorter than ``MIN_LOG`` samples
    is taken as samples of the map (one per speed): by default no blocks and
    standstill only at ``v = 0``. ``breakaway``: measured breakaway torques,
    fitted as the map's limit at ``v -> 0``.
    """
    from encoder_ctrl.identify._common import check_int

    n = int(np.size(velocity))
    log = n >= MIN_LOG
    if standstill is None:
        still = standstill_threshold(velocity) if log else 0.0
    else:
        still = standstill
    if block is None:
        block = BLOCK if log else 1
    if check_int(block, "from_samples", "block", low=1, high=10**9) == 1:
        fit = fit_friction(
            velocity, torque, separate=separate, standstill=still, breakaway=breakaway
        )
        v_fit, t_fit = velocity, torque
    else:
        v_fit, t_fit, dropped = block_means(velocity, torque, block, still)
        if v_fit.size == 0:
            raise ValueError(
                f"from_samples: no block of {block} samples is steady sliding (all above the "
                f"standstill threshold {still:.4g} rad/s, one way, velocity spread within "
                f"{100 * BLOCK_STEADY:g} %): give a shorter block, or block=1"
            )
        fit = fit_friction(v_fit, t_fit, separate=separate, standstill=still, breakaway=breakaway)
        fit = dc.replace(fit, n_standstill=dropped, block=block)
    return Identification(
        friction=fit,
        velocity=np.asarray(v_fit, dtype=np.float64).reshape(-1),
        torque=np.asarray(t_fit, dtype=np.float64).reshape(-1),
    )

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
from encoder_ctrl.identify.friction import PARAM_NAMES, FrictionFit, fit_friction
from encoder_ctrl.identify.presliding import PreslidingFit, fit_presliding

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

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
    ``dropped`` as not smooth."""

    friction: FrictionFit
    velocity: Array
    torque: Array
    ripple: RippleFit | None = None
    inertia: InertiaFit | None = None
    breakaway: Array = dc.field(default_factory=lambda: np.empty(0))
    truth: dict[str, float] | None = None
    dropped: Array = dc.field(default_factory=lambda: np.empty(0))
    runs: int = 0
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
    """Fit friction, inertia and ripple to ``data`` (breakaway torques: a
    check), and the bristles (:func:`fit_presliding`) when ``data`` carry
    presliding experiments; a presliding fit that is refused (no presliding:
    a static-friction joint) is an :class:`IdentificationWarning` naming the
    reason, and the identification stays of the static kind."""
    brk = data.breakaway[np.isfinite(data.breakaway)]
    if data.breakaway.size and brk.size < data.breakaway.size:
        warnings.warn(
            f"identify: {data.breakaway.size - brk.size} breakaway ramps never moved the joint",
            IdentificationWarning,
            stacklevel=2,
        )
    # The breakaway torques are a check, not data of the fit: they carry the
    # ripple at the rest position and the ramp's detection lag.
    fit = fit_friction(data.velocity, data.torque, separate=separate)
    inertia = None
    if data.step_position:
        inertia = fit_inertia(data.step_position, data.step_torque, data.period, fit.params)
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
    )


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


def from_samples(velocity: Any, torque: Any, *, separate: bool = True) -> Identification:
    """Identification of friction alone from raw samples (a log)."""
    fit = fit_friction(velocity, torque, separate=separate)
    return Identification(
        friction=fit,
        velocity=np.asarray(velocity, dtype=np.float64).reshape(-1),
        torque=np.asarray(torque, dtype=np.float64).reshape(-1),
    )

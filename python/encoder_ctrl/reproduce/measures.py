"""The measures taken on the runs: delay, roughness, per-run figures, eq. 6.

Pure functions of recorded runs or arrays; nothing here simulates or plots.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import numpy.typing as npt

from encoder_ctrl.simulation import SimResult

__all__ = [
    "Array",
    "bound_check",
    "measure_delay",
    "noise_without_jumps",
    "rms",
    "roughness",
    "run_metrics",
    "sliding_metrics",
]

Array = npt.NDArray[np.float64]

#: Length of a breakaway burst after the start and each reversal [s] (the
#: backward window caps at m = 200 steps, the joint breaks away 0.2-0.5 s on).
_BURST_S = 0.5


# ----------------------------------------------------------------- measures


def rms(x: npt.ArrayLike) -> float:
    """Root mean square."""
    return float(np.sqrt(np.mean(np.square(x))))


def measure_delay(
    t: Array, estimate: Array, truth: Array, max_lag: float, period: float
) -> tuple[float, float]:
    """Delay of ``estimate`` behind ``truth`` and the residual that remains.

    The delay is the lag ``d`` in ``[0, max_lag]`` that minimises
    ``RMS(estimate(t) - truth(t - d))`` (truth interpolated linearly), found
    on a grid of ``period`` and refined on a grid of ``period / 20``, over the
    samples at least ``max_lag`` after the start; the residual is that
    minimum RMS [same unit as the velocities].
    """

    # Compare only where every lag tried has truth to look back on.
    valid = t >= t[0] + max_lag + period
    if np.count_nonzero(valid) < 10:
        valid = np.ones_like(t, dtype=bool)
    tv, ev = t[valid], estimate[valid]

    def cost(d: float) -> float:
        return rms(ev - np.interp(tv - d, t, truth))

    coarse = np.arange(0.0, max_lag + period, period)
    best = coarse[int(np.argmin([cost(d) for d in coarse]))]
    fine = np.arange(max(0.0, best - period), best + period, period / 20)
    costs = [cost(d) for d in fine]
    i = int(np.argmin(costs))
    return float(fine[i]), float(costs[i])


def roughness(estimate: Array) -> float:
    """Noise of an estimate: the RMS of its sample-to-sample change [rad/s].

    What "smoother" means for a controller that differentiates nothing but
    feeds the estimate straight into the torque; unlike an error against the
    truth it does not mix in the lag or the window's averaging of a curving
    velocity (reported separately as the residual).
    """
    return rms(np.diff(estimate)) if len(estimate) > 1 else 0.0


def noise_without_jumps(estimate: Array, jumps: int) -> float:
    """:func:`roughness` with the ``jumps`` largest sample-to-sample changes
    left out (the steps at the motion's reversals, one per reversal, where the
    capped window restarts)."""
    steps = np.abs(np.diff(estimate))
    if jumps <= 0 or len(steps) <= jumps:
        return roughness(estimate)
    return rms(np.sort(steps)[:-jumps])


def run_metrics(result: SimResult, settle: float) -> dict[str, float]:
    """The per-run figures of the report.

    The delay is that of the velocity estimate behind the reference velocity
    (after ``settle`` seconds): in closed loop the true velocity is a train
    of stick-slip bursts, while "the estimate follows the reference with a
    delay" is the paper's statement (section 4).
    """
    m = result.metrics()
    keep = result.t >= settle
    delay, _ = measure_delay(
        result.t[keep],
        result.velocity_estimate[keep],
        result.ref_velocity[keep],
        0.5,
        result.period,
    )
    deflection = result.link_position - result.position
    link_acc = np.diff(result.link_velocity) / result.period
    return {
        "rms_error_rad": m["rms_error_rad"],
        "max_error_rad": m["max_error_rad"],
        "rms_error_counts": m["rms_error_counts"],
        "max_error_counts": m["max_error_counts"],
        "rms_velocity_error": m["rms_velocity_error"],
        "delay_s": delay,
        "closed_loop_delay_s": delay,
        "torque_chatter": m["rms_torque_step"],
        "link_vibration": rms(deflection),
        "peak_link_deflection": float(np.max(np.abs(deflection))),
        "link_acceleration_rms": rms(link_acc) if len(link_acc) else 0.0,
        "time_stuck": m["fraction_stuck"],
        "stick_slip_transitions": m["stick_slip_transitions"],
        **sliding_metrics(result),
    }


def sliding_metrics(result: SimResult) -> dict[str, float]:
    """Link deflection and torque chatter over the sliding samples only (the
    joint not stuck), and the share of the whole-run deflection's mean square
    that falls in the breakaway bursts (the first ``_BURST_S`` after the start
    and after each reversal of the reference velocity)."""
    deflection = result.link_position - result.position
    sliding = ~np.asarray(result.stuck, dtype=bool)
    steps = np.concatenate([[0.0], np.diff(result.torque)])
    rev = np.flatnonzero(np.diff(np.sign(result.ref_velocity)) != 0)
    burst = np.zeros(len(result.t), dtype=bool)
    for i in rev:
        burst |= (result.t >= result.t[i]) & (result.t < result.t[i] + _BURST_S)
    total = float(np.sum(np.square(deflection)))
    return {
        "sliding_link_vibration": rms(deflection[sliding]) if sliding.any() else 0.0,
        "sliding_torque_chatter": rms(steps[sliding]) if sliding.any() else 0.0,
        "burst_share_of_vibration": float(np.sum(np.square(deflection[burst])) / total)
        if total > 0
        else 0.0,
    }


def _bound_check_run(result: SimResult, resolution: float | None = None) -> dict[str, float]:
    """eq. 6 at every sample of a backward-estimator run, from the true
    positions; ``resolution`` (default the encoder's ``R``) is the ``R`` of the
    bound, ``R_w`` for an encoder with uneven edges (Remark 3)."""
    k = np.arange(1, len(result))
    j = result.window[1:]
    T = result.period
    R = result.resolution if resolution is None else resolution
    vbar = (result.position[k] - result.position[k - j]) / (j * T)
    err = np.abs(vbar - result.velocity_estimate[1:])
    bound = 2 * R / (j * T)
    return {
        "samples": float(len(k)),
        "violations": float(np.count_nonzero(err > bound)),
        "max_error_over_bound": float(np.max(err / bound)),
    }


def bound_check(results: Iterable[SimResult], resolution: float | None = None) -> dict[str, float]:
    """eq. 6 over several backward-estimator runs: samples and violations
    summed, the largest error as a fraction of the bound (``resolution`` as in
    the single-run check)."""
    bound = [_bound_check_run(r, resolution) for r in results]
    return {
        "samples": sum(b["samples"] for b in bound),
        "violations": sum(b["violations"] for b in bound),
        "max_error_over_bound": max(b["max_error_over_bound"] for b in bound),
    }

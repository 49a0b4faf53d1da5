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
    "MODE_BAND",
    "PEAK_SHARE",
    "TORQUE_JUMP",
    "noise_without_jumps",
    "peak_noise",
    "relative_bound",
    "reversal_metrics",
    "rms",
    "roughness",
    "run_metrics",
    "sliding_metrics",
    "switching",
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


def _after_reversals(result: SimResult, length: float) -> npt.NDArray[np.bool_]:
    """Samples within ``length`` seconds after a reversal of the reference
    velocity (the start counts as one: the joint starts at rest)."""
    rev = np.flatnonzero(np.diff(np.sign(result.ref_velocity)) != 0)
    near = np.zeros(len(result.t), dtype=bool)
    for i in (0, *rev):
        near |= (result.t >= result.t[i]) & (result.t < result.t[i] + length)
    return near


def reversal_metrics(result: SimResult, max_steps: int) -> dict[str, float]:
    """Near the reversals (the first :data:`_BURST_S` after the start and
    after each reversal of the reference velocity) against elsewhere: the
    share of samples whose window sits at its cap ``max_steps``, the RMS
    error of the velocity estimate against the true velocity, and the RMS
    tracking error."""
    near = _after_reversals(result, _BURST_S)
    far = ~near
    at_cap = np.asarray(result.window) >= max_steps
    v_err = result.velocity_estimate - result.velocity
    e = result.position - result.ref_position
    return {
        "window_s": _BURST_S,
        "at_cap_near": float(np.mean(at_cap[near])),
        "at_cap_elsewhere": float(np.mean(at_cap[far])),
        "velocity_error_near": rms(v_err[near]),
        "velocity_error_elsewhere": rms(v_err[far]),
        "tracking_error_near": rms(e[near]),
        "tracking_error_elsewhere": rms(e[far]),
    }


#: Share of the peak reference speed above which a sample is "at peak velocity".
PEAK_SHARE = 0.8


def peak_noise(result: SimResult) -> dict[str, float]:
    """The estimate's noise (:func:`roughness`) at peak velocity (reference
    speed at least :data:`PEAK_SHARE` of its peak) against the rest of the
    run away from the reversals; the noise of the measured position (the
    count against the true position, RMS, in counts) in the same two sets."""
    near = _after_reversals(result, _BURST_S)
    speed = np.abs(result.ref_velocity)
    peak = speed >= PEAK_SHARE * float(np.max(speed))
    rest = ~peak & ~near
    steps = np.concatenate([[0.0], np.diff(result.velocity_estimate)])
    quant = result.count - result.position / result.resolution
    return {
        "noise_at_peak": rms(steps[peak]),
        "noise_elsewhere": rms(steps[rest]),
        "position_noise_at_peak_counts": float(np.std(quant[peak])),
        "position_noise_elsewhere_counts": float(np.std(quant[rest])),
        "samples_at_peak": float(np.count_nonzero(peak)),
    }


def relative_bound(result: SimResult, min_pulses: int, max_steps: int) -> dict[str, float]:
    """eq. 9-12 at every sample of a backward-estimator run: the relative
    error ``|vbar - vhat| / |vhat|`` against ``2 / s_j`` (``s_j`` the pulses
    in the window; samples with ``s_j = 0`` have no relative error), the share
    of samples whose window sits at its cap ``max_steps`` and the share whose
    ``s_j`` falls short of ``min_pulses`` (where the relative accuracy asked
    for, ``2 / s``, is not met)."""
    k = np.arange(1, len(result))
    j = np.asarray(result.window[1:])
    T = result.period
    vbar = (result.position[k] - result.position[k - j]) / (j * T)
    vhat = result.velocity_estimate[1:]
    s_j = np.abs(result.count[k] - result.count[k - j])
    moving = s_j > 0
    rel = np.abs(vbar - vhat)[moving] / np.abs(vhat[moving])
    bound = 2.0 / s_j[moving]
    return {
        "samples": float(len(k)),
        "samples_with_pulses": float(np.count_nonzero(moving)),
        "violations": float(np.count_nonzero(rel > bound)),
        "max_error_over_bound": float(np.max(rel / bound)) if moving.any() else 0.0,
        "share_at_cap": float(np.mean(j >= max_steps)),
        "share_short_of_s": float(np.mean(s_j < min_pulses)),
    }


#: A torque step counted as a jump in :func:`switching`, [N m].
TORQUE_JUMP = 5.0


def switching(result: SimResult) -> dict[str, float]:
    """How a run's torque switches: the share of samples whose velocity
    estimate is exactly 0 (then ``sgn(0) = 0`` drops the nominal law's dry
    friction feed-forward, eq. 14 and 24) and the number of torque steps
    between periods larger than :data:`TORQUE_JUMP`."""
    steps = np.abs(np.diff(result.torque))
    return {
        "share_estimate_zero": float(np.mean(result.velocity_estimate == 0.0)),
        "torque_jumps": float(np.count_nonzero(steps > TORQUE_JUMP)),
    }


#: The flexible mode's band, as multiples of its locked-rotor frequency: wide
#: enough for the closed loop's shift of the mode (the differentiator's runs
#: peak near 150 Hz for an 80 Hz mode).
MODE_BAND = (0.5, 2.0)


def mode_band_vibration(result: SimResult, mode_hz: float) -> float:
    """Link vibration in the mode band during sliding [rad]: the spring
    deflection band-passed to :data:`MODE_BAND` times ``mode_hz`` (its
    spectrum zeroed outside the band), RMS over the samples where the joint
    slides. What "the arm vibrates" means on the flexible plant: energy at
    the mode while the joint moves, not the slow deflection of a stuck
    joint loaded by the torque (0 when it never slides)."""
    deflection = result.link_position - result.position
    sliding = ~np.asarray(result.stuck, dtype=bool)
    if not sliding.any() or len(deflection) < 4:
        return 0.0
    spectrum = np.fft.rfft(deflection - np.mean(deflection))
    f = np.fft.rfftfreq(len(deflection), result.period)
    lo, hi = MODE_BAND
    spectrum[(f < lo * mode_hz) | (f > hi * mode_hz)] = 0.0
    band = np.fft.irfft(spectrum, n=len(deflection))
    return rms(band[sliding])

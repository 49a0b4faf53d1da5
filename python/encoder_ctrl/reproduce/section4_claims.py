"""Verdicts on the section 4 statements the figures illustrate, and the
integrator check.

(9) the drive's differentiator at low speed, (10) larger errors after the
reversals because of the capped window, (11) larger noise at peak velocity,
(12) eq. 12's relative bound and how often the window's cap keeps it from
being met. Same record as :mod:`encoder_ctrl.reproduce.claims`; the
integrator check is the project's own (``source`` says so).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from encoder_ctrl.reproduce.claims import Claim

__all__ = [
    "differentiator_low_speed_claim",
    "integrator_check",
    "peak_noise_claim",
    "relative_bound_claim",
    "reversal_claim",
]


def _partly(parts: Sequence[bool]) -> str:
    if all(parts):
        return "holds"
    return "partly holds" if any(parts) else "does not hold"


def differentiator_low_speed_claim(estimation: Mapping[str, Mapping[str, float]]) -> Claim:
    """(9) ``estimation`` keyed by estimator (``backward``,
    ``differentiator``), each with ``rms_error`` against the truth and
    ``noise``: holds when the differentiator is worse in both; partly in one."""
    b, d = estimation["backward"], estimation["differentiator"]
    worse_error = d["rms_error"] > b["rms_error"]
    worse_noise = d["noise"] > b["noise"]
    return {
        "id": 9,
        "claim": "At low speed the drive's differentiator is not as good as the backward "
        "estimator.",
        "source": "paper, section 4.1: 'The velocity measurements provided by the motor "
        "drive is not as good as velocity estimates obtained using the proposed estimation "
        "method at low speeds.'",
        "criterion": "on the Fig. 5 slow motion (open loop, the encoder's counts), the "
        "differentiator's RMS error against the true mean velocity and its noise (RMS "
        "sample-to-sample change) both above the backward estimator's; one of the two: partly",
        "evidence": f"RMS error: differentiator {d['rms_error'] * 1e3:.3f} mrad/s, backward "
        f"{b['rms_error'] * 1e3:.3f} mrad/s ({d['rms_error'] / b['rms_error']:.2f}x); noise "
        f"{d['noise'] * 1e6:.2f} against {b['noise'] * 1e6:.2f} urad/s per sample "
        f"({d['noise'] / b['noise']:.2f}x).",
        "verdict": _partly((worse_error, worse_noise)),
    }


def reversal_claim(rev: Mapping[str, float], max_steps: int) -> Claim:
    """(10) ``rev`` from :func:`encoder_ctrl.reproduce.measures.reversal_metrics`
    on the paper run: holds when near the reversals the window is at its cap
    in a larger share of samples, the velocity estimate's error is larger
    and the tracking error is larger than elsewhere; partly for some."""
    cap = rev["at_cap_near"] > rev["at_cap_elsewhere"]
    vel = rev["velocity_error_near"] > rev["velocity_error_elsewhere"]
    track = rev["tracking_error_near"] > rev["tracking_error_elsewhere"]
    return {
        "id": 10,
        "claim": "After a reversal the velocity estimate and the tracking error are worse, "
        "because of the limited maximum backward step.",
        "source": "paper, section 4.2: 'As the robot joint reverses its moving direction, "
        "the actual velocity is close to zero, and the velocity estimation contains larger "
        "errors as shown in Fig. 7, due to the limited maximum backward step. The positional "
        "tracking error also increases as a result.'",
        "criterion": f"in the paper run, over the {rev['window_s']:g} s after the start and "
        f"each reversal against the rest: the window at its cap m = {max_steps} in a larger "
        "share of samples, a larger RMS error of the estimate against the true velocity, and "
        "a larger RMS tracking error; some of the three: partly",
        "evidence": f"window at its cap in {100 * rev['at_cap_near']:.0f} % of the samples "
        f"after a reversal, {100 * rev['at_cap_elsewhere']:.0f} % elsewhere; velocity error "
        f"{rev['velocity_error_near'] * 1e3:.2f} against "
        f"{rev['velocity_error_elsewhere'] * 1e3:.2f} mrad/s RMS; tracking error "
        f"{rev['tracking_error_near'] * 1e6:.1f} against "
        f"{rev['tracking_error_elsewhere'] * 1e6:.1f} urad RMS.",
        "verdict": _partly((cap, vel, track)),
    }


def peak_noise_claim(noise: Mapping[str, float]) -> Claim:
    """(11) ``noise`` from :func:`encoder_ctrl.reproduce.measures.peak_noise`
    on the paper run: holds when the estimate's noise at peak velocity is
    above its noise elsewhere (away from the reversals). The paper's cause,
    noise in the position measurement, is reported: the simulated encoder's
    only position noise is its quantisation, the same at every speed."""
    larger = noise["noise_at_peak"] > noise["noise_elsewhere"]
    return {
        "id": 11,
        "claim": "The velocity estimate is noisier at peak velocity.",
        "source": "paper, section 4.2: 'The relatively large velocity estimation noise at "
        "peak velocities in Fig. 7 is a direct result of the relatively large noise in the "
        "position measurement as shown in Fig. 6.'",
        "criterion": "in the paper run, the estimate's noise (RMS sample-to-sample change) "
        "where the reference speed is at least 80 % of its peak above that in the rest of "
        "the run away from the reversals",
        "evidence": f"noise {noise['noise_at_peak'] * 1e6:.2f} urad/s per sample at peak "
        f"velocity ({noise['samples_at_peak']:.0f} samples) against "
        f"{noise['noise_elsewhere'] * 1e6:.2f} elsewhere. The measured position's noise "
        f"(count against the true position) is {noise['position_noise_at_peak_counts']:.3f} "
        f"counts at peak and {noise['position_noise_elsewhere_counts']:.3f} elsewhere: the "
        "simulation's encoder has no noise beyond quantisation, so a larger noise at peak "
        "comes from the closed loop (stick-slip bursts at the highest speeds), not from the "
        "cause the paper gives.",
        "verdict": _holds(larger),
    }


def _holds(ok: bool) -> str:
    return "holds" if ok else "does not hold"


def relative_bound_claim(rel: Mapping[str, float], min_pulses: int, max_steps: int) -> Claim:
    """(12) ``rel`` from :func:`encoder_ctrl.reproduce.measures.relative_bound`
    on the paper run: holds when no sample's relative error exceeds
    ``2 / s_j`` (eq. 12); the share of samples at the cap, where ``s_j`` may
    fall short of ``s`` and the relative accuracy asked for is not met, is
    the informative part."""
    ok = rel["violations"] == 0
    return {
        "id": 12,
        "claim": "The relative error is bounded by 2/s_j, so s pulses give r = 2/s; the cap m "
        "limits how small r can be.",
        "source": "paper, section 2: 'r_j <= 2/s_j' (eq. 12), 'to limit the relative "
        "accuracy within r_j = 2 %, s_j = 100', and 'this constraint also sets a limit to the "
        "relative accuracy r_j, i.e. r_j cannot be arbitrarily small once m is chosen'",
        "criterion": "at every sample of the paper run with pulses in the window, "
        "|vbar - vhat| / |vhat| <= 2/s_j; reported: the share of samples at the cap and the "
        f"share with fewer than s = {min_pulses} pulses (relative accuracy not met)",
        "evidence": f"{rel['violations']:.0f} of {rel['samples_with_pulses']:.0f} samples "
        f"outside 2/s_j (largest {rel['max_error_over_bound']:.3f} of it; like eq. 6 this "
        f"holds by construction). The window sits at its cap m = {max_steps} in "
        f"{100 * rel['share_at_cap']:.0f} % of the samples, and "
        f"{100 * rel['share_short_of_s']:.0f} % have fewer than s pulses: there the relative "
        f"accuracy 2/s = {200 / min_pulses:.0f} % is not met.",
        "verdict": _holds(ok),
    }


def integrator_check(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The integrator study judged (project-derived): for each plant, the
    spread of the Taylor runs' RMS error over encoder phase is the yardstick;
    an RK4 row passes when its RMS error is within that spread of the Taylor
    run at phase 0 and its run completed. Returns ``verdict``, ``criterion``
    and ``rows`` (plant, integrator, departure, yardstick, passes)."""
    out: list[dict[str, Any]] = []
    for plant in dict.fromkeys(r["plant"] for r in rows):
        taylor = [r for r in rows if r["plant"] == plant and r["integrator"] == "taylor"]
        errs = [float(r["rms_error_counts"]) for r in taylor if not r.get("failed")]
        spread = max(errs) - min(errs)
        ref = next(float(r["rms_error_counts"]) for r in taylor if float(r["encoder.phase"]) == 0.0)
        for r in rows:
            if r["plant"] != plant or r["integrator"] == "taylor":
                continue
            departure = abs(float(r["rms_error_counts"]) - ref)
            out.append(
                {
                    "plant": plant,
                    "integrator": r["integrator"],
                    "rms_error_counts": float(r["rms_error_counts"]),
                    "departure_counts": departure,
                    "phase_spread_counts": spread,
                    "passes": not r.get("failed") and departure <= spread,
                }
            )
    return {
        "criterion": "project-derived: each RK4 run's RMS error within the spread of the "
        "Taylor runs' over encoder phase (what the closed loop moves by when only the edges "
        "move) of the Taylor run at phase 0",
        "rows": out,
        "verdict": "holds" if all(r["passes"] for r in out) else "does not hold",
    }

"""Walkthrough: your own joint, end to end.

A joint unlike the paper's: a 16384-count encoder read at 2 kHz, inertia
0.05 kg m^2, its own friction (B = 0.02 N m s/rad, Fc = 0.3 N m,
Fs = 0.15 N m, Ft = 200 s^2/rad^2), tracking a 0.02 rad sine at 0.2 Hz.

1. choose the estimator settings for the speed and delay budget;
2. describe the joint once and run the closed loop;
3. save the configuration as TOML and read it back;
4. plot the run;
5. compare with the PD baseline.

Run it as ``python walkthrough.py [output-directory]``; it writes
``walkthrough_run.png``, ``walkthrough_estimate.png`` and
``walkthrough.toml`` there (default: the working directory).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import encoder_ctrl as ec  # noqa: E402


def main(outdir: Path) -> dict[str, Any]:
    outdir.mkdir(parents=True, exist_ok=True)
    period = 1 / 2000  # 2 kHz
    resolution = ec.Encoder(16384).resolution  # R = 2 pi / N, not N

    # 1. Estimator settings. The sine's peak speed is A w = 0.025 rad/s; ask
    # for the relative bound down to 0.01 rad/s (40 % of it), within a 0.1 s lag.
    suggestion = ec.suggest_estimator(resolution, period, min_speed=0.01, max_delay=0.1)
    print(
        f"s = {suggestion.min_pulses} pulses, m = {suggestion.max_steps} steps: "
        f"at 0.01 rad/s the window is {suggestion.window} steps, the lag "
        f"{1e3 * suggestion.delay:.0f} ms, the bound {suggestion.bound:.4f} rad/s "
        f"({100 * suggestion.rel_error:.0f} %)"
    )

    # 2. The joint, described once: the controller's model defaults to it,
    # and a joint with its own friction has no position-dependent ripple.
    friction = ec.FrictionConfig(viscous=0.02, coulomb=0.3, static=0.15, stribeck=200.0)
    config = ec.SimConfig(
        encoder=ec.EncoderConfig(pulses_per_rev=16384),
        estimator=suggestion.config(),
        plant=ec.PlantConfig(inertia=0.05, friction=friction),
        controller=ec.ControllerConfig(kind="decomposition", **ec.scaled_gains(0.05, period)),
        reference=ec.ReferenceConfig(kind="sine", amplitude=0.02, frequency_hz=0.2),
        period=period,
        duration=10.0,
    )
    result = ec.simulate(config)
    metrics = result.metrics()
    print(
        f"decomposition: true RMS error {metrics['rms_error_counts']:.2f} counts, "
        f"max {metrics['max_error_counts']:.2f} counts"
    )

    # 3. TOML round trip: the file holds every setting.
    path = outdir / "walkthrough.toml"
    config.save_toml(path)
    again = ec.SimConfig.from_toml(path)
    assert again == config
    print(f"{path.name}: {len(path.read_text().splitlines())} lines, read back equal")

    # 4. Plots: the run, and the estimate with its certified bound.
    axes = result.plot()
    axes[0].figure.savefig(outdir / "walkthrough_run.png", dpi=80)
    encoder = ec.Encoder(16384)
    estimates = suggestion.estimator().process(encoder.counts(result.position))
    axes = estimates.plot(period=period, true_velocity=result.velocity)
    axes[0].figure.savefig(outdir / "walkthrough_estimate.png", dpi=80)

    # 5. The PD baseline on the same joint (one dotted-path change).
    pd_config = config.update({"controller.kind": "pd"})
    pd = ec.simulate(pd_config).metrics()
    print(
        f"PD: true RMS error {pd['rms_error_counts']:.2f} counts "
        f"({pd['rms_error_counts'] / metrics['rms_error_counts']:.1f} times the decomposition's)"
    )
    return {
        "suggestion": suggestion,
        "config": config,
        "metrics": metrics,
        "pd_metrics": pd,
        "result": result,
    }


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path.cwd())

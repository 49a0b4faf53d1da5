"""The reproduction's integrator study runs the integrators it names, and
their sub-steps visibly take effect on the flexible plant."""

from __future__ import annotations

from encoder_ctrl import SimConfig
from encoder_ctrl.reproduce.experiments import ENCODER_PHASES, SUBSTEPS, integrator_study


def test_integrator_study_varies_what_it_says() -> None:
    study = integrator_study(SimConfig.paper().replace(duration=2.5))
    flexible = {
        r["integrator"]: r["rms_error_counts"]
        for r in study["rows"]
        if r["plant"] == "flexible" and r["integrator"] != "taylor"
    }
    assert sorted(flexible) == sorted(f"rk4 {n}" for n in SUBSTEPS)
    # RK4's sub-steps take effect on the flexible plant (not all rows equal)
    assert len(set(flexible.values())) > 1, flexible
    phases = [r for r in study["rows"] if r["plant"] == "rigid" and r["integrator"] == "taylor"]
    assert [r["encoder.phase"] for r in phases] == list(ENCODER_PHASES)
    # the encoder phase takes effect: the yardstick is not zero
    assert len({r["rms_error_counts"] for r in phases}) == len(ENCODER_PHASES)
    assert study["counts_part_s"]["flexible"]["5"] is not None

"""The reproduction's sub-step study runs the integrator whose sub-steps it varies."""

from __future__ import annotations

from encoder_ctrl import SimConfig
from encoder_ctrl.reproduce.experiments import SUBSTEPS, substep_study


def test_substep_study_varies_the_rk4_sub_steps() -> None:
    """The Taylor integrator has no sub-steps: the study takes RK4, and its
    sub-steps visibly take effect."""
    study = substep_study(SimConfig.paper().replace(duration=2.5))
    flexible = {
        r["plant.integrator.substeps"]: r["rms_error_counts"]
        for r in study["rows"]
        if r["plant"] == "flexible" and r["estimator.kind"] == "backward"
    }
    assert sorted(flexible) == sorted(SUBSTEPS)
    assert len(set(flexible.values())) == len(SUBSTEPS), flexible

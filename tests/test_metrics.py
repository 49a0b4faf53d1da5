"""SimResult.metrics(): the core's summary of every step, whatever is recorded.

The references here are transcriptions of the definitions in
``SimResult.metrics`` from the records, with ``math.fsum`` (the correctly
rounded sum) for the sums of squares.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from encoder_ctrl import (
    EstimatorConfig,
    FlexibleConfig,
    PlantConfig,
    SimConfig,
    SimResult,
    Simulation,
)
from encoder_ctrl.simulation import WindowAtCapWarning

STEPS = 8000
RECORDINGS: list[str | int] = ["all", "none", 1, 7, 1000, STEPS, STEPS + 1]
FLEXIBLE = SimConfig.paper().replace(plant=PlantConfig(flexible=FlexibleConfig()))
CONFIGS = {
    "paper": SimConfig.paper(),
    "flexible": FLEXIBLE,
    "kalman": SimConfig.paper().replace(estimator=EstimatorConfig(kind="kalman")),
}


def _bits(metrics: dict[str, float]) -> dict[str, int]:
    return {k: int(np.float64(v).view(np.int64)) for k, v in metrics.items()}


def _run(config: SimConfig, record: str | int, steps: int = STEPS) -> SimResult:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WindowAtCapWarning)
        return Simulation(config).run(steps=steps, record=record)


def _reference(r: SimResult) -> dict[str, float]:
    """The metrics from the records: numpy for the arrays, fsum for the sums."""

    def rms(x: np.ndarray) -> float:
        return math.sqrt(math.fsum(np.square(x).tolist()) / len(x))

    n = len(r)
    true_error = r.position - r.ref_position
    stuck = r.stuck.astype(bool)
    return {
        "rms_error_rad": rms(true_error),
        "max_error_rad": float(np.max(np.abs(true_error))),
        "rms_error_counts": rms(true_error) / r.resolution,
        "max_error_counts": float(np.max(np.abs(true_error))) / r.resolution,
        "rms_measured_error_counts": rms(r.error) / r.resolution,
        "max_measured_error_counts": float(np.max(np.abs(r.error))) / r.resolution,
        "rms_velocity_error": rms(r.velocity_estimate - r.velocity),
        "rms_torque_step": rms(np.diff(r.torque)) if n > 1 else 0.0,
        "fraction_stuck": float(np.count_nonzero(stuck)) / n,
        "stick_slip_transitions": float(np.count_nonzero(stuck[:-1] & ~stuck[1:])),
        "rms_link_deflection": rms(r.link_position - r.position),
    }


@pytest.fixture(scope="module")
def runs() -> dict[str, dict[str | int, SimResult]]:
    return {name: {rec: _run(c, rec) for rec in RECORDINGS} for name, c in CONFIGS.items()}


@pytest.mark.parametrize("name", list(CONFIGS))
def test_metrics_are_bit_identical_whatever_is_recorded(
    runs: dict[str, dict[str | int, SimResult]], name: str
) -> None:
    by_record = runs[name]
    want = _bits(by_record["all"].metrics())
    for record, result in by_record.items():
        assert result.steps == STEPS
        assert _bits(result.metrics()) == want, record
    assert len(by_record["none"]) == 0 and len(by_record[STEPS]) == 1
    # The columns alone (no run summary) give the same figures.
    full = by_record["all"]
    alone = SimResult.from_columns(full.columns(), full.resolution, full.period)
    assert alone.summary is None
    assert _bits(alone.metrics()) == want


@pytest.mark.parametrize("name", list(CONFIGS))
def test_metrics_against_the_records(
    runs: dict[str, dict[str | int, SimResult]], name: str
) -> None:
    """Within 2 ulps of the transcription: the core's compensated sum is
    within an ulp of fsum's, the division and the root add at most one each
    on either side. Maxima and counts are exact."""
    full = runs[name]["all"]
    got, want = full.metrics(), _reference(full)
    assert got.keys() == want.keys()
    for k, v in want.items():
        if k.startswith("rms_"):
            assert abs(got[k] - v) <= 2 * np.spacing(v), (k, got[k], v)
        else:
            assert got[k] == v, k
    # No figure is trivially 0 where the run makes it move.
    assert want["rms_velocity_error"] > 0 and want["rms_torque_step"] > 0
    assert 0 < want["fraction_stuck"] < 1 and want["stick_slip_transitions"] > 10
    assert (want["rms_link_deflection"] > 0) == (name == "flexible")


def test_the_paper_preset_keeps_its_figure() -> None:
    assert Simulation().run(seconds=8.0, record="none").metrics()["rms_error_counts"] == (
        10.283725236454757
    )


@pytest.mark.parametrize("cut", [1, 1023, 1024, 3000, 7999])
def test_continued_runs_join_bit_for_bit(cut: int) -> None:
    whole = _bits(_run(SimConfig.paper(), "none").metrics())
    sim = Simulation(SimConfig.paper())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WindowAtCapWarning)
        parts = [sim.run(steps=cut, record="all"), sim.run(steps=STEPS - cut, record=3)]
    joined = SimResult.concatenate(parts)
    assert joined.steps == STEPS and _bits(joined.metrics()) == whole
    summary = joined.summary
    assert summary is not None and summary.window_cap == 200
    assert summary.window_at_cap == sum(p.summary.window_at_cap for p in parts if p.summary)
    # Parts built from columns join too (their cap is not known).
    columns = [SimResult.from_columns(p.columns(), p.resolution, p.period) for p in parts[:1]]
    rest = SimResult.concatenate([*columns, parts[1]])
    assert _bits(rest.metrics()) == _bits(SimResult.concatenate([parts[0], parts[1]]).metrics())


def test_window_at_cap_is_counted_over_every_step() -> None:
    full = _run(SimConfig.paper(), "all")
    at_cap = int(np.count_nonzero(full.window == 200))
    assert 0 < at_cap < STEPS
    for record in RECORDINGS:
        s = _run(SimConfig.paper(), record).summary
        assert s is not None and (s.window_cap, s.window_at_cap) == (200, at_cap), record
    s = _run(CONFIGS["kalman"], "none").summary
    assert s is not None and (s.window_cap, s.window_at_cap) == (None, 0)


@pytest.mark.parametrize("record", ["all", "none", 1000])
def test_window_at_its_cap_warns_whatever_is_recorded(record: str | int) -> None:
    # 95 % of the steps at the cap; the one step of 1000 kept (step 0, window 0) says 0 %.
    at_cap = SimConfig(estimator=EstimatorConfig(min_pulses=10_000, max_steps=50), duration=1.0)
    with pytest.warns(WindowAtCapWarning, match="cap m = 50 in 95 %"):
        Simulation(at_cap).run(seconds=1.0, record=record)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Simulation(SimConfig(duration=1.0)).run(seconds=1.0, record=record)
        # Half the steps at the cap is not most of them.
        half = SimConfig.paper()
        Simulation(half).run(steps=400, record=record)


def test_columns_of_other_lengths_are_refused() -> None:
    full = _run(SimConfig.paper(), "all", steps=20)
    columns = full.columns()
    columns["torque"] = columns["torque"][:-1]
    with pytest.raises(ValueError, match="torque must be 20 values, as many as t, got 19 values"):
        SimResult.from_columns(columns, full.resolution, full.period).metrics()
    with pytest.raises(ValueError, match="no steps"):
        SimResult.from_columns(
            {k: v[:0] for k, v in full.columns().items()}, full.resolution, full.period
        ).metrics()

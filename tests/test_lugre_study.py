"""The reproduce study of the paper's loop on LuGre friction (claim 13): its
measures on signals with known answers, its verdict on numbers where it must
hold, partly hold and fail, and the study itself on the quick runs."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

import encoder_ctrl as ec
from encoder_ctrl.preset import PAPER
from encoder_ctrl.reproduce.lugre_study import (
    ESTIMATORS,
    LUGRE_FIGURE,
    PRECISION_RATIO,
    STIFFNESSES,
    STUDY_TOLERANCE,
    _lugre_config,
    fig_lugre,
    limit_cycle,
    lugre_claim,
    lugre_section,
    lugre_study,
    presliding_share,
    sign_changes,
)
from encoder_ctrl.reproduce.studies import SETTLE_S, paper_config


def test_sign_changes_with_hysteresis():
    assert sign_changes(np.array([1.0, -1.0, 1.0, -1.0]), 0.5) == 3
    # Inside the band nothing changes; crossing through it counts once.
    assert sign_changes(np.array([1.0, 0.1, -0.1, 0.2, 1.0]), 0.5) == 0
    assert sign_changes(np.array([1.0, 0.0, 0.0, -1.0]), 0.5) == 1
    t = np.arange(0, 2, 1e-3)
    assert sign_changes(np.sin(2 * np.pi * 5 * t), 0.1) == 19


def test_presliding_share_and_line():
    v = np.array([0.0, 0.0, 1.0, 0.0])
    z = np.array([0.0, 1.0, 0.0, 0.5])
    assert presliding_share(v, z, 0.1, 1.0) == pytest.approx(0.5)
    t = np.arange(0, 4, 1e-3)
    e = 3.0 * np.sin(2 * np.pi * 0.25 * t) + 1.5 * np.sin(2 * np.pi * 37.0 * t)
    hz, amp = limit_cycle(e, 1e-3)
    assert hz == pytest.approx(37.0, abs=0.3) and amp == pytest.approx(1.5, rel=0.05)


def _rows(backward, euler, differentiator):
    return [
        {
            "bristle_stiffness": s,
            "estimators": {
                "backward": _m(b),
                "euler": _m(e),
                "differentiator": _m(d),
            },
        }
        for s, b, e, d in zip(STIFFNESSES, backward, euler, differentiator)
    ]


def _m(rms):
    return {
        "rms_error_counts": rms,
        "time_in_presliding": 0.05,
        "extra_sign_changes_per_s": 10.0,
        "line_hz": 36.0,
        "line_counts": 1.0,
        "complete": True,
    }


STATIC = {k: _m(v) for k, v in zip(ESTIMATORS, (9.0, 20.0, 11.0))}


@pytest.mark.parametrize(
    ("backward", "euler", "differentiator", "verdict"),
    [
        ((10.0, 3.6, 3.3), (15.0, 13.0, 9.0), (11.0, 4.0, 4.7), "holds"),
        ((10.0, 3.6, 3.3), (15.0, 13.0, 9.0), (11.0, 3.4, 4.7), "partly holds"),
        # Precision lost at one stiffness: 9 x 1.5 = 13.5 < 14.
        ((14.0, 3.6, 3.3), (15.0, 13.0, 9.0), (15.0, 4.0, 4.7), "does not hold"),
        ((float("nan"), 3.6, 3.3), (15.0, 13.0, 9.0), (11.0, 4.0, 4.7), "does not hold"),
    ],
)
def test_claim_verdicts(backward, euler, differentiator, verdict):
    c = lugre_claim(_rows(backward, euler, differentiator), STATIC)
    assert c["id"] == 13 and c["verdict"] == verdict
    assert c["source"].startswith("project-derived")
    assert f"{PRECISION_RATIO}x" in c["criterion"]
    assert "sigma0 = 1e+05 N m/rad" in c["evidence"]


def test_an_incomplete_run_fails_the_claim():
    rows = _rows((10.0, 3.6, 3.3), (15.0, 13.0, 9.0), (11.0, 4.0, 4.7))
    rows[2]["estimators"]["euler"]["complete"] = False
    assert lugre_claim(rows, STATIC)["verdict"] == "does not hold"


@pytest.fixture(scope="module")
def study():
    return lugre_study(paper_config(2.5), SETTLE_S)


def test_study_runs_every_stiffness_and_estimator(study, tmp_path: Path):
    assert [r["bristle_stiffness"] for r in study["rows"]] == list(STIFFNESSES)
    for row in study["rows"]:
        assert set(row["estimators"]) == set(ESTIMATORS)
        for m in row["estimators"].values():
            assert m["complete"] and np.isfinite(m["rms_error_counts"])
            assert 0 <= m["time_in_presliding"] <= 1
            # The bristle deflection stays within its bound (SPEC section 9).
            assert m["max_deflection_share"] <= 1 + 1e-9
    # The static plant is stuck a large share of the time; LuGre has no stuck mode.
    assert study["static"]["backward"]["time_in_presliding"] > 0.1
    assert study["claim"]["verdict"] in ("holds", "partly holds", "does not hold")
    copy.deepcopy(study)
    path = fig_lugre(tmp_path, study)
    assert path.name == LUGRE_FIGURE and path.read_bytes()[:4] == b"\x89PNG"
    section = "\n".join(lugre_section({k: v for k, v in study.items() if k != "series"}))
    assert LUGRE_FIGURE in section and "| 1e+06 | differentiator |" in section
    assert lugre_section(None) == []


def test_the_study_integrates_at_the_static_plants_tolerance_unless_given():
    cfg = _lugre_config(ec.SimConfig(), 1e5, "backward")
    assert (cfg.plant.friction.kind, cfg.plant.integrator.tolerance) == ("lugre", 1e-13)
    assert STUDY_TOLERANCE == PAPER["tolerance"]
    given = ec.SimConfig().update({"plant.integrator.tolerance": 1e-11})
    assert _lugre_config(given, 1e5, "backward").plant.integrator.tolerance == 1e-11

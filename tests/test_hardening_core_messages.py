"""Numbers in the core's own refusals are short (Python's repr), never
printed digit by digit: one row per message that used to print in full."""

from __future__ import annotations

from typing import Any

import pytest

import encoder_ctrl as ec


def _plant_ripple(value: float) -> Any:
    return ec.simulate(ec.SimConfig.paper().update({"plant.ripple_amplitude": value}))


def _tolerance(value: float) -> Any:
    return ec.simulate(ec.SimConfig.paper().update({"plant.integrator.tolerance": value}))


def _torque_limit(value: float) -> Any:
    return ec.simulate(ec.SimConfig.paper().update({"controller.torque_limit": value}))


def _plant_dt(value: float) -> Any:
    return ec.Plant(0.76, ec.FrictionParams.paper()).step(1.0, value)


@pytest.mark.parametrize(
    ("call", "value", "shown"),
    [
        (_plant_ripple, 1e300, "1e300"),
        (_plant_ripple, -1e300, "-1e300"),
        (_tolerance, 5e-324, "5e-324"),
        (_tolerance, 1e300, "1e300"),
        (_torque_limit, -1e300, "-1e300"),
        (_plant_dt, 1e300, "1e300"),
    ],
)
def test_a_huge_or_tiny_number_is_shown_short(call: Any, value: float, shown: str) -> None:
    with pytest.raises(ValueError) as info:
        call(value)
    text = str(info.value)
    assert f"got {shown}" in text, text
    assert not any(len(tok) > 30 for tok in text.split()), text  # no 300-digit number


def test_the_paper_preset_diverging_blames_no_parameter() -> None:
    """Every gain and the period at the paper's values: a divergence (here
    from a plant without friction that the controller does not expect) is
    not blamed on the period."""
    config = ec.SimConfig.paper().update(
        {
            "plant.friction.viscous": 0.0,
            "plant.friction.coulomb": 0.0,
            "plant.friction.static": 0.0,
            "plant.ripple_amplitude": 0.0,
            "controller.nominal": ec.FrictionConfig(),
        }
    )
    with pytest.raises(ec.DivergenceError) as info:
        ec.simulate(config)
    assert info.value.cause == "unknown"
    assert "the period too long" not in str(info.value)
    assert "look at the plant and the reference" in str(info.value)

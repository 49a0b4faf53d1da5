"""A Hypothesis state machine over configuration edits: ``update``,
``replace``, ``to_toml``/``from_toml_string``, ``from_dict``, ``validate``
and a short ``simulate`` must agree on every configuration reached, and
every refusal (at the edit, or at ``validate``) must leave the configuration
as it was and be given alike by every path that checks the value."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, invariant, precondition, rule

from encoder_ctrl import SimConfig, simulate, sweep

#: Valid edits: a dotted path and the values it takes.
VALID: dict[str, st.SearchStrategy[Any]] = {
    "controller.error_pole": st.floats(50.0, 400.0),
    "controller.kind": st.sampled_from(["decomposition", "pd"]),
    "controller.nominal.coulomb": st.floats(0.0, 3.0),
    "plant.friction.coulomb": st.floats(0.0, 3.0),
    "plant.friction.viscous": st.floats(0.0, 5.0),
    "plant.integrator.kind": st.sampled_from(["taylor", "rk4"]),
    "estimator.kind": st.sampled_from(["backward", "euler", "fixed"]),
    "estimator.max_steps": st.integers(1, 500),
    "encoder.pulses_per_rev": st.integers(1000, 2**20),
    "seed": st.integers(0, 2**63 - 1),
    "period": st.floats(5e-4, 2e-3),
    "reference.sampled_position": st.just(np.zeros(3)),
}

#: Edits refused by update itself (a wrong type, an unknown path).
REFUSED_AT_UPDATE: list[tuple[dict[str, Any], type[Exception]]] = [
    ({"period": "1e-3"}, TypeError),
    ({"seed": 2**64}, ValueError),
    ({"seed": 1.5}, TypeError),
    ({"estimator.kind": {"kind": "euler"}}, TypeError),
    ({"controller.error_pole": True}, TypeError),
    ({"plant.friction.coulomb": [1.0]}, TypeError),
    ({"controller.param_boundary_layers": "abcd"}, TypeError),
    ({"plant.mass": 1.0}, KeyError),
    ({"period.value": 1.0}, KeyError),
]

#: Edits that update takes but validate refuses, with the path it names.
REFUSED_AT_VALIDATE: list[tuple[dict[str, Any], str]] = [
    ({"period": 0.0}, "period"),
    ({"period": 1e300}, "period"),
    ({"plant.friction.coulomb": -1.0}, "plant.friction.coulomb"),
    ({"duration": 2e6}, "duration"),
    ({"estimator.max_steps": 0}, "estimator.max_steps"),
    ({"controller.nominal.static": -2.0}, "controller.nominal.static"),
    ({"encoder.pulses_per_rev": 0}, "encoder.pulses_per_rev"),
]


def _replace_at(config: Any, path: str, value: Any, root: Any = None) -> Any:
    """``config`` with the field at ``path`` replaced through nested ``replace``
    (an unset ``controller.nominal`` starts, as update starts it, from the
    plant's friction)."""
    root = config if root is None else root
    head, _, rest = path.partition(".")
    if not rest:
        return config.replace(**{head: value})
    section = getattr(config, head)
    if section is None:
        section = root.plant.friction
    return config.replace(**{head: _replace_at(section, rest, value, root)})


class ConfigurationEdits(RuleBasedStateMachine):
    def __init__(self) -> None:
        super().__init__()
        self.config = SimConfig.paper().replace(duration=0.004)

    def _same(self, other: Any) -> None:
        assert other == self.config
        assert other.to_toml() == self.config.to_toml()

    @rule(data=st.data(), path=st.sampled_from(sorted(VALID)))
    def edit(self, data: st.DataObject, path: str) -> None:
        value = data.draw(VALID[path])
        by_update = self.config.update({path: value})
        by_replace = _replace_at(self.config, path, value)
        assert by_update == by_replace
        if path == "reference.sampled_position":
            return  # a sampled reference needs all three arrays; kept out of the state
        by_update.validate()
        self.config = by_update

    @rule(case=st.sampled_from(REFUSED_AT_UPDATE))
    def refused_edit(self, case: tuple[dict[str, Any], type[Exception]]) -> None:
        changes, exc = case
        before = self.config.to_toml()
        with pytest.raises(exc):
            self.config.update(changes)
        assert self.config.to_toml() == before

    @rule(case=st.sampled_from(REFUSED_AT_VALIDATE))
    def refused_at_validate(self, case: tuple[dict[str, Any], str]) -> None:
        changes, path = case
        before = self.config.to_toml()
        bad = self.config.update(changes)
        if path.startswith("controller.nominal") and self.config.controller.kind == "pd":
            # A field the chosen kind does not use is carried, not checked,
            # by every path alike (until a kind that uses it is chosen).
            bad.validate()
            SimConfig.from_toml_string(bad.to_toml()).validate()
            with pytest.raises(ValueError, match=path):
                bad.update({"controller.kind": "decomposition"}).validate()
            return
        with pytest.raises(ValueError) as first:
            bad.validate()
        assert first.value.path == path  # type: ignore[attr-defined]
        # The same refusal from the configuration read back from its TOML
        # and from its dict, and the run refuses it before any step.
        with pytest.raises(ValueError) as again:
            SimConfig.from_toml_string(bad.to_toml()).validate()
        assert str(again.value) == str(first.value)
        with pytest.raises(ValueError) as from_dict:
            SimConfig.from_dict(bad.to_dict()).validate()
        assert str(from_dict.value) == str(first.value)
        with pytest.raises(ValueError):
            simulate(bad)
        assert self.config.to_toml() == before

    @rule()
    def round_trips(self) -> None:
        self._same(SimConfig.from_toml_string(self.config.to_toml()))
        assert SimConfig.from_dict(self.config.to_dict()).to_dict() == self.config.to_dict()

    @precondition(lambda self: self.config.duration / self.config.period <= 10)
    @rule()
    def runs_alike(self) -> None:
        a = simulate(self.config)
        b = simulate(SimConfig.from_toml_string(self.config.to_toml()))
        np.testing.assert_array_equal(a.position, b.position)
        metrics = a.metrics()["rms_error_counts"]
        assert math.isfinite(metrics) or math.isnan(metrics)

    @precondition(lambda self: self.config.duration / self.config.period <= 10)
    @rule(value=st.floats(100.0, 300.0))
    def sweep_agrees(self, value: float) -> None:
        row = sweep(self.config, grid={"controller.error_pole": [value]}, threads=1)
        alone = simulate(self.config.update({"controller.error_pole": value})).metrics()
        got = float(row["rms_error_counts"].iloc[0])
        assert got == alone["rms_error_counts"] or (
            math.isnan(got) and math.isnan(alone["rms_error_counts"])
        )

    @invariant()
    def stays_valid(self) -> None:
        self.config.validate()


ConfigurationEdits.TestCase.settings = settings(
    max_examples=60,
    stateful_step_count=15,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
test_configuration_edits = ConfigurationEdits.TestCase

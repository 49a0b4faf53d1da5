"""A configuration read once: ``SimConfig`` hands the core a ``CoreConfig``
(its dict read into the core's form, cached on the immutable section), and
everything built from it is what the dict builds."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import encoder_ctrl as ec
from encoder_ctrl import _core

CASES = {
    "paper": ec.SimConfig.paper().replace(duration=0.4),
    "edges": ec.SimConfig.paper()
    .replace(duration=0.4, seed=5)
    .update({"encoder.edge_tolerance": 0.3}),
    "kalman": ec.SimConfig.paper()
    .replace(duration=0.4)
    .update({"estimator": ec.EstimatorConfig(kind="kalman")}),
    "lugre": ec.SimConfig.paper()
    .replace(duration=0.2)
    .update({"plant.friction": ec.FrictionConfig(kind="lugre")}),
    "other joint": ec.SimConfig.paper()
    .replace(duration=0.2, period=2.5e-4)
    .update(
        {
            "encoder.pulses_per_rev": 16384,
            "plant.inertia": 0.01,
            "plant.friction": ec.FrictionConfig(
                viscous=0.002, coulomb=0.1, static=0.05, stribeck=100.0
            ),
            "plant.ripple_amplitude": 0.0,
            "controller.inertia": 0.01,
            "controller.nominal": ec.FrictionConfig(
                viscous=0.002, coulomb=0.1, static=0.05, stribeck=100.0
            ),
            "reference.amplitude": 0.5,
            "estimator.min_pulses": 4,
        }
    ),
}


def bits(r: ec.SimResult) -> dict[str, bytes]:
    return {name: np.asarray(getattr(r, name)).tobytes() for name in r.to_pandas().columns}


@pytest.mark.parametrize("name", list(CASES))
def test_a_loop_from_the_read_config_is_the_loop_from_the_dict(name: str) -> None:
    config = CASES[name]
    read = config._core_config()
    assert isinstance(read, _core.CoreConfig)
    steps = round(config.duration / config.period)
    from_read = _core.Simulation(read)._run(steps, 1)
    from_dict = _core.Simulation(config.to_dict())._run(steps, 1)
    for column in from_dict["columns"]:
        np.testing.assert_array_equal(from_read["columns"][column], from_dict["columns"][column])
    assert from_read["summary"].metrics() == from_dict["summary"].metrics()
    assert bits(ec.simulate(config)) == bits(ec.Simulation(config).run(steps=steps))


def test_the_read_config_is_cached_on_the_immutable_section_only() -> None:
    config = ec.SimConfig.paper()
    assert config._core_config() is config._core_config()
    changed = config.replace(duration=1.0)
    assert changed._core_config() is not config._core_config()
    assert changed.update({"seed": 3})._core_config() is not changed._core_config()


def test_copies_and_pickles_of_the_section_do_not_carry_it() -> None:
    config = ec.SimConfig.paper()
    config._core_config()
    for other in (copy.copy(config), copy.deepcopy(config), pickle.loads(pickle.dumps(config))):
        assert other == config
        assert "_core_config_cache" not in other.__dict__
        assert (
            ec.Simulation(other).run(steps=50).metrics()
            == ec.Simulation(config).run(steps=50).metrics()
        )


def test_the_read_config_refuses_to_pickle_naming_itself() -> None:
    read = ec.SimConfig.paper()._core_config()
    with pytest.raises(TypeError, match="CoreConfig"):
        pickle.dumps(read)


def test_a_bad_dict_is_refused_where_it_is_read_with_its_path() -> None:
    with pytest.raises(ec.ConfigError, match="plant.friction.coulomb"):
        _core.CoreConfig({"plant": {"friction": {"coulomb": "a"}}})
    with pytest.raises(ec.ConfigError, match="plant.inertai"):
        _core.CoreConfig({"plant": {"inertai": 1.0}})
    # Ranges are checked where it is built into a loop, as for the dict.
    read = _core.CoreConfig({"plant": {"inertia": -1.0}})
    with pytest.raises(ValueError, match="plant.inertia"):
        _core.Simulation(read)


def test_the_batch_takes_read_configs_and_dicts_alike() -> None:
    configs = [
        CASES["paper"].replace(seed=i).update({"encoder.edge_tolerance": 0.2}) for i in range(3)
    ]
    read = _core.run_batch([c._core_config() for c in configs], threads=2)
    dicts = _core.run_batch([c.to_dict() for c in configs], threads=2)
    np.testing.assert_array_equal(read["metrics"], dicts["metrics"])
    assert len({tuple(row) for row in read["metrics"]}) == 3  # the seeds differ

"""One override path: ``SimConfig.update``, ``sweep`` (grid, samples, random
designs) and sweep files apply dotted paths through one implementation, so
the same change set gives the same configuration and bit-identical runs."""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import encoder_ctrl as ec
from encoder_ctrl import ConfigError, FrictionConfig, SimConfig, _core
from encoder_ctrl.config import KINDS
from encoder_ctrl.sweep_files import load_sweep
from encoder_ctrl.sweeps import _apply_row, _dicts

#: The plant's friction changed (static 2.5 N m, not the paper's 5.27) and
#: ``controller.nominal`` unset.
BASE = SimConfig(duration=1.0).update({"plant.friction.static": 2.5})
NOMINAL = {"controller.nominal.coulomb": 2.0}
METRICS = ec.metric_names()


def _bits(values: Any) -> list[str]:
    return [float(v).hex() for v in values]


def _run(config: SimConfig) -> dict[str, float]:
    """The core's metrics of one run (those a sweep row holds)."""
    sim = ec.Simulation(config)
    return sim.run(seconds=config.duration, record="none").metrics()


def test_an_unset_nominal_starts_from_the_plants_friction_in_update_and_sweep() -> None:
    updated = BASE.update(NOMINAL)
    assert updated.controller.nominal == BASE.plant.friction.replace(coulomb=2.0)
    one = _run(updated)
    row = ec.sweep(BASE, samples=[NOMINAL]).iloc[0]
    assert row["error"] is None
    assert _bits(row[METRICS]) == _bits(one[m] for m in METRICS)
    grid = ec.sweep(BASE, grid={"controller.nominal.coulomb": [2.0]}).iloc[0]
    assert _bits(grid[METRICS]) == _bits(row[METRICS])
    # The default friction with coulomb 2 is another run: the check can fail.
    other = BASE.replace(controller=BASE.controller.replace(nominal=FrictionConfig(coulomb=2.0)))
    assert _run(other)["rms_error_counts"] != one["rms_error_counts"]


def test_a_sweep_file_takes_the_same_path(tmp_path: Path) -> None:
    spec = tmp_path / "sweep.toml"
    spec.write_text(
        "[base]\nduration = 1.0\n[base.plant.friction]\nstatic = 2.5\n"
        "[[samples]]\ncontroller.nominal.coulomb = 2.0\n"
    )
    frame = load_sweep(spec).run()
    one = _run(BASE.update(NOMINAL))
    assert _bits(frame.iloc[0][METRICS]) == _bits(one[m] for m in METRICS)


def test_the_nominal_starts_from_the_plant_after_the_same_change_set() -> None:
    changes = {"controller.nominal.coulomb": 2.0, "plant.friction.static": 3.0}
    paper = SimConfig.paper()
    want = paper.plant.friction.replace(static=3.0, coulomb=2.0)
    for order in itertools.permutations(changes):
        ordered = {k: changes[k] for k in order}
        assert paper.update(ordered).controller.nominal == want
        assert _apply_row(paper, ordered, 0).controller.nominal == want
    # A whole plant replaced in the same set: the nominal starts from it.
    plant = paper.plant.replace(friction=FrictionConfig(viscous=1.0))
    both = {"controller.nominal.static": 9.0, "plant": plant}
    assert paper.update(both).controller.nominal == FrictionConfig(viscous=1.0, static=9.0)
    # A set nominal is kept, not restarted from the plant.
    set_nominal = paper.update({"controller.nominal": FrictionConfig(viscous=7.0)})
    assert set_nominal.update(changes).controller.nominal == FrictionConfig(
        viscous=7.0, coulomb=2.0
    )


def test_a_section_then_its_fields_whatever_the_key_order() -> None:
    paper = SimConfig.paper()
    flexible = ec.FlexibleConfig(frequency_hz=30.0)
    changes = {"plant.flexible.damping_ratio": 0.2, "plant.flexible": flexible}
    for order in itertools.permutations(changes):
        out = paper.update({k: changes[k] for k in order})
        assert out.plant.flexible == flexible.replace(damping_ratio=0.2)


def test_each_caller_keeps_its_error_type() -> None:
    with pytest.raises(KeyError, match=r"'plant.coulomb'.*did you mean plant.friction.coulomb"):
        BASE.update({"plant.coulomb": 1.0})
    with pytest.raises(KeyError, match=r"'duration.x'; duration is a float"):
        BASE.update({"duration.x": 1.0})
    with pytest.raises(
        ConfigError, match=r"sweep: unknown field 'duration.x': duration is a value"
    ):
        ec.sweep(BASE, samples=[{"duration.x": 1.0}])
    with pytest.raises(ConfigError, match=r"plant has no field 'coulomb'") as info:
        ec.sweep(BASE, samples=[{"seed": 2}, {"plant.coulomb": 1.0}])
    assert (info.value.run, info.value.path) == (1, "plant.coulomb")
    with pytest.raises(TypeError, match="update: paths must be non-empty strings"):
        BASE.update({"": 1.0})
    with pytest.raises(TypeError, match="sweep: field names must be dotted strings"):
        ec.sweep(BASE, samples=[{"": 1.0}])


def test_the_sweep_crosses_into_rust_once(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[str] = []
    real_run, real_validate = _core.run_batch, _core.validate_configs

    def run_batch(*args: Any, **kwargs: Any) -> Any:
        calls.append("run_batch")
        return real_run(*args, **kwargs)

    def validate_configs(*args: Any, **kwargs: Any) -> Any:
        calls.append("validate_configs")
        return real_validate(*args, **kwargs)

    monkeypatch.setattr(_core, "run_batch", run_batch)
    monkeypatch.setattr(_core, "validate_configs", validate_configs)
    base = SimConfig(duration=0.01)
    frame = ec.sweep(base, grid={"controller.error_pole": [100.0, 200.0]})
    assert calls == ["run_batch"]
    assert list(frame["error"]) == [None, None]
    calls.clear()
    with pytest.raises(ConfigError, match=r"run 1 \(controller.error_pole=-1.0\)"):
        ec.sweep(base, grid={"controller.error_pole": [100.0, -1.0]}, progress=calls.append)
    assert calls == ["run_batch"]  # refused in that one call, before any run (no progress)


# Paths and values a change set draws from: plain values, kinds, unset
# sections, whole sections, numpy values, lists for tuples.
_CHANGES: dict[str, st.SearchStrategy[Any]] = {
    "period": st.sampled_from([1e-3, 5e-4, np.float64(2e-3)]),
    "seed": st.integers(0, 5) | st.sampled_from([np.int64(3)]),
    "controller.error_pole": st.floats(50.0, 400.0),
    "controller.kind": st.sampled_from(["decomposition", "pd", "nominal"]),
    "controller.nominal.coulomb": st.floats(0.0, 5.0),
    "controller.nominal.static": st.floats(0.0, 8.0),
    "controller.nominal": st.sampled_from([None, FrictionConfig(viscous=2.0)]),
    "controller.param_boundary_layers": st.sampled_from(
        [[0.1, 0.2, 0.3, 0.4], np.array([0.5, 0.5, 0.5, 0.5])]
    ),
    "controller.inertia": st.sampled_from([None, 0.5, 1.0]),
    "plant.friction.coulomb": st.floats(0.0, 5.0),
    "plant.friction.static": st.floats(0.0, 8.0),
    "plant.friction": st.sampled_from([FrictionConfig(coulomb=1.0), FrictionConfig()]),
    "plant.flexible.frequency_hz": st.floats(10.0, 100.0),
    "plant.inertia": st.floats(0.1, 2.0),
    "estimator.max_steps": st.integers(10, 300),
    "estimator.kind": st.sampled_from(["backward", "fixed"]),
    "reference.kind": st.sampled_from(["cosine", "sine"]),
}


@st.composite
def _change_sets(draw: st.DrawFn) -> dict[str, Any]:
    names = draw(st.lists(st.sampled_from(sorted(_CHANGES)), min_size=1, max_size=6, unique=True))
    return {name: draw(_CHANGES[name]) for name in names}


@settings(max_examples=300, deadline=None)
@given(
    changes=_change_sets(),
    base=st.sampled_from(
        [SimConfig.paper(), BASE, BASE.update({"controller.nominal.viscous": 1.0})]
    ),
    order=st.randoms(use_true_random=False),
)
def test_update_and_the_sweep_give_the_same_configuration(
    changes: dict[str, Any], base: SimConfig, order: Any
) -> None:
    keys = list(changes)
    order.shuffle(keys)
    shuffled = {k: changes[k] for k in keys}
    updated = base.update(changes)
    assert base.update(shuffled) == updated  # independent of the key order
    assert _apply_row(base, shuffled, 0) == updated
    # The sweep's dicts (its fast path on the repeat) are update's to_dict;
    # a field the chosen kind does not use is the sweep's to refuse.
    if all(_used(updated, path) for path in changes):
        assert _dicts(base, [changes, changes, shuffled]) == [updated.to_dict()] * 3
    else:
        with pytest.raises(ValueError, match="is not used by"):
            _dicts(base, [changes])


def _used(config: SimConfig, path: str) -> bool:
    """Whether the chosen kind of the section at ``path`` has its field."""
    group, _, rest = path.partition(".")
    if group not in KINDS or rest.split(".")[0] in ("", "kind"):
        return True
    spec = KINDS[group][getattr(config, group).kind]
    return rest.split(".")[0] in {f["name"] for f in spec["section"]["fields"]}

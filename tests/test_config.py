"""The one configuration: Python's dataclasses are the core's schema, their
defaults are the core's preset, TOML round-trips, old files still load, and
errors name the field path."""

from __future__ import annotations

import ast
import dataclasses as dc
import inspect
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from encoder_ctrl import (
    ControllerConfig,
    EncoderConfig,
    EstimatorConfig,
    FlexibleConfig,
    FrictionConfig,
    IntegratorConfig,
    PlantConfig,
    ReferenceConfig,
    SimConfig,
    Simulation,
    _core,
)
from encoder_ctrl.config import _ALL_KINDS, KINDS, SCHEMA
from encoder_ctrl.preset import PAPER
from encoder_ctrl.results import COLUMNS, SimResult

DATA = Path(__file__).parent / "data"
#: Read-only, so that no test can empty it for the tests after it.
CLASSES = MappingProxyType(
    {
        "SimConfig": SimConfig,
        "EncoderConfig": EncoderConfig,
        "EstimatorConfig": EstimatorConfig,
        "FrictionConfig": FrictionConfig,
        "FlexibleConfig": FlexibleConfig,
        "PlantConfig": PlantConfig,
        "ControllerConfig": ControllerConfig,
        "ReferenceConfig": ReferenceConfig,
    }
)


# ----------------------------------------------------- defaults = the preset


def test_every_python_default_is_the_core_preset() -> None:
    """Value by value against ``PAPER`` (the preset's own list), so a default
    typed anywhere else, or a wrong one, fails here."""
    c = SimConfig()
    rows = [
        ("period", c.period, PAPER["period"]),
        ("duration", c.duration, PAPER["duration"]),
        ("encoder.pulses_per_rev", c.encoder.pulses_per_rev, PAPER["pulses_per_rev"]),
        ("encoder.phase", c.encoder.phase, PAPER["encoder_phase"]),
        ("encoder.edge_tolerance", c.encoder.edge_tolerance, PAPER["edge_tolerance"]),
    ]
    for name, got, want in rows:
        assert got == want, f"{name}: default {got!r}, preset {want!r}"
    assert c.seed == 0
    assert (c.estimator.kind, c.estimator.max_steps) == ("backward", PAPER["max_steps"])
    assert c.estimator.steps == PAPER["fixed_window_steps"]
    assert c.estimator.cutoff_hz == PAPER["differentiator_cutoff_hz"]
    assert c.estimator.min_pulses is None and c.estimator.rel_accuracy is None
    assert (c.estimator.noise_band, c.estimator.fit) == (PAPER["foaw_noise_band"], "end")
    assert c.estimator.accel_noise == PAPER["kalman_accel_noise"]
    assert c.estimator.meas_var is None and c.estimator.init_vel_var is None
    assert c.estimator.bandwidth_hz == PAPER["tracking_bandwidth_hz"]
    assert c.estimator.snap_to_zero is False
    # The controller's model is the plant's unless given (none).
    assert c.controller.nominal is None and c.controller.inertia is None
    for friction in (c.plant.friction,):
        assert (friction.viscous, friction.coulomb, friction.static, friction.stribeck) == (
            PAPER["viscous_friction"],
            PAPER["coulomb_friction"],
            PAPER["static_friction"],
            PAPER["stribeck"],
        )
    p = c.plant
    assert (p.inertia, p.integrator.substeps) == (PAPER["inertia"], PAPER["substeps"])
    # None: the paper's ripple for the paper's friction (the core's rule).
    assert (p.ripple_amplitude, p.ripple_period, p.ripple_phase) == (
        None,
        PAPER["ripple_period"],
        PAPER["ripple_phase"],
    )
    assert (p.position, p.velocity, p.flexible) == (0.0, 0.0, None)
    f = FlexibleConfig()
    assert (f.link_fraction, f.frequency_hz, f.damping_ratio) == (
        PAPER["link_fraction"],
        PAPER["flex_frequency_hz"],
        PAPER["flex_damping_ratio"],
    )
    k = c.controller
    assert (k.kind, k.inertia, k.error_pole, k.adaptation_gain, k.boundary_layer) == (
        "decomposition",
        None,
        PAPER["error_pole"],
        PAPER["adaptation_gain"],
        PAPER["boundary_layer"],
    )
    assert k.param_boundary_layers == tuple(PAPER["param_boundary_layers"])
    assert k.nonparametric_bound == PAPER["nonparametric_bound"]
    assert (k.param_variation_bounds, k.torque_limit, k.adaptive, k.robust) == (
        None,
        None,
        True,
        True,
    )
    r = c.reference
    assert (r.kind, r.amplitude, r.angular_frequency) == (
        "cosine",
        PAPER["reference_amplitude"],
        PAPER["reference_angular_frequency"],
    )
    assert r.sampled_period == PAPER["period"]


def test_compiled_constructor_defaults_are_the_preset() -> None:
    """The compiled classes' default arguments (pyo3 reads them from
    ``rust/core/src/preset.rs``) are the preset too, seen through what they build."""
    assert _core.Differentiator(1e-3, 1e-3).cutoff_hz == PAPER["differentiator_cutoff_hz"]
    plant = _core.Plant({"inertia": 1.0})
    assert (plant.integrator.kind, plant.integrator.tolerance, plant.ripple_period) == (
        PAPER["integrator"],
        PAPER["tolerance"],
        PAPER["ripple_period"],
    )
    ref = _core.CosineReference()
    assert (ref.amplitude, ref.angular_frequency) == (
        PAPER["reference_amplitude"],
        PAPER["reference_angular_frequency"],
    )
    nominal = _core.FrictionParams.paper()
    default = _core.DecompositionController(0.76, nominal, 1e-3)
    explicit = _core.DecompositionController(
        0.76,
        nominal,
        1e-3,
        error_pole=PAPER["error_pole"],
        adaptation_gain=PAPER["adaptation_gain"],
        boundary_layer=PAPER["boundary_layer"],
        param_boundary_layers=PAPER["param_boundary_layers"],
        nonparametric_bound=PAPER["nonparametric_bound"],
    )
    pd, pd_explicit = _core.PDController(0.76), _core.PDController(0.76, error_pole=200.0)
    for k in range(50):
        args = (1e-5 * k, 1e-3 * (k % 7 - 3), 2e-5 * k, 1e-3, 0.1)
        assert default.update(*args) == explicit.update(*args)
        assert pd.update(*args) == pd_explicit.update(*args)
    assert PAPER["error_pole"] == 200.0


def test_the_built_loop_is_the_preset() -> None:
    """What the core builds from the defaults, value by value (the core's own
    test compares its run against a loop composed by hand from the constants)."""
    sim = Simulation(SimConfig())
    assert sim.period == PAPER["period"]
    assert sim.resolution == 2 * np.pi / PAPER["pulses_per_rev"]

    def lists(x: Any) -> Any:
        if isinstance(x, dict):
            return {k: lists(v) for k, v in x.items()}
        return list(x) if isinstance(x, tuple) else x

    assert lists(SimConfig().to_dict()) == lists(_core.normalize_config({}))


# ------------------------------------------------------ schema = dataclasses


def test_dataclass_fields_are_the_core_schema() -> None:
    sections = {
        SimConfig: SCHEMA["config"],
        EncoderConfig: SCHEMA["encoder"],
        FlexibleConfig: SCHEMA["flexible"],
        PlantConfig: SCHEMA["plant"],
    }
    for cls, schema in sections.items():
        assert [f.name for f in dc.fields(cls)] == [f["name"] for f in schema["fields"]]
        for f in schema["fields"]:
            assert f["doc"].strip().splitlines()[0].strip() in (cls.__doc__ or ""), f["name"]
    for cls, group in [
        (EstimatorConfig, "estimator"),
        (ControllerConfig, "controller"),
        (ReferenceConfig, "reference"),
        (FrictionConfig, "friction"),
        (IntegratorConfig, "integrator"),
    ]:
        names = [f.name for f in dc.fields(cls)]
        # Friction's kind comes last, so Table 1's four coefficients go by position.
        assert names[-1 if group == "friction" else 0] == "kind"
        union = {f["name"] for k in SCHEMA[group] for f in k["section"]["fields"]}
        assert set(names) - {"kind"} == union and len(names) == len(union) + 1
        assert [k["kind"] for k in SCHEMA[group]] == list(_ALL_KINDS[group])


def test_static_stub_matches_the_runtime_classes() -> None:
    """``_config_types.pyi`` (what mypy sees) lists every runtime field, in order."""
    stub = Path(_core.__file__).parent / "_config_types.pyi"
    tree = ast.parse(stub.read_text())
    checked = set()
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and node.name in CLASSES:
            declared = [
                s.target.id
                for s in node.body
                if isinstance(s, ast.AnnAssign) and isinstance(s.target, ast.Name)
            ]
            runtime = [f.name for f in dc.fields(CLASSES[node.name])]
            assert declared == runtime, node.name
            checked.add(node.name)
    missing = sorted(set(CLASSES) - checked)
    assert not missing, f"not in the stub: {missing}"


def test_result_columns_are_the_core_list() -> None:
    src = inspect.getsource(SimResult)
    tree = ast.parse(src.strip())
    cls = tree.body[0]
    assert isinstance(cls, ast.ClassDef)
    block = next(s for s in cls.body if isinstance(s, ast.If))
    declared = [s.target.id for s in block.body if isinstance(s, ast.AnnAssign)]  # type: ignore[union-attr]
    assert declared == [name for name, _, _ in COLUMNS]
    # The transcription of the record layout the core defines (step_columns!).
    assert [name for name, _, _ in COLUMNS] == [
        "t", "position", "velocity", "count", "velocity_estimate", "window", "torque",
        "ref_position", "ref_velocity", "error", "stuck", "link_position", "link_velocity",
    ]  # fmt: skip
    result = Simulation(SimConfig()).run(steps=3)
    for name, dtype, _ in COLUMNS:
        assert getattr(result, name).dtype == np.dtype(dtype), name
    with pytest.raises(ValueError, match="missing \\['t'\\]"):
        SimResult({k: v for k, v in result.columns().items() if k != "t"}, 1.0, 1.0)


# ------------------------------------------------------------------- TOML


def test_toml_of_earlier_versions_still_loads() -> None:
    """A file in the 0.1 layout (friction flat in [plant] and [controller],
    ``substeps`` flat in [plant])."""
    config = SimConfig.from_toml(DATA / "legacy_v0_1.toml")
    assert config.plant.friction == FrictionConfig(3.0, 2.0, 4.0, 30.0)
    assert config.controller.nominal == FrictionConfig()
    assert config.plant.flexible == FlexibleConfig(0.3, 60.0, 0.05)
    # That layout had one integrator, RK4 on `substeps`.
    assert config.plant.integrator == IntegratorConfig(kind="rk4", substeps=5)
    assert config.estimator.rel_accuracy == 0.05 and config.estimator.steps == 3
    assert config.controller.param_variation_bounds == (0.1, 0.2, 0.3, 0.4)
    assert (config.period, config.duration, config.seed) == (5e-4, 2.5, 7)
    config.validate()
    assert SimConfig.from_toml_string(config.to_toml()) == config


def test_toml_is_written_by_tomli_w_with_nested_tables() -> None:
    text = SimConfig(
        plant=PlantConfig(flexible=FlexibleConfig()),
        controller=ControllerConfig(nominal=FrictionConfig()),
    ).to_toml()
    assert "[plant.friction]" in text and "[plant.flexible]" in text
    assert "[controller.nominal]" in text
    assert "None" not in text and "np." not in text


_finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=60, deadline=None)
@given(
    values=st.lists(_finite, min_size=4, max_size=4),
    steps=st.integers(1, 2**20),
    seed=st.integers(-(2**63), 2**63 - 1),
    numpy_scalars=st.booleans(),
    kind=st.sampled_from(sorted(KINDS["estimator"])),
)
def test_toml_round_trip_any_values(
    values: list[float], steps: int, seed: int, numpy_scalars: bool, kind: str
) -> None:
    wrap: Any = np.float64 if numpy_scalars else float
    wrap_int: Any = np.int64 if numpy_scalars else int
    config = SimConfig(
        estimator=EstimatorConfig(kind=kind, max_steps=wrap_int(steps), cutoff_hz=wrap(1.5)),
        plant=PlantConfig(position=wrap(values[0]), velocity=wrap(values[1])),
        reference=ReferenceConfig(amplitude=wrap(values[2]), start=wrap(values[3])),
        period=wrap(1e-3),
        seed=wrap_int(seed),
    )
    again = SimConfig.from_toml_string(config.to_toml())
    assert again == config
    assert type(again.period) is float and type(again.seed) is int


def test_other_kinds_fields_are_kept_and_checked() -> None:
    config = SimConfig.from_dict({"estimator": {"kind": "euler", "steps": 7, "max_steps": 9}})
    assert (config.estimator.kind, config.estimator.steps, config.estimator.max_steps) == (
        "euler",
        7,
        9,
    )
    with pytest.raises(TypeError, match="estimator.steps: "):
        SimConfig.from_dict({"estimator": {"kind": "euler", "steps": "many"}})


# ------------------------------------------------------------ field paths


@pytest.mark.parametrize(
    "data, exc, message",
    [
        ({"plant": {"friction": {"coulomb": -1.0}}}, ValueError,
         "plant.friction.coulomb: must be a finite number >= 0, got -1"),
        ({"plant": {"inertia": "heavy"}}, TypeError, "plant.inertia: "),
        ({"plant": {"mass": 1.0}}, ValueError, "plant.mass: unknown field `mass`"),
        ({"plant": 3}, TypeError, "plant: "),
        ({"estimator": {"kind": "backward", "max_steps": 0}}, ValueError,
         "estimator.max_steps: must be an integer in [1, 1048576], got 0"),
        ({"estimator": {"kind": "nope"}}, ValueError, "estimator.kind: unknown variant `nope`"),
        ({"controller": {"nominal": {"static": -2.0}}}, ValueError,
         "controller.nominal.static: must be a finite number >= 0, got -2"),
        ({"reference": {"kind": "sampled", "sampled_position": [0.0],
                        "sampled_velocity": [0.0, 1.0], "sampled_acceleration": [0.0]}},
         ValueError, "reference.sampled_velocity: must be as long as position"),
        ({"encoder": {"edge_tolerance": 0.5}}, ValueError, "encoder.edge_tolerance: must be"),
        ({"period": -1.0}, ValueError, "period: must be a finite number > 0, got -1"),
        ({"estimator": {"kind": "foaw", "noise_band": -1.0}}, ValueError,
         "estimator.noise_band: must be a finite number >= 0, got -1"),
        ({"estimator": {"kind": "foaw", "fit": "least"}}, ValueError,
         'estimator.fit: must be one of "end", "best", got "least"'),
        ({"estimator": {"kind": "foaw", "max_steps": 0}}, ValueError,
         "estimator.max_steps: must be an integer in [1, 1048576], got 0"),
        ({"estimator": {"kind": "foaw", "fit": 3}}, TypeError, "estimator.fit: "),
        ({"estimator": {"kind": "kalman", "accel_noise": 0.0}}, ValueError,
         "estimator.accel_noise: must be a finite number > 0, got 0"),
        ({"estimator": {"kind": "kalman", "meas_var": -1.0}}, ValueError,
         "estimator.meas_var: must be a finite number > 0, got -1"),
        ({"estimator": {"kind": "kalman", "init_vel_var": -1.0}}, ValueError,
         "estimator.init_vel_var: must be a finite number >= 0, got -1"),
        ({"estimator": {"kind": "tracking_loop", "bandwidth_hz": 500.0}}, ValueError,
         "estimator.bandwidth_hz: must be in (0, 131.8"),
    ],
)  # fmt: skip
def test_errors_name_the_field_path(data: dict[str, Any], exc: type, message: str) -> None:
    with pytest.raises(exc) as info:
        SimConfig.from_dict(data).validate()
    assert str(info.value).startswith(message), str(info.value)
    # The same error from the simulation itself: nothing runs. A value of the
    # wrong type the Python layer words itself, naming what is accepted.
    with pytest.raises(exc) as again:
        _core.validate_config(data)
    assert again.value.path == info.value.path  # type: ignore[attr-defined]
    if exc is ValueError:
        assert str(again.value) == str(info.value)


def test_the_core_refuses_another_kinds_field() -> None:
    """The flat dataclass keeps other kinds' fields; the core's own schema
    (what a Rust program or a hand-written dict meets) does not take them."""
    with pytest.raises(ValueError, match="controller.nominal: unknown field `nominal`"):
        _core.validate_config({"controller": {"kind": "pd", "nominal": {}}})


def test_from_dict_refuses_a_non_mapping() -> None:
    with pytest.raises(TypeError, match="must be a mapping, got list"):
        SimConfig.from_dict([1, 2])  # type: ignore[arg-type]

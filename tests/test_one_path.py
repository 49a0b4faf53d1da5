"""One construction path: a compiled object and its configuration section are
one concept, accepted interchangeably, built by the core from the section and
saying what they were built from.

Each check compares two ways of building the same thing and requires
bit-identical behaviour (runs of the same torques, same metrics), so a second
path that drifted from the first fails here.
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import encoder_ctrl as ec
from encoder_ctrl.preset import PAPER

#: A joint unlike the paper's: light, small friction, another encoder.
SMALL = ec.FrictionConfig(viscous=0.02, coulomb=0.3, static=0.15, stribeck=200.0)
TORQUES = 0.6 * np.sin(2 * np.pi * 1.5 * np.arange(1500) * 1e-3)


def _run(plant: ec.Plant, torques: np.ndarray = TORQUES) -> tuple[np.ndarray, np.ndarray]:
    return plant.simulate(torques, 1e-3)


def _same(a: ec.Plant, b: ec.Plant) -> None:
    qa, va = _run(a)
    qb, vb = _run(b)
    assert np.array_equal(qa, qb) and np.array_equal(va, vb)


def test_friction_params_and_friction_config_go_wherever_friction_goes() -> None:
    params = ec.FrictionParams(0.02, 0.3, 0.15, 200.0)
    assert params.config() == SMALL
    assert ec.FrictionParams.from_config(SMALL) == params
    # What a fit returns goes straight back into a configuration ...
    config = ec.PlantConfig(inertia=0.01, friction=params)
    assert config.friction == SMALL and isinstance(config.friction, ec.FrictionConfig)
    assert (
        ec.SimConfig(plant=config).to_toml()
        == ec.SimConfig(plant=ec.PlantConfig(inertia=0.01, friction=SMALL)).to_toml()
    )
    assert ec.SimConfig().update({"plant.friction": params}).plant.friction == SMALL
    # ... and a configuration section goes wherever a FrictionParams does.
    _same(ec.Plant(0.01, params), ec.Plant(0.01, SMALL))
    v = np.linspace(-1.0, 1.0, 11)
    assert np.array_equal(ec.friction_torque(v, params), ec.friction_torque(v, SMALL))
    with pytest.raises(
        ValueError, match=r"^FrictionParams: coulomb must be a finite number >= 0, got -1"
    ):
        ec.FrictionParams.from_config(ec.FrictionConfig(coulomb=-1.0))
    with pytest.raises(TypeError, match="params must be a FrictionParams or a FrictionConfig"):
        ec.friction_torque(v, 3.0)  # type: ignore[arg-type]


def test_plant_is_built_from_its_section_and_says_what_it_is() -> None:
    configs = [
        ec.PlantConfig(),
        ec.PlantConfig(inertia=0.01, friction=SMALL, ripple_amplitude=0.05, position=0.2),
        ec.PlantConfig(
            inertia=0.01,
            friction=SMALL,
            integrator=ec.IntegratorConfig(kind="rk4", substeps=3),
            velocity=-0.3,
            flexible=ec.FlexibleConfig(link_fraction=0.3, frequency_hz=120.0),
        ),
    ]
    for config in configs:
        plant = ec.Plant.from_config(config)
        assert isinstance(plant, ec.Plant)
        described = plant.config()
        # The ripple and the Taylor tolerance in force are written out (the
        # core resolves None; the static map's tolerance is the preset's).
        assert described == config.replace(
            ripple_amplitude=described.ripple_amplitude, integrator=described.integrator
        )
        assert described.ripple_amplitude == plant.ripple_amplitude
        want = config.integrator
        if want.kind == "taylor" and want.tolerance is None:
            want = want.replace(tolerance=PAPER["tolerance"])
        assert described.integrator == want == plant.integrator
        # The keyword constructor is the same path: its fields, its defaults.
        fields = {k: getattr(config, k) for k in ("ripple_amplitude", "integrator", "flexible")}
        direct = ec.Plant(
            config.inertia,
            config.friction,
            position=config.position,
            velocity=config.velocity,
            **fields,
        )
        _same(ec.Plant.from_config(described), plant)
        _same(direct, ec.Plant.from_config(config))
        # A dict is a section too.
        assert ec.Plant.from_config(described.to_dict()).config() == described


def test_plant_and_configuration_have_one_set_of_defaults() -> None:
    # The ripple: the paper's for Table 1's friction, none for any other, in both.
    paper = ec.Plant(PAPER["inertia"], ec.FrictionParams.paper())
    assert paper.ripple_amplitude == PAPER["ripple_amplitude"] == 0.1
    assert ec.Plant.from_config(ec.PlantConfig()).config() == paper.config()
    own = ec.Plant(0.01, SMALL)
    assert own.ripple_amplitude == 0.0
    # The integrator: the configuration leaves the tolerance to the plant,
    # which says the static map's, the preset's.
    assert ec.PlantConfig().integrator.tolerance is None
    assert own.config().integrator == ec.PlantConfig().integrator.replace(
        tolerance=PAPER["tolerance"]
    )
    _same(ec.Plant.from_config(ec.PlantConfig()), paper)


def test_the_closed_loop_plant_is_the_plant_of_its_section() -> None:
    # The loop builds its plant from the same section: the paper run's torques
    # held open loop on Plant.from_config(config.plant) retrace its positions.
    config = ec.SimConfig.paper().replace(duration=1.0)
    run = ec.simulate(config)
    plant = ec.Plant.from_config(config.plant)
    q, _ = plant.simulate(run.torque, config.period)
    assert np.array_equal(q[:-1], run.position[1:])


def test_an_integrator_field_of_the_other_kind_is_refused_with_its_path() -> None:
    taylor_with_substeps = ec.SimConfig(
        plant=ec.PlantConfig(integrator=ec.IntegratorConfig(kind="taylor", substeps=4))
    )
    with pytest.raises(ValueError, match=r"^plant\.integrator\.substeps: a field of integrator"):
        taylor_with_substeps.validate()
    rk4_with_tolerance = ec.SimConfig(
        plant=ec.PlantConfig(integrator=ec.IntegratorConfig(kind="rk4", tolerance=1e-10))
    )
    with pytest.raises(ValueError, match=r"^plant\.integrator\.tolerance: a field of integrator"):
        ec.Simulation(rk4_with_tolerance)
    # The sub-steps take effect under RK4 (and only there).
    base = ec.SimConfig.paper().replace(duration=2.0)
    rk = [
        ec.simulate(base.update({"plant.integrator": "rk4", "plant.integrator.substeps": n}))
        for n in (1, 10)
    ]
    assert not np.array_equal(rk[0].position, rk[1].position)
    # A bare kind is the kind with its defaults.
    assert ec.PlantConfig(integrator="rk4").integrator == ec.IntegratorConfig(
        kind="rk4", substeps=PAPER["substeps"]
    )


def test_a_flat_integrator_layout_in_toml_still_loads() -> None:
    text = '[plant]\nintegrator = "rk4"\nsubsteps = 4\ntolerance = 1e-13\n'
    config = ec.SimConfig.from_toml_string(text)
    assert config.plant.integrator == ec.IntegratorConfig(kind="rk4", substeps=4)
    text = '[plant]\nintegrator = "taylor"\nsubsteps = 4\ntolerance = 1e-12\n'
    config = ec.SimConfig.from_toml_string(text)
    assert config.plant.integrator == ec.IntegratorConfig(kind="taylor", tolerance=1e-12)
    # Round trip of the nested layout.
    again = ec.SimConfig.from_toml_string(config.to_toml())
    assert again == config


def test_identification_runs_the_configured_integrator() -> None:
    # The experiments build their plants from the configuration's section:
    # an RK4 configuration is identified on RK4, not on the default Taylor series.
    from encoder_ctrl.identify.experiments import plant_of

    config = ec.SimConfig.paper().update(
        {"plant.integrator": "rk4", "plant.integrator.substeps": 2, "plant.ripple_amplitude": 0.0}
    )
    plant = plant_of(config, velocity=0.2)
    assert plant.integrator == ec.IntegratorConfig(kind="rk4", substeps=2)
    assert plant.config() == config.plant.replace(velocity=0.2)
    # ... and a Plant given to the experiments keeps every field.
    from encoder_ctrl.identify.experiments import _config_of

    custom = ec.Plant(0.01, SMALL, integrator=ec.IntegratorConfig(kind="taylor", tolerance=1e-11))
    assert _config_of(custom).plant == custom.config()


def test_flexible_mode_and_its_section_are_one_concept() -> None:
    mode = ec.FlexibleMode(0.3, 120.0, 0.02)
    assert mode.config() == ec.FlexibleConfig(0.3, 120.0, 0.02)
    assert ec.FlexibleMode.from_config(mode.config()) == mode
    assert ec.PlantConfig(flexible=mode).flexible == mode.config()
    with pytest.raises(ValueError, match=r"^FlexibleMode: link_fraction must be in \(0, 1\)"):
        ec.FlexibleMode.from_config(ec.FlexibleConfig(link_fraction=1.5))


def test_bad_sections_are_refused_naming_the_field() -> None:
    with pytest.raises(ValueError, match=r"^Plant: inertia must be a finite number > 0"):
        ec.Plant.from_config(ec.PlantConfig(inertia=-1.0))
    with pytest.raises(
        ValueError, match=r"^FrictionParams: coulomb must be a finite number >= 0, got NaN"
    ):
        ec.Plant.from_config({"friction": {"coulomb": math.nan}})
    with pytest.raises(ValueError, match=r"^integrator\.substeps: unknown field"):
        ec.Plant.from_config({"integrator": {"kind": "taylor", "substeps": 5}})
    with pytest.raises(TypeError, match=r"must be a configuration section or a dict"):
        ec.Plant.from_config(3.0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^Plant: .*unexpected keyword argument 'substeps'"):
        ec.Plant(0.76, SMALL, substeps=5)


def test_sections_pickle() -> None:
    config = ec.Plant(0.01, SMALL).config()
    assert pickle.loads(pickle.dumps(config)) == config


def test_the_python_side_type_checks_are_structured_errors_too() -> None:
    bad = ec.SimConfig(plant=ec.PlantConfig(inertia=True))  # type: ignore[arg-type]
    with pytest.raises(ec.ConfigTypeError) as info:
        bad.validate()
    assert isinstance(info.value, TypeError)
    assert (info.value.path, info.value.expected, info.value.got) == (
        "plant.inertia",
        "a number, not a bool",
        "True",
    )
    strict = ec.SimConfig(plant=ec.PlantConfig(integrator=ec.IntegratorConfig(substeps=3)))
    with pytest.raises(ec.ConfigError) as refused:
        strict.validate()
    assert refused.value.path == "plant.integrator.substeps"
    assert str(refused.value) == f"{refused.value.path}: {refused.value.reason}"


def test_a_configuration_is_exported_once_and_pickles_without_it() -> None:
    config = ec.SimConfig.paper().replace(period=5e-4)
    first = config._core_dict()
    assert config._core_dict() is first and first == config.to_dict()
    assert config.to_dict() is not first  # the caller's copy is its own
    again = pickle.loads(pickle.dumps(config))
    assert again == config and "_core_dict_cache" not in again.__dict__
    assert ec.Simulation(config).period == 5e-4


@pytest.mark.parametrize(
    ("cls", "name", "value"),
    [
        (ec.DecompositionController, "boundary_layer", PAPER["boundary_layer"]),
        (ec.PDController, "error_pole", PAPER["error_pole"]),
        (ec.Foaw, "noise_band", PAPER["foaw_noise_band"]),
        (ec.Encoder, "phase", PAPER["encoder_phase"]),
        (ec.CosineReference, "amplitude", PAPER["reference_amplitude"]),
        (ec.Plant, "ripple_period", PAPER["ripple_period"]),
    ],
)
def test_help_shows_the_defaults_of_the_sections(cls: type, name: str, value: float) -> None:
    import inspect

    params = inspect.signature(cls).parameters
    assert params[name].default == value
    assert all(p.default is not Ellipsis for p in params.values())

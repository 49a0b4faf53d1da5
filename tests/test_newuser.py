"""A new user's path: the sine reference, a sampled reference past
its end, the joint described once, dotted updates, settings guidance, result
names, plots, DivergenceError and the walkthrough example."""

from __future__ import annotations

import math
import runpy
import warnings
from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import encoder_ctrl as ec  # noqa: E402
from encoder_ctrl import (  # noqa: E402
    BackwardDifference,
    ControllerConfig,
    Encoder,
    EstimatorConfig,
    FrictionConfig,
    PlantConfig,
    ReferenceConfig,
    SampledReference,
    SimConfig,
    SineReference,
    simulate,
)
from encoder_ctrl.preset import PAPER  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
OWN = FrictionConfig(viscous=0.02, coulomb=0.3, static=0.15, stribeck=200.0)

# ------------------------------------------------------------ references


def test_sine_matches_its_closed_form() -> None:
    a, f, phase, offset = 0.02, 0.2, 0.7, -0.1
    t = np.linspace(-1.0, 12.0, 1001)
    w = 2 * math.pi * f
    q, qd, qdd = SineReference(a, f, phase, offset).sample(t)
    np.testing.assert_allclose(q, offset + a * np.sin(w * t + phase), rtol=0, atol=1e-15)
    np.testing.assert_allclose(qd, a * w * np.cos(w * t + phase), rtol=0, atol=1e-15)
    np.testing.assert_allclose(qdd, -a * w * w * np.sin(w * t + phase), rtol=0, atol=1e-15)
    assert SineReference(a, f).at(0.0) == (0.0, a * w, 0.0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"frequency_hz": -1.0}, "frequency_hz"),
        ({"amplitude": math.nan}, "amplitude"),
        ({"phase": math.inf}, "phase"),
        ({"offset": math.nan}, "offset"),
    ],
)
def test_sine_refuses_bad_values_by_name(kwargs: dict[str, float], name: str) -> None:
    args = {"amplitude": 0.02, "frequency_hz": 0.2, **kwargs}
    with pytest.raises(ValueError, match=f"SineReference.*{name}"):
        SineReference(**args)
    config = SimConfig(reference=ReferenceConfig(kind="sine", **args))
    with pytest.raises(ValueError, match=f"reference.{name}: "):
        config.validate()


def test_sine_kind_runs_the_loop_like_the_reference() -> None:
    config = SimConfig(
        reference=ReferenceConfig(kind="sine", amplitude=0.003, frequency_hz=0.25), duration=1.0
    )
    r = simulate(config)
    q, qd, _ = SineReference(0.003, 0.25).sample(r.t)
    np.testing.assert_array_equal(r.ref_position, q)
    np.testing.assert_array_equal(r.ref_velocity, qd)


def test_sampled_reference_is_a_standstill_past_its_end() -> None:
    t = np.arange(11) * 0.1
    ref = SampledReference(np.sin(t), np.cos(t), -np.sin(t), 0.1)
    q, qd, qdd = ref.sample(np.array([-0.5, 1.0, 1.5, 20.0]))
    assert list(q) == [0.0, math.sin(1.0), math.sin(1.0), math.sin(1.0)]
    assert list(qd) == [0.0, math.cos(1.0), 0.0, 0.0]
    assert list(qdd) == [0.0, -math.sin(1.0), 0.0, 0.0]


def test_sampled_reference_held_past_its_end_does_not_diverge() -> None:
    # The case: 20 s run on a 10 s reference.
    T = 1e-3
    t = np.arange(10_001) * T
    w = 0.5 * math.pi
    ref = ReferenceConfig(
        kind="sampled",
        sampled_position=tuple(0.003 * np.sin(w * t)),
        sampled_velocity=tuple(0.003 * w * np.cos(w * t)),
        sampled_acceleration=tuple(-0.003 * w * w * np.sin(w * t)),
        sampled_period=T,
    )
    r = simulate(SimConfig(reference=ref, duration=20.0))
    assert np.all(np.isfinite(r.position))
    assert r.ref_velocity[-1] == 0.0
    assert abs(r.true_error_counts[-1]) < 50


def test_sampled_arrays_go_to_a_side_file(tmp_path: Path) -> None:
    n = 20_001
    t = np.arange(n) * 1e-3
    ref = ReferenceConfig(
        kind="sampled",
        sampled_position=tuple(np.sin(t)),
        sampled_velocity=tuple(np.cos(t)),
        sampled_acceleration=tuple(-np.sin(t)),
    )
    config = SimConfig(reference=ref)
    sub = tmp_path / "runs"
    sub.mkdir()
    path = sub / "exp.toml"
    config.save_toml(path)
    text = path.read_text()
    assert len(text) < 5000 and "np.float64" not in text
    assert 'sampled_file = "exp.samples.npz"' in text
    assert (sub / "exp.samples.npz").exists()
    assert SimConfig.from_toml(path) == config  # relative to the TOML, not the cwd
    again = SimConfig.from_toml_string(text, base=sub)
    assert again == config
    with pytest.raises(ValueError, match="reference.sampled_file: cannot read"):
        SimConfig.from_toml_string(text, base=tmp_path)


# ------------------------------------------------------ your joint in one place


def test_the_nominal_model_defaults_to_the_plant() -> None:
    plant = PlantConfig(inertia=0.05, friction=OWN)
    sim = ec.Simulation(SimConfig(plant=plant, duration=0.5))
    explicit = ec.Simulation(
        SimConfig(
            plant=plant,
            controller=ControllerConfig(inertia=0.05, nominal=OWN),
            duration=0.5,
        )
    )
    a, b = sim.run(steps=500), explicit.run(steps=500)
    np.testing.assert_array_equal(a.torque, b.torque)
    assert SimConfig().controller.nominal is None and SimConfig().controller.inertia is None


def test_own_friction_has_no_ripple_unless_asked() -> None:
    # With the ripple the joint would stick at a different torque: compare
    # against an explicit ripple_amplitude = 0.
    own = SimConfig(plant=PlantConfig(friction=OWN), duration=0.5)
    zero = own.update({"plant.ripple_amplitude": 0.0})
    paper = own.update({"plant.ripple_amplitude": PAPER["ripple_amplitude"]})
    a, b, c = (simulate(x) for x in (own, zero, paper))
    np.testing.assert_array_equal(a.position, b.position)
    assert not np.array_equal(a.position, c.position)
    # The paper preset keeps its ripple.
    p = simulate(SimConfig(duration=0.5))
    q = simulate(SimConfig(duration=0.5).update({"plant.ripple_amplitude": 0.1}))
    np.testing.assert_array_equal(p.position, q.position)


def test_dotted_updates() -> None:
    cfg = SimConfig.paper().update({"plant.friction.coulomb": 0.4, "period": 5e-4})
    assert cfg.plant.friction.coulomb == 0.4 and cfg.period == 5e-4
    assert SimConfig.paper().plant.friction.coulomb != 0.4  # a copy
    nominal = cfg.update({"controller.nominal.static": 0.2}).controller.nominal
    assert nominal == cfg.plant.friction.replace(static=0.2)  # from the plant's
    flex = cfg.update({"plant.flexible.frequency_hz": 50.0}).plant.flexible
    assert flex is not None and flex.frequency_hz == 50.0
    arr = cfg.update({"reference.sampled_position": np.zeros(3)}).reference.sampled_position
    assert arr == (0.0, 0.0, 0.0)
    with pytest.raises(KeyError, match=r"'plant.coulomb'.*did you mean plant.friction.coulomb"):
        cfg.update({"plant.coulomb": 0.4})
    with pytest.raises(KeyError, match="'plant.friction.colomb'.*fields of plant.friction"):
        cfg.update({"plant.friction.colomb": 0.4})
    with pytest.raises(TypeError, match="plant.inertia: must be a number"):
        cfg.update({"plant.inertia": True})
    with pytest.raises(ValueError, match="plant.friction.coulomb: must be"):
        cfg.update({"plant.friction.coulomb": -1.0}).validate()


# ------------------------------------------------------------ guidance


def _counts_over(j: int, speed: float, R: float, T: float) -> float:
    return speed * j * T / R


@pytest.mark.parametrize(
    ("n", "T", "v", "d"),
    [(16384, 5e-4, 0.01, 0.1), (1_024_000, 1e-3, 0.002, 0.1), (4096, 1e-3, 0.5, 0.02)],
)
def test_suggest_estimator_meets_the_relations(n: int, T: float, v: float, d: float) -> None:
    R = Encoder(n).resolution
    s = ec.suggest_estimator(R, T, v, d)
    # m from the delay budget (lag about jT/2), s the most a window of m collects.
    assert s.max_steps == math.floor(2 * d / T + 1e-9)
    assert s.min_pulses <= _counts_over(s.max_steps, v, R, T) < s.min_pulses + 1
    assert s.rel_accuracy == 2 / s.min_pulses
    assert s.window <= s.max_steps and s.delay <= d
    assert s.bound == pytest.approx(2 * R / (s.window * T))
    # A simulated ramp at min_speed: the estimator's window is the suggestion's
    # and its error is within the bound.
    t = np.arange(4 * s.max_steps) * T
    q = v * t + 0.3 * R
    est = s.estimator().process(Encoder(n).counts(q))
    tail = slice(2 * s.max_steps, None)
    assert np.all(est.window[tail] <= s.window)
    pulses = np.rint(est.velocity[tail] * est.window[tail] * T / R)
    assert np.all(pulses >= s.min_pulses)  # the threshold is met: the 2/s bound holds
    assert np.all(np.abs(est.velocity[tail] - v) <= 2 / s.min_pulses * np.abs(est.velocity[tail]))


def test_suggest_estimator_refuses_what_cannot_work() -> None:
    with pytest.raises(ValueError, match="did you pass pulses per revolution"):
        ec.suggest_estimator(16384, 1e-3, 0.01, 0.1)
    with pytest.raises(ValueError, match="max_delay must be at least half a period"):
        ec.suggest_estimator(1e-3, 1e-3, 0.01, 1e-4)
    with pytest.raises(ValueError, match="only .* pulses arrive"):
        ec.suggest_estimator(Encoder(1024).resolution, 1e-3, 1e-4, 0.05)
    with pytest.raises(ValueError, match="min_speed must be a finite number > 0"):
        ec.suggest_estimator(1e-3, 1e-3, -1.0, 0.1)


def test_resolution_and_rel_accuracy_hints() -> None:
    with pytest.raises(ValueError, match=r"did you pass pulses per revolution\? use Encoder"):
        BackwardDifference(16384, 1e-3, min_pulses=1, max_steps=10)
    with pytest.raises(ValueError, match=r"rel_accuracy.*fraction.*0.02 means 2 %"):
        BackwardDifference(1e-5, 1e-3, rel_accuracy=2.0, max_steps=10)
    BackwardDifference(1e-5, 1e-3, rel_accuracy=1.0, max_steps=10)
    with pytest.raises(ValueError, match="estimator.rel_accuracy: .*fraction"):
        SimConfig(estimator=EstimatorConfig(rel_accuracy=2.0)).validate()


def test_window_at_its_cap_warns() -> None:
    at_cap = SimConfig(estimator=EstimatorConfig(min_pulses=10_000, max_steps=50), duration=1.0)
    with pytest.warns(ec.simulation.WindowAtCapWarning, match="cap m = 50 in 95 %"):
        simulate(at_cap)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        simulate(SimConfig(duration=1.0))


def test_scaled_gains_give_table_2_for_the_paper_joint() -> None:
    g = ec.scaled_gains(PAPER["inertia"], PAPER["period"])
    assert g["error_pole"] == PAPER["error_pole"]
    assert g["adaptation_gain"] == pytest.approx(PAPER["adaptation_gain"], rel=1e-15)
    assert g["boundary_layer"] == pytest.approx(PAPER["boundary_layer"], rel=1e-15)
    assert g["param_boundary_layers"] == pytest.approx(tuple(PAPER["param_boundary_layers"]))
    slow = ec.scaled_gains(0.76, 2e-3)
    assert slow["error_pole"] * 2e-3 == pytest.approx(0.2)


# ------------------------------------------------------------ results


def test_error_names_and_counts() -> None:
    r = simulate(SimConfig(duration=1.0))
    np.testing.assert_array_equal(r.true_error, r.position - r.ref_position)
    np.testing.assert_array_equal(r.measured_error, r.error)
    np.testing.assert_allclose(r.true_error_counts * r.resolution, r.true_error, atol=1e-18)
    # The measured error is theta - q_ref with theta a whole number of counts.
    theta = r.count * r.resolution
    np.testing.assert_allclose(r.measured_error, theta - r.ref_position, atol=1e-15)
    m = r.metrics()
    assert m["rms_error_counts"] == pytest.approx(np.sqrt(np.mean(r.true_error_counts**2)))
    assert m["rms_measured_error_counts"] == pytest.approx(
        np.sqrt(np.mean(r.measured_error_counts**2))
    )


def test_plots_have_units() -> None:
    r = simulate(SimConfig(duration=0.5))
    axes = r.plot()
    labels = [a.get_ylabel() for a in axes]
    assert labels == [
        "position [rad]",
        "tracking error [counts]",
        "velocity [rad/s]",
        "torque [N m]",
    ]
    assert axes[-1].get_xlabel() == "time [s]"
    est = BackwardDifference(r.resolution, r.period, min_pulses=10, max_steps=50).process(r.count)
    ax = est.plot(period=r.period, true_velocity=r.velocity)
    assert [a.get_ylabel() for a in ax] == ["velocity [rad/s]", "window j [samples]"]
    with pytest.raises(ValueError, match="axes must be 4"):
        r.plot(axes=[ax[0]])
    import matplotlib.pyplot as plt

    plt.close("all")


def test_divergence_names_the_cause_and_keeps_the_steps() -> None:
    config = SimConfig(controller=ControllerConfig(error_pole=2000.0), duration=5.0)
    with pytest.raises(ec.DivergenceError) as info:
        simulate(config)
    err = info.value
    assert isinstance(err, RuntimeError)
    assert err.cause == "error_pole"
    assert "likely cause: the error pole lambda too large" in str(err)
    assert isinstance(err.partial, ec.SimResult) and len(err.partial) > 0
    assert np.all(np.isfinite(err.partial.torque))


# ------------------------------------------------------------ the walkthrough


def test_walkthrough_runs(tmp_path: Path) -> None:
    module = runpy.run_path(str(REPO / "docs" / "examples" / "walkthrough.py"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = module["main"](tmp_path)
    s = out["suggestion"]
    assert (s.min_pulses, s.max_steps) == (5, 400)
    assert out["metrics"]["rms_error_counts"] < 1.0
    assert out["pd_metrics"]["rms_error_counts"] > out["metrics"]["rms_error_counts"]
    for name in ("walkthrough_run.png", "walkthrough_estimate.png", "walkthrough.toml"):
        assert (tmp_path / name).stat().st_size > 0


def test_docstring_examples_hold() -> None:
    import doctest

    from encoder_ctrl import guidance, references

    for module in (guidance, references):
        failures, tried = doctest.testmod(module, raise_on_error=False)
        assert tried > 0 and failures == 0, module.__name__

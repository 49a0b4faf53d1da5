"""The drive model: the delay between the computed and the applied torque
(``SimConfig.delay_steps``), the first-order torque loop
(``plant.torque_bandwidth_hz``) and the noise on the differentiator's output
(``estimator.noise``), each against an independent reference."""

from __future__ import annotations

import dataclasses as dc
import math
from typing import Any

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import encoder_ctrl as ec
from encoder_ctrl import _core
from reference import differentiator as reference_differentiator

T = 1e-3
M = 0.76


def _loop(**fields: Any) -> ec.SimConfig:
    """A PD loop on a ramp (zero reference acceleration): its torque can be
    recomputed from the records alone."""
    return dc.replace(
        ec.SimConfig(),
        controller=ec.ControllerConfig(kind="pd", inertia=M, error_pole=50.0),
        reference=ec.ReferenceConfig(kind="ramp", velocity=0.5),
        **fields,
    )


# ------------------------------------------------------------------ delay


@pytest.mark.parametrize("delay", [0, 1, 3])
def test_the_torque_of_sample_k_reaches_the_plant_at_k_plus_d(delay: int) -> None:
    config = _loop(delay_steps=delay)
    run = ec.Simulation(config).run(steps=800, record="all")
    # The law's output from the records, by a PD controller of its own.
    pd = _core.PDController(M, error_pole=50.0)
    theta = run.count * run.resolution
    computed = np.array(
        [
            pd.update(float(q), float(v), float(r), float(w), 0.0)
            for q, v, r, w in zip(theta, run.velocity_estimate, run.ref_position, run.ref_velocity)
        ]
    )
    assert np.all(run.torque[:delay] == 0.0)
    assert np.array_equal(run.torque[delay:], computed[: len(computed) - delay])
    # The torque column is what the plant received: a plant fed with it
    # alone retraces the run's positions bit for bit.
    plant = ec.Plant.from_config(config.plant)
    q, v = plant.simulate(run.torque, T)
    assert np.array_equal(q[:-1], run.position[1:]) and np.array_equal(v[:-1], run.velocity[1:])


def test_a_delay_changes_the_closed_loop_and_zero_is_the_default() -> None:
    base = ec.Simulation(ec.SimConfig()).run(seconds=2.0, record="none").metrics()
    zero = ec.Simulation(dc.replace(ec.SimConfig(), delay_steps=0))
    assert zero.run(seconds=2.0, record="none").metrics() == base
    late = ec.Simulation(dc.replace(ec.SimConfig(), delay_steps=1)).run(seconds=2.0, record="none")
    assert late.metrics()["rms_error_counts"] != base["rms_error_counts"]


# ------------------------------------------------------------ torque loop


def _reference_torque_loop(
    commands: np.ndarray, f: float, friction: dict[str, float], v0: float, z0: float = 0.0
) -> np.ndarray:
    """scipy's Radau (rtol 1e-10) of the continuous system, period by period
    with the command held: ``M qdd = tau_a - F``, ``d tau_a/dt = 2 pi f
    (tau_c - tau_a)``; F the sliding friction ``B v + Fc sgn(v)`` (the test
    keeps ``v > 0``) or LuGre's with its bristle state."""
    a = 2 * math.pi * f
    B, Fc = friction["viscous"], friction["coulomb"]
    lugre = "bristle_stiffness" in friction
    y = np.array([0.0, v0, 0.0] + ([z0] if lugre else []))
    out = []
    for tc in commands:

        def rhs(_t: float, y: np.ndarray, tc: float = float(tc)) -> list[float]:
            v, ta = y[1], y[2]
            if lugre:
                s0, s1 = friction["bristle_stiffness"], friction["bristle_damping"]
                g = Fc + friction["static"] * math.exp(-friction["stribeck"] * v * v)
                dz = v - s0 * abs(v) * y[3] / g
                force = s0 * y[3] + s1 * dz + B * v
                return [v, (ta - force) / M, a * (tc - ta), dz]
            return [v, (ta - B * v - Fc * np.sign(v)) / M, a * (tc - ta)]

        y = solve_ivp(rhs, (0.0, T), y, method="Radau", rtol=1e-10, atol=1e-13).y[:, -1]
        out.append(y.copy())
    return np.array(out)


def _commands(n: int) -> np.ndarray:
    k = np.arange(n)
    return 20 + 8 * np.sin(2 * np.pi * k / 97) + 3.0 * (k % 13 == 0)


FREE = {"viscous": 0.0, "coulomb": 0.0, "static": 0.0, "stribeck": 0.0}
COULOMB = {"viscous": 0.5, "coulomb": 2.0, "static": 0.0, "stribeck": 0.0}


@pytest.mark.parametrize("friction", [FREE, COULOMB], ids=["free", "coulomb"])
@pytest.mark.parametrize("f", [50.0, 1000.0, 20000.0])
def test_the_torque_loop_against_an_independent_integration(
    friction: dict[str, float], f: float
) -> None:
    """Tolerances: the reference's own error (rtol 1e-10 on states of order
    1 over 150 periods, about 1e-9) dominates; the core's two-level hold is
    exact for a force that does not depend on velocity and leaves 1e-11 rad
    with B = 0.5 at 50 Hz (measured against rtol 1e-12)."""
    commands = _commands(150)
    plant = ec.Plant(
        M,
        ec.FrictionConfig(**friction),
        ripple_amplitude=0.0,
        velocity=1.0,
        torque_bandwidth_hz=f,
    )
    got = []
    for c in commands:
        plant.step(float(c), T)
        got.append((plant.position, plant.velocity, plant.applied_torque))
    ours, ref = np.array(got), _reference_torque_loop(commands, f, friction, 1.0)
    assert ref[:, 1].min() > 0.5  # sliding throughout
    assert np.abs(ours[:, 0] - ref[:, 0]).max() <= 2e-9
    assert np.abs(ours[:, 1] - ref[:, 1]).max() <= 2e-9
    assert np.abs(ours[:, 2] - ref[:, 2]).max() <= 1e-9
    # The lag is there: an ideal loop parts from it by far more.
    ideal = ec.Plant(M, ec.FrictionConfig(**friction), ripple_amplitude=0.0, velocity=1.0)
    q, _ = ideal.simulate(commands, T)
    assert np.abs(q - ref[:, 0]).max() > 1e3 * 2e-9 / f


@pytest.mark.parametrize("f", [50.0, 1000.0])
def test_the_torque_loop_under_lugre(f: float) -> None:
    """LuGre's force depends on the torque's shape through ``dz/dt``: the
    velocity error is larger (1.4e-8 rad/s at 50 Hz, 1.2e-10 at 1 kHz against
    rtol 1e-12); tolerance 5e-8 rad/s, 2e-9 rad."""
    friction = {
        "viscous": 0.5,
        "coulomb": 2.0,
        "static": 1.0,
        "stribeck": 4.0,
        "bristle_stiffness": 1e4,
        "bristle_damping": 30.0,
    }
    commands = _commands(40)
    plant = ec.Plant(
        M,
        ec.FrictionConfig(kind="lugre", **friction),
        ripple_amplitude=0.0,
        torque_bandwidth_hz=f,
    )
    plant.set_state(0.0, 1.0, 2.0 / 1e4)
    got = []
    for c in commands:
        plant.step(float(c), T)
        got.append((plant.position, plant.velocity, plant.applied_torque, plant.bristle_deflection))
    ours = np.array(got)
    ref = _reference_torque_loop(commands, f, friction, 1.0, 2.0 / 1e4)
    assert np.abs(ours[:, 0] - ref[:, 0]).max() <= 2e-9
    assert np.abs(ours[:, 1] - ref[:, 1]).max() <= 5e-8
    assert np.abs(ours[:, 2] - ref[:, 2]).max() <= 1e-9
    assert np.abs(ours[:, 3] - ref[:, 3]).max() <= 1e-9


def test_the_applied_torque_is_the_exponential_and_the_section_round_trips() -> None:
    plant = ec.Plant(M, ec.FrictionParams.paper(), torque_bandwidth_hz=200.0)
    assert plant.torque_bandwidth_hz == 200.0 and plant.applied_torque == 0.0
    a = 2 * math.pi * 200.0
    expect = 0.0
    for k in range(30):
        tau = 12.0 if k < 20 else -3.0
        plant.step(tau, T)
        expect = tau + (expect - tau) * math.exp(-a * T)
        assert plant.applied_torque == pytest.approx(expect, rel=1e-13, abs=1e-13)
    assert plant.config().torque_bandwidth_hz == 200.0
    again = ec.Plant.from_config(plant.config())
    assert again.torque_bandwidth_hz == 200.0
    copy = plant.__copy__()
    assert copy.applied_torque == plant.applied_torque
    plant.set_state(0.0, 0.0)
    assert plant.applied_torque == 0.0
    assert ec.Plant(M, ec.FrictionParams.paper()).torque_bandwidth_hz is None


def test_the_torque_loop_in_the_paper_loop() -> None:
    ideal = ec.Simulation(ec.SimConfig()).run(seconds=2.0, record="none").metrics()
    fast, slow = (
        ec.Simulation(dc.replace(ec.SimConfig(), plant=ec.PlantConfig(torque_bandwidth_hz=f)))
        .run(seconds=2.0, record="none")
        .metrics()["rms_error_counts"]
        for f in (1e6, 100.0)
    )
    # A loop far faster than the period is nearly ideal; a slow one is not
    # (50 Hz, a 3 ms lag, destabilises the paper's loop: the run diverges).
    ideal_rms = ideal["rms_error_counts"]
    assert abs(fast - ideal_rms) <= 0.01 * ideal_rms, (fast, ideal_rms)
    assert abs(slow - ideal_rms) > 0.02 * ideal_rms, (slow, ideal_rms)


# -------------------------------------------------------------- the noise

R = 2 * math.pi / 1_024_000


def test_the_noise_is_standard_normal_times_sigma() -> None:
    """On constant counts the filter state is 0, so the output is the noise
    alone. N = 200000 draws, seed 11: mean, variance, the share within one
    sigma and the lag-1 correlation, each within 4 standard errors (a false
    failure about once in 16000)."""
    sigma, n = 0.3, 200_000
    d = ec.Differentiator(R, T, 100.0, noise=sigma, seed=11)
    out = d.process(np.zeros(n, np.int64)).velocity / sigma
    assert abs(out.mean()) <= 4 / math.sqrt(n)
    assert abs(out.var() - 1) <= 4 * math.sqrt(2 / n)
    p = math.erf(1 / math.sqrt(2))
    assert abs(np.mean(np.abs(out) < 1) - p) <= 4 * math.sqrt(p * (1 - p) / n)
    assert abs(np.corrcoef(out[1:], out[:-1])[0, 1]) <= 4 / math.sqrt(n)
    # Not the encoder's stream: uncorrelated with its edge errors of the same seed.
    enc = ec.Encoder(pulses_per_rev=1_024_000, phase=0.0, edge_tolerance=0.4, seed=11)
    edges = np.array([enc.edge_position(i) / R - i for i in range(20_000)])
    assert abs(np.corrcoef(edges, out[:20_000])[0, 1]) <= 4 / math.sqrt(20_000)


def test_the_noise_is_on_the_output_only_and_reproducible() -> None:
    counts = np.cumsum(np.random.default_rng(3).integers(0, 40, 3000)).astype(np.int64)
    clean = np.array(reference_differentiator(counts.tolist(), R, T, 100.0))
    a = ec.Differentiator(R, T, 100.0, noise=0.2, seed=7).process(counts).velocity
    b = ec.Differentiator(R, T, 100.0, noise=0.4, seed=7).process(counts).velocity
    # Same draws scaled: noise added after the filter, never fed back into it.
    np.testing.assert_allclose(b - clean, 2 * (a - clean), rtol=1e-9, atol=1e-9)
    assert np.std(a - clean) == pytest.approx(0.2, rel=0.1)
    d = ec.Differentiator(R, T, 100.0, noise=0.2, seed=7)
    first = d.process(counts).velocity
    assert np.array_equal(first, a)
    d.reset()
    assert np.array_equal(d.process(counts).velocity, a)
    other = ec.Differentiator(R, T, 100.0, noise=0.2, seed=8).process(counts).velocity
    assert not np.array_equal(other, a)
    # No noise: the reference to the bit, and no draws.
    assert np.array_equal(ec.Differentiator(R, T, 100.0, noise=0.0).process(counts).velocity, clean)
    # A section carries the noise; the seed is the configuration's (0 alone).
    e = ec.Differentiator(R, T, 100.0, noise=0.2, seed=0)
    f = ec.Differentiator.from_config(e.config(), resolution=R, period=T)
    assert f.noise == 0.2 and f.seed == 0
    assert np.array_equal(f.process(counts).velocity, e.process(counts).velocity)


def test_the_noise_in_the_closed_loop() -> None:
    def run(noise: float, seed: int) -> ec.SimResult:
        config = dc.replace(
            ec.SimConfig(),
            estimator=ec.EstimatorConfig(kind="differentiator", noise=noise),
            seed=seed,
        )
        return ec.Simulation(config).run(seconds=1.0)

    quiet, loud, again, other = run(0.0, 0), run(0.05, 0), run(0.05, 0), run(0.05, 1)
    assert np.array_equal(loud.torque, again.torque)
    assert not np.array_equal(loud.torque, other.torque)
    step = [np.sqrt(np.mean(np.diff(r.torque) ** 2)) for r in (quiet, loud)]
    assert step[1] > 2 * step[0]


# -------------------------------------------------------------- bad input

BAD = [
    ({"delay_steps": -1}, ValueError, r"delay_steps: must be an integer in \[0, 1048576\], got -1"),
    (
        {"delay_steps": 1 << 20 | 1},
        ValueError,
        r"delay_steps: must be an integer in \[0, 1048576\]",
    ),
    ({"delay_steps": 1.5}, TypeError, r"delay_steps: "),
    (
        {"plant": {"torque_bandwidth_hz": 0.0}},
        ValueError,
        r"plant\.torque_bandwidth_hz: must be a finite number > 0, got 0",
    ),
    ({"plant": {"torque_bandwidth_hz": -5.0}}, ValueError, r"plant\.torque_bandwidth_hz: .*> 0"),
    ({"plant": {"torque_bandwidth_hz": math.inf}}, ValueError, r"plant\.torque_bandwidth_hz"),
    ({"plant": {"torque_bandwidth_hz": 1e308}}, ValueError, r"plant\.torque_bandwidth_hz"),
    (
        {"plant": {"torque_bandwidth_hz": "fast"}},
        TypeError,
        r"plant\.torque_bandwidth_hz: .*real number",
    ),
    (
        {"estimator": {"kind": "differentiator", "noise": -0.1}},
        ValueError,
        r"estimator\.noise: must be a finite number >= 0, got -0\.1",
    ),
    (
        {"estimator": {"kind": "differentiator", "noise": math.nan}},
        ValueError,
        r"estimator\.noise: must be a finite number >= 0",
    ),
]


@pytest.mark.parametrize(("fields", "error", "message"), BAD)
def test_bad_drive_values_are_refused_at_their_path(
    fields: dict[str, Any], error: type[Exception], message: str
) -> None:
    with pytest.raises(error, match=message):
        _core.Simulation(fields)
    with pytest.raises(error, match=message):
        ec.SimConfig.from_dict(fields).validate()


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (
            lambda: ec.Differentiator(R, T, 100.0, noise=-1.0),
            ValueError,
            r"Differentiator: noise must be a finite number >= 0, got -1",
        ),
        (lambda: ec.Differentiator(R, T, 100.0, noise=0.1, seed=1.5), TypeError, r"seed"),
        (
            lambda: ec.Plant(M, ec.FrictionParams.paper(), torque_bandwidth_hz=-1.0),
            ValueError,
            r"Plant: torque_bandwidth_hz must be a finite number > 0, got -1",
        ),
    ],
)
def test_bad_standalone_values(call: Any, error: type[Exception], message: str) -> None:
    with pytest.raises(error, match=message):
        call()

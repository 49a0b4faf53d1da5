"""Every compiled object is built from its configuration section by the core
and says what it is: ``X.from_config(section, **context)`` and
``x.config()``, with ``X.from_config(x.config(), **context)`` behaving
exactly, bit for bit, as ``x`` did when built, and the direct constructors
building the same section from their arguments."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from encoder_ctrl import (
    BackwardDifference,
    ControllerConfig,
    CosineReference,
    DecompositionController,
    Differentiator,
    Encoder,
    EncoderConfig,
    EstimatorConfig,
    Euler,
    FixedWindow,
    Foaw,
    FrictionConfig,
    FrictionParams,
    KalmanFilter,
    NominalController,
    PDController,
    RampReference,
    ReferenceConfig,
    SampledReference,
    SineReference,
    TrackingLoop,
)
from encoder_ctrl.comparison.catalog import CATALOG
from encoder_ctrl.estimators import Estimates, estimator_from_config

R, T = 2 * math.pi / 4096, 1e-3
NOMINAL = FrictionParams(2.5, 1.5, 3.0, 25.0)


def counts() -> np.ndarray:
    """A slow, reversing motion with bursts: every window and threshold is met."""
    t = np.arange(3000) * T
    return np.floor(400 * np.sin(3 * t) + 30 * np.sin(40 * t) * t).astype(np.int64)


def estimates(est: Any) -> tuple[bytes, bytes, bytes]:
    e = est.process(counts())
    assert isinstance(e, Estimates)
    return e.velocity.tobytes(), e.window.tobytes(), e.bound.tobytes()


# (class, the direct construction, the section it is built from), every
# parameter away from its default.
ESTIMATORS: list[tuple[type, Callable[[], Any], EstimatorConfig]] = [
    (
        BackwardDifference,
        lambda: BackwardDifference(R, T, min_pulses=7, max_steps=37),
        EstimatorConfig(kind="backward", min_pulses=7, max_steps=37),
    ),
    (Euler, lambda: Euler(R, T), EstimatorConfig(kind="euler")),
    (FixedWindow, lambda: FixedWindow(R, T, 11), EstimatorConfig(kind="fixed", steps=11)),
    (
        Differentiator,
        lambda: Differentiator(R, T, 37.5),
        EstimatorConfig(kind="differentiator", cutoff_hz=37.5),
    ),
    (
        Foaw,
        lambda: Foaw(R, T, 23, 1.7, "best"),
        EstimatorConfig(kind="foaw", max_steps=23, noise_band=1.7, fit="best"),
    ),
    (
        KalmanFilter,
        lambda: KalmanFilter(R, T, 3e-4, 2.5e-7, 0.3),
        EstimatorConfig(kind="kalman", accel_noise=3e-4, meas_var=2.5e-7, init_vel_var=0.3),
    ),
    (
        TrackingLoop,
        lambda: TrackingLoop(R, T, 42.0, True),
        EstimatorConfig(kind="tracking_loop", bandwidth_hz=42.0, snap_to_zero=True),
    ),
]


@pytest.mark.parametrize(
    ("cls", "direct", "section"), ESTIMATORS, ids=lambda v: getattr(v, "KIND", "")
)
def test_estimators_round_trip_bit_for_bit(cls: Any, direct: Any, section: EstimatorConfig) -> None:
    x = direct()
    assert cls.KIND == section.kind
    assert x.config() == section
    built = cls.from_config(section, resolution=R, period=T)
    assert type(built) is cls  # the Python class, with its Estimates
    assert built.config() == section
    again = cls.from_config(x.config(), resolution=x.resolution, period=x.period)
    assert (again.resolution, again.period) == (R, T)
    reference = estimates(x)
    assert estimates(built) == reference
    assert estimates(again) == reference
    assert estimates(estimator_from_config(section, resolution=R, period=T)) == reference
    assert estimates(cls.from_config(section.to_dict(), resolution=R, period=T)) == reference
    if cls is not Euler:  # the section is what was built: the default one estimates otherwise
        default = cls.from_config(EstimatorConfig(kind=cls.KIND), resolution=R, period=T)
        assert estimates(default) != reference


def test_estimator_sections_are_written_out() -> None:
    # A relative accuracy goes back as its threshold, s = ceil(2/r).
    b = BackwardDifference(R, T, rel_accuracy=0.05, max_steps=50)
    assert b.config() == EstimatorConfig(kind="backward", min_pulses=40, max_steps=50)
    # Neither: the section takes the preset's threshold (the constructor
    # asks for one of the two).
    b = BackwardDifference.from_config(EstimatorConfig(kind="backward"), resolution=R, period=T)
    assert b.config() == EstimatorConfig(kind="backward", min_pulses=100, max_steps=200)
    with pytest.raises(ValueError, match="neither"):
        BackwardDifference(R, T, max_steps=5)
    # The Kalman filter's variances in use.
    k = KalmanFilter(R, T, 1e-6)
    assert (k.config().meas_var, k.config().init_vel_var) == (R * R / 12, (R / T) ** 2)
    assert estimates(KalmanFilter.from_config(k.config(), resolution=R, period=T)) == estimates(k)


def test_estimator_sections_are_refused_by_kind_and_field() -> None:
    with pytest.raises(ValueError) as info:
        BackwardDifference.from_config(EstimatorConfig(kind="euler"), resolution=R, period=T)
    assert str(info.value) == (
        "estimator.kind: BackwardDifference is built from kind 'backward', got 'euler'"
    )
    with pytest.raises(ValueError, match=r"^estimator\.steps: must be an integer in"):
        FixedWindow.from_config(EstimatorConfig(kind="fixed", steps=0), resolution=R, period=T)
    with pytest.raises(ValueError, match=r"^estimator\.kind: unknown variant `nope`"):
        estimator_from_config({"kind": "nope"}, resolution=R, period=T)
    with pytest.raises(TypeError, match="resolution"):
        Euler.from_config(EstimatorConfig(kind="euler"), period=T)  # type: ignore[call-arg]
    with pytest.raises(TypeError, match="configuration section or a dict"):
        Euler.from_config(Euler(R, T), resolution=R, period=T)  # type: ignore[arg-type]
    # The direct constructors keep naming their parameter.
    with pytest.raises(ValueError, match=r"^FixedWindow: steps must be"):
        FixedWindow(R, T, 0)


def test_a_python_subclass_is_built_by_from_config() -> None:
    class Mine(FixedWindow):
        pass

    m = Mine.from_config(EstimatorConfig(kind="fixed", steps=4), resolution=R, period=T)
    assert type(m) is Mine and m.steps == 4


# --- controllers


def torques(c: Any) -> list[float]:
    out = []
    for k in range(400):
        t = k * T
        q_ref, qd_ref, qdd_ref = (
            0.003 * (1 - math.cos(1.5 * t)),
            0.0045 * math.sin(1.5 * t),
            0.00675 * math.cos(1.5 * t),
        )
        q = q_ref + 2e-5 * math.sin(37 * t)
        v = qd_ref + 3e-3 * math.cos(53 * t)
        out.append(c.update(q, v, q_ref, qd_ref, qdd_ref))
    assert len(set(out)) > 100  # a run that exercises the law
    return out


GAINS: dict[str, Any] = dict(
    error_pole=150.0,
    adaptation_gain=90.0,
    boundary_layer=0.05,
    param_boundary_layers=(0.02, 0.03, 0.04, 0.06),
    nonparametric_bound=0.7,
    param_variation_bounds=(0.2, 0.1, 0.3, 2.0),
    torque_limit=8.0,
    adaptive=True,
    robust=True,
)
CONTROLLERS: list[tuple[type, Callable[[], Any], ControllerConfig]] = [
    (
        DecompositionController,
        lambda: DecompositionController(0.9, NOMINAL, T, **GAINS),
        ControllerConfig(kind="decomposition", inertia=0.9, nominal=NOMINAL.config(), **GAINS),
    ),
    (
        PDController,
        lambda: PDController(0.9, error_pole=150.0, torque_limit=8.0),
        ControllerConfig(kind="pd", inertia=0.9, error_pole=150.0, torque_limit=8.0),
    ),
    (
        NominalController,
        lambda: NominalController(0.9, NOMINAL, error_pole=150.0, torque_limit=8.0),
        ControllerConfig(
            kind="nominal",
            inertia=0.9,
            nominal=NOMINAL.config(),
            error_pole=150.0,
            torque_limit=8.0,
        ),
    ),
]


@pytest.mark.parametrize(
    ("cls", "direct", "section"), CONTROLLERS, ids=lambda v: getattr(v, "KIND", "")
)
def test_controllers_round_trip_bit_for_bit(
    cls: Any, direct: Any, section: ControllerConfig
) -> None:
    x = direct()
    assert cls.KIND == section.kind
    assert x.config() == section
    built = cls.from_config(section, period=T)
    assert type(built) is cls and built.config() == section
    reference = torques(x)
    assert torques(built) == reference
    assert torques(cls.from_config(x.config(), period=T)) == reference
    default = cls.from_config(
        ControllerConfig(kind=cls.KIND), period=T, inertia=0.76, friction=FrictionParams.paper()
    )
    assert torques(default) != reference


def test_controllers_take_the_plants_model_where_the_section_has_none() -> None:
    plant = FrictionParams(2.0, 1.0, 2.0, 30.0)
    for cls in (DecompositionController, PDController, NominalController):
        section = ControllerConfig(kind=cls.KIND)
        for friction in (plant, plant.config()):
            c = cls.from_config(section, period=T, inertia=0.5, friction=friction)
            written = c.config()
            assert written.inertia == 0.5
            assert written.nominal == (None if cls is PDController else plant.config())
            # Written out, the round trip needs only the period.
            assert torques(cls.from_config(written, period=T)) == torques(c)
        with pytest.raises(ValueError) as info:
            cls.from_config(section, period=T, friction=plant)
        assert str(info.value) == (
            "controller.inertia: must be given: the section's inertia, or inertia= for the "
            "plant's, got none"
        )
    for cls in (DecompositionController, NominalController):
        with pytest.raises(ValueError) as info:
            cls.from_config(ControllerConfig(kind=cls.KIND), period=T, inertia=0.5)
        assert str(info.value).startswith("controller.nominal: must be given")
    # The section's own model wins over the plant's.
    own = CONTROLLERS[0][2]
    c = DecompositionController.from_config(own, period=T, inertia=2.0, friction=plant)
    assert c.config() == own
    # The default variation bounds stay unset: 10 % of the nominal magnitudes.
    d = DecompositionController(0.76, plant, T)
    assert d.config().param_variation_bounds is None
    np.testing.assert_allclose(d.param_variation_bounds, [0.2, 0.1, 0.2, 3.0])


def test_controller_sections_are_refused_by_kind_and_field() -> None:
    with pytest.raises(ValueError) as info:
        PDController.from_config(ControllerConfig(), period=T, inertia=0.76)
    assert str(info.value) == (
        "controller.kind: PDController is built from kind 'pd', got 'decomposition'"
    )
    bad = ControllerConfig(kind="nominal", inertia=0.76, nominal=FrictionConfig(coulomb=-1.0))
    with pytest.raises(ValueError, match=r"^controller\.nominal\.coulomb: must be"):
        NominalController.from_config(bad, period=T)
    with pytest.raises(ValueError, match=r"^controller\.boundary_layer: must be"):
        DecompositionController.from_config(
            ControllerConfig(boundary_layer=0.0), period=T, inertia=0.76, friction=NOMINAL
        )
    with pytest.raises(TypeError, match="friction must be a FrictionParams or a FrictionConfig"):
        DecompositionController.from_config(ControllerConfig(), period=T, inertia=1.0, friction=3)
    # The direct constructors keep naming their parameter, and take either
    # friction type.
    with pytest.raises(ValueError, match=r"^DecompositionController: boundary_layer must be"):
        DecompositionController(0.76, NOMINAL, T, boundary_layer=0.0)
    as_config = DecompositionController(0.76, NOMINAL.config(), T)
    assert torques(as_config) == torques(DecompositionController(0.76, NOMINAL, T))
    assert NominalController(0.76, NOMINAL.config()).nominal == NOMINAL


# --- references and the encoder


def trajectory(r: Any) -> bytes:
    t = np.arange(300) * 1.3e-3
    return b"".join(a.tobytes() for a in r.sample(t))


REFERENCES: list[tuple[type, Callable[[], Any], ReferenceConfig]] = [
    (
        CosineReference,
        lambda: CosineReference(0.02, 2.5),
        ReferenceConfig(kind="cosine", amplitude=0.02, angular_frequency=2.5),
    ),
    (
        SineReference,
        lambda: SineReference(0.4, 0.7, 0.3, -0.1),
        ReferenceConfig(kind="sine", amplitude=0.4, frequency_hz=0.7, phase=0.3, offset=-0.1),
    ),
    (
        RampReference,
        lambda: RampReference(0.25, start=0.5),
        ReferenceConfig(kind="ramp", velocity=0.25, start=0.5),
    ),
    (
        SampledReference,
        lambda: SampledReference([0.0, 0.1, 0.15], [0.0, 1.0, 0.5], [1.0, -2.0, -3.0], 0.05),
        ReferenceConfig(
            kind="sampled",
            sampled_position=(0.0, 0.1, 0.15),
            sampled_velocity=(0.0, 1.0, 0.5),
            sampled_acceleration=(1.0, -2.0, -3.0),
            sampled_period=0.05,
        ),
    ),
]


@pytest.mark.parametrize(
    ("cls", "direct", "section"), REFERENCES, ids=lambda v: getattr(v, "KIND", "")
)
def test_references_round_trip_bit_for_bit(cls: Any, direct: Any, section: ReferenceConfig) -> None:
    x = direct()
    assert cls.KIND == section.kind
    assert x.config() == section
    built = cls.from_config(section)
    assert type(built) is cls and built.config() == section
    assert trajectory(built) == trajectory(x)
    assert trajectory(cls.from_config(x.config())) == trajectory(x)
    if cls is not SampledReference:  # the default sampled reference has no samples
        assert trajectory(cls.from_config(ReferenceConfig(kind=cls.KIND))) != trajectory(x)


def test_reference_sections_are_refused_by_kind_and_field() -> None:
    with pytest.raises(ValueError) as info:
        SampledReference.from_config(ReferenceConfig())
    assert str(info.value) == (
        "reference.kind: SampledReference is built from kind 'sampled', got 'cosine'"
    )
    short = ReferenceConfig(
        kind="sampled", sampled_position=(0.0, 1.0), sampled_velocity=(0.0,),
        sampled_acceleration=(0.0, 0.0),
    )  # fmt: skip
    with pytest.raises(ValueError, match=r"^reference\.sampled_velocity: "):
        SampledReference.from_config(short)
    with pytest.raises(ValueError, match=r"^RampReference: velocity must be"):
        RampReference(math.nan)


def test_the_encoder_round_trips_with_its_seed() -> None:
    e = Encoder(4096, phase=0.25, edge_tolerance=0.125, seed=7)
    section = EncoderConfig(pulses_per_rev=4096, phase=0.25, edge_tolerance=0.125)
    assert e.config() == section
    positions = np.linspace(-0.3, 0.3, 5001)
    built = Encoder.from_config(section, seed=7)
    assert type(built) is Encoder and built.seed == 7
    assert built.counts(positions).tobytes() == e.counts(positions).tobytes()
    again = Encoder.from_config(e.config(), seed=e.seed)
    assert again.counts(positions).tobytes() == e.counts(positions).tobytes()
    # Another seed, other edges.
    assert Encoder.from_config(section).counts(positions).tobytes() != e.counts(positions).tobytes()
    with pytest.raises(ValueError, match=r"^encoder\.phase: must be"):
        Encoder.from_config(EncoderConfig(phase=1.5))
    with pytest.raises(ValueError, match=r"^Encoder: pulses_per_rev must be"):
        Encoder(0)


def test_the_catalog_builds_each_estimator_as_its_constructor_does() -> None:
    by_hand = {
        "backward": lambda t: BackwardDifference(
            R, T, min_pulses=t["min_pulses"], max_steps=t["max_steps"]
        ),
        "foaw": lambda t: Foaw(R, T, t["max_steps"], t["noise_band"], t["fit"]),
        "foaw_best": lambda t: Foaw(R, T, t["max_steps"], t["noise_band"], t["fit"]),
        "kalman": lambda t: KalmanFilter(R, T, t["accel_noise"]),
        "tracking_loop": lambda t: TrackingLoop(R, T, t["bandwidth_hz"]),
        "differentiator": lambda t: Differentiator(R, T, t["cutoff_hz"]),
        "fixed": lambda t: FixedWindow(R, T, t["steps"]),
        "euler": lambda t: Euler(R, T),
    }
    assert set(by_hand) == set(CATALOG)
    for name, kind in CATALOG.items():
        grid = kind.grid(R, T, True)
        for tuning in (grid[0], grid[len(grid) // 2], grid[-1]):
            made = kind.make(R, T, tuning)
            assert made.KIND == kind.kind
            assert estimates(made) == estimates(by_hand[name](tuning)), (name, tuning)


def test_direct_defaults_are_the_sections() -> None:
    """Every default of a direct constructor is its section's (one declaration)."""
    m, f = 0.76, FrictionParams.paper()
    pairs: list[tuple[Any, Any]] = [
        (Differentiator(R, T), EstimatorConfig(kind="differentiator")),
        (Foaw(R, T, 200), EstimatorConfig(kind="foaw")),
        (TrackingLoop(R, T, 15.0), EstimatorConfig(kind="tracking_loop")),
        (DecompositionController(m, f, T), ControllerConfig(inertia=m, nominal=f.config())),
        (PDController(m), ControllerConfig(kind="pd", inertia=m)),
        (NominalController(m, f), ControllerConfig(kind="nominal", inertia=m, nominal=f.config())),
        (CosineReference(), ReferenceConfig()),
        (SineReference(0.003, 0.25), ReferenceConfig(kind="sine", frequency_hz=0.25)),
        (RampReference(0.0), ReferenceConfig(kind="ramp")),
        (Encoder(1_024_000), EncoderConfig()),
    ]
    for built, section in pairs:
        assert built.config() == section, type(built).__name__

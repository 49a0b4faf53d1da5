"""encoder_ctrl: precise slow-motion control of a direct-drive joint.

Velocity from encoder counts (the adaptive backward difference of Liu,
Goldenberg & Zhang 2004 and its peers), with a Rust core.
"""

from __future__ import annotations

import importlib as _importlib
from importlib.metadata import version as _dist_version
from typing import TYPE_CHECKING, Any

from encoder_ctrl._core import ConfigError, ConfigTypeError, ParameterError
from encoder_ctrl.config import IntegratorConfig, PaperDefaultWarning, _signatures_from_schema
from encoder_ctrl.controllers import (
    ControlTerms,
    DecompositionController,
    NominalController,
    PDController,
)
from encoder_ctrl.encoder import Encoder, unwrap_counts
from encoder_ctrl.estimators import _BY_KIND as _ESTIMATORS_BY_KIND
from encoder_ctrl.estimators import (
    BackwardDifference,
    Differentiator,
    Estimates,
    Euler,
    FixedWindow,
    Foaw,
    KalmanFilter,
    TrackingLoop,
)
from encoder_ctrl.friction import FrictionParams, LuGre, friction_torque
from encoder_ctrl.guidance import (
    EstimatorSuggestion,
    KalmanSuggestion,
    scaled_gains,
    suggest_estimator,
    suggest_kalman,
)
from encoder_ctrl.plant import FlexibleMode, Plant
from encoder_ctrl.references import (
    CosineReference,
    MinJerkReference,
    RampReference,
    SampledReference,
    SineReference,
)
from encoder_ctrl.simulation import (
    BelowBreakawayWarning,
    Cancelled,
    ControllerConfig,
    DivergenceError,
    EncoderConfig,
    EstimatorConfig,
    FlexibleConfig,
    FrictionConfig,
    JointNeverMovedWarning,
    PlantConfig,
    ReferenceConfig,
    SimConfig,
    SimResult,
    Simulation,
    StepRecord,
    WindowAtCapWarning,
    simulate,
)
from encoder_ctrl.sweeps import (
    SeedsWithoutEffectWarning,
    heat_map,
    metric_names,
    random_design,
    sweep,
)

__all__ = [
    "PaperDefaultWarning",
    "SeedsWithoutEffectWarning",
    "WindowAtCapWarning",
    "heat_map",
    "compare",
    "ConfigError",
    "ConfigTypeError",
    "ParameterError",
    "BackwardDifference",
    "BelowBreakawayWarning",
    "JointNeverMovedWarning",
    "Cancelled",
    "ControlTerms",
    "ControllerConfig",
    "CosineReference",
    "DivergenceError",
    "EstimatorSuggestion",
    "KalmanSuggestion",
    "DecompositionController",
    "Differentiator",
    "EncoderConfig",
    "EstimatorConfig",
    "FlexibleConfig",
    "FrictionConfig",
    "IntegratorConfig",
    "NominalController",
    "PDController",
    "PlantConfig",
    "MinJerkReference",
    "RampReference",
    "ReferenceConfig",
    "SampledReference",
    "SineReference",
    "SimConfig",
    "SimResult",
    "Simulation",
    "StepRecord",
    "scaled_gains",
    "simulate",
    "sweep",
    "random_design",
    "metric_names",
    "suggest_estimator",
    "suggest_kalman",
    "Encoder",
    "Estimates",
    "Euler",
    "FixedWindow",
    "FlexibleMode",
    "Foaw",
    "KalmanFilter",
    "TrackingLoop",
    "FrictionParams",
    "LuGre",
    "Plant",
    "friction_torque",
    "identify",
    "unwrap_counts",
]

# help() shows the defaults the binding reads from the core's sections.
_signatures_from_schema(
    {
        "estimator": list(_ESTIMATORS_BY_KIND.values()),
        "controller": [DecompositionController, PDController, NominalController],
        "reference": [
            CosineReference,
            SineReference,
            RampReference,
            SampledReference,
            MinJerkReference,
        ],
        "encoder": [Encoder],
    }
)

if TYPE_CHECKING:
    from encoder_ctrl import identify
    from encoder_ctrl.comparison import compare


def __getattr__(name: str) -> Any:
    """``compare`` (the function of :mod:`encoder_ctrl.comparison`) and the
    package ``identify``, imported on first use: ``import encoder_ctrl``
    loads neither they nor what they need (tqdm, scipy, argparse)."""
    value: Any
    if name == "compare":
        from encoder_ctrl.comparison import compare as value
    elif name == "identify":
        value = _importlib.import_module("encoder_ctrl.identify")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


# The installed distribution's version: the one in Cargo.toml ([workspace.package]).
__version__: str = _dist_version("encoder_ctrl")

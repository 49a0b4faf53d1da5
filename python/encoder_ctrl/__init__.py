"""encoder_ctrl: precise slow-motion control of a direct-drive joint.

Velocity from encoder counts (the adaptive backward difference of Liu,
Goldenberg & Zhang 2004 and its peers), with a Rust core.
"""

from importlib.metadata import version as _dist_version

# The identification package (issue 12); scipy is imported only when fitting.
from encoder_ctrl import identify
from encoder_ctrl._core import ConfigError, ConfigTypeError, ParameterError

# The comparison of the estimators (``encoder-ctrl compare``): the function,
# so that ``encoder_ctrl.compare(...)`` runs it; its package stays importable
# as ``encoder_ctrl.compare.<module>``.
from encoder_ctrl.compare import compare
from encoder_ctrl.controllers import (
    ControlTerms,
    DecompositionController,
    NominalController,
    PDController,
)
from encoder_ctrl.encoder import Encoder, unwrap_counts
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
from encoder_ctrl.friction import FrictionParams, friction_torque
from encoder_ctrl.guidance import EstimatorSuggestion, scaled_gains, suggest_estimator
from encoder_ctrl.plant import FlexibleMode, Plant
from encoder_ctrl.references import (
    CosineReference,
    RampReference,
    SampledReference,
    SineReference,
)
from encoder_ctrl.simulation import (
    ControllerConfig,
    DivergenceError,
    EncoderConfig,
    EstimatorConfig,
    FlexibleConfig,
    FrictionConfig,
    PlantConfig,
    ReferenceConfig,
    SimConfig,
    SimResult,
    Simulation,
    StepRecord,
    simulate,
)
from encoder_ctrl.sweeps import metric_names, random_design, sweep

__all__ = [
    "compare",
    "ConfigError",
    "ConfigTypeError",
    "ParameterError",
    "BackwardDifference",
    "ControlTerms",
    "ControllerConfig",
    "CosineReference",
    "DivergenceError",
    "EstimatorSuggestion",
    "DecompositionController",
    "Differentiator",
    "EncoderConfig",
    "EstimatorConfig",
    "FlexibleConfig",
    "FrictionConfig",
    "NominalController",
    "PDController",
    "PlantConfig",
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
    "Encoder",
    "Estimates",
    "Euler",
    "FixedWindow",
    "FlexibleMode",
    "Foaw",
    "KalmanFilter",
    "TrackingLoop",
    "FrictionParams",
    "Plant",
    "friction_torque",
    "identify",
    "unwrap_counts",
]

# The installed distribution's version: the one in Cargo.toml ([workspace.package]).
__version__: str = _dist_version("encoder_ctrl")

"""encoder_ctrl: precise slow-motion control of a direct-drive joint.

Velocity from encoder counts (the adaptive backward difference of Liu,
Goldenberg & Zhang 2004 and its peers), with a Rust core.
"""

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
from encoder_ctrl.plant import FlexibleMode, Plant
from encoder_ctrl.references import CosineReference, RampReference, SampledReference
from encoder_ctrl.simulation import (
    ControllerConfig,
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

__all__ = [
    "compare",
    "BackwardDifference",
    "ControlTerms",
    "ControllerConfig",
    "CosineReference",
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
    "SimConfig",
    "SimResult",
    "Simulation",
    "StepRecord",
    "simulate",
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
    "unwrap_counts",
]

__version__ = "0.1.0"

//! # encoder_ctrl
//!
//! Precise slow-motion control of a direct-drive joint, after G. Liu,
//! A. A. Goldenberg and Y. Zhang, "Precise slow motion control of a
//! direct-drive robot arm with velocity estimation and friction
//! compensation", Mechatronics 14 (2004) 821-834.
//!
//! The core is plain Rust and knows nothing of Python: the binding crate
//! `rust/bindings` (pyo3, rust-numpy) wraps it for `encoder_ctrl._core`.
//!
//! * [`encoder`] — incremental encoder quantisation and counter unwrapping.
//! * [`estimators`] — the adaptive backward difference and its peers.
//! * [`preset`] — the paper preset, the single source of every default.
//! * [`friction`] — the friction model of eq. 13 and its position-dependent term.
//! * [`plant`] — the joint: exact stick, breakaway and reversal, integrated
//!   by the error-controlled Taylor series or RK4 (an integrator kind).
//! * [`config`] — the configuration: one section per part, each kind
//!   registered once; every object is built from its section.
//! * [`logs`] — the strict reader of CSV logs of encoder counts.

pub mod batch;
pub mod chunks;
pub mod config;
pub mod controllers;
pub mod divergence;
pub mod encoder;
pub mod error;
pub mod estimators;
pub mod friction;
pub(crate) mod lanes;
pub mod logs;
pub mod plant;
pub mod preset;
pub mod records;
pub mod references;
pub mod series;
pub mod simulation;
pub mod summary;

pub use encoder::{unwrap_counts, Encoder};
pub use error::{CoreError, CoreResult};
pub use estimators::{
    BackwardDifference, Differentiator, Estimates, Euler, FixedWindow, NaiveBackwardDifference,
    VelocityEstimator,
};
pub use friction::{friction_torque, FrictionParams, Ripple};
pub use plant::{FlexibleMode, Plant};

//! # encoder_ctrl
//!
//! Precise slow-motion control of a direct-drive joint, after G. Liu,
//! A. A. Goldenberg and Y. Zhang, "Precise slow motion control of a
//! direct-drive robot arm with velocity estimation and friction
//! compensation", Mechatronics 14 (2004) 821-834.
//!
//! The core is plain Rust and knows nothing of Python; the `python` feature
//! (enabled only by maturin) adds the binding module.
//!
//! * [`encoder`] — incremental encoder quantisation and counter unwrapping.
//! * [`estimators`] — the adaptive backward difference and its peers.
//! * [`preset`] — the paper preset, the single source of every default.

pub mod controllers;
pub mod encoder;
pub mod error;
pub mod estimators;
pub mod preset;
pub mod references;

pub use encoder::{unwrap_counts, Encoder};
pub use error::{CoreError, CoreResult};
pub use estimators::{
    BackwardDifference, Estimates, Euler, FixedWindow, NaiveBackwardDifference, VelocityEstimator,
};

#[cfg(feature = "python")]
mod python;

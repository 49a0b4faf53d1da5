//! The estimator and the control law of encoder_ctrl as a drive runs them:
//! `no_std`, no allocation, no panic, bounded time per update, generic over
//! `f32` and `f64` (counts stay 64-bit integers).
//!
//! * [`BackwardDifference`] / [`Backward`]: the paper's adaptive backward
//!   difference (its section 2) with its `O(log j)` search, in inline
//!   const-generic storage or in buffers the caller provides;
//! * [`AlphaBeta`]: the tracking loop of ODrive and moteus
//!   ([`AlphaBeta::tracking`]) and the Kalman filter's steady-state form
//!   ([`AlphaBeta::steady_state`]);
//! * [`StaticFriction`]: the friction map of the paper's eq. 13;
//! * [`DecompositionLaw`]: the paper's decomposition-based friction
//!   compensation (eq. 22-29), one update per control period.
//!
//! Constructors check their parameters and return [`Error`] naming the
//! first one out of range; an `update` cannot fail. The simulation core
//! (crate `encoder_ctrl`) builds its estimators and its law on these, in
//! `f64`, so that what is simulated is the code a drive runs. The method is
//! described in docs/method.rst; the firmware use in docs/firmware.rst.
//!
//! ```
//! use encoder_ctrl_kernel::BackwardDifference;
//! // 4096 lines read X4 (R = 2 pi / 16384), 4 kHz, s = 8 pulses, m <= 255.
//! let r = core::f32::consts::TAU / 16384.0;
//! let mut est = BackwardDifference::<f32, 256>::new(r, 2.5e-4, 8, 200).unwrap();
//! for k in 0..1000i64 {
//!     est.update(k / 3);
//! }
//! assert_eq!(est.window(), 22);
//! assert!((est.velocity() - r / 3.0 / 2.5e-4).abs() <= est.bound());
//! ```

#![no_std]
#![deny(
    clippy::panic,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]
#![cfg_attr(
    test,
    allow(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::indexing_slicing,
        clippy::panic
    )
)]

#[cfg(test)]
extern crate std;

mod alpha_beta;
mod backward;
mod control;
mod friction;
mod real;
mod ring;

pub use alpha_beta::AlphaBeta;
pub use backward::{inverse_window_time, Backward, BackwardDifference, LINEAR_SCAN};
pub use control::{dot4, saturate, tracking_errors, DecompositionLaw, Gains, Reference, Terms};
pub use friction::{dry_magnitude, sliding, StaticFriction};
pub use real::{clamp, sgn, Exp, Libm, Real};
pub use ring::Entry;

/// The parameter a constructor refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C)]
pub enum Error {
    /// `resolution` not finite and > 0.
    Resolution = 1,
    /// `period` not finite and > 0.
    Period,
    /// `min_pulses` is 0.
    MinPulses,
    /// `max_steps` is 0 (or absurdly large).
    MaxSteps,
    /// The storage is too small for `max_steps`, or not a power of two long.
    Storage,
    /// The tracking loop's bandwidth is not in `(0, max_bandwidth_hz)`.
    Bandwidth,
    /// The alpha-beta `alpha` is not in `(0, 2)`.
    Alpha,
    /// The alpha-beta `beta` is not in `(0, 4 - 2 alpha)`.
    Beta,
    /// A friction coefficient not finite and >= 0.
    Friction,
    /// The model inertia not finite and > 0.
    Inertia,
    /// `error_pole` not finite and > 0.
    ErrorPole,
    /// `adaptation_gain` not finite and >= 0.
    AdaptationGain,
    /// `boundary_layer` not finite and > 0.
    BoundaryLayer,
    /// A `param_boundary_layers` entry not finite and > 0.
    ParamBoundaryLayers,
    /// `nonparametric_bound` not finite and >= 0.
    NonparametricBound,
    /// A `variation_bounds` entry not finite and >= 0.
    VariationBounds,
    /// `torque_limit` not finite and > 0.
    TorqueLimit,
}

impl Error {
    /// The parameter's name.
    pub fn parameter(self) -> &'static str {
        match self {
            Error::Resolution => "resolution",
            Error::Period => "period",
            Error::MinPulses => "min_pulses",
            Error::MaxSteps => "max_steps",
            Error::Storage => "storage",
            Error::Bandwidth => "bandwidth_hz",
            Error::Alpha => "alpha",
            Error::Beta => "beta",
            Error::Friction => "friction",
            Error::Inertia => "inertia",
            Error::ErrorPole => "error_pole",
            Error::AdaptationGain => "adaptation_gain",
            Error::BoundaryLayer => "boundary_layer",
            Error::ParamBoundaryLayers => "param_boundary_layers",
            Error::NonparametricBound => "nonparametric_bound",
            Error::VariationBounds => "variation_bounds",
            Error::TorqueLimit => "torque_limit",
        }
    }
}

impl core::fmt::Display for Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} out of range", self.parameter())
    }
}

#[cfg(test)]
#[path = "laws_tests.rs"]
mod laws_tests;

#[cfg(test)]
mod tests {
    /// Small deterministic generator for test sequences (xorshift64*).
    pub(crate) struct Rng(pub(crate) u64);
    impl Rng {
        pub(crate) fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
        }
        pub(crate) fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
    }
}

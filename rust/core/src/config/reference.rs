//! Reference kinds: one registration line each, its section and its build arm.

use super::{Build, BuildContext};
use crate::error::CoreResult;
use crate::preset as p;
use crate::references::{
    CosineReference, RampReference, RefSample, Reference, SampledReference, SineReference,
};

kinds! {
    $
    /// The reference trajectory (SPEC section 5), chosen by `kind`.
    config ReferenceConfig, built AnyReference, dispatch each_reference, default Cosine;
    /// The paper's `q = A (1 - cos(w t))` (section 4, Fig. 5).
    "cosine" => Cosine(CosineConfig, CosineReference),
    /// A general sinusoid `q = offset + A sin(2 pi f t + phase)`.
    "sine" => Sine(SineConfig, SineReference),
    /// Constant speed `q = start + velocity t`.
    "ramp" => Ramp(RampConfig, RampReference),
    /// Arrays sampled every `sampled_period`, interpolated linearly; past
    /// the last sample the last position is held at rest.
    "sampled" => Sampled(SampledConfig, SampledReference),
}

section! {
    /// The paper's cosine reference.
    CosineConfig {
        /// Amplitude `A` [rad].
        amplitude: f64 = p::REFERENCE_AMPLITUDE,
        /// Angular frequency `w` [rad/s].
        angular_frequency: f64 = p::REFERENCE_ANGULAR_FREQUENCY,
    }
}

impl Build for CosineConfig {
    type Output = CosineReference;
    fn build(&self, _: &BuildContext, path: &str) -> CoreResult<CosineReference> {
        CosineReference::new(self.amplitude, self.angular_frequency).map_err(|e| e.at(path))
    }
}

section! {
    /// A general sinusoid `q = offset + A sin(2 pi f t + phase)`.
    SineConfig {
        /// Amplitude `A` [rad].
        amplitude: f64 = p::REFERENCE_AMPLITUDE,
        /// Frequency `f` [Hz], >= 0 (default: the paper's, `w / (2 pi)`).
        frequency_hz: f64 = p::REFERENCE_ANGULAR_FREQUENCY / std::f64::consts::TAU,
        /// Phase at `t = 0` [rad].
        phase: f64 = 0.0,
        /// Offset added to the position [rad].
        offset: f64 = 0.0,
    }
}

impl Build for SineConfig {
    type Output = SineReference;
    fn build(&self, _: &BuildContext, path: &str) -> CoreResult<SineReference> {
        SineReference::new(self.amplitude, self.frequency_hz, self.phase, self.offset)
            .map_err(|e| e.at(path))
    }
}

section! {
    /// A constant-speed ramp (delay-versus-speed studies).
    RampConfig {
        /// Speed [rad/s].
        velocity: f64 = 0.0,
        /// Position at `t = 0` [rad].
        start: f64 = 0.0,
    }
}

impl Build for RampConfig {
    type Output = RampReference;
    fn build(&self, _: &BuildContext, path: &str) -> CoreResult<RampReference> {
        RampReference::new(self.velocity, self.start).map_err(|e| e.at(path))
    }
}

section! {
    /// A reference from arrays: sample `i` holds at `t = i sampled_period`,
    /// linear in between; outside the samples a standstill (the first or
    /// last position, zero velocity and acceleration).
    SampledConfig {
        /// Positions [rad].
        sampled_position: Vec<f64> = Vec::new(),
        /// Velocities [rad/s], as many as positions.
        sampled_velocity: Vec<f64> = Vec::new(),
        /// Accelerations [rad/s^2], as many as positions.
        sampled_acceleration: Vec<f64> = Vec::new(),
        /// Sample spacing [s], > 0.
        sampled_period: f64 = p::PERIOD,
    }
}

impl Build for SampledConfig {
    type Output = SampledReference;
    fn build(&self, _: &BuildContext, path: &str) -> CoreResult<SampledReference> {
        SampledReference::new(
            self.sampled_position.clone(),
            self.sampled_velocity.clone(),
            self.sampled_acceleration.clone(),
            self.sampled_period,
        )
        .map_err(|e| {
            e.at_renamed(
                path,
                &[
                    ("position", "sampled_position"),
                    ("velocity", "sampled_velocity"),
                    ("acceleration", "sampled_acceleration"),
                    ("period", "sampled_period"),
                ],
            )
        })
    }
}

impl Reference for AnyReference {
    #[inline]
    fn at(&self, t: f64) -> RefSample {
        each_reference!(self, r => r.at(t))
    }
}

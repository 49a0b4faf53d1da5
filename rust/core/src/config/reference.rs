//! Reference kinds: one registration line each, its section and its build arm.

use super::{locate, Build, BuildContext};
use crate::error::CoreResult;
use crate::friction::FrictionParams;
use crate::preset as p;
use crate::references::{
    CosineReference, MinJerkReference, RampReference, RefSample, Reference, SampledReference,
    SineReference,
};

kinds! {
    $
    /// The reference trajectory (the experiments of section 4), chosen by `kind`.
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
    /// A minimum-jerk move `A (10 s^3 - 15 s^4 + 6 s^5)`, `s = t/move_time`,
    /// a dwell, the same move back, a dwell, repeated.
    "min_jerk" => MinJerk(MinJerkConfig, MinJerkReference),
}

section! {
    /// The paper's cosine reference.
    CosineConfig {
        /// Amplitude `A` \[rad\].
        amplitude: f64 = p::REFERENCE_AMPLITUDE,
        /// Angular frequency `w` [rad/s].
        angular_frequency: f64 = p::REFERENCE_ANGULAR_FREQUENCY,
    }
}

impl Build for CosineConfig {
    type Output = CosineReference;
    fn build(&self, _: &BuildContext, path: &str) -> CoreResult<CosineReference> {
        CosineReference::new(self.amplitude, self.angular_frequency).map_err(|e| locate(e, path))
    }
}

section! {
    /// A general sinusoid `q = offset + A sin(2 pi f t + phase)`.
    SineConfig {
        /// Amplitude `A` \[rad\].
        amplitude: f64 = p::REFERENCE_AMPLITUDE,
        /// Frequency `f` \[Hz\], >= 0 (default: the paper's, `w / (2 pi)`).
        frequency_hz: f64 = p::REFERENCE_ANGULAR_FREQUENCY / std::f64::consts::TAU,
        /// Phase at `t = 0` \[rad\].
        phase: f64 = 0.0,
        /// Offset added to the position \[rad\].
        offset: f64 = 0.0,
    }
}

impl Build for SineConfig {
    type Output = SineReference;
    fn build(&self, _: &BuildContext, path: &str) -> CoreResult<SineReference> {
        SineReference::new(self.amplitude, self.frequency_hz, self.phase, self.offset)
            .map_err(|e| locate(e, path))
    }
}

section! {
    /// A constant-speed ramp (delay-versus-speed studies).
    RampConfig {
        /// Speed [rad/s].
        velocity: f64 = 0.0,
        /// Position at `t = 0` \[rad\].
        start: f64 = 0.0,
    }
}

impl Build for RampConfig {
    type Output = RampReference;
    fn build(&self, _: &BuildContext, path: &str) -> CoreResult<RampReference> {
        RampReference::new(self.velocity, self.start).map_err(|e| locate(e, path))
    }
}

section! {
    /// A reference from arrays: sample `i` holds at `t = i sampled_period`,
    /// linear in between; outside the samples a standstill (the first or
    /// last position, zero velocity and acceleration).
    SampledConfig {
        /// Positions \[rad\].
        sampled_position: Vec<f64> = Vec::new(),
        /// Velocities [rad/s], as many as positions.
        sampled_velocity: Vec<f64> = Vec::new(),
        /// Accelerations [rad/s^2], as many as positions.
        sampled_acceleration: Vec<f64> = Vec::new(),
        /// Sample spacing \[s\], > 0.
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
            if path.is_empty() {
                return e;
            }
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

section! {
    /// A point-to-point move: the minimum-jerk curve from 0 to `amplitude`
    /// in `move_time`, a `dwell`, the same move back, a `dwell`, repeated.
    MinJerkConfig {
        /// Amplitude `A` of the move \[rad\], finite.
        amplitude: f64 = p::REFERENCE_AMPLITUDE,
        /// Duration of one move \[s\], > 0 (default: half the paper's period, 2 s).
        move_time: f64 = 2.0,
        /// Rest after each move \[s\], >= 0.
        dwell: f64 = 0.5,
    }
}

impl Build for MinJerkConfig {
    type Output = MinJerkReference;
    fn build(&self, _: &BuildContext, path: &str) -> CoreResult<MinJerkReference> {
        MinJerkReference::new(self.amplitude, self.move_time, self.dwell)
            .map_err(|e| locate(e, path))
    }
}

impl MinJerkReference {
    /// The configuration section this reference is built from.
    pub fn config(&self) -> ReferenceConfig {
        ReferenceConfig::MinJerk(MinJerkConfig {
            amplitude: self.amplitude(),
            move_time: self.move_time(),
            dwell: self.dwell(),
        })
    }
}

impl CosineReference {
    /// The configuration section this reference is built from.
    pub fn config(&self) -> ReferenceConfig {
        ReferenceConfig::Cosine(CosineConfig {
            amplitude: self.amplitude(),
            angular_frequency: self.angular_frequency(),
        })
    }
}

impl SineReference {
    /// The configuration section this reference is built from.
    pub fn config(&self) -> ReferenceConfig {
        ReferenceConfig::Sine(SineConfig {
            amplitude: self.amplitude(),
            frequency_hz: self.frequency_hz(),
            phase: self.phase(),
            offset: self.offset(),
        })
    }
}

impl RampReference {
    /// The configuration section this reference is built from.
    pub fn config(&self) -> ReferenceConfig {
        ReferenceConfig::Ramp(RampConfig {
            velocity: self.velocity(),
            start: self.start(),
        })
    }
}

impl SampledReference {
    /// The configuration section this reference is built from (a copy of
    /// its samples).
    pub fn config(&self) -> ReferenceConfig {
        ReferenceConfig::Sampled(SampledConfig {
            sampled_position: self.position().to_vec(),
            sampled_velocity: self.velocity().to_vec(),
            sampled_acceleration: self.acceleration().to_vec(),
            sampled_period: self.period(),
        })
    }
}

impl AnyReference {
    /// The configuration section of the built reference:
    /// `ReferenceConfig::build` of it gives the same trajectory.
    pub fn config(&self) -> ReferenceConfig {
        each_reference!(self, r => r.config())
    }
}

impl ReferenceConfig {
    /// Build the reference outside a whole configuration (a reference reads
    /// nothing of the loop). Errors as [`ReferenceConfig::build`].
    pub fn build_alone(&self, path: &str) -> CoreResult<AnyReference> {
        // A reference reads nothing of the loop: its context is left undefined.
        let context = BuildContext {
            resolution: f64::NAN,
            period: f64::NAN,
            plant_inertia: f64::NAN,
            plant_friction: FrictionParams::paper(),
        };
        self.build(&context, path)
    }
}

impl Reference for AnyReference {
    #[inline]
    fn at(&self, t: f64) -> RefSample {
        each_reference!(self, r => r.at(t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One section of every kind, away from its defaults.
    fn sections() -> Vec<ReferenceConfig> {
        vec![
            ReferenceConfig::Cosine(CosineConfig {
                amplitude: 0.02,
                angular_frequency: 2.5,
            }),
            ReferenceConfig::Sine(SineConfig {
                amplitude: 0.4,
                frequency_hz: 0.7,
                phase: 0.3,
                offset: -0.1,
            }),
            ReferenceConfig::Ramp(RampConfig {
                velocity: 0.25,
                start: 0.5,
            }),
            ReferenceConfig::Sampled(SampledConfig {
                sampled_position: vec![0.0, 0.1, 0.15, 0.12],
                sampled_velocity: vec![0.0, 1.0, 0.5, -0.3],
                sampled_acceleration: vec![1.0, -2.0, -3.0, 0.5],
                sampled_period: 0.05,
            }),
            ReferenceConfig::MinJerk(MinJerkConfig {
                amplitude: 0.05,
                move_time: 0.2,
                dwell: 0.03,
            }),
        ]
    }

    fn samples(r: &AnyReference) -> Vec<[u64; 3]> {
        (0..300)
            .map(|k| {
                let s = r.at(k as f64 * 1.3e-3);
                [
                    s.position.to_bits(),
                    s.velocity.to_bits(),
                    s.acceleration.to_bits(),
                ]
            })
            .collect()
    }

    #[test]
    fn every_kind_gives_back_its_section_and_rebuilds_to_the_same_trajectory() {
        let kinds: Vec<&str> = sections().iter().map(|s| s.kind()).collect();
        assert_eq!(kinds, ReferenceConfig::KINDS);
        for section in sections() {
            let built = section.build_alone("reference").unwrap();
            assert_eq!(built.config(), section);
            let again = built.config().build_alone("").unwrap();
            assert_eq!(samples(&built), samples(&again), "{}", section.kind());
            let default = ReferenceConfig::schema()
                .into_iter()
                .find(|k| k.kind == section.kind())
                .unwrap()
                .default;
            if let Ok(other) = default.build_alone("") {
                assert_ne!(samples(&other), samples(&built), "{}", section.kind());
            }
        }
    }

    #[test]
    fn sampled_errors_name_the_parameter_alone_and_the_field_in_a_section() {
        let bad = ReferenceConfig::Sampled(SampledConfig {
            sampled_position: vec![0.0, 1.0],
            sampled_velocity: vec![0.0],
            sampled_acceleration: vec![0.0, 0.0],
            sampled_period: 0.1,
        });
        let e = bad.build_alone("").unwrap_err().to_string();
        assert!(e.starts_with("SampledReference: velocity"), "{e}");
        let e = bad.build_alone("reference").unwrap_err().to_string();
        assert!(e.starts_with("reference.sampled_velocity: "), "{e}");
        let e = ReferenceConfig::Cosine(CosineConfig {
            amplitude: f64::NAN,
            ..CosineConfig::default()
        })
        .build_alone("")
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("CosineReference: amplitude must be"), "{e}");
    }
}

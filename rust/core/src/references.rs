//! Reference trajectories `q_ref(t)`, `q_ref'(t)`, `q_ref''(t)` (the
//! experiments of section 4 of the paper).

mod min_jerk;

pub use min_jerk::MinJerkReference;

use crate::chunks::{in_chunks, Stopped, CHUNK};
use crate::error::{
    require_all_finite, require_finite, require_nonnegative, require_positive_finite, CoreError,
    CoreResult, Real,
};

/// One sample of a reference: position \[rad\], velocity [rad/s], acceleration [rad/s^2].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RefSample {
    pub position: f64,
    pub velocity: f64,
    pub acceleration: f64,
}

/// A reference trajectory.
pub trait Reference {
    /// The reference at time `t` \[s\].
    fn at(&self, t: f64) -> RefSample;
}

/// The reference at `t`, checked: `t` must be finite, and so must every
/// value of the sample (else an error, never a NaN or inf result).
pub fn checked_at<R: Reference + ?Sized>(
    reference: &R,
    context: &'static str,
    t: f64,
) -> CoreResult<RefSample> {
    require_finite(context, "t", t)?;
    let s = reference.at(t);
    if s.position.is_finite() && s.velocity.is_finite() && s.acceleration.is_finite() {
        Ok(s)
    } else {
        Err(CoreError::Numerical {
            context,
            message: format!(
                "the reference is not finite at t = {}: ({}, {}, {})",
                Real(t),
                Real(s.position),
                Real(s.velocity),
                Real(s.acceleration)
            ),
        })
    }
}

/// The reference at each of `times`, written into `q`, `qd`, `qdd` (same
/// lengths), in chunks, asking `keep_going` between them.
pub fn sample_into_with<R: Reference + ?Sized>(
    reference: &R,
    context: &'static str,
    times: &[f64],
    out: (&mut [f64], &mut [f64], &mut [f64]),
    keep_going: &mut dyn FnMut() -> bool,
) -> Result<(), Stopped> {
    let (q, qd, qdd) = out;
    require_all_finite(context, "times", times).map_err(|error| Stopped { done: 0, error })?;
    in_chunks(times.len(), CHUNK, context, keep_going, |range| {
        for i in range {
            let s = checked_at(reference, context, times[i])
                .map_err(|error| Stopped { done: i, error })?;
            (q[i], qd[i], qdd[i]) = (s.position, s.velocity, s.acceleration);
        }
        Ok(())
    })
}

/// The paper's reference (section 4, Fig. 5): `q = A (1 - cos(w t))`,
/// `q' = A w sin(w t)`, `q'' = A w^2 cos(w t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CosineReference {
    amplitude: f64,
    angular_frequency: f64,
}

impl CosineReference {
    /// * `amplitude` — `A` \[rad\], finite (the paper: 0.003).
    /// * `angular_frequency` — `w` [rad/s], finite (the paper: `0.5 pi`).
    pub fn new(amplitude: f64, angular_frequency: f64) -> CoreResult<Self> {
        const CTX: &str = "CosineReference";
        Ok(CosineReference {
            amplitude: require_finite(CTX, "amplitude", amplitude)?,
            angular_frequency: require_finite(CTX, "angular_frequency", angular_frequency)?,
        })
    }

    /// The paper's reference (section 4, Fig. 5).
    pub fn paper() -> Self {
        CosineReference {
            amplitude: crate::preset::REFERENCE_AMPLITUDE,
            angular_frequency: crate::preset::REFERENCE_ANGULAR_FREQUENCY,
        }
    }

    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    pub fn angular_frequency(&self) -> f64 {
        self.angular_frequency
    }

    /// Whether `other` is this reference to the bit (so it gives the same
    /// samples to the bit; `==` would take `-0.0` for `0.0`).
    #[inline(always)]
    pub fn same_bits(&self, other: &CosineReference) -> bool {
        self.amplitude.to_bits() == other.amplitude.to_bits()
            && self.angular_frequency.to_bits() == other.angular_frequency.to_bits()
    }
}

impl CosineReference {
    /// The reference at `t` from `origin = (w t0, sin, cos)`, libm's values
    /// at an earlier angle: rotated by `e = w t - w t0` with the series of
    /// [`crate::series`] when `|e| <= 1/2` (a few ulps from libm, never
    /// compounded), else by libm, and `origin` moves there. The closed loop
    /// uses this to call libm once per `1 / (2 w T)` steps (318 at the paper's
    /// 1 kHz and `0.5 pi` rad/s) instead of at every step.
    #[inline]
    pub fn at_from(&self, t: f64, origin: &mut Option<(f64, f64, f64)>) -> RefSample {
        use crate::series::{sin_cos_wide, ROTATION_WIDE_MAX};
        let theta = self.angular_frequency * t;
        let (s, c) = match *origin {
            Some((theta0, s0, c0)) if (theta - theta0).abs() <= ROTATION_WIDE_MAX => {
                let (se, ce) = sin_cos_wide(theta - theta0);
                (s0 * ce + c0 * se, c0 * ce - s0 * se)
            }
            _ => {
                let (s, c) = theta.sin_cos();
                *origin = Some((theta, s, c));
                (s, c)
            }
        };
        self.sample(s, c)
    }

    #[inline(always)]
    fn sample(&self, s: f64, c: f64) -> RefSample {
        let (a, w) = (self.amplitude, self.angular_frequency);
        RefSample {
            position: a * (1.0 - c),
            velocity: a * w * s,
            acceleration: a * w * w * c,
        }
    }
}

impl Reference for CosineReference {
    #[inline]
    fn at(&self, t: f64) -> RefSample {
        let (s, c) = (self.angular_frequency * t).sin_cos();
        self.sample(s, c)
    }
}

/// A general sinusoid `q = offset + A sin(2 pi f t + phase)`,
/// `q' = A w cos(w t + phase)`, `q'' = -A w^2 sin(w t + phase)` with
/// `w = 2 pi f`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineReference {
    amplitude: f64,
    frequency_hz: f64,
    phase: f64,
    offset: f64,
}

impl SineReference {
    /// * `amplitude` — `A` \[rad\], finite.
    /// * `frequency_hz` — `f` \[Hz\], finite and >= 0.
    /// * `phase` — \[rad\], finite.
    /// * `offset` — \[rad\], finite.
    pub fn new(amplitude: f64, frequency_hz: f64, phase: f64, offset: f64) -> CoreResult<Self> {
        const CTX: &str = "SineReference";
        Ok(SineReference {
            amplitude: require_finite(CTX, "amplitude", amplitude)?,
            frequency_hz: require_nonnegative(CTX, "frequency_hz", frequency_hz)?,
            phase: require_finite(CTX, "phase", phase)?,
            offset: require_finite(CTX, "offset", offset)?,
        })
    }

    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    pub fn frequency_hz(&self) -> f64 {
        self.frequency_hz
    }

    pub fn phase(&self) -> f64 {
        self.phase
    }

    pub fn offset(&self) -> f64 {
        self.offset
    }
}

impl Reference for SineReference {
    #[inline]
    fn at(&self, t: f64) -> RefSample {
        let a = self.amplitude;
        let w = 2.0 * std::f64::consts::PI * self.frequency_hz;
        let (s, c) = (w * t + self.phase).sin_cos();
        RefSample {
            position: self.offset + a * s,
            velocity: a * w * c,
            acceleration: -a * w * w * s,
        }
    }
}

/// Constant speed from a start position: `q = q0 + v t`, `q' = v`, `q'' = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RampReference {
    velocity: f64,
    start: f64,
}

impl RampReference {
    /// * `velocity` — `v` [rad/s], finite.
    /// * `start` — `q0` \[rad\], finite.
    pub fn new(velocity: f64, start: f64) -> CoreResult<Self> {
        const CTX: &str = "RampReference";
        Ok(RampReference {
            velocity: require_finite(CTX, "velocity", velocity)?,
            start: require_finite(CTX, "start", start)?,
        })
    }

    pub fn velocity(&self) -> f64 {
        self.velocity
    }

    pub fn start(&self) -> f64 {
        self.start
    }
}

impl Reference for RampReference {
    #[inline]
    fn at(&self, t: f64) -> RefSample {
        RefSample {
            position: self.start + self.velocity * t,
            velocity: self.velocity,
            acceleration: 0.0,
        }
    }
}

/// A reference given as arrays sampled every `period`: sample `i` holds at
/// `t = i * period`; between samples each quantity is interpolated linearly.
/// Outside the samples the reference is a consistent standstill: before the
/// first it holds the first position, after the last the last position,
/// both with zero velocity and zero acceleration (so a run longer than the
/// samples asks the joint to stop and stay, never to move at a held speed
/// while the position stays put).
#[derive(Debug, Clone, PartialEq)]
pub struct SampledReference {
    position: Vec<f64>,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
    period: f64,
}

impl SampledReference {
    pub fn new(
        position: Vec<f64>,
        velocity: Vec<f64>,
        acceleration: Vec<f64>,
        period: f64,
    ) -> CoreResult<Self> {
        const CTX: &str = "SampledReference";
        require_positive_finite(CTX, "period", period)?;
        if position.is_empty() {
            return Err(CoreError::invalid(
                CTX,
                "position",
                "at least one sample",
                "an empty array",
            ));
        }
        for (name, values) in [("velocity", &velocity), ("acceleration", &acceleration)] {
            if values.len() != position.len() {
                return Err(CoreError::invalid(
                    CTX,
                    name,
                    format!("as long as position ({} samples)", position.len()),
                    format!("{} samples", values.len()),
                ));
            }
        }
        for (name, values) in [
            ("position", &position),
            ("velocity", &velocity),
            ("acceleration", &acceleration),
        ] {
            require_all_finite(CTX, name, values)?;
        }
        Ok(SampledReference {
            position,
            velocity,
            acceleration,
            period,
        })
    }

    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    pub fn period(&self) -> f64 {
        self.period
    }

    pub fn position(&self) -> &[f64] {
        &self.position
    }

    pub fn velocity(&self) -> &[f64] {
        &self.velocity
    }

    pub fn acceleration(&self) -> &[f64] {
        &self.acceleration
    }
}

impl Reference for SampledReference {
    fn at(&self, t: f64) -> RefSample {
        let last = self.position.len() - 1;
        let x = t / self.period;
        let sample = |i: usize| RefSample {
            position: self.position[i],
            velocity: self.velocity[i],
            acceleration: self.acceleration[i],
        };
        let hold = |i: usize| RefSample {
            position: self.position[i],
            velocity: 0.0,
            acceleration: 0.0,
        };
        // NaN or before the start: hold the first position at rest.
        if x.is_nan() || x < 0.0 {
            return hold(0);
        }
        if x > last as f64 {
            return hold(last);
        }
        if x == last as f64 {
            return sample(last);
        }
        let i = x.floor() as usize;
        let w = x - i as f64;
        if w == 0.0 {
            return sample(i);
        }
        let lerp = |a: &[f64]| a[i] + w * (a[i + 1] - a[i]);
        RefSample {
            position: lerp(&self.position),
            velocity: lerp(&self.velocity),
            acceleration: lerp(&self.acceleration),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_from_an_origin_equals_libm_to_a_few_ulps() {
        let r = CosineReference::paper();
        let mut origin = None;
        let mut calls = 0;
        for k in 0..20_000 {
            let t = k as f64 * 1e-3;
            let before = origin;
            let (a, b) = (r.at_from(t, &mut origin), r.at(t));
            calls += usize::from(origin != before);
            let scale = r.amplitude() * r.angular_frequency().powi(2);
            for (x, y, s) in [
                (a.position, b.position, r.amplitude()),
                (
                    a.velocity,
                    b.velocity,
                    r.amplitude() * r.angular_frequency(),
                ),
                (a.acceleration, b.acceleration, scale),
            ] {
                assert!((x - y).abs() <= 4.0 * f64::EPSILON * s, "t {t}: {x} {y}");
            }
        }
        // One libm call per 1/(2 w T) = 318 steps.
        assert!(calls <= 20_000 / 300, "{calls}");
    }

    #[test]
    fn cosine_is_consistent() {
        let r = CosineReference::paper();
        let h = 1e-6;
        for &t in &[0.0, 0.3, 1.0, 2.5, 7.9] {
            let s = r.at(t);
            let (a, b) = (r.at(t - h), r.at(t + h));
            assert!(((b.position - a.position) / (2.0 * h) - s.velocity).abs() < 1e-9);
            assert!(((b.velocity - a.velocity) / (2.0 * h) - s.acceleration).abs() < 1e-9);
        }
        assert_eq!(r.at(0.0).position, 0.0);
        assert!((r.at(2.0).position - 0.006).abs() < 1e-15);
    }

    #[test]
    fn sampled_interpolates_and_holds() {
        let r = SampledReference::new(vec![0.0, 1.0, 3.0], vec![1.0, 2.0, 2.0], vec![0.0; 3], 0.5)
            .unwrap();
        assert_eq!(r.at(0.0).position, 0.0);
        assert_eq!(r.at(0.5).position, 1.0);
        assert_eq!(r.at(0.75).position, 2.0);
        assert_eq!(r.at(0.25).velocity, 1.5);
        assert_eq!(r.at(-1.0).position, 0.0);
        assert_eq!(r.at(9.0).position, 3.0);
        assert_eq!(r.at(f64::NAN).position, 0.0);
        // Past the end (and before the start): a standstill, consistent.
        assert_eq!(r.at(1.0).velocity, 2.0);
        assert_eq!(r.at(9.0).velocity, 0.0);
        assert_eq!(r.at(9.0).acceleration, 0.0);
        assert_eq!(r.at(-1.0).velocity, 0.0);
        assert!(SampledReference::new(vec![], vec![], vec![], 1.0).is_err());
        assert!(SampledReference::new(vec![0.0], vec![], vec![0.0], 1.0).is_err());
        assert!(SampledReference::new(vec![f64::NAN], vec![0.0], vec![0.0], 1.0).is_err());
        assert!(SampledReference::new(vec![0.0], vec![0.0], vec![0.0], 0.0).is_err());
    }

    #[test]
    fn sine_matches_its_closed_form_and_derivatives() {
        let r = SineReference::new(0.02, 0.2, 0.3, -0.1).unwrap();
        let w = 2.0 * std::f64::consts::PI * 0.2;
        let h = 1e-6;
        for &t in &[0.0, 0.3, 1.0, 2.5, 7.9] {
            let s = r.at(t);
            assert!((s.position - (-0.1 + 0.02 * (w * t + 0.3).sin())).abs() < 1e-15);
            let (a, b) = (r.at(t - h), r.at(t + h));
            assert!(((b.position - a.position) / (2.0 * h) - s.velocity).abs() < 1e-9);
            assert!(((b.velocity - a.velocity) / (2.0 * h) - s.acceleration).abs() < 1e-9);
        }
        assert!(SineReference::new(0.02, -1.0, 0.0, 0.0).is_err());
        assert!(SineReference::new(f64::NAN, 1.0, 0.0, 0.0).is_err());
    }

    #[test]
    fn ramp() {
        let r = RampReference::new(0.01, 0.5).unwrap();
        assert_eq!(
            r.at(2.0),
            RefSample {
                position: 0.52,
                velocity: 0.01,
                acceleration: 0.0
            }
        );
        assert!(RampReference::new(f64::INFINITY, 0.0).is_err());
    }

    #[test]
    fn parts_of_every_reference() {
        let c = CosineReference::new(0.002, 3.0).unwrap();
        assert_eq!((c.amplitude(), c.angular_frequency()), (0.002, 3.0));
        let p = CosineReference::paper();
        assert_eq!(
            (p.amplitude(), p.angular_frequency()),
            (
                crate::preset::REFERENCE_AMPLITUDE,
                crate::preset::REFERENCE_ANGULAR_FREQUENCY
            )
        );
        let s = SineReference::new(0.5, 2.0, 0.3, -0.1).unwrap();
        assert_eq!(
            (s.amplitude(), s.frequency_hz(), s.phase(), s.offset()),
            (0.5, 2.0, 0.3, -0.1)
        );
        let r = RampReference::new(0.02, 1.5).unwrap();
        assert_eq!((r.velocity(), r.start()), (0.02, 1.5));
        let q = SampledReference::new(vec![1.0, 2.0], vec![3.0, 4.0], vec![5.0, 6.0], 0.1).unwrap();
        assert_eq!((q.len(), q.is_empty(), q.period()), (2, false, 0.1));
        assert_eq!(
            (q.position(), q.velocity(), q.acceleration()),
            (&[1.0, 2.0][..], &[3.0, 4.0][..], &[5.0, 6.0][..])
        );
        // At t = 0 the first sample itself (before it: held at rest).
        let first = RefSample {
            position: 1.0,
            velocity: 3.0,
            acceleration: 5.0,
        };
        assert_eq!(q.at(0.0), first);
        assert_eq!(q.at(-1e-9).velocity, 0.0);
    }

    /// A reference that returns one sample whatever the time.
    struct Fixed(RefSample);
    impl Reference for Fixed {
        fn at(&self, _: f64) -> RefSample {
            self.0
        }
    }

    #[test]
    fn checked_needs_all_three_values_finite() {
        let good = RefSample {
            position: 1.0,
            velocity: 2.0,
            acceleration: 3.0,
        };
        assert_eq!(checked_at(&Fixed(good), "t", 0.5).unwrap(), good);
        assert!(checked_at(&Fixed(good), "t", f64::NAN).is_err());
        for bad in [
            RefSample {
                position: f64::NAN,
                ..good
            },
            RefSample {
                velocity: f64::INFINITY,
                ..good
            },
            RefSample {
                acceleration: f64::NEG_INFINITY,
                ..good
            },
        ] {
            let e = checked_at(&Fixed(bad), "t", 0.5).unwrap_err();
            assert!(matches!(e, CoreError::Numerical { .. }), "{bad:?}");
        }
    }

    #[test]
    fn samples_in_chunks_are_the_pointwise_ones() {
        let r = SineReference::new(0.5, 2.0, 0.3, -0.1).unwrap();
        let n = CHUNK + 5;
        let times: Vec<f64> = (0..n).map(|i| i as f64 * 1e-4).collect();
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        sample_into_with(&r, "t", &times, (&mut q, &mut qd, &mut qdd), &mut || true).unwrap();
        for i in [0, 1, CHUNK, n - 1] {
            let s = r.at(times[i]);
            assert_eq!(
                (q[i], qd[i], qdd[i]),
                (s.position, s.velocity, s.acceleration)
            );
        }
        // Stopped after the first chunk, and non-finite times refused.
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let out = (&mut q[..], &mut qd[..], &mut qdd[..]);
        let stopped = sample_into_with(&r, "t", &times, out, &mut || false).unwrap_err();
        let k = stopped.done;
        assert!((1..n).contains(&k), "{k}");
        assert_eq!(q[k - 1], r.at(times[k - 1]).position);
        assert_eq!(q[k], 0.0);
        let out = (&mut q[..2], &mut qd[..2], &mut qdd[..2]);
        assert!(sample_into_with(&r, "t", &[0.0, f64::NAN], out, &mut || true).is_err());
    }
}

//! The minimum-jerk point-to-point move (a move, a dwell, the same move
//! back, a dwell, repeated).

use super::{RefSample, Reference};
use crate::error::{require_finite, require_nonnegative, require_positive_finite, CoreResult};

/// A move-hold-return profile: from 0 to `A` along the minimum-jerk curve
/// `q = A (10 s^3 - 15 s^4 + 6 s^5)`, `s = t / move_time` (Flash & Hogan
/// 1985: zero velocity and acceleration at both ends), a dwell at `A`, the
/// same move back to 0, a dwell at 0, repeated with period
/// `2 (move_time + dwell)`. Velocity and acceleration are the curve's exact
/// derivatives; before `t = 0` the reference rests at 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinJerkReference {
    amplitude: f64,
    move_time: f64,
    dwell: f64,
}

impl MinJerkReference {
    /// * `amplitude` — `A` \[rad\], finite (negative moves the other way).
    /// * `move_time` — the duration of one move \[s\], finite and > 0.
    /// * `dwell` — the rest after each move \[s\], finite and >= 0.
    pub fn new(amplitude: f64, move_time: f64, dwell: f64) -> CoreResult<Self> {
        const CTX: &str = "MinJerkReference";
        Ok(MinJerkReference {
            amplitude: require_finite(CTX, "amplitude", amplitude)?,
            move_time: require_positive_finite(CTX, "move_time", move_time)?,
            dwell: require_nonnegative(CTX, "dwell", dwell)?,
        })
    }

    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    pub fn move_time(&self) -> f64 {
        self.move_time
    }

    pub fn dwell(&self) -> f64 {
        self.dwell
    }

    /// One move from 0 to `A` at `tau` \[s\] into it, `0 <= tau <= move_time`.
    fn up(&self, tau: f64) -> RefSample {
        let (a, tm) = (self.amplitude, self.move_time);
        let s = (tau / tm).clamp(0.0, 1.0);
        let s2 = s * s;
        RefSample {
            position: a * s2 * s * (10.0 + s * (-15.0 + 6.0 * s)),
            velocity: a / tm * s2 * (30.0 + s * (-60.0 + 30.0 * s)),
            acceleration: a / (tm * tm) * s * (60.0 + s * (-180.0 + 120.0 * s)),
        }
    }
}

impl Reference for MinJerkReference {
    fn at(&self, t: f64) -> RefSample {
        if t <= 0.0 {
            return RefSample::default();
        }
        let (tm, d) = (self.move_time, self.dwell);
        let cycle = 2.0 * (tm + d);
        let phase = t - cycle * (t / cycle).floor();
        if phase < tm {
            self.up(phase)
        } else if phase < tm + d {
            RefSample {
                position: self.amplitude,
                ..RefSample::default()
            }
        } else if phase < 2.0 * tm + d {
            let up = self.up(phase - tm - d);
            RefSample {
                position: self.amplitude - up.position,
                velocity: -up.velocity,
                acceleration: -up.acceleration,
            }
        } else {
            RefSample::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r() -> MinJerkReference {
        MinJerkReference::new(0.01, 2.0, 0.5).unwrap()
    }

    #[test]
    fn the_move_is_the_minimum_jerk_polynomial() {
        // Independent transcription: q = A (10 s^3 - 15 s^4 + 6 s^5). Its
        // terms reach 15 A while q <= A, so the two evaluation orders differ
        // by rounding of up to about 15 ulp of 15 A: 1e-16 for A = 0.01.
        let m = r();
        for k in 0..=40 {
            let t = 2.0 * k as f64 / 40.0;
            let s: f64 = t / 2.0;
            let q = 0.01 * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
            assert!((m.at(t).position - q).abs() <= 1e-16, "{t}");
        }
        // Midpoint: half the amplitude at the peak velocity 15 A / (8 move_time).
        let mid = m.at(1.0);
        assert!((mid.position - 0.005).abs() < 1e-17);
        assert!((mid.velocity - 15.0 * 0.01 / 16.0).abs() < 1e-17);
        assert!(mid.acceleration.abs() < 1e-17);
    }

    #[test]
    fn derivatives_agree_with_central_differences() {
        // O(h^2) central differences with h = 1e-5 s: the third derivative
        // is at most 60 A / tm^3 = 0.075 rad/s^3, so the truncation error is
        // below 1e-11; rounding adds about 1e-17 / 1e-5.
        let m = r();
        let h = 1e-5;
        for k in 1..200 {
            let t = 0.0371 * k as f64;
            let (a, b, c) = (m.at(t - h), m.at(t), m.at(t + h));
            let v = (c.position - a.position) / (2.0 * h);
            let acc = (c.velocity - a.velocity) / (2.0 * h);
            assert!((v - b.velocity).abs() < 1e-9, "v at {t}");
            assert!((acc - b.acceleration).abs() < 1e-8, "a at {t}");
        }
    }

    #[test]
    fn dwells_hold_at_rest_and_the_cycle_repeats() {
        let m = r();
        for t in [2.0, 2.2, 2.49] {
            assert_eq!(
                m.at(t),
                RefSample {
                    position: 0.01,
                    ..Default::default()
                }
            );
        }
        for t in [4.5, 4.7, 4.99, -1.0, 0.0] {
            assert_eq!(m.at(t), RefSample::default(), "{t}");
        }
        let back = m.at(2.5 + 1.0);
        assert!((back.position - 0.005).abs() < 1e-17 && back.velocity < 0.0);
        for t in [0.3, 1.7, 2.1, 3.3, 4.6] {
            let (a, b) = (m.at(t), m.at(t + 5.0 * 3.0));
            assert!((a.position - b.position).abs() < 1e-16, "{t}");
        }
    }

    #[test]
    fn a_zero_dwell_and_a_negative_amplitude() {
        let m = MinJerkReference::new(-0.02, 1.0, 0.0).unwrap();
        assert!((m.at(1.0).position + 0.02).abs() < 1e-17);
        assert!(m.at(0.5).velocity < 0.0 && m.at(1.5).velocity > 0.0);
        assert!(m.at(2.0).position.abs() < 1e-17);
    }

    #[test]
    fn bad_parameters_are_refused_with_their_names() {
        for (a, tm, d, name) in [
            (f64::NAN, 1.0, 0.0, "amplitude"),
            (0.1, 0.0, 0.0, "move_time"),
            (0.1, f64::INFINITY, 0.0, "move_time"),
            (0.1, 1.0, -0.1, "dwell"),
            (0.1, 1.0, f64::NAN, "dwell"),
        ] {
            let e = MinJerkReference::new(a, tm, d).unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
        }
    }
}

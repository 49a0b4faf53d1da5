//! The drive's current (torque) loop: a first-order lag between the
//! commanded torque `tau_c` and the torque `tau_a` that acts on the joint,
//! `d tau_a/dt = a (tau_c - tau_a)`, `a = 2 pi f` (`f` the loop's bandwidth).
//!
//! Over a step the command is held, so `tau_a(t) = tau_c + D e^{-a t}`
//! exactly, `D` the deviation at the start of the step. The integrators hold
//! their torque constant over an interval, so the step is cut into
//! sub-intervals of length `h_i` (`x_i = a h_i`), and each is held as two
//! constant levels on its halves, `tau_c + D_i (4 r - mu)` then
//! `tau_c + D_i (3 mu - 4 r)` with `mu = (1 - e^{-x}) / x` and
//! `r = (x - 1 + e^{-x}) / x^2`: the two levels whose integral and first
//! moment over the sub-interval are those of the exponential. A mass under
//! a force that does not depend on its velocity therefore ends each
//! sub-interval with exactly the velocity and the position the exponential
//! torque gives it (to rounding); what is left is the coupling of the
//! torque's shape inside the sub-interval with velocity-dependent friction
//! (viscous `B`, Stribeck, LuGre's bristles), of order `B x_i^2 D_i h_i^2 / M^2`
//! in position, and the breakaway or stop instant, placed within the
//! half-interval where the held level crosses the friction at rest rather
//! than where the exponential does.
//!
//! The sub-intervals grow with the decay, `x_i = theta e^{a t_i / 3}` with
//! `theta` [`THETA`] = 0.5, so the deviation they hold shrinks as they grow,
//! and a step needs at most [`MAX_PIECES`] = 10 of them whatever `a T`
//! (about `3 / theta` in the continuum limit; 10 is the largest count over
//! `a T` from 1e-2 to 1e19): a fast loop has decayed within the first few.
//! A step whose deviation is exactly 0 is one interval at `tau_c` (no
//! splitting at all while the command is constant and reached). The test
//! against an independent integration of the continuous system
//! (tests/test_drive_model.py) measures the error left.

use crate::error::{require_positive_finite, CoreResult};

/// `a h` of the first sub-interval of a step (see the module docs).
pub(crate) const THETA: f64 = 0.5;

/// Most sub-intervals of one step (see the module docs); each is two holds.
pub(crate) const MAX_PIECES: usize = 10;

/// `mu(x) = (1 - e^{-x}) / x` and `r(x) = (x - 1 + e^{-x}) / x^2` for `x > 0`:
/// the mean and the first moment `int_0^1 (1 - s) e^{-x s} ds` of
/// `e^{-x s}` over the unit interval (`r` by its series below 0.01, where
/// the closed form cancels).
#[inline]
fn moments(x: f64) -> (f64, f64) {
    let mu = -(-x).exp_m1() / x;
    let r = if x < 0.01 {
        // 1/2 - x/6 + x^2/24 - x^3/120 + x^4/720 - x^5/5040 + x^6/40320.
        let c = [
            1.0 / 2.0,
            -1.0 / 6.0,
            1.0 / 24.0,
            -1.0 / 120.0,
            1.0 / 720.0,
            -1.0 / 5040.0,
            1.0 / 40320.0,
        ];
        c.iter().rev().fold(0.0, |acc, &k| acc * x + k)
    } else {
        (x + (-x).exp_m1()) / (x * x)
    };
    (mu, r)
}

/// The first-order torque loop's bandwidth and rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TorqueLoop {
    /// Bandwidth `f` \[Hz\].
    pub bandwidth_hz: f64,
    /// `a = 2 pi f` \[1/s\].
    pub rate: f64,
}

impl TorqueLoop {
    pub(crate) fn new(bandwidth_hz: f64) -> CoreResult<Self> {
        require_positive_finite("Plant", "torque_bandwidth_hz", bandwidth_hz)?;
        let rate = std::f64::consts::TAU * bandwidth_hz;
        require_positive_finite("Plant", "torque_bandwidth_hz", rate)?;
        Ok(TorqueLoop { bandwidth_hz, rate })
    }

    /// The holds of a step of length `dt` from the deviation
    /// `deviation` = `tau_a - tau_c` at its start: calls `hold(torque, h)`
    /// on each in turn (two per sub-interval) and returns the deviation at
    /// the end of the step.
    pub(crate) fn split<E>(
        &self,
        command: f64,
        deviation: f64,
        dt: f64,
        mut hold: impl FnMut(f64, f64) -> Result<(), E>,
    ) -> Result<f64, E> {
        if deviation == 0.0 {
            hold(command, dt)?;
            return Ok(0.0);
        }
        let a = self.rate;
        let (mut t, mut d) = (0.0, deviation);
        let mut pieces = 0;
        loop {
            pieces += 1;
            debug_assert!(pieces <= MAX_PIECES, "{pieces} sub-intervals");
            let remaining = dt - t;
            let grown = THETA / a * (a * t / 3.0).exp();
            // The last sub-interval takes the rest of the step (also when
            // what would be left after this one is a rounding error).
            let last = grown >= remaining * (1.0 - 1e-9);
            let h = if last { remaining } else { grown };
            let x = a * h;
            let (mu, r) = moments(x);
            hold(command + d * (4.0 * r - mu), 0.5 * h)?;
            hold(command + d * (3.0 * mu - 4.0 * r), 0.5 * h)?;
            d *= (-x).exp();
            if last {
                return Ok(d);
            }
            t += h;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{FrictionConfig, PlantConfig, StaticFrictionConfig};

    /// See `a_viscous_mass_follows_the_exact_solution_to_the_schemes_order`.
    const VISCOUS_BOUND: f64 = 1e-6;

    /// A mass of inertia `m` with viscous friction `b` alone (0: a free
    /// mass) behind a torque loop of `f` Hz.
    fn mass(m: f64, f: f64, b: f64) -> crate::plant::Plant {
        PlantConfig {
            inertia: m,
            friction: FrictionConfig::Static(StaticFrictionConfig {
                viscous: b,
                coulomb: 0.0,
                r#static: 0.0,
                stribeck: 0.0,
            }),
            ripple_amplitude: Some(0.0),
            torque_bandwidth_hz: Some(f),
            ..PlantConfig::default()
        }
        .build("")
        .unwrap()
    }

    #[test]
    fn a_free_mass_follows_the_exponential_exactly() {
        // The moments against their quadrature (Simpson, 2000 panels).
        for &x in &[1e-6, 1e-3, 0.0099, 0.01, 0.3, 0.5, 2.0, 40.0] {
            let n = 2000;
            let (mut m0, mut m1) = (0.0, 0.0);
            for i in 0..=n {
                let s = i as f64 / n as f64;
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                m0 += w * (-x * s).exp();
                m1 += w * (1.0 - s) * (-x * s).exp();
            }
            let (m0, m1) = (m0 / (3.0 * n as f64), m1 / (3.0 * n as f64));
            let (mu, r) = moments(x);
            let tol = 1e-12 * (1.0 + x.powi(4));
            assert!(
                (mu - m0).abs() <= tol && (r - m1).abs() <= tol,
                "x {x}: {mu} {r}"
            );
        }
        // The exact motion of a free mass from rest under a command step
        // `tau` held from t = 0 with tau_a(0) = 0:
        // v = (tau t - tau (1 - e^-at)/a)/M, q = (tau t^2/2 - tau (t/a - (1 - e^-at)/a^2))/M.
        for &f in &[10.0, 159.0, 1000.0, 1e5] {
            let (m, tau, dt) = (0.76, 10.0, 1e-3);
            let a = std::f64::consts::TAU * f;
            let mut plant = mass(m, f, 0.0);
            let mut steps = 0usize;
            for k in 1..=20 {
                let before = plant.applied_torque();
                plant.step(tau, dt).unwrap();
                steps += 1usize;
                let t = k as f64 * dt;
                let decay = (-a * t).exp();
                let v = (tau * t + tau * (-a * t).exp_m1() / a) / m;
                let q = (tau * t * t / 2.0 - tau * (t / a + (-a * t).exp_m1() / (a * a))) / m;
                assert!(
                    (plant.velocity() - v).abs() <= 1e-13 * v.abs().max(1.0),
                    "f {f}"
                );
                // Bound per step (module docs) summed over the steps so far,
                // the first one's deviation `tau` the largest.
                let bound =
                    steps as f64 * MAX_PIECES as f64 * tau * THETA.powi(3) / (12.0 * m * a * a);
                assert!(
                    (plant.position() - q).abs() <= bound + 1e-15,
                    "f {f}, k {k}: {} vs {q}, bound {bound}",
                    plant.position()
                );
                assert!((plant.applied_torque() - tau * (1.0 - decay)).abs() <= 1e-12 * tau);
                assert!(plant.applied_torque() >= before);
            }
        }
    }

    #[test]
    fn the_first_moments_series_is_exact_to_rounding() {
        // r(x) = sum_n (-x)^n / (n + 2)!, 30 terms, against the 7-term series
        // used below x = 0.01: its truncation, x^7 / 9!, is below 1e-19 there,
        // so the two agree to rounding (4 ulp of r ~ 1/2).
        for &x in &[1e-6, 1e-3, 0.005, 0.0099] {
            let (mut term, mut sum) = (0.5f64, 0.0f64);
            for n in 0..30 {
                sum += term;
                term *= -x / (n as f64 + 3.0);
            }
            let (_, r) = moments(x);
            assert!(
                (r - sum).abs() <= 4.0 * f64::EPSILON * sum,
                "x {x}: {r} vs {sum}"
            );
        }
    }

    /// The largest velocity error over 20 steps of a mass with viscous
    /// friction `b` behind a loop of `f` Hz, against the exact solution of
    /// `M v' = tau (1 - e^-at) - B v` from rest.
    fn viscous_error(f: f64, b: f64) -> f64 {
        let (m, tau, dt) = (0.76, 10.0, 1e-3);
        let a = std::f64::consts::TAU * f;
        let mut plant = mass(m, f, b);
        let beta = b / m;
        let mut worst: f64 = 0.0;
        for k in 1..=20 {
            plant.step(tau, dt).unwrap();
            let t = k as f64 * dt;
            let v = tau / b * -(-beta * t).exp_m1()
                - tau / m * ((-a * t).exp() - (-beta * t).exp()) / (beta - a);
            worst = worst.max((plant.velocity() - v).abs() / v.abs());
        }
        worst
    }

    #[test]
    fn a_viscous_mass_follows_the_exact_solution_to_the_schemes_order() {
        // The two levels match the exponential's integral and first moment on
        // each sub-interval; with a viscous force the shape inside it is left
        // (module docs). Measured when written: 1.0e-9 to 1.0e-7 relative (the
        // largest at B = 20, 159 Hz); the bound is 10 times that, so that a
        // coarser partition of the step fails it.
        for &(f, b) in &[(30.0, 2.0), (159.0, 2.0), (159.0, 20.0), (1000.0, 20.0)] {
            let e = viscous_error(f, b);
            assert!(e <= VISCOUS_BOUND, "f {f}, B {b}: {e:e}");
        }
    }

    #[test]
    fn sub_intervals_are_few_whatever_the_bandwidth() {
        for &f in &[1.0, 1e3, 24e3, 1e6, 1e9, 1e15] {
            let l = TorqueLoop::new(f).unwrap();
            let mut n = 0;
            let mut total = 0.0;
            let d = l
                .split::<()>(1.0, -1.0, 1e-3, |_, h| {
                    n += 1;
                    total += h;
                    Ok(())
                })
                .unwrap();
            assert!(n <= 2 * MAX_PIECES, "f {f}: {n} holds");
            assert!((total - 1e-3).abs() <= 1e-15);
            assert!((d + (-l.rate * 1e-3).exp()).abs() <= 1e-12);
        }
        // The partition is the documented one: x_i = theta e^{a t_i / 3}, each
        // sub-interval held in two halves, the last taking the rest.
        for &f in &[100.0, 1e3, 1e4] {
            let l = TorqueLoop::new(f).unwrap();
            let mut holds = vec![];
            l.split::<()>(1.0, -1.0, 1e-3, |_, h| {
                holds.push(h);
                Ok(())
            })
            .unwrap();
            let mut t = 0.0;
            for (i, pair) in holds.chunks(2).enumerate() {
                assert_eq!(pair[0], pair[1], "f {f}: halves of sub-interval {i}");
                let h = 2.0 * pair[0];
                if 2 * (i + 1) < holds.len() {
                    let want = THETA / l.rate * (l.rate * t / 3.0).exp();
                    assert!(
                        (h - want).abs() <= 1e-12 * want,
                        "f {f}, {i}: {h} vs {want}"
                    );
                }
                t += h;
            }
            assert!((t - 1e-3).abs() <= 1e-15, "f {f}");
        }
        // A reached command: one interval at the command.
        let l = TorqueLoop::new(100.0).unwrap();
        let mut calls = vec![];
        l.split::<()>(2.5, 0.0, 1e-3, |m, h| {
            calls.push((m, h));
            Ok(())
        })
        .unwrap();
        assert_eq!(calls, vec![(2.5, 1e-3)]);
        assert!(TorqueLoop::new(0.0).is_err());
        assert!(TorqueLoop::new(f64::INFINITY).is_err());
        assert!(TorqueLoop::new(1e308).is_err());
    }

    #[test]
    fn an_ideal_loop_is_the_plain_plant() {
        let mut ideal = PlantConfig::default().build("").unwrap();
        let mut plain = PlantConfig::default().build("").unwrap();
        for k in 0..300 {
            let tau = 9.0 * (k as f64 * 0.05).sin();
            ideal.step(tau, 1e-3).unwrap();
            plain.step(tau, 1e-3).unwrap();
            assert_eq!(ideal.applied_torque(), tau);
        }
        assert_eq!(ideal.position().to_bits(), plain.position().to_bits());
        let bad = PlantConfig {
            torque_bandwidth_hz: Some(-1.0),
            ..PlantConfig::default()
        };
        assert_eq!(
            bad.build("plant").unwrap_err().to_string(),
            "plant.torque_bandwidth_hz: must be a finite number > 0, got -1.0"
        );
    }
}

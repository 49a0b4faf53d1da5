//! The optional flexible mode: [`FlexibleMode`], its derived quantities and
//! the two-mass dynamics (motor sliding, or stuck while the link moves).

use super::events::{locate, locate_stop, zeno_error, EVENT_TIME_RTOL, MAX_EVENTS_PER_SUBSTEP};
use super::model::Model;
use super::{Plant, State};
use crate::error::{require_in_open, require_nonnegative, require_positive_finite, CoreResult};
use crate::friction::{friction_torque, sgn};
use crate::preset;

/// Optional unmodelled higher-order dynamics (docs/method.rst): the inertia
/// `M` split into a motor side `Jm = (1 - beta) M` and a link `Jl = beta M`
/// joined by a spring `K = Jl (2 pi f)^2` and damper `D = 2 zeta sqrt(K Jl)`;
/// `f` is the locked-rotor frequency, the free-free one is
/// `f / sqrt(1 - beta)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexibleMode {
    pub(super) link_fraction: f64,
    pub(super) frequency_hz: f64,
    pub(super) damping_ratio: f64,
}

impl FlexibleMode {
    /// `link_fraction` `beta` in `(0, 1)`, locked-rotor `frequency_hz` `f`
    /// (finite, `> 0`), `damping_ratio` `zeta` (finite, `>= 0`).
    pub fn new(link_fraction: f64, frequency_hz: f64, damping_ratio: f64) -> CoreResult<Self> {
        const CTX: &str = "FlexibleMode";
        require_in_open(CTX, "link_fraction", link_fraction, 0.0, 1.0)?;
        require_positive_finite(CTX, "frequency_hz", frequency_hz)?;
        require_nonnegative(CTX, "damping_ratio", damping_ratio)?;
        Ok(FlexibleMode {
            link_fraction,
            frequency_hz,
            damping_ratio,
        })
    }

    /// The project's vibration-experiment preset (see [`crate::preset`]).
    pub fn paper() -> Self {
        FlexibleMode {
            link_fraction: preset::LINK_FRACTION,
            frequency_hz: preset::FLEX_FREQUENCY_HZ,
            damping_ratio: preset::FLEX_DAMPING_RATIO,
        }
    }

    /// Link fraction `beta` of the total inertia.
    pub fn link_fraction(&self) -> f64 {
        self.link_fraction
    }

    /// Locked-rotor frequency `f` \[Hz\].
    pub fn frequency_hz(&self) -> f64 {
        self.frequency_hz
    }

    /// Damping ratio `zeta` of the locked-rotor mode.
    pub fn damping_ratio(&self) -> f64 {
        self.damping_ratio
    }

    /// Free-free frequency `f / sqrt(1 - beta)` \[Hz\].
    pub fn free_frequency_hz(&self) -> f64 {
        self.frequency_hz / (1.0 - self.link_fraction).sqrt()
    }
}

/// Derived flexible-mode quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Flex {
    pub(super) mode: FlexibleMode,
    pub(super) motor_inertia: f64,
    pub(super) link_inertia: f64,
    pub(super) stiffness: f64,
    pub(super) damping: f64,
}

impl Model {
    /// Spring and damper torque `K (qm - ql) + D (vm - vl)`.
    #[inline(always)]
    pub(super) fn spring(&self, y: &[f64; 4]) -> f64 {
        self.stiffness * (y[0] - y[2]) + self.damping * (y[1] - y[3])
    }

    /// Flexible joint, motor sliding with sign `s`: `dy/dt`.
    #[inline(always)]
    fn flex_deriv(&self, y: &[f64; 4], s: f64, tau: f64) -> [f64; 4] {
        let ts = self.spring(y);
        [
            y[1],
            (tau - self.friction(y[0], y[1], s) - ts) * self.inv_motor,
            y[3],
            ts * self.inv_link,
        ]
    }

    /// One RK4 step of the flexible joint with the motor sliding with sign `s`.
    fn rk4_flex(&self, y: &[f64; 4], s: f64, tau: f64, h: f64) -> ([f64; 4], bool) {
        let hh = 0.5 * h;
        let k1 = self.flex_deriv(y, s, tau);
        let y2 = axpy(y, hh, &k1);
        let k2 = self.flex_deriv(&y2, s, tau);
        let y3 = axpy(y, hh, &k2);
        let k3 = self.flex_deriv(&y3, s, tau);
        let y4 = axpy(y, h, &k3);
        let k4 = self.flex_deriv(&y4, s, tau);
        let h6 = h / 6.0;
        let mut out = *y;
        for i in 0..4 {
            out[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        let stage = s * y2[1] < 0.0 || s * y3[1] < 0.0 || s * y4[1] < 0.0;
        (out, stage)
    }

    /// Link acceleration while the motor is stuck at `qm`.
    #[inline(always)]
    fn stuck_link_accel(&self, qm: f64, ql: f64, vl: f64) -> f64 {
        (self.stiffness * (qm - ql) - self.damping * vl) * self.inv_link
    }

    /// Motor-side net torque `tau - tau_s` while the motor is stuck at `qm`.
    #[inline(always)]
    pub(super) fn stuck_net(&self, qm: f64, ql: f64, vl: f64, tau: f64) -> f64 {
        tau - (self.stiffness * (qm - ql) - self.damping * vl)
    }

    /// One RK4 step of the link with the motor stuck at `qm`; returns
    /// `[ql, vl]` and the smallest margin `rest - |tau_net|` over the stages
    /// (negative: the motor breaks away inside the step).
    fn rk4_stuck(&self, qm: f64, z: [f64; 2], tau: f64, rest: f64, h: f64) -> ([f64; 2], f64) {
        let hh = 0.5 * h;
        let (ql, vl) = (z[0], z[1]);
        let a1 = self.stuck_link_accel(qm, ql, vl);
        let (q2, v2) = (ql + hh * vl, vl + hh * a1);
        let a2 = self.stuck_link_accel(qm, q2, v2);
        let (q3, v3) = (ql + hh * v2, vl + hh * a2);
        let a3 = self.stuck_link_accel(qm, q3, v3);
        let (q4, v4) = (ql + h * v3, vl + h * a3);
        let a4 = self.stuck_link_accel(qm, q4, v4);
        let h6 = h / 6.0;
        let q1 = ql + h6 * (vl + 2.0 * (v2 + v3) + v4);
        let v1 = vl + h6 * (a1 + 2.0 * (a2 + a3) + a4);
        let margin = [(q2, v2), (q3, v3), (q4, v4), (q1, v1)]
            .iter()
            .map(|&(q, v)| rest - self.stuck_net(qm, q, v, tau).abs())
            .fold(f64::INFINITY, f64::min);
        ([q1, v1], margin)
    }
}

#[inline(always)]
fn axpy(y: &[f64; 4], h: f64, k: &[f64; 4]) -> [f64; 4] {
    [
        y[0] + h * k[0],
        y[1] + h * k[1],
        y[2] + h * k[2],
        y[3] + h * k[3],
    ]
}

impl Plant {
    pub(super) fn advance_flex(&self, tau: f64, h: f64) -> CoreResult<State> {
        let m = &self.model;
        let mut y = self.state.y;
        for i in 0..self.substeps {
            if super::rigid::stop_midway(i) {
                return Err(super::rigid::interrupted_midway());
            }
            let mut left = h;
            let mut events = 0u32;
            while left > 0.0 {
                events += 1;
                if events > MAX_EVENTS_PER_SUBSTEP {
                    return Err(zeno_error());
                }
                let s = if y[1] == 0.0 {
                    let qm = y[0];
                    let rest = m.rest(qm);
                    let net = m.stuck_net(qm, y[2], y[3], tau);
                    if net.abs() <= rest {
                        // Motor stuck: the link moves alone.
                        let z0 = [y[2], y[3]];
                        let (z1, margin) = m.rk4_stuck(qm, z0, tau, rest, left);
                        if margin >= 0.0 {
                            y[2] = z1[0];
                            y[3] = z1[1];
                            break;
                        }
                        let eval = |t: f64| {
                            let (z, _) = m.rk4_stuck(qm, z0, tau, rest, t);
                            (rest - m.stuck_net(qm, z[0], z[1], tau).abs(), z)
                        };
                        let f1 = rest - m.stuck_net(qm, z1[0], z1[1], tau).abs();
                        let (b, fb, zb) = if f1 < 0.0 {
                            (left, f1, z1)
                        } else {
                            let (fm, zm) = eval(0.5 * left);
                            if fm < 0.0 {
                                (0.5 * left, fm, zm)
                            } else {
                                // Only a stage grazed the bound.
                                y[2] = z1[0];
                                y[3] = z1[1];
                                break;
                            }
                        };
                        let f0 = rest - net.abs();
                        let (t, z) =
                            locate(eval, true, 0.0, f0, b, fb, zb, EVENT_TIME_RTOL * left, 0.0);
                        y[2] = z[0];
                        y[3] = z[1];
                        left -= t;
                        continue;
                    }
                    sgn(net)
                } else {
                    sgn(y[1])
                };
                let (y1, stage) = m.rk4_flex(&y, s, tau, left);
                if s * y1[1] > 0.0 && !stage {
                    y = y1;
                    break;
                }
                let y0 = y;
                let eval = |t: f64| {
                    let (yt, _) = m.rk4_flex(&y0, s, tau, t);
                    (s * yt[1], yt)
                };
                match locate_stop(eval, s * y0[1], left, s * y1[1], y1) {
                    None => {
                        y = y1;
                        break;
                    }
                    Some((t, yt)) => {
                        y = yt;
                        y[1] = 0.0;
                        left -= t;
                    }
                }
            }
        }
        let (stuck, friction, rest) = if y[1] == 0.0 {
            let rest = m.rest(y[0]);
            let net = m.stuck_net(y[0], y[2], y[3], tau);
            if net.abs() <= rest {
                (true, net, rest)
            } else {
                (false, sgn(net) * rest, rest)
            }
        } else {
            (
                false,
                friction_torque(y[1], y[0], self.friction_params(), &self.ripple),
                f64::NAN,
            )
        };
        Ok(State {
            y,
            stuck,
            friction,
            rest,
            anchor: None,
            origin: None,
            z: 0.0,
            h: 0.0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::tests::paper_plant;
    use crate::plant::tests::{plant_config, PlantConfig};

    #[test]
    fn flexible_stuck_motor_link_rings() {
        let mut p = paper_plant(PlantConfig {
            velocity: 0.01,
            flexible: Some(FlexibleMode::paper().config()),
            ..plant_config()
        });
        for _ in 0..5 {
            p.step(0.0, 1e-3).unwrap();
        }
        assert!(p.stuck());
        let qm = p.position();
        let mut moved = false;
        for _ in 0..100 {
            p.step(0.0, 1e-3).unwrap();
            assert_eq!(p.position(), qm);
            moved |= p.link_velocity() != 0.0;
        }
        assert!(moved);
    }
}

#[cfg(test)]
#[path = "flexible_tests.rs"]
mod more_tests;

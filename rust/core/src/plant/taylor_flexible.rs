//! The Taylor integrator (see `taylor.rs`) for the two-mass joint: the motor
//! sliding (four states, the friction of the rigid joint on the motor side)
//! and the motor stuck while the link rings (two states, linear).
//!
//! Sliding, with `d = qm - ql`, `dv = vm - vl` and the series `E, S, C` of
//! the motor side as in `taylor.rs`:
//!
//! ```text
//! VM_{n+1} = h (a [n = 0] - b VM_n - g E_n - c S_n - (K d_n + D dv_n)/Jm) / (n+1)
//! VL_{n+1} = h (K d_n + D dv_n)/Jl / (n+1)
//! ```
//!
//! Stuck: `VL_{n+1} = h (K (qm [n = 0] - QL_n) - D VL_n)/Jl / (n+1)`, and the
//! breakaway is the first instant where `|tau - tau_s| > rest`, located on
//! the polynomial `tau_s(theta)`. The error control is that of the rigid
//! joint on both velocities, and its rule for the Stribeck factor on the
//! motor's.

use super::model::Model;
use super::taylor::{
    first_event, stribeck_resolved, stribeck_sigma, too_many_pieces, FULL, INV, MAX_ORDER,
    MAX_PIECES_PER_PERIOD, MIN_ORDER,
};
use super::{Anchor, Plant, State};
use crate::error::CoreResult;
use crate::friction::{friction_torque, sgn};

/// The two-mass motion over one step as polynomials in `theta = t / h`:
/// `y[i]` are the terms of `qm, vm, ql, vl` (zero beyond the order).
#[derive(Debug, Clone, Copy)]
struct FlexExpansion {
    y: [[f64; FULL]; 4],
    h: f64,
}

impl FlexExpansion {
    fn at(&self, theta: f64) -> [f64; 4] {
        let mut out = [0.0; 4];
        for (o, terms) in out.iter_mut().zip(&self.y) {
            let mut p = terms[FULL - 1];
            for i in (0..FULL - 1).rev() {
                p = p * theta + terms[i];
            }
            *o = p;
        }
        out
    }

    fn end(&self) -> [f64; 4] {
        let mut out = [0.0; 4];
        for (o, terms) in out.iter_mut().zip(&self.y) {
            let mut p = 0.0;
            for i in (1..FULL).rev() {
                p += terms[i];
            }
            *o = terms[0] + p;
        }
        out
    }

    /// `sum_{n >= 2} |terms_n|` of component `i` (see `Expansion::may_stop`).
    fn curvature(&self, i: usize) -> f64 {
        self.y[i][2..].iter().map(|t| t.abs()).sum()
    }

    /// Shorten the step of `MAX_ORDER` terms until the last two of every
    /// velocity meet `tol` (term `i` scales by `sigma^i`).
    fn shorten(&mut self, tol: f64) {
        self.shorten_capped(tol, f64::INFINITY);
    }

    /// [`Self::shorten`], by a factor `sigma` of at most `cap` (that of
    /// the Stribeck rule, `stribeck_sigma`).
    fn shorten_capped(&mut self, tol: f64, cap: f64) {
        let n = MAX_ORDER;
        let last = [1, 3]
            .iter()
            .map(|&i| self.h * (self.y[i][n - 1].abs() + self.y[i][n].abs()))
            .fold(0.0, f64::max);
        let sigma = (0.8 * (tol / last).powf(1.0 / n as f64)).min(cap);
        let mut f = 1.0;
        for i in 1..FULL {
            f *= sigma;
            for terms in self.y.iter_mut() {
                terms[i] *= f;
            }
        }
        self.h *= sigma;
    }
}

impl Model {
    /// The expansion of the two-mass joint, motor sliding with sign `s`.
    #[allow(clippy::too_many_arguments)]
    fn expand_flex_sliding(
        &self,
        y0: &[f64; 4],
        a: &Anchor,
        s: f64,
        tau: f64,
        h: f64,
        tol: f64,
    ) -> FlexExpansion {
        let inv = self.inv_motor;
        let accel0 = (tau - s * self.coulomb) * inv;
        let (bm, gm, cm) = (
            self.viscous * inv,
            s * self.static_friction * inv,
            s * self.ripple_amplitude * inv,
        );
        let (km, dm) = (self.stiffness * inv, self.damping * inv);
        let (kl, dl) = (self.stiffness * self.inv_link, self.damping * self.inv_link);
        let (ft, kh) = (self.stribeck, self.wavenumber * h);
        let stribeck = self.static_friction != 0.0;
        let mut x = FlexExpansion {
            y: [[0.0; FULL]; 4],
            h,
        };
        let mut w = [0.0; FULL];
        let mut e = [0.0; FULL];
        let mut sn = [0.0; FULL];
        let mut cn = [0.0; FULL];
        e[0] = a.stribeck_exp;
        sn[0] = a.sin;
        cn[0] = a.cos;
        let [qm, vm, ql, vl] = &mut x.y;
        (qm[0], vm[0], ql[0], vl[0]) = (y0[0], y0[1], y0[2], y0[3]);
        let mut n = 0;
        loop {
            if n >= 1 {
                // E_n, S_n, C_n of the motor side, as for the rigid joint.
                let mut p = 0.0;
                for j in 1..n {
                    p += vm[j] * vm[n - j];
                }
                let u = -ft * (p + 2.0 * vm[0] * vm[n]);
                let mut pe = 0.0;
                for j in 1..n {
                    pe += w[j] * e[n - j];
                }
                w[n] = n as f64 * u;
                e[n] = pe * INV[n] + u * e[0];
                let (mut ps, mut pc) = (0.0, 0.0);
                for j in 1..n {
                    ps += vm[j - 1] * cn[n - j];
                    pc += vm[j - 1] * sn[n - j];
                }
                let r = vm[n - 1];
                sn[n] = kh * (ps + r * cn[0]) * INV[n];
                cn[n] = -kh * (pc + r * sn[0]) * INV[n];
            }
            let c = h * INV[n + 1];
            let spring = km * (qm[n] - ql[n]) + dm * (vm[n] - vl[n]);
            let link = kl * (qm[n] - ql[n]) + dl * (vm[n] - vl[n]);
            let drive = if n == 0 { accel0 } else { 0.0 };
            vm[n + 1] = c * (drive - bm * vm[n] - gm * e[n] - cm * sn[n] - spring);
            vl[n + 1] = c * link;
            qm[n + 1] = c * vm[n];
            ql[n + 1] = c * vl[n];
            n += 1;
            if n >= MIN_ORDER
                && converged(h, n, tol, vl)
                && converged(h, n, tol, vm)
                && (!stribeck || stribeck_resolved(ft, vm, n))
            {
                break;
            }
            if n == MAX_ORDER {
                let cap = if stribeck {
                    stribeck_sigma(ft, vm)
                } else {
                    f64::INFINITY
                };
                x.shorten_capped(tol, cap);
                break;
            }
        }
        finish(&mut x, n);
        x
    }

    /// The expansion of the link with the motor stuck at `qm` (`vm = 0`).
    fn expand_flex_stuck(&self, qm: f64, ql0: f64, vl0: f64, h: f64, tol: f64) -> FlexExpansion {
        let (kl, dl) = (self.stiffness * self.inv_link, self.damping * self.inv_link);
        let mut x = FlexExpansion {
            y: [[0.0; FULL]; 4],
            h,
        };
        x.y[0][0] = qm;
        let [_, _, ql, vl] = &mut x.y;
        (ql[0], vl[0]) = (ql0, vl0);
        let mut n = 0;
        loop {
            let c = h * INV[n + 1];
            let rel = if n == 0 { qm - ql[0] } else { -ql[n] };
            vl[n + 1] = c * (kl * rel - dl * vl[n]);
            ql[n + 1] = c * vl[n];
            n += 1;
            if n >= MIN_ORDER && converged(h, n, tol, vl) {
                break;
            }
            if n == MAX_ORDER {
                x.shorten(tol);
                break;
            }
        }
        finish(&mut x, n);
        x
    }
}

/// Whether the last two terms of a velocity move the position by at most
/// `tol`: `h (|V_{n-1}| + |V_n|) <= tol`.
fn converged(h: f64, n: usize, tol: f64, v: &[f64; FULL]) -> bool {
    h * (v[n - 1].abs() + v[n].abs()) <= tol
}

/// The last position terms `h V_n / (n + 1)`.
fn finish(x: &mut FlexExpansion, n: usize) {
    let c = x.h * INV[n + 1];
    x.y[0][n + 1] = c * x.y[1][n];
    x.y[2][n + 1] = c * x.y[3][n];
}

impl Plant {
    /// One period of the two-mass joint by the Taylor integrator, with the
    /// stick/slip rules of `advance_flex`.
    pub(super) fn advance_flex_taylor(&self, tau: f64, dt: f64) -> CoreResult<State> {
        let m = &self.model;
        let tol = self.tolerance;
        let mut y = self.state.y;
        let mut left = dt;
        let mut pieces = 0u32;
        while left > 0.0 {
            pieces += 1;
            if pieces > MAX_PIECES_PER_PERIOD {
                return Err(too_many_pieces());
            }
            let s = if y[1] == 0.0 {
                let qm = y[0];
                let rest = m.rest(qm);
                let net = m.stuck_net(qm, y[2], y[3], tau);
                if net.abs() <= rest {
                    // Motor stuck: the link moves alone until a breakaway.
                    let x = m.expand_flex_stuck(qm, y[2], y[3], left, tol);
                    let y1 = x.end();
                    let margin = |z: &[f64; 4]| rest - m.stuck_net(qm, z[2], z[3], tau).abs();
                    // |net(theta)| <= |net(0)| + sum_{n >= 1} |net_n|.
                    let swing: f64 = (1..FULL)
                        .map(|i| (m.stiffness * x.y[2][i] + m.damping * x.y[3][i]).abs())
                        .sum();
                    let event = if net.abs() + swing > rest {
                        let eval = |theta: f64| {
                            let z = x.at(theta);
                            (margin(&z), z)
                        };
                        first_event(eval, true, rest - net.abs(), margin(&y1), y1)
                    } else {
                        None
                    };
                    match event {
                        None => {
                            (y[2], y[3]) = (y1[2], y1[3]);
                            left = if x.h == left { 0.0 } else { left - x.h };
                        }
                        Some((theta, z)) => {
                            (y[2], y[3]) = (z[2], z[3]);
                            left -= theta * x.h;
                        }
                    }
                    continue;
                }
                sgn(net)
            } else {
                sgn(y[1])
            };
            let a0 = m.anchor(y[0], y[1]);
            let x = m.expand_flex_sliding(&y, &a0, s, tau, left, tol);
            let y1 = x.end();
            let low = (s * y[1]).min(s * y1[1]);
            let event = if low <= 2.0 * x.curvature(1) {
                let eval = |theta: f64| {
                    let z = x.at(theta);
                    (s * z[1], z)
                };
                first_event(eval, false, s * y[1], s * y1[1], y1)
            } else {
                None
            };
            match event {
                None => {
                    y = y1;
                    left = if x.h == left { 0.0 } else { left - x.h };
                }
                Some((theta, z)) => {
                    y = z;
                    y[1] = 0.0;
                    left -= theta * x.h;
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
#[path = "taylor_flexible_tests.rs"]
mod tests;

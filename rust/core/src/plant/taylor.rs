//! The error-controlled Taylor-series integrator (see the `plant` module
//! docs, "Integration"): the expansion of the rigid joint's motion in time,
//! its error control, and the step of a rigid joint with it.
//!
//! While the joint slides with sign `s` (frozen) under the held torque,
//! eq. 13 is the analytic system
//!
//! ```text
//! q' = v,   v' = a - b v - g E - c S,   E = exp(-Ft v^2),   S = sin(k q + phi)
//! ```
//!
//! with `a = (tau - s Fc)/M`, `b = B/M`, `g = s Fs/M`, `c = s w/M`,
//! `k = 2 pi/L`. Its Taylor coefficients at the start of a step follow from
//! the classical recurrences of automatic differentiation: with scaled
//! coefficients `X_n = x^(n)(0) h^n / n!` (so `x(theta h) = sum X_n theta^n`),
//!
//! ```text
//! Q_{n+1} = h V_n / (n+1)
//! V_{n+1} = h (a [n = 0] - b V_n - g E_n - c S_n) / (n+1)
//! U_n     = -Ft sum_{j=0..n} V_j V_{n-j}                 (U = -Ft v^2)
//! n E_n   = sum_{j=1..n} j U_j E_{n-j}                    (E' = U' E)
//! n S_n   = k h sum_{j=1..n} V_{j-1} C_{n-j}              (S' = k v C)
//! n C_n   = -k h sum_{j=1..n} V_{j-1} S_{n-j}             (C' = -k v S)
//! ```
//!
//! so a step costs a few multiply-adds per term and no transcendental
//! beyond `E_0, S_0, C_0`, which the previous step leaves behind.
//!
//! **Error control.** The expansion is accepted when its last two velocity
//! terms are small, `h (|V_{n-1}| + |V_n|) <= tolerance`: a bound on the
//! position the next terms could still move in the step (position terms
//! are `h V_n / (n+1)`, smaller still). First [`FAST_ORDER`] terms are
//! computed with every index known at compile time (straight-line code,
//! no arrays in memory); if they do not meet the tolerance the expansion is
//! recomputed term by term up to [`MAX_ORDER`], and if even that does not,
//! the step is shortened by the factor `sigma` that brings the last two
//! terms under the tolerance, which costs no new evaluation: term `n` of the
//! shorter step is `sigma^n` times term `n` of the longer one. A smooth
//! period is thus one step, whatever its length.
//!
//! The velocity terms alone do not see the Stribeck factor when it starts
//! negligible and rises within the step: the terms of `E = E_0 exp(U - U_0)`
//! grow like those of `exp(x)`, `x^n / n!`, up to order `|x|`, so from
//! `E_0` tiny (or underflowed to 0, above 4.3 rad/s with the paper's
//! `Ft = 40`) they stay tiny up to order 20 even where `E` rises to 1 in the
//! step (a slowdown of more than some 1000 rad/s^2 to near rest). So, with
//! the Stribeck term on, an expansion of order `n` is accepted only if the
//! exponent's change over the step, bounded by `D = Ft S (2 |V_0| + S)`
//! with `S = sum_{i=1..=n} |V_i|` (as `|v - v0| <= S` and
//! `|v + v0| <= 2 |v0| + S`), is at most `n / 4`
//! ([`STRIBECK_SWING_PER_ORDER`]): past order `4 |x|` the terms of `exp(x)`
//! fall by a factor 4 or more per order, so the last ones bound the rest,
//! as the velocity test assumes. Or if `E` stays below
//! `e^-40` over the step, `Ft V_0^2 - D >= 40` ([`STRIBECK_NEGLIGIBLE`]),
//! whatever its series. Else the expansion goes on to [`MAX_ORDER`] and the
//! step is shortened as above, by the smaller of the velocity's `sigma` and
//! the largest that brings `D` of the shorter step (its `S` is `sum |V_i|
//! sigma^i`) within 0.8 of the larger of those two limits, found by
//! bisection. Where the rule holds, as in slow motion (`D` some 1e-7 at
//! 1e-3 rad/s), it costs a sum of `n` magnitudes and a few multiplies at
//! acceptance.
//!
//! **Events.** The expansion is its own dense output, as accurate inside the
//! step as at its end: a stop (velocity sign change) is located on the
//! velocity polynomial by the same Illinois iteration as under RK4, and the
//! position there is the position polynomial's value.
//!
//! The expansion and its error control are in `taylor_series.rs`; here are
//! the rules they follow, the transcendentals at the start of a step, and
//! the period of the rigid joint made of pieces.

pub(super) use super::events::first_event;
use super::model::Model;
use super::{Anchor, Plant, State};
use crate::config::{AnyFriction, AnyIntegrator};
use crate::error::{CoreError, CoreResult};
use crate::friction::sgn;
use crate::series::{
    exp_wide, exp_wide_lanes, sin_cos_wide, sin_cos_wide_lanes, EXP_WIDE_MAX, ROTATION_WIDE_MAX,
};

#[path = "taylor_series.rs"]
mod series;
use series::{expand_fast_lanes, Expansion, LaneEnds, LaneStarts};

/// Most velocity terms of the fast expansion (degree 8 in time, position 9).
pub(super) const FAST_ORDER: usize = 8;
/// Fewest velocity terms of the fast expansion.
const FAST_MIN_ORDER: usize = 6;
/// Fewest velocity terms of the term-by-term expansion.
pub(super) const MIN_ORDER: usize = 3;
/// Most velocity terms of an expansion; beyond that the step is shortened.
pub(super) const MAX_ORDER: usize = 20;
/// Largest change of the Stribeck exponent `-Ft v^2` over a step, per
/// velocity term of the expansion (module docs, "Error control"): past
/// order `4 |x|` the terms of `exp(x)` fall by a factor 4 or more per
/// order, so the last two bound the rest.
pub(super) const STRIBECK_SWING_PER_ORDER: f64 = 0.25;
/// A Stribeck exponent below `-40` all over the step leaves the Stribeck
/// torque under `e^-40 Fs = 4e-18 Fs`, a 50th of an ulp of the friction at
/// rest: its series may then be as truncated as it likes.
pub(super) const STRIBECK_NEGLIGIBLE: f64 = 40.0;
/// Array lengths: position terms `0..=order + 1`.
const FAST: usize = FAST_ORDER + 2;
pub(super) const FULL: usize = MAX_ORDER + 2;

/// Steps and stick/slip events allowed inside one period before the step is
/// refused. A smooth period is one step and each event is followed by a
/// stick or by a slip that lasts; what takes many steps is a fast crossing
/// of the ripple, a few radians of ripple phase per step: 10^5 steps cover
/// `2 pi v T / L` up to about 3e5 (80 rad/s with the paper's ripple).
pub(super) const MAX_PIECES_PER_PERIOD: u32 = 100_000;

/// `1/n` for `n < FULL + 1`.
pub(super) const INV: [f64; FULL + 1] = {
    let mut t = [0.0; FULL + 1];
    let mut n = 1;
    while n < FULL + 1 {
        t[n] = 1.0 / n as f64;
        n += 1;
    }
    t
};

/// The bound `D = Ft S (2 |V_0| + S)`, `S = sum_{i=1..=n} |V_i|`, on the
/// change of the Stribeck exponent `-Ft v^2` over a step of velocity terms
/// `v` (module docs, "Error control").
#[inline(always)]
pub(super) fn stribeck_swing(ft: f64, v: &[f64], n: usize) -> f64 {
    let mut s = 0.0;
    for t in &v[1..=n] {
        s += t.abs();
    }
    ft * s * (2.0 * v[0].abs() + s)
}

/// The largest swing `D` an expansion of order `n` from `v0` accepts:
/// `n / 4`, or up to where `E` stays below `e^-40`.
#[inline(always)]
pub(super) fn stribeck_room(ft: f64, v0: f64, n: usize) -> f64 {
    (STRIBECK_SWING_PER_ORDER * n as f64).max(ft * v0 * v0 - STRIBECK_NEGLIGIBLE)
}

/// Whether the series of `E` is resolved by an expansion of order `n` with
/// velocity terms `v`: the swing within [`stribeck_room`].
#[inline(always)]
pub(super) fn stribeck_resolved(ft: f64, v: &[f64], n: usize) -> bool {
    let swing = stribeck_swing(ft, v, n);
    swing <= stribeck_room(ft, v[0], n)
}

/// The factor `sigma < 1` by which a step of [`MAX_ORDER`] velocity terms
/// `v` is to be shortened for the series of `E` to be resolved, or infinity
/// if it is. The shorter step's `S(sigma) = sum |V_i| sigma^i` is to meet
/// `Ft S (2 |V_0| + S) <= 0.8 room`; as `S(sigma) <= sigma S`, `sigma =
/// target / S` does, and bisection (on `log sigma`, 24 halvings) from
/// there finds the largest that does to 1e-4 or better: a step whose high
/// terms dominate `S` (the series far from converged) need not be
/// shortened in proportion.
#[inline(never)]
pub(super) fn stribeck_sigma(ft: f64, v: &[f64]) -> f64 {
    let n = MAX_ORDER;
    let d = stribeck_swing(ft, v, n);
    let v0 = v[0].abs();
    let room = stribeck_room(ft, v0, n);
    if d <= room {
        return f64::INFINITY;
    }
    // The root of S^2 + 2 v0 S = r, without cancellation.
    let r = 0.8 * room / ft;
    let target = r / (v0 + (v0 * v0 + r).sqrt());
    let swing = |sigma: f64| {
        let mut p = 0.0;
        for i in (1..=n).rev() {
            p = (p + v[i].abs()) * sigma;
        }
        p
    };
    let (mut lo, mut hi) = ((target / swing(1.0)).min(1.0), 1.0f64);
    for _ in 0..24 {
        let mid = (lo * hi).sqrt();
        if swing(mid) <= target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

impl Model {
    /// `(sin, cos)(2 pi q/L + phi)` and `exp(-Ft v^2)` at `(q, v)` by libm.
    #[inline(always)]
    pub(super) fn anchor(&self, q: f64, v: f64) -> Anchor {
        let (sin, cos) = if self.ripple_amplitude == 0.0 {
            (0.0, 1.0)
        } else {
            (self.wavenumber * q + self.ripple_phase).sin_cos()
        };
        let stribeck_exp = if self.static_friction == 0.0 {
            0.0
        } else {
            (-self.stribeck * v * v).exp()
        };
        Anchor {
            sin,
            cos,
            stribeck_exp,
        }
    }

    /// The anchor at `(q, v)` from the libm values at the origin
    /// `(q0, v0)`: the ripple angle rotated by `e = k (q - q0)` and the
    /// Stribeck factor times `exp(-Ft (v - v0)(v + v0))`, each by a short
    /// series exact to rounding for `|e| <= 1/2` and an exponent `<= 1/16`
    /// (a few ulps in all, and never compounded: always one series away
    /// from libm). `None` outside those ranges.
    #[inline(always)]
    pub(super) fn anchor_from(
        &self,
        origin: &(f64, f64, Anchor),
        q: f64,
        v: f64,
    ) -> Option<Anchor> {
        let (q0, v0, a0) = origin;
        let e = self.wavenumber * (q - q0);
        let dx = -self.stribeck * (v - v0) * (v + v0);
        if !(e.abs() <= ROTATION_WIDE_MAX && dx.abs() <= EXP_WIDE_MAX) {
            return None;
        }
        let (sin, cos) = if self.ripple_amplitude == 0.0 {
            (0.0, 1.0)
        } else {
            let (se, ce) = sin_cos_wide(e);
            (a0.sin * ce + a0.cos * se, a0.cos * ce - a0.sin * se)
        };
        let stribeck_exp = if self.static_friction == 0.0 {
            0.0
        } else {
            a0.stribeck_exp * exp_wide(dx)
        };
        Some(Anchor {
            sin,
            cos,
            stribeck_exp,
        })
    }

    /// Sliding friction at `v != 0` from the anchor at `(q, v)`.
    #[inline(always)]
    pub(super) fn friction_at(&self, v: f64, a: &Anchor) -> f64 {
        self.viscous * v
            + sgn(v)
                * (self.coulomb
                    + self.static_friction * a.stribeck_exp
                    + self.ripple_amplitude * a.sin)
    }
}

/// What one piece of a period did.
struct Piece {
    q: f64,
    /// The velocity at the end; 0 at a located stop.
    v: f64,
    /// Its length [s].
    length: f64,
    stopped: bool,
}

/// End the piece of expansion `x` (from velocity `v0`, sliding with sign
/// `s`): the full step, or the located stop inside it.
#[inline(always)]
fn piece<const N: usize>(x: &Expansion<N>, s: f64, v0: f64) -> Piece {
    let (q1, v1) = x.end();
    if x.may_stop(s, v1) {
        let eval = |theta: f64| (s * x.velocity(theta), x.position(theta));
        if let Some((theta, q)) = first_event(eval, false, s * v0, s * v1, q1) {
            return Piece {
                q,
                v: 0.0,
                length: theta * x.h,
                stopped: true,
            };
        }
    }
    Piece {
        q: q1,
        v: v1,
        length: x.h,
        stopped: false,
    }
}

impl Plant {
    /// One period of the rigid joint by the Taylor integrator.
    #[inline]
    pub(super) fn advance_rigid_taylor(&self, tau: f64, dt: f64) -> CoreResult<State> {
        self.advance_rigid_taylor_with(tau, dt, None)
    }

    /// [`Plant::advance_rigid_taylor`], its first piece given as `first`
    /// when it is known already (from the lanes: the piece its first
    /// expansion gives, from a state not held stuck).
    #[inline(always)]
    fn advance_rigid_taylor_with(
        &self,
        tau: f64,
        dt: f64,
        mut first: Option<Piece>,
    ) -> CoreResult<State> {
        let m = &self.model;
        let tol = self.tolerance;
        let [mut q, mut v, _, _] = self.state.y;
        let mut rest = self.state.rest;
        if v == 0.0 && tau.abs() <= rest {
            // Stuck and held for the whole period (see advance_rigid).
            return Ok(State {
                y: [q, v, q, v],
                stuck: true,
                friction: tau,
                rest,
                anchor: None,
                origin: self.state.origin,
                z: 0.0,
                h: 0.0,
            });
        }
        let mut anchor = self.state.anchor;
        let mut left = dt;
        let mut pieces = 0u32;
        while left > 0.0 {
            let s = if v == 0.0 {
                if tau.abs() <= rest {
                    break;
                }
                sgn(tau)
            } else {
                sgn(v)
            };
            let p = match first.take() {
                Some(p) => p,
                None => {
                    let a0 = match anchor {
                        Some(a) => a,
                        None => m.anchor(q, v),
                    };
                    match m.expand_fast(q, v, &a0, s, tau, left, tol) {
                        Some(x) => piece(&x, s, v),
                        None => piece(&m.expand_full(q, v, &a0, s, tau, left, tol), s, v),
                    }
                }
            };
            (q, v) = (p.q, p.v);
            anchor = None;
            if p.stopped {
                rest = m.rest(q);
                left -= p.length;
            } else {
                left = if p.length == left {
                    0.0
                } else {
                    left - p.length
                };
            }
            pieces += 1;
            if pieces >= MAX_PIECES_PER_PERIOD {
                return Err(too_many_pieces());
            }
        }
        if v == 0.0 {
            let (stuck, friction) = if tau.abs() <= rest {
                (true, tau)
            } else {
                (false, sgn(tau) * rest)
            };
            return Ok(State {
                y: [q, v, q, v],
                stuck,
                friction,
                rest,
                anchor: None,
                origin: self.state.origin,
                z: 0.0,
                h: 0.0,
            });
        }
        Ok(self.sliding_end(q, v))
    }

    /// The state of the rigid joint sliding at `(q, v)` at the end of a
    /// period. The transcendentals there give the friction reported now and
    /// start the next step's expansion.
    #[inline(always)]
    fn sliding_end(&self, q: f64, v: f64) -> State {
        let m = &self.model;
        let near = self
            .state
            .origin
            .and_then(|o| Some((m.anchor_from(&o, q, v)?, o)));
        self.sliding_state(q, v, near)
    }

    /// [`Plant::sliding_end`] with the anchor at `(q, v)` from the origin
    /// (`near`), if it is near enough; else the anchor by libm, a new
    /// origin.
    #[inline(always)]
    fn sliding_state(&self, q: f64, v: f64, near: Option<(Anchor, (f64, f64, Anchor))>) -> State {
        let m = &self.model;
        let (a, origin) = near.unwrap_or_else(|| {
            let a = m.anchor(q, v);
            (a, (q, v, a))
        });
        State {
            y: [q, v, q, v],
            stuck: false,
            friction: m.friction_at(v, &a),
            rest: f64::NAN,
            anchor: Some(a),
            origin: Some(origin),
            z: 0.0,
            h: 0.0,
        }
    }

    /// Whether [`step_lanes`] takes this plant's steps side by side with
    /// others': a rigid joint under the static map, by the Taylor
    /// integrator, behind an ideal torque loop.
    pub(super) fn lane_ready(&self) -> bool {
        matches!(self.integrator, AnyIntegrator::Taylor(_))
            && self.flex.is_none()
            && self.torque_loop.is_none()
            && matches!(self.friction_model, AnyFriction::Static(_))
    }
}

/// One step of each plant of `lanes` (`Some((plant, torque, dt))`), bit for
/// bit as [`Plant::step`] steps it, the lanes that slide side by side:
/// their Taylor expansions (`expand_fast_lanes`) and the transcendentals
/// at their ends (the series of `Model::anchor_from`) go term by term
/// together. One step's expansion is a chain of dependent multiply-adds,
/// and several independent chains run in about the time of one. A lane
/// whose plant is not a rigid joint under the static map by the Taylor
/// integrator behind an ideal torque loop, or whose period's first
/// expansion the fast path does not accept, is stepped alone from where it
/// was; a lane whose expansion may stop inside the period goes on alone
/// from its first piece (the stop located, or its end). `None` lanes are
/// left out. A lane whose step is refused (`torque` not finite, `dt` out of
/// range) or fails gets its error in `errors`, its plant as it was; the
/// others' entries are left as they are.
pub fn step_lanes<const K: usize>(
    mut lanes: [Option<(&mut Plant, f64, f64)>; K],
    errors: &mut [Option<CoreError>; K],
) {
    const CTX: &str = "Plant.step";
    for (lane, error) in lanes.iter_mut().zip(errors.iter_mut()) {
        if let Some((plant, tau, dt)) = lane {
            let checked = plant
                .check_dt(CTX, *dt)
                .and_then(|()| crate::error::require_finite(CTX, "torque", *tau));
            if let Err(e) = checked {
                *error = Some(e);
                *lane = None;
            }
        }
    }
    let scratch = &mut LaneScratch::new();
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { step_lanes_avx(lanes, errors, scratch) };
    }
    step_lanes_in_loop(lanes, errors, scratch)
}

/// Where the lanes' expansions are kept from one step to the next (every
/// step writes every term of it, so nothing is cleared or copied a step).
pub(crate) struct LaneScratch<const K: usize>(LaneEnds<K>);

impl<const K: usize> LaneScratch<K> {
    pub(crate) fn new() -> Self {
        LaneScratch(LaneEnds::new())
    }
}

// How many lane steps took each way through `step_lanes_in_loop` on this
// thread: the fast path, the continuation from the first piece, and alone
// (tests only: a lane sent the slow way gives the same bits, so only this
// shows that the fast way is the one taken).
#[cfg(test)]
thread_local! {
    pub(super) static LANE_PATHS: std::cell::Cell<[u64; 3]> = const { std::cell::Cell::new([0; 3]) };
}

#[cfg(test)]
fn count_path(path: usize) {
    LANE_PATHS.with(|c| {
        let mut n = c.get();
        n[path] += 1;
        c.set(n);
    });
}

/// [`step_lanes`] compiled for AVX2: each lane operation on four lanes is
/// one instruction instead of two. The same IEEE operations (no fused
/// multiply-add), so the same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn step_lanes_avx<const K: usize>(
    lanes: [Option<(&mut Plant, f64, f64)>; K],
    errors: &mut [Option<CoreError>; K],
    scratch: &mut LaneScratch<K>,
) {
    step_lanes_in_loop(lanes, errors, scratch)
}

/// [`step_lanes`] for the closed loop, whose torques are finite and whose
/// period was checked once ([`Plant::check_period`]), as
/// [`Plant::step_in_loop`] assumes. Inlined where it is called, it is
/// compiled as its caller is (the batch's pack: AVX2 where the CPU has it).
#[inline(always)]
pub(crate) fn step_lanes_in_loop<const K: usize>(
    mut lanes: [Option<(&mut Plant, f64, f64)>; K],
    errors: &mut [Option<CoreError>; K],
    scratch: &mut LaneScratch<K>,
) {
    // A lane stepped alone, its error (if any) kept.
    let alone = |plant: &mut Plant, tau: f64, dt: f64, error: &mut Option<CoreError>| {
        if let Err(e) = plant.step_in_loop(tau, dt) {
            *error = Some(e);
        }
    };
    let mut sliding = [false; K];
    let mut st = LaneStarts::<K>::default();
    for (l, lane) in lanes.iter_mut().enumerate() {
        let Some((plant, tau, dt)) = lane else {
            continue;
        };
        let [q, v, _, _] = plant.state.y;
        if !plant.lane_ready() {
            alone(plant, *tau, *dt, &mut errors[l]);
            continue;
        }
        if v == 0.0 && tau.abs() <= plant.state.rest {
            // Held stuck for the whole period: the state
            // `advance_rigid_taylor` gives (finite, as the torque is).
            plant.state = State {
                y: [q, v, q, v],
                stuck: true,
                friction: *tau,
                rest: plant.state.rest,
                anchor: None,
                origin: plant.state.origin,
                z: 0.0,
                h: 0.0,
            };
            plant.applied = *tau;
            continue;
        }
        // Where `advance_rigid_taylor` starts its first expansion.
        let m = &plant.model;
        let a = match plant.state.anchor {
            Some(a) => a,
            None => m.anchor(q, v),
        };
        sliding[l] = true;
        st.q0[l] = q;
        st.v0[l] = v;
        st.sin[l] = a.sin;
        st.cos[l] = a.cos;
        st.stribeck_exp[l] = a.stribeck_exp;
        st.s[l] = if v == 0.0 { sgn(*tau) } else { sgn(v) };
        st.tau[l] = *tau;
        st.h[l] = *dt;
        st.tol[l] = plant.tolerance;
        st.inv_motor[l] = m.inv_motor;
        st.coulomb[l] = m.coulomb;
        st.viscous[l] = m.viscous;
        st.static_friction[l] = m.static_friction;
        st.ripple_amplitude[l] = m.ripple_amplitude;
        st.stribeck[l] = m.stribeck;
        st.wavenumber[l] = m.wavenumber;
    }
    if !sliding.contains(&true) {
        return;
    }
    let ends = &mut scratch.0;
    expand_fast_lanes(&st, ends);
    // Lanes whose period is that one expansion, ending sliding; the others
    // go alone. Then `sliding_end`'s transcendentals, from each plant's
    // origin, by the series in every lane.
    let mut origin_q = [0.0; K];
    let mut origin_v = [0.0; K];
    let mut e = [0.0; K];
    let mut dx = [0.0; K];
    for l in 0..K {
        if !sliding[l] {
            continue;
        }
        let Some((plant, tau, dt)) = &mut lanes[l] else {
            continue;
        };
        if ends.order[l] == 0 {
            sliding[l] = false;
            #[cfg(test)]
            count_path(2);
            alone(plant, *tau, *dt, &mut errors[l]);
            continue;
        }
        if ends.may_stop[l] || ends.v[l] == 0.0 {
            // The first piece as `advance_rigid_taylor` ends it (a stop
            // located inside the expansion, or its end), and the rest of
            // the period alone from it, kept as `Plant::hold` keeps it.
            sliding[l] = false;
            #[cfg(test)]
            count_path(1);
            let p = piece(&ends.expansion(l, st.h[l]), st.s[l], st.v0[l]);
            let next = plant.advance_rigid_taylor_with(*tau, *dt, Some(p));
            plant.applied = *tau;
            if let Err(e) = plant.commit("Plant.step", *tau, *dt, next) {
                errors[l] = Some(e);
            }
            continue;
        }
        if let Some((q0, v0, _)) = plant.state.origin {
            (origin_q[l], origin_v[l]) = (q0, v0);
            let m = &plant.model;
            let (q, v) = (ends.q[l], ends.v[l]);
            e[l] = m.wavenumber * (q - q0);
            dx[l] = -m.stribeck * (v - v0) * (v + v0);
        }
    }
    let (sin_e, cos_e) = sin_cos_wide_lanes(e);
    let exp_dx = exp_wide_lanes(dx);
    for l in 0..K {
        if !sliding[l] {
            continue;
        }
        let Some((plant, tau, dt)) = &mut lanes[l] else {
            continue;
        };
        let (q, v) = (ends.q[l], ends.v[l]);
        let m = &plant.model;
        // `Model::anchor_from` with the series' values of this lane.
        let near = plant.state.origin.and_then(|o| {
            let (_, _, a0) = o;
            if !(e[l].abs() <= ROTATION_WIDE_MAX && dx[l].abs() <= EXP_WIDE_MAX) {
                return None;
            }
            debug_assert!(o.0 == origin_q[l] && o.1 == origin_v[l]);
            let (sin, cos) = if m.ripple_amplitude == 0.0 {
                (0.0, 1.0)
            } else {
                let (se, ce) = (sin_e[l], cos_e[l]);
                (a0.sin * ce + a0.cos * se, a0.cos * ce - a0.sin * se)
            };
            let stribeck_exp = if m.static_friction == 0.0 {
                0.0
            } else {
                a0.stribeck_exp * exp_dx[l]
            };
            Some((
                Anchor {
                    sin,
                    cos,
                    stribeck_exp,
                },
                o,
            ))
        });
        let next = plant.sliding_state(q, v, near);
        #[cfg(test)]
        count_path(0);
        plant.applied = *tau;
        if let Err(e) = plant.commit("Plant.step", *tau, *dt, Ok(next)) {
            errors[l] = Some(e);
        }
    }
}

pub(super) fn too_many_pieces() -> CoreError {
    CoreError::Numerical {
        context: "Plant.step",
        message: format!(
            "more than {MAX_PIECES_PER_PERIOD} steps and stick/slip events in one period \
             (Zeno-like motion, or a tolerance too tight for the motion)"
        ),
    }
}

#[cfg(test)]
#[path = "taylor_tests.rs"]
mod tests;

#[cfg(test)]
#[path = "taylor_lanes_tests.rs"]
mod lanes_tests;

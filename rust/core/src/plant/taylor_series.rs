//! The Taylor expansion of the rigid joint's motion over one step (see the
//! `taylor` module docs): the recurrences of its coefficients, straight-line
//! up to [`FAST_ORDER`] and term by term up to [`MAX_ORDER`], the error
//! control that accepts or shortens it, and its evaluation as the step's
//! dense output.

use super::{
    stribeck_resolved, stribeck_room, stribeck_sigma, Anchor, Model, FAST, FAST_MIN_ORDER,
    FAST_ORDER, FULL, INV, MAX_ORDER, MIN_ORDER,
};
use crate::lanes::{add, mul, neg, sub};

/// The motion over one step as polynomials in `theta = t / h`, `theta` in
/// `[0, 1]`: position terms `q[0..N]`, velocity terms `v[0..N-1]`; terms
/// beyond the expansion's order are zero (and add nothing).
#[derive(Debug, Clone, Copy)]
pub(super) struct Expansion<const N: usize> {
    q: [f64; N],
    v: [f64; N],
    /// Step length [s].
    pub(super) h: f64,
    /// The terms past velocity term `top` and position term `top + 1` are
    /// +0 (`N - 1`: none known to be).
    top: usize,
}

impl<const N: usize> Expansion<N> {
    /// Position at `theta` (Horner).
    #[inline(always)]
    pub(super) fn position(&self, theta: f64) -> f64 {
        let mut p = self.q[N - 1];
        for i in (0..N - 1).rev() {
            p = p * theta + self.q[i];
        }
        p
    }

    /// Velocity at `theta` (Horner).
    #[inline(always)]
    pub(super) fn velocity(&self, theta: f64) -> f64 {
        let mut p = self.v[N - 2];
        for i in (0..N - 2).rev() {
            p = p * theta + self.v[i];
        }
        p
    }

    /// Position and velocity at the end of the step (`theta = 1`): the
    /// sums of the terms, smallest first. The +0 terms past the order add
    /// +0 to the sums' +0 start, so the sums start at the last term that
    /// can be nonzero (the same bits, and up to three additions fewer on the
    /// loop's chain of dependent operations).
    #[inline(always)]
    pub(super) fn end(&self) -> (f64, f64) {
        const _: () = assert!(FAST_MIN_ORDER == 6 && FAST_ORDER == 8);
        match (N, self.top) {
            (FAST, 6) => self.sums(7, 6),
            (FAST, 7) => self.sums(8, 7),
            _ => self.sums(N - 1, N - 1),
        }
    }

    /// `q[0] + (0 + q[top_q] + ... + q[1])` and
    /// `v[0] + (0 + v[top_v] + ... + v[1])`.
    #[inline(always)]
    fn sums(&self, top_q: usize, top_v: usize) -> (f64, f64) {
        let mut q = 0.0;
        for i in (1..=top_q).rev() {
            q += self.q[i];
        }
        let mut v = 0.0;
        for i in (1..=top_v).rev() {
            v += self.v[i];
        }
        (self.q[0] + q, self.v[0] + v)
    }

    /// Whether the velocity may reach zero inside the step. Not when both
    /// ends are on the side `s` by more than twice `r = sum_{n >= 2} |V_n|`:
    /// the velocity stays within `r` of the line `V_0 + V_1 theta`, so then
    /// `s v(theta) >= min(s v(0), s v(1)) - 2 r > 0` on the whole step.
    #[inline(always)]
    pub(super) fn may_stop(&self, s: f64, v1: f64) -> bool {
        let mut r = 0.0;
        for i in 2..N {
            r += self.v[i].abs();
        }
        let low = (s * self.v[0]).min(s * v1);
        low <= 2.0 * r
    }
}

impl Model {
    /// The expansion of [`FAST_ORDER`] terms of the rigid joint sliding
    /// with sign `s` under `tau` from `(q0, v0)` with transcendentals `a`,
    /// over `h`; `None` if it does not meet `tol`. Straight-line code: the
    /// recurrences of [`Recurrence::term`] with every index a constant.
    #[inline(always)]
    #[allow(clippy::too_many_arguments, unused_assignments)]
    pub(super) fn expand_fast(
        &self,
        q0: f64,
        v0: f64,
        a: &Anchor,
        s: f64,
        tau: f64,
        h: f64,
        tol: f64,
    ) -> Option<Expansion<FAST>> {
        let inv = self.inv_motor;
        let accel0 = (tau - s * self.coulomb) * inv;
        let bm = self.viscous * inv;
        let gm = s * self.static_friction * inv;
        let cm = s * self.ripple_amplitude * inv;
        let ft = self.stribeck;
        let kh = self.wavenumber * h;
        let mut v = [0.0; FAST];
        let mut q = [0.0; FAST];
        let mut w = [0.0; FAST];
        let mut e = [0.0; FAST];
        let mut sn = [0.0; FAST];
        let mut cn = [0.0; FAST];
        v[0] = v0;
        q[0] = q0;
        e[0] = a.stribeck_exp;
        sn[0] = a.sin;
        cn[0] = a.cos;
        v[1] = h * (accel0 - bm * v0 - gm * e[0] - cm * sn[0]);
        q[1] = h * v0;
        macro_rules! term {
            ($n:expr) => {{
                let n: usize = $n;
                let mut p = 0.0;
                for j in 1..=(n - 1) / 2 {
                    p += v[j] * v[n - j];
                }
                p += p;
                if n % 2 == 0 {
                    p += v[n / 2] * v[n / 2];
                }
                let u = -ft * (p + 2.0 * v[0] * v[n]);
                let mut pe = 0.0;
                for j in 1..n {
                    pe += w[j] * e[n - j];
                }
                w[n] = n as f64 * u;
                e[n] = pe * INV[n] + u * e[0];
                let mut ps = 0.0;
                let mut pc = 0.0;
                for j in 1..n {
                    ps += v[j - 1] * cn[n - j];
                    pc += v[j - 1] * sn[n - j];
                }
                let r = v[n - 1];
                sn[n] = kh * (ps + r * cn[0]) * INV[n];
                cn[n] = -kh * (pc + r * sn[0]) * INV[n];
                let c = h * INV[n + 1];
                v[n + 1] = -c * (bm * v[n] + gm * e[n] + cm * sn[n]);
                q[n + 1] = c * v[n];
            }};
        }
        macro_rules! done {
            ($n:expr) => {{
                let n: usize = $n;
                if h * (v[n - 1].abs() + v[n].abs()) <= tol
                    && (gm == 0.0 || stribeck_resolved(ft, &v, n))
                {
                    q[n + 1] = h * INV[n + 1] * v[n];
                    return Some(Expansion { q, v, h, top: n });
                }
            }};
        }
        term!(1);
        term!(2);
        term!(3);
        term!(4);
        term!(5);
        const _: () = assert!(FAST_MIN_ORDER == 6 && FAST_ORDER == 8);
        done!(6);
        term!(6);
        done!(7);
        term!(7);
        done!(8);
        None
    }

    /// The expansion term by term up to [`MAX_ORDER`] (at least
    /// [`MIN_ORDER`]); over `h` if it meets `tol` by then, else over the
    /// shorter step that does.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn expand_full(
        &self,
        q0: f64,
        v0: f64,
        a: &Anchor,
        s: f64,
        tau: f64,
        h: f64,
        tol: f64,
    ) -> Expansion<FULL> {
        let mut r = Recurrence::<FULL>::new(self, q0, v0, a, s, tau, h);
        let mut n = 1;
        loop {
            r.term(n);
            n += 1;
            if n >= MIN_ORDER && r.converged(n, tol) {
                return r.finish(n);
            }
            if n == MAX_ORDER {
                r.shorten(tol);
                return r.finish(n);
            }
        }
    }
}

/// Where the steps of `K` lanes start, lane by lane: the arguments of
/// [`Model::expand_fast`] and the lanes' coefficients. A lane left at zero
/// everywhere computes zeros (its result is not used).
#[derive(Debug, Clone, Copy)]
pub(super) struct LaneStarts<const K: usize> {
    pub(super) q0: [f64; K],
    pub(super) v0: [f64; K],
    pub(super) sin: [f64; K],
    pub(super) cos: [f64; K],
    pub(super) stribeck_exp: [f64; K],
    pub(super) s: [f64; K],
    pub(super) tau: [f64; K],
    pub(super) h: [f64; K],
    pub(super) tol: [f64; K],
    pub(super) inv_motor: [f64; K],
    pub(super) coulomb: [f64; K],
    pub(super) viscous: [f64; K],
    pub(super) static_friction: [f64; K],
    pub(super) ripple_amplitude: [f64; K],
    pub(super) stribeck: [f64; K],
    pub(super) wavenumber: [f64; K],
}

impl<const K: usize> Default for LaneStarts<K> {
    fn default() -> Self {
        let z = [0.0; K];
        LaneStarts {
            q0: z,
            v0: z,
            sin: z,
            cos: z,
            stribeck_exp: z,
            s: z,
            tau: z,
            h: z,
            tol: z,
            inv_motor: z,
            coulomb: z,
            viscous: z,
            static_friction: z,
            ripple_amplitude: z,
            stribeck: z,
            wavenumber: z,
        }
    }
}

/// How the lanes' fast expansions end: each lane's accepted order (0: not
/// accepted within [`FAST_ORDER`]), and the [`Expansion::end`] and
/// [`Expansion::may_stop`] of the expansion `expand_fast` gives.
#[derive(Debug, Clone, Copy)]
pub(super) struct LaneEnds<const K: usize> {
    pub(super) order: [usize; K],
    pub(super) q: [f64; K],
    pub(super) v: [f64; K],
    pub(super) may_stop: [bool; K],
    /// The expansions' terms, `[term][lane]`.
    pub(super) q_terms: [[f64; K]; FAST],
    pub(super) v_terms: [[f64; K]; FAST],
}

impl<const K: usize> LaneEnds<K> {
    /// Ends for [`expand_fast_lanes`] to fill.
    #[inline(always)]
    pub(super) fn new() -> Self {
        LaneEnds {
            order: [0; K],
            q: [0.0; K],
            v: [0.0; K],
            may_stop: [false; K],
            q_terms: [[0.0; K]; FAST],
            v_terms: [[0.0; K]; FAST],
        }
    }

    /// Lane `l`'s expansion (accepted: `order[l] > 0`) over `h`.
    #[inline(always)]
    pub(super) fn expansion(&self, l: usize, h: f64) -> Expansion<FAST> {
        Expansion {
            q: std::array::from_fn(|i| self.q_terms[i][l]),
            v: std::array::from_fn(|i| self.v_terms[i][l]),
            h,
            top: self.order[l],
        }
    }
}

/// [`Model::expand_fast`] of `K` independent steps at once and how each
/// ends: each lane's order, end and stop test are bit for bit those of the
/// expansion `expand_fast` gives for its start, as every lane does the same
/// operations in the same order (terms past a lane's order count as the
/// zeros `expand_fast` leaves there). The lanes go term by term together,
/// so the recurrences' chains of dependent multiply-adds, which one step
/// alone waits on, run side by side: the reason for computing them this
/// way. A term is computed while a lane still needs it.
#[inline(always)]
#[allow(unused_assignments)]
pub(super) fn expand_fast_lanes<const K: usize>(st: &LaneStarts<K>, ends: &mut LaneEnds<K>) {
    let z = [0.0; K];
    // The terms are computed where the ends keep them (returning them
    // would copy 2 x 10 x K values a step), over what the last call left
    // there: every term of every lane is written below (computed up to the
    // largest order any lane takes, each lane's past its own order
    // cleared), so nothing of it is read before it is written.
    let LaneEnds {
        order: order_kept,
        q: q_end,
        v: v_end,
        may_stop,
        q_terms: q,
        v_terms: v,
    } = ends;
    let mut w = [z; FAST];
    let mut e = [z; FAST];
    let mut sn = [z; FAST];
    let mut cn = [z; FAST];
    let inv = st.inv_motor;
    let s = st.s;
    let accel0 = mul(sub(st.tau, mul(s, st.coulomb)), inv);
    let bm = mul(st.viscous, inv);
    let gm = mul(mul(s, st.static_friction), inv);
    let cm = mul(mul(s, st.ripple_amplitude), inv);
    let ft = st.stribeck;
    let h = st.h;
    let kh = mul(st.wavenumber, h);
    v[0] = st.v0;
    q[0] = st.q0;
    e[0] = st.stribeck_exp;
    sn[0] = st.sin;
    cn[0] = st.cos;
    v[1] = mul(
        h,
        sub(
            sub(sub(accel0, mul(bm, v[0])), mul(gm, e[0])),
            mul(cm, sn[0]),
        ),
    );
    q[1] = mul(h, v[0]);
    // `expand_fast`'s term in every lane (the same operations in the
    // same order).
    macro_rules! term {
        ($n:expr) => {{
            let n: usize = $n;
            let mut p = z;
            for j in 1..=(n - 1) / 2 {
                p = add(p, mul(v[j], v[n - j]));
            }
            p = add(p, p);
            if n % 2 == 0 {
                p = add(p, mul(v[n / 2], v[n / 2]));
            }
            let u = mul(neg(ft), add(p, mul(mul([2.0; K], v[0]), v[n])));
            let mut pe = z;
            for j in 1..n {
                pe = add(pe, mul(w[j], e[n - j]));
            }
            w[n] = mul([n as f64; K], u);
            e[n] = add(mul(pe, [INV[n]; K]), mul(u, e[0]));
            let mut ps = z;
            let mut pc = z;
            for j in 1..n {
                ps = add(ps, mul(v[j - 1], cn[n - j]));
                pc = add(pc, mul(v[j - 1], sn[n - j]));
            }
            let r = v[n - 1];
            sn[n] = mul(mul(kh, add(ps, mul(r, cn[0]))), [INV[n]; K]);
            cn[n] = mul(mul(neg(kh), add(pc, mul(r, sn[0]))), [INV[n]; K]);
            let c = mul(h, [INV[n + 1]; K]);
            v[n + 1] = mul(
                neg(c),
                add(add(mul(bm, v[n]), mul(gm, e[n])), mul(cm, sn[n])),
            );
            q[n + 1] = mul(c, v[n]);
        }};
    }
    term!(1);
    term!(2);
    term!(3);
    term!(4);
    term!(5);
    const _: () = assert!(FAST_MIN_ORDER == 6 && FAST_ORDER == 8);
    // Each lane's order: the first its error control accepts (0: none),
    // as `expand_fast` tries 6, 7 and 8 in turn.
    let mut order = [0usize; K];
    let mut accept = |n: usize, v: &[[f64; K]; FAST]| {
        // `h (|V_{n-1}| + |V_n|) <= tol` and `stribeck_resolved`, lane by
        // lane with the same operations.
        let mut swing_sum = z;
        for t in &v[1..=n] {
            swing_sum = std::array::from_fn(|l| swing_sum[l] + t[l].abs());
        }
        for l in 0..K {
            let small = h[l] * (v[n - 1][l].abs() + v[n][l].abs()) <= st.tol[l];
            let resolved = || {
                let sum = swing_sum[l];
                let swing = ft[l] * sum * (2.0 * v[0][l].abs() + sum);
                swing <= stribeck_room(ft[l], v[0][l], n)
            };
            if order[l] == 0 && small && (gm[l] == 0.0 || resolved()) {
                order[l] = n;
            }
        }
        order.iter().all(|&o| o != 0)
    };
    // An expansion of order `n` ends with `Q_{n+1} = h V_n / (n + 1)`, the
    // value term `n` gives it (when it runs for another lane).
    let last = |v: &[f64; K], n: usize| mul(mul(h, [INV[n + 1]; K]), *v);
    if accept(6, v) {
        q[7] = last(&v[6], 6);
    } else {
        term!(6);
        if accept(7, v) {
            q[8] = last(&v[7], 7);
        } else {
            term!(7);
            q[9] = last(&v[8], 8);
            accept(8, v);
        }
    }
    // Each lane's expansion as `expand_fast` leaves it: velocity terms
    // `0..=n`, position terms `0..=n + 1`, zeros beyond (terms computed
    // for another lane cleared).
    for l in 0..K {
        let n = order[l];
        for t in v.iter_mut().skip(n + 1) {
            t[l] = 0.0;
        }
        for t in q.iter_mut().skip(n + 2) {
            t[l] = 0.0;
        }
    }
    // `Expansion::end` and `may_stop`, in every lane.
    let mut q_sum = z;
    let mut v_sum = z;
    for i in (1..FAST).rev() {
        q_sum = add(q_sum, q[i]);
        v_sum = add(v_sum, v[i]);
    }
    let q1 = add(q[0], q_sum);
    let v1 = add(v[0], v_sum);
    let mut r = z;
    for t in &v[2..] {
        r = std::array::from_fn(|l| r[l] + t[l].abs());
    }
    *order_kept = order;
    *q_end = q1;
    *v_end = v1;
    *may_stop = std::array::from_fn(|l| {
        let low = (s[l] * v[0][l]).min(s[l] * v1[l]);
        low <= 2.0 * r[l]
    });
}

/// The Taylor recurrences of the rigid joint (see the module docs), with
/// arrays of `N` terms.
struct Recurrence<const N: usize> {
    x: Expansion<N>,
    /// `W_n = n U_n`, `U = -Ft v^2`.
    w: [f64; N],
    /// `E = exp(-Ft v^2)`.
    e: [f64; N],
    /// `S, C = (sin, cos)(k q + phi)`.
    sn: [f64; N],
    cn: [f64; N],
    bm: f64,
    gm: f64,
    cm: f64,
    ft: f64,
    kh: f64,
    stribeck: bool,
    ripple: bool,
}

impl<const N: usize> Recurrence<N> {
    #[inline(always)]
    fn new(m: &Model, q0: f64, v0: f64, a: &Anchor, s: f64, tau: f64, h: f64) -> Self {
        let inv = m.inv_motor;
        let accel0 = (tau - s * m.coulomb) * inv;
        let mut r = Recurrence {
            x: Expansion {
                q: [0.0; N],
                v: [0.0; N],
                h,
                top: N - 1,
            },
            w: [0.0; N],
            e: [0.0; N],
            sn: [0.0; N],
            cn: [0.0; N],
            bm: m.viscous * inv,
            gm: s * m.static_friction * inv,
            cm: s * m.ripple_amplitude * inv,
            ft: m.stribeck,
            kh: m.wavenumber * h,
            stribeck: m.static_friction != 0.0,
            ripple: m.ripple_amplitude != 0.0,
        };
        r.x.v[0] = v0;
        r.x.q[0] = q0;
        r.e[0] = a.stribeck_exp;
        r.sn[0] = a.sin;
        r.cn[0] = a.cos;
        r.x.v[1] = h * (accel0 - r.bm * v0 - r.gm * r.e[0] - r.cm * r.sn[0]);
        r.x.q[1] = h * v0;
        r
    }

    /// With `V_0..=V_n` known: `E_n, S_n, C_n`, then `V_{n+1}, Q_{n+1}`.
    #[inline(always)]
    fn term(&mut self, n: usize) {
        let v = &mut self.x.v;
        let (e, w, sn, cn) = (&mut self.e, &mut self.w, &mut self.sn, &mut self.cn);
        if self.stribeck {
            // U_n = -Ft sum_j V_j V_{n-j}, older products first.
            let mut p = 0.0;
            for j in 1..=(n - 1) / 2 {
                p += v[j] * v[n - j];
            }
            p += p;
            if n % 2 == 0 {
                p += v[n / 2] * v[n / 2];
            }
            let u = -self.ft * (p + 2.0 * v[0] * v[n]);
            // n E_n = sum_{j=1..n} W_j E_{n-j}.
            let mut pe = 0.0;
            for j in 1..n {
                pe += w[j] * e[n - j];
            }
            w[n] = n as f64 * u;
            e[n] = pe * INV[n] + u * e[0];
        }
        if self.ripple {
            // n S_n = k h sum_{j=1..n} V_{j-1} C_{n-j}, and C likewise.
            let mut ps = 0.0;
            let mut pc = 0.0;
            for j in 1..n {
                ps += v[j - 1] * cn[n - j];
                pc += v[j - 1] * sn[n - j];
            }
            let r = v[n - 1];
            sn[n] = self.kh * (ps + r * cn[0]) * INV[n];
            cn[n] = -self.kh * (pc + r * sn[0]) * INV[n];
        }
        let c = self.x.h * INV[n + 1];
        v[n + 1] = -c * (self.bm * v[n] + self.gm * e[n] + self.cm * sn[n]);
        self.x.q[n + 1] = c * v[n];
    }

    /// The last two velocity terms move the position by at most `tol`, and
    /// the series of the Stribeck factor is resolved (module docs).
    #[inline(always)]
    fn converged(&self, n: usize, tol: f64) -> bool {
        self.x.h * (self.x.v[n - 1].abs() + self.x.v[n].abs()) <= tol
            && (!self.stribeck || stribeck_resolved(self.ft, &self.x.v, n))
    }

    /// Shorten the step so that the last two of `MAX_ORDER` terms fall below
    /// `tol` and the Stribeck factor's series is resolved: term `i` of the
    /// shorter step is `sigma^i` times term `i` here.
    fn shorten(&mut self, tol: f64) {
        let n = MAX_ORDER;
        let cap = if self.stribeck {
            stribeck_sigma(self.ft, &self.x.v)
        } else {
            f64::INFINITY
        };
        let x = &mut self.x;
        let last = x.h * (x.v[n - 1].abs() + x.v[n].abs());
        let sigma = (0.8 * (tol / last).powf(1.0 / n as f64)).min(cap);
        let mut f = 1.0;
        for i in 1..=n {
            f *= sigma;
            x.v[i] *= f;
            x.q[i] *= f;
        }
        x.h *= sigma;
    }

    /// The expansion with velocity terms `0..=n` (position `0..=n + 1`).
    #[inline(always)]
    fn finish(mut self, n: usize) -> Expansion<N> {
        self.x.q[n + 1] = self.x.h * INV[n + 1] * self.x.v[n];
        self.x
    }
}

#[cfg(test)]
#[path = "taylor_series_tests.rs"]
mod tests;

//! Element-wise arithmetic on `K` lanes (`[f64; K]`), for the code that
//! steps several runs side by side (the batch's packs): each helper is the
//! scalar operation in every lane, so a lane's result is the scalar
//! computation's to the bit. Written as plain loops over arrays, which the
//! compiler turns into SSE2 or AVX2 instructions as the target allows.

/// `a + b` in each lane.
#[inline(always)]
pub(crate) fn add<const K: usize>(a: [f64; K], b: [f64; K]) -> [f64; K] {
    std::array::from_fn(|l| a[l] + b[l])
}

/// `a - b` in each lane.
#[inline(always)]
pub(crate) fn sub<const K: usize>(a: [f64; K], b: [f64; K]) -> [f64; K] {
    std::array::from_fn(|l| a[l] - b[l])
}

/// `a * b` in each lane.
#[inline(always)]
pub(crate) fn mul<const K: usize>(a: [f64; K], b: [f64; K]) -> [f64; K] {
    std::array::from_fn(|l| a[l] * b[l])
}

/// `a / b` in each lane.
#[inline(always)]
pub(crate) fn div<const K: usize>(a: [f64; K], b: [f64; K]) -> [f64; K] {
    std::array::from_fn(|l| a[l] / b[l])
}

/// `-a` in each lane.
#[inline(always)]
pub(crate) fn neg<const K: usize>(a: [f64; K]) -> [f64; K] {
    std::array::from_fn(|l| -a[l])
}

/// `if when { yes } else { no }` in each lane.
#[inline(always)]
pub(crate) fn select<const K: usize>(when: [bool; K], yes: [f64; K], no: [f64; K]) -> [f64; K] {
    std::array::from_fn(|l| if when[l] { yes[l] } else { no[l] })
}

/// The kernel's `sgn` in each lane: 1, 0, -1 for `x > 0`, `= 0`, `< 0`
/// (and 0 for NaN).
#[inline(always)]
pub(crate) fn sgn<const K: usize>(x: [f64; K]) -> [f64; K] {
    let positive = std::array::from_fn(|l| x[l] > 0.0);
    let negative = std::array::from_fn(|l| x[l] < 0.0);
    select(negative, [-1.0; K], select(positive, [1.0; K], [0.0; K]))
}

/// The kernel's boundary-layer `saturate(f, eps)` in each lane: `sgn f` if
/// `|f| >= eps`, else `f / eps`.
#[inline(always)]
pub(crate) fn saturate<const K: usize>(f: [f64; K], eps: [f64; K]) -> [f64; K] {
    let outside = std::array::from_fn(|l| f[l].abs() >= eps[l]);
    select(outside, sgn(f), div(f, eps))
}

/// The kernel's `clamp(x, -limit, limit)` in each lane (`limit > 0`; an
/// infinite one leaves every `x` as it is, NaN included).
#[inline(always)]
pub(crate) fn clamp_symmetric<const K: usize>(x: [f64; K], limit: [f64; K]) -> [f64; K] {
    std::array::from_fn(|l| {
        let lo = -limit[l];
        let x = if x[l] < lo { lo } else { x[l] };
        if x > limit[l] {
            limit[l]
        } else {
            x
        }
    })
}

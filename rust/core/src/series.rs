//! Short Taylor series for `sin, cos` and `exp` of small arguments, exact to
//! rounding in the ranges where they are used (the first omitted term far
//! below an ulp; a couple of ulps of evaluation rounding). The plant and the
//! cosine reference use them to move from a libm value at a nearby argument
//! instead of calling libm at every step: always one series away from a libm
//! value, so the error never compounds.

/// Largest `|e|` for [`sin_cos_wide`] (1/2): the first omitted terms,
/// `e^17/17! < 2.1e-20` and `e^18/18! < 5.9e-22`, are far below an ulp.
pub const ROTATION_WIDE_MAX: f64 = 0.5;
/// Largest `|x|` for [`exp_wide`] (1/16): the first omitted term,
/// `x^10/10! < 2.6e-19`, is below a four-hundredth of an ulp of the result.
pub const EXP_WIDE_MAX: f64 = 1.0 / 16.0;

/// `(sin e, cos e)` for `|e| <= 1/2`: Taylor polynomials of degree 15 and 16.
#[inline(always)]
pub fn sin_cos_wide(e: f64) -> (f64, f64) {
    let x = e * e;
    (
        e * horner(&SIN_COEFFICIENTS, x),
        horner(&COS_COEFFICIENTS, x),
    )
}

/// [`sin_cos_wide`] of each of `K` arguments, bit for bit (the same
/// operations, lane by lane, which the compiler can run side by side).
#[inline(always)]
pub fn sin_cos_wide_lanes<const K: usize>(e: [f64; K]) -> ([f64; K], [f64; K]) {
    let x: [f64; K] = std::array::from_fn(|l| e[l] * e[l]);
    let s = horner_lanes(&SIN_COEFFICIENTS, x);
    (
        std::array::from_fn(|l| e[l] * s[l]),
        horner_lanes(&COS_COEFFICIENTS, x),
    )
}

/// [`exp_wide`] of each of `K` arguments, bit for bit.
#[inline(always)]
pub fn exp_wide_lanes<const K: usize>(x: [f64; K]) -> [f64; K] {
    horner_lanes(&EXP_COEFFICIENTS, x)
}

/// [`horner`] in each lane.
#[inline(always)]
fn horner_lanes<const K: usize>(c: &[f64], x: [f64; K]) -> [f64; K] {
    c.iter()
        .rev()
        .fold([0.0; K], |p, &k| std::array::from_fn(|l| p[l] * x[l] + k))
}

/// `c[0] + x (c[1] + x (c[2] + ...))`, from the last coefficient in.
#[inline(always)]
fn horner(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |p, &k| p * x + k)
}

/// `(-1)^k / (2k + 1)!`, k = 0..7: the sine's series in `e^2`, times `e`.
const SIN_COEFFICIENTS: [f64; 8] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
];
/// `(-1)^k / (2k)!`, k = 0..8: the cosine's series in `e^2`.
const COS_COEFFICIENTS: [f64; 9] = [
    1.0,
    -0.5,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
];

/// `exp(x)` for `|x| <= 1/16`: Taylor polynomial of degree 9.
#[inline(always)]
pub fn exp_wide(x: f64) -> f64 {
    horner(&EXP_COEFFICIENTS, x)
}

/// `1 / k!`, k = 0..9.
const EXP_COEFFICIENTS: [f64; 10] = [
    1.0,
    1.0,
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_are_the_taylor_ones() {
        // 1/n! with n! exact in f64 (n <= 22): the same one rounding as the
        // written constants.
        let factorial = |n: u32| (1..=n).map(f64::from).product::<f64>();
        let sign = |k: usize| if k % 2 == 0 { 1.0 } else { -1.0 };
        for (k, c) in SIN_COEFFICIENTS.iter().enumerate() {
            assert_eq!(*c, sign(k) / factorial(2 * k as u32 + 1), "sin {k}");
        }
        for (k, c) in COS_COEFFICIENTS.iter().enumerate() {
            assert_eq!(*c, sign(k) / factorial(2 * k as u32), "cos {k}");
        }
        for (k, c) in EXP_COEFFICIENTS.iter().enumerate() {
            assert_eq!(*c, 1.0 / factorial(k as u32), "exp {k}");
        }
    }

    #[test]
    fn wide_series_match_libm_to_a_few_ulps() {
        for i in -1000..=1000 {
            let e = ROTATION_WIDE_MAX * i as f64 / 1000.0;
            let (s, c) = sin_cos_wide(e);
            assert!(
                (s - e.sin()).abs() <= 2.0 * f64::EPSILON * e.abs(),
                "sin {e}"
            );
            assert!((c - e.cos()).abs() <= 2.0 * f64::EPSILON, "cos {e}");
            let x = EXP_WIDE_MAX * i as f64 / 1000.0;
            let ex = x.exp();
            assert!(
                (exp_wide(x) - ex).abs() <= 2.0 * f64::EPSILON * ex,
                "exp {x}"
            );
        }
    }
}

//! The backward difference against the plain backward scan, in each
//! storage form and in both precisions.

use super::*;
use crate::tests::Rng;
use std::vec;
use std::vec::Vec;

const R: f64 = 0.001;
const T: f64 = 0.01;

/// The window rule by the plain backward scan (`O(j)` per sample): the
/// first `j` in `1..=min(k, m)` with `|c(k) - c(k-j)| >= s`, or the last.
fn naive<F: Real>(r: F, t: F, s: u64, m: usize, counts: &[i64]) -> Vec<(F, usize)> {
    (0..counts.len())
        .map(|k| {
            if k == 0 {
                return (F::ZERO, 0);
            }
            let h = k.min(m);
            let mut j = 1;
            while j < h && counts[k].abs_diff(counts[k - j]) < s {
                j += 1;
            }
            let d = counts[k] as i128 - counts[k - j] as i128;
            let v = F::from_i128(d) * r * (F::ONE / (F::from_u64(j as u64) * t));
            (v, j)
        })
        .collect()
}

/// Random walk with stretches of standstill, slow and fast motion and reversals.
pub(crate) fn random_counts(rng: &mut Rng, n: usize, start: i64) -> Vec<i64> {
    let mut c = start;
    let mut out = Vec::with_capacity(n);
    let mut step = 0i64;
    for _ in 0..n {
        if rng.below(50) == 0 {
            step = match rng.below(5) {
                0 => 0,
                1 => 1,
                2 => -1,
                3 => rng.below(40) as i64 - 20,
                _ => rng.below(400) as i64 - 200,
            };
        }
        if step.abs() > 1 || rng.below(4) == 0 {
            c += step;
        }
        out.push(c);
    }
    out
}

#[test]
fn hand_worked_example() {
    // s = 3, m = 4.
    let mut e = BackwardDifference::<f64, 8>::new(R, T, 3, 4).unwrap();
    let counts = [10, 11, 13, 13, 16, 16, 16, 16, 16, 16];
    let expect_j = [0, 1, 2, 3, 1, 2, 3, 4, 4, 4];
    let expect_d = [0, 1, 3, 3, 3, 3, 3, 3, 0, 0];
    for ((&c, &j), &d) in counts.iter().zip(&expect_j).zip(&expect_d) {
        let v = e.update(c);
        assert_eq!(e.window(), j, "count {c}");
        assert_eq!(v, d as f64 * R * (1.0 / (j.max(1) as f64 * T)), "count {c}");
    }
    assert_eq!(e.bound(), 2.0 * R * (1.0 / (4.0 * T)));
    e.reset();
    assert_eq!(
        (e.update(99), e.window(), e.bound()),
        (0.0, 0, f64::INFINITY)
    );
}

#[test]
fn equals_the_naive_scan_in_every_storage_and_both_precisions() {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    for case in 0..120 {
        let s = 1 + rng.below(60);
        let m = 1 + rng.below(300) as usize;
        let start = [0, 1 << 40, -(1 << 40), i64::MAX / 4][case % 4];
        let counts = random_counts(&mut rng, 2000, start);
        let want64 = naive(R, T, s, m, &counts);
        let want32 = naive(R as f32, T as f32, s, m, &counts);
        let mut inline = BackwardDifference::<f64, 512>::new(R, T, s, m).unwrap();
        let mut single = BackwardDifference::<f32, 512>::new(R as f32, T as f32, s, m).unwrap();
        let (mut hist, mut hi, mut lo) = (
            vec![0i64; m.next_power_of_two()],
            vec![Entry::EMPTY; (m + 1).next_power_of_two()],
            vec![Entry::EMPTY; (m + 1).next_power_of_two()],
        );
        let mut borrowed =
            Backward::with_storage(R, T, s, m, &mut hist[..], &mut hi[..], &mut lo[..]).unwrap();
        for (k, &c) in counts.iter().enumerate() {
            let (v, j) = want64[k];
            for (got, window) in [
                (inline.update(c), inline.window()),
                (borrowed.update(c), borrowed.window()),
            ] {
                assert_eq!(got.to_bits(), v.to_bits(), "case {case} k {k} s {s} m {m}");
                assert_eq!(window, j, "case {case} k {k}");
            }
            let (v, j) = want32[k];
            assert_eq!(
                single.update(c).to_bits(),
                v.to_bits(),
                "f32 case {case} k {k}"
            );
            assert_eq!(single.window(), j, "f32 case {case} k {k}");
        }
    }
}

#[test]
fn slowing_down_after_fast_motion_equals_naive_scan() {
    let mut rng = Rng(0x5eed_0fde9e);
    for case in 0..60 {
        let m = if case % 5 == 0 {
            1 << (4 + case / 5 % 4)
        } else {
            LINEAR_SCAN as usize + 1 + rng.below(48) as usize
        };
        let s = 2 + rng.below(40);
        let mut counts = Vec::new();
        let mut c = rng.below(1000) as i64 - 500;
        for k in 0..3000 {
            let phase = (k / (50 + case)) % 3;
            c += match phase {
                0 => rng.below(2 * s + 1) as i64 - s as i64 / 2,
                1 => i64::from(rng.below(9) == 0),
                _ => -i64::from(rng.below(5) == 0),
            };
            counts.push(c);
        }
        let want = naive(R, T, s, m, &counts);
        let mut e = BackwardDifference::<f64, 256>::new(R, T, s, m).unwrap();
        for (k, &c) in counts.iter().enumerate() {
            assert_eq!(
                e.update(c).to_bits(),
                want[k].0.to_bits(),
                "case {case} k {k}"
            );
            assert_eq!(e.window(), want[k].1, "case {case} k {k}");
        }
    }
}

#[test]
fn f32_windows_equal_f64_and_velocities_within_a_few_ulps() {
    // The window is integer logic: identical in both precisions. The f32
    // estimate (c(k) - c(k-j)) R (1/(jT)) rounds R, T, jT, its inverse and
    // two products: at most about 5.5 f32 half-ulps from the exact value
    // while the count difference stays below 2^24 (exact in f32).
    let mut rng = Rng(0x0f32_0f64);
    let mut worst = 0.0f64;
    for case in 0..60 {
        let s = 1 + rng.below(60);
        let m = 1 + rng.below(250) as usize;
        let start = rng.below(1 << 20) as i64;
        let counts = random_counts(&mut rng, 4000, start);
        let mut a = BackwardDifference::<f64, 256>::new(R, T, s, m).unwrap();
        let mut b = BackwardDifference::<f32, 256>::new(R as f32, T as f32, s, m).unwrap();
        for (k, &c) in counts.iter().enumerate() {
            let (v64, v32) = (a.update(c), b.update(c));
            assert_eq!(a.window(), b.window(), "case {case} k {k}");
            if v64 != 0.0 {
                worst = worst.max((f64::from(v32) - v64).abs() / v64.abs());
            } else {
                assert_eq!(v32, 0.0);
            }
            let bound_rel = (f64::from(b.bound()) - a.bound()).abs() / a.bound();
            assert!(a.window() == 0 || bound_rel <= 3.0 * f64::from(f32::EPSILON));
        }
    }
    assert!(
        worst > 0.0 && worst <= 3.0 * f64::from(f32::EPSILON),
        "{worst:e}"
    );
    std::println!("f32 vs f64 velocity: worst relative difference {worst:e}");
}

#[test]
fn extreme_counts_do_not_overflow() {
    let counts = [i64::MAX, i64::MIN, i64::MAX, 0, i64::MIN + 1];
    let want = naive(R, T, 2, 3, &counts);
    let mut e = BackwardDifference::<f64, 4>::new(R, T, 2, 3).unwrap();
    for (k, &c) in counts.iter().enumerate() {
        assert_eq!(e.update(c).to_bits(), want[k].0.to_bits());
        assert_eq!(e.window(), want[k].1);
        assert!(e.velocity().is_finite());
    }
}

#[test]
fn standstill_is_exact_zero_at_max_window() {
    let mut e = BackwardDifference::<f32, 64>::new(R as f32, T as f32, 100, 50).unwrap();
    for k in 0..500 {
        assert_eq!(e.update(-77), 0.0);
        assert_eq!(e.window(), (k as usize).min(50));
    }
}

#[test]
fn bad_parameters_name_themselves() {
    type B = BackwardDifference<f64, 16>;
    assert_eq!(B::new(0.0, T, 1, 1).unwrap_err(), Error::Resolution);
    assert_eq!(B::new(f64::NAN, T, 1, 1).unwrap_err(), Error::Resolution);
    assert_eq!(B::new(R, -T, 1, 1).unwrap_err(), Error::Period);
    assert_eq!(B::new(R, f64::INFINITY, 1, 1).unwrap_err(), Error::Period);
    assert_eq!(B::new(R, T, 0, 1).unwrap_err(), Error::MinPulses);
    assert_eq!(B::new(R, T, 1, 0).unwrap_err(), Error::MaxSteps);
    // m + 1 deque entries must fit: m <= M - 1.
    assert!(B::new(R, T, 1, 15).is_ok());
    assert_eq!(B::new(R, T, 1, 16).unwrap_err(), Error::Storage);
    assert_eq!(
        BackwardDifference::<f64, 24>::new(R, T, 1, 3).unwrap_err(),
        Error::Storage
    );
    let (mut h, mut a, mut a2, mut b) = (
        [0i64; 8],
        [Entry::EMPTY; 16],
        [Entry::EMPTY; 16],
        [Entry::EMPTY; 8],
    );
    // The history needs m slots, each deque m + 1.
    assert!(Backward::with_storage(R, T, 1, 8, &mut h[..], &mut a[..], &mut a2[..]).is_ok());
    assert_eq!(
        Backward::with_storage(R, T, 1, 8, &mut h[..], &mut a[..], &mut b[..]).unwrap_err(),
        Error::Storage
    );
    // ... the maxima as much as the minima: m entries are one short.
    assert_eq!(
        Backward::with_storage(R, T, 1, 8, &mut h[..], &mut b[..], &mut a2[..]).unwrap_err(),
        Error::Storage
    );
    assert_eq!(Error::Storage.parameter(), "storage");
    assert_eq!(
        std::format!("{}", Error::MinPulses),
        "min_pulses out of range"
    );
}

#[test]
#[cfg(target_pointer_width = "64")]
fn memory_per_estimator_is_40_bytes_a_window_step_plus_a_header() {
    // History 8 M, each deque 16 M, and the fixed part (parameters,
    // counters, the last estimate) on a 64-bit target.
    use core::mem::size_of;
    fn size<F: Real, const M: usize>() -> usize {
        size_of::<BackwardDifference<F, M>>()
    }
    assert_eq!(size::<f64, 64>(), 40 * 64 + 128);
    assert_eq!(size::<f64, 256>(), 40 * 256 + 128);
    assert_eq!(size::<f64, 1024>(), 40 * 1024 + 128);
    assert_eq!(size::<f32, 256>(), 40 * 256 + 112);
    assert_eq!(size::<f32, 1024>(), 40 * 1024 + 112);
    assert_eq!(size_of::<crate::AlphaBeta<f32>>(), 56);
    assert_eq!(size_of::<crate::AlphaBeta<f64>>(), 88);
    assert_eq!(size_of::<crate::DecompositionLaw<f32>>(), 144);
    assert_eq!(size_of::<crate::DecompositionLaw<f64>>(), 288);
}

//! Unit tests of `foaw.rs`.

use super::*;
use crate::estimators::tests::{random_counts, Rng, R, T};

#[test]
fn floor_times_is_exact() {
    assert_eq!(floor_times(10, 0.7), 6); // 10 * 0.6999999999999999556
    assert_eq!(floor_f64(10.0 * 0.7), 7); // the rounded product
    assert_eq!(floor_times(3, 1.0), 3);
    assert_eq!(floor_times(0, 5.5), 0);
    assert_eq!(floor_times(7, 0.0), 0);
    assert_eq!(floor_times(1 << 20, 0.5), 1 << 19);
    assert_eq!(floor_times(3, 5e-324), 0);
    assert_eq!(floor_times(u64::MAX as u128, 1e300), BAND_MAX);
    let n = best_fit_norm(1 << 20) as u128;
    assert_eq!(floor_times(n, 1.0), n as i128);
    assert_eq!(floor_times(n, 2.5), (n * 5 / 2) as i128);
    // delta >= 2^52 (the mantissa shifted left): exact integers.
    assert_eq!(floor_times(3, 2f64.powi(60)), 3 << 60);
    assert_eq!(floor_times(5, 2f64.powi(53) + 2.0), 5 * ((1 << 53) + 2));
    assert_eq!(floor_times(1 << 70, 2f64.powi(60)), BAND_MAX);
    // Subnormal delta: a * M * 2^-1074.
    assert_eq!(floor_times(1 << 100, 5e-324), 0);
    assert_eq!(floor_times(1 << 60, f64::MIN_POSITIVE), 0);
}

#[test]
fn fit_names_parse_both_ways() {
    for (fit, name) in [(FoawFit::End, "end"), (FoawFit::Best, "best")] {
        assert_eq!(fit.name(), name);
        assert_eq!(FoawFit::parse("t", name).unwrap(), fit);
    }
    let e = FoawFit::parse("t", "least-squares")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("fit") && e.contains("end") && e.contains("best"),
        "{e}"
    );
}

fn equal_to_naive(fast: &mut Foaw, slow: &mut NaiveFoaw, counts: &[i64], what: &str) {
    for (k, &c) in counts.iter().enumerate() {
        let (a, b) = (fast.update(c), slow.update(c));
        assert_eq!(fast.window(), slow.window(), "{what} k {k}");
        let tol = 1e-14 * b.abs();
        assert!((a - b).abs() <= tol, "{what} k {k}: {a} vs {b}");
        assert!(a.is_finite(), "{what} k {k}");
    }
}

/// Cases `part`, `part + 4`, ... of 64 random ones (four tests, so the
/// harness runs them side by side): the interval search against the literal
/// rule, on both of its paths.
fn interval_search_equals_the_literal_rule_part(part: usize) {
    let mut rng = Rng(0x0f0a_0b0c_1234_5678 ^ part as u64);
    let bands = [0.0, 0.5, 0.7, 1.0, 1.3, 2.0, 3.75, 1e12 + 0.3];
    for case in (part..64).step_by(4) {
        let m = 1 + rng.below(80) as i64;
        let delta = bands[case % bands.len()];
        let fit = if case % 3 == 0 {
            FoawFit::Best
        } else {
            FoawFit::End
        };
        let start = [0, 1 << 40, -(1 << 40), i64::MAX / 4][case % 4];
        let mut counts = random_counts(&mut rng, 400, start);
        if case % 5 == 0 {
            // Staircases: slow motion with long accepted windows.
            let mut c = start;
            for (k, slot) in counts.iter_mut().enumerate() {
                if rng.below(3) == 0 || k % 7 == 0 {
                    c += 1;
                }
                *slot = c;
            }
        }
        let what = format!("case {case} m {m} delta {delta} {fit:?}");
        let mut fast = Foaw::new(R, T, m, delta, fit).unwrap();
        let mut slow = NaiveFoaw::new(R, T, m, delta, fit).unwrap();
        equal_to_naive(&mut fast, &mut slow, &counts, &what);
        // The plain-scan path alone gives the same answers too.
        let mut scanning = Foaw::from_parts(R, T, m as usize, delta, fit, true);
        let mut slow = NaiveFoaw::new(R, T, m, delta, fit).unwrap();
        equal_to_naive(&mut scanning, &mut slow, &counts, &what);
    }
}

#[test]
fn interval_search_equals_the_literal_rule_0() {
    interval_search_equals_the_literal_rule_part(0);
}

#[test]
fn interval_search_equals_the_literal_rule_1() {
    interval_search_equals_the_literal_rule_part(1);
}

#[test]
fn interval_search_equals_the_literal_rule_2() {
    interval_search_equals_the_literal_rule_part(2);
}

#[test]
fn interval_search_equals_the_literal_rule_3() {
    interval_search_equals_the_literal_rule_part(3);
}

#[test]
fn rounded_band_is_the_specs() {
    // delta = 0.7: the f64 product 10 * 0.7 is 7.0 (the exact one is
    // below 7), so a sample 0.7 counts off the line at n = 10 is inside.
    // Exact arithmetic would stop at n = 9 (found by a search over such
    // sequences; the Python transcription agrees).
    let counts = [0, 0, 1, 2, 3, 3, 4, 5, 6, 6, 7];
    let mut fast = Foaw::new(R, T, 10, 0.7, FoawFit::End).unwrap();
    let mut slow = NaiveFoaw::new(R, T, 10, 0.7, FoawFit::End).unwrap();
    equal_to_naive(&mut fast, &mut slow, &counts, "delta 0.7");
    assert_eq!(fast.window(), 10);
}

#[test]
fn rescans_only_where_documented() {
    let first = |delta: f64, fit: FoawFit, m: usize| {
        let e = Foaw::from_parts(R, T, m, delta, fit, false);
        e.band.iter().position(|&b| b == SCAN)
    };
    assert_eq!(first(1.0, FoawFit::End, 1 << 20), None);
    assert_eq!(first(0.7, FoawFit::End, 1 << 20), None);
    assert_eq!(first(2047.3, FoawFit::End, 1 << 20), None);
    assert_eq!(first(1.0, FoawFit::Best, 200_000), None);
    assert_eq!(first(0.7, FoawFit::Best, 10_000), Some(7533));
    assert_eq!(first(3.7, FoawFit::Best, 80_000), Some(75_022));
    assert_eq!(first(1.0, FoawFit::Best, 270_000), Some(262_145));
}

#[test]
fn standstill_and_start() {
    let mut e = Foaw::new(R, T, 50, 1.0, FoawFit::End).unwrap();
    assert_eq!(e.update(i64::MIN + 5), 0.0);
    assert_eq!((e.window(), e.bound()), (0, f64::INFINITY));
    for k in 1..200 {
        assert_eq!(e.update(i64::MIN + 5), 0.0);
        assert_eq!(e.window(), k.min(50));
    }
    assert_eq!(e.bound(), 2.0 * R * (1.0 / (50.0 * T)));
    // A step: window 1 at once (no line through it and the flat past).
    let v = e.update(i64::MIN + 9);
    assert_eq!((e.window(), v), (1, 4.0 * R * (1.0 / T)));
    e.reset();
    assert_eq!((e.update(3), e.window()), (0.0, 0));
}

#[test]
fn ramps_are_exact_and_fill_the_window() {
    for fit in [FoawFit::End, FoawFit::Best] {
        let mut e = Foaw::new(R, T, 30, 1.0, fit).unwrap();
        for k in 0..100i64 {
            let v = e.update(5 * k - 7);
            if k > 0 {
                assert_eq!(e.window(), (k as usize).min(30));
                assert!((v - 5.0 * R / T).abs() < 1e-12 * v, "{fit:?} {k}");
            }
        }
    }
}

#[test]
fn extreme_counts_stay_finite() {
    for fit in [FoawFit::End, FoawFit::Best] {
        let mut e = Foaw::new(R, T, 4, 1.0, fit).unwrap();
        let mut n = NaiveFoaw::new(R, T, 4, 1.0, fit).unwrap();
        let counts = [i64::MAX, i64::MIN, i64::MAX, 0, i64::MIN + 1, i64::MIN + 1];
        equal_to_naive(&mut e, &mut n, &counts, "extremes");
    }
}

#[test]
fn bad_parameters() {
    assert!(Foaw::new(R, T, 0, 1.0, FoawFit::End).is_err());
    assert!(Foaw::new(R, T, 5, -1.0, FoawFit::End).is_err());
    assert!(Foaw::new(R, T, 5, f64::NAN, FoawFit::End).is_err());
    assert!(Foaw::new(R, 0.0, 5, 1.0, FoawFit::End).is_err());
    let msg = Foaw::with_fit_name(R, T, 5, 1.0, "least").unwrap_err();
    assert_eq!(
        msg.to_string(),
        "Foaw: fit must be one of \"end\", \"best\", got \"least\""
    );
    assert_eq!(
        Foaw::new(R, T, 5, -1.0, FoawFit::End)
            .unwrap_err()
            .to_string(),
        "Foaw: noise_band must be a finite number >= 0, got -1.0"
    );
}

#[test]
fn parts_and_differences_beyond_2_pow_40_equal_the_literal_rule() {
    let e = Foaw::new(R, T, 30, 1.5, FoawFit::End).unwrap();
    assert_eq!(
        (e.max_steps(), e.noise_band(), e.fit()),
        (30, 1.5, FoawFit::End)
    );
    // Steps of 2^41 to 2^58 counts leave the i64 search for the i128 one
    // (the i64 products would overflow); both fits against the literal rule.
    let mut rng = Rng(77);
    for fit in [FoawFit::End, FoawFit::Best] {
        for shift in [41u32, 50, 58] {
            let mut fast = Foaw::new(R, T, 12, 1.0, fit).unwrap();
            let mut slow = NaiveFoaw::new(R, T, 12, 1.0, fit).unwrap();
            let mut c = 0i64;
            let counts: Vec<i64> = (0..200)
                .map(|k| {
                    c += match k % 40 {
                        0..=9 => 1i64 << shift,
                        10..=19 => rng.below(3) as i64 - 1,
                        20..=29 => -(1i64 << shift),
                        _ => 3,
                    };
                    c
                })
                .collect();
            equal_to_naive(&mut fast, &mut slow, &counts, &format!("{fit:?} 2^{shift}"));
        }
    }
}

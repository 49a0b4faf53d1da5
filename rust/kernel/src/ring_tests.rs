//! The monotone deques against a brute-force window.

use super::*;
use crate::tests::Rng;
use core::cell::Cell;
use std::vec;
use std::vec::Vec;

type HeapDeque<const MAX: bool> = MonotoneDeque<MAX, Vec<Entry>>;

fn deque<const MAX: bool>(capacity: usize) -> HeapDeque<MAX> {
    MonotoneDeque::new(vec![Entry::EMPTY; capacity.next_power_of_two()])
}

/// The entries a deque of the window `[oldest, k]` must hold: the samples
/// no later one equals or exceeds (`MAX`), or undercuts (`!MAX`).
fn extremes(samples: &[(u64, i64)], oldest: u64, max: bool) -> Vec<(u64, i64)> {
    let window: Vec<_> = samples
        .iter()
        .copied()
        .filter(|&(i, _)| i >= oldest)
        .collect();
    (0..window.len())
        .filter(|&a| {
            window[a + 1..].iter().all(|&(_, c)| {
                if max {
                    c < window[a].1
                } else {
                    c > window[a].1
                }
            })
        })
        .map(|a| window[a])
        .collect()
}

fn entries<const MAX: bool>(d: &HeapDeque<MAX>) -> Vec<(u64, i64)> {
    (d.head..d.tail)
        .map(|p| (d.get(p).index, d.get(p).count))
        .collect()
}

#[test]
fn deques_hold_the_window_extremes_and_find_the_last_qualifier() {
    let mut rng = Rng(0xdeadbeef);
    for case in 0..60 {
        let m = 1 + rng.below(40);
        let mut maxima = deque::<true>(m as usize + 1);
        let mut minima = deque::<false>(m as usize + 1);
        let mut samples = Vec::new();
        let mut c = 0i64;
        for k in 0..600u64 {
            c += rng.below(7) as i64 - 3;
            samples.push((k, c));
            let oldest = (k + 1).saturating_sub(m);
            maxima.push(k, c, oldest);
            minima.push(k, c, oldest);
            assert_eq!(
                entries(&maxima),
                extremes(&samples, oldest, true),
                "case {case} k {k}"
            );
            assert_eq!(
                entries(&minima),
                extremes(&samples, oldest, false),
                "case {case} k {k}"
            );
            // Queries at thresholds about the present count, in any order.
            for _ in 0..3 {
                let s = rng.below(12) as i64 - 2;
                let above = |x: i64| x - c >= s;
                let below = |x: i64| c - x >= s;
                let want = |v: &[(u64, i64)], p: &dyn Fn(i64) -> bool| {
                    v.iter().rev().find(|&&(_, x)| p(x)).map(|&(i, _)| i)
                };
                let e = entries(&maxima);
                assert_eq!(
                    maxima.last_where(above),
                    want(&e, &above),
                    "case {case} k {k}"
                );
                let e = entries(&minima);
                assert_eq!(
                    minima.last_where(below),
                    want(&e, &below),
                    "case {case} k {k}"
                );
            }
        }
        maxima.clear();
        assert_eq!(maxima.last_where(|_| true), None);
        assert!(entries(&maxima).is_empty());
    }
}

#[test]
fn an_answer_d_entries_away_costs_order_log_d_probes() {
    // 4096 strictly decreasing counts: the deque holds them all. Answers
    // jumping by d entries cost at most 2 log2(d) + 6 probes either way
    // (four fixed checks, galloping, then bisecting), not d nor log2(4096).
    let n = 4096u64;
    let mut d = deque::<true>(n as usize + 1);
    for k in 0..n {
        d.push(k, -(k as i64), 0);
    }
    let probes = Cell::new(0u32);
    let mut at = 0i64;
    let targets = [
        0i64, 1, 2, 3, 5, 8, 40, 41, 1000, 1003, 3000, 3001, 2998, 2990, 500, 7, 4094, 4095, 4095,
        0,
    ];
    for target in targets {
        probes.set(0);
        // pred holds on counts >= -target: the answer is entry `target`.
        let found = d.last_where(|x| {
            probes.set(probes.get() + 1);
            x >= -target
        });
        assert_eq!(found, Some(target as u64));
        let jump = (target - at).unsigned_abs();
        // The same answer or the next one (smooth motion): the first, the
        // hinted and the next entry, and the one after to confirm; at the
        // last entry there is none after.
        let limit = match jump {
            0 | 1 if target == n as i64 - 1 => 3.0,
            0 | 1 => 4.0,
            _ => 2.0 * (jump as f64).log2() + 6.0,
        };
        assert!(
            f64::from(probes.get()) <= limit,
            "{at} -> {target}: {} probes > {limit}",
            probes.get()
        );
        at = target;
    }
}

#[test]
fn history_keeps_the_last_len_counts() {
    let mut h = History::new([0i64; 8]);
    assert_eq!(h.len(), 8);
    for k in 0..20u64 {
        h.set(k, 100 + k as i64);
    }
    for k in 12..20u64 {
        assert_eq!(h.get(k), 100 + k as i64);
    }
    // An index 8 back is the same slot.
    assert_eq!(h.get(4), h.get(12));
}

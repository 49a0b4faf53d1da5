//! Cost of one estimator update, in ns per sample (divan prints time per
//! iteration; one iteration is one `update`).
//!
//! The backward search at standstill is the naive scan's worst case (it walks
//! all `m` steps); at 0.3 pulses per sample (77/256) it walks about `s / 0.3 = 333`
//! steps (or `m`), at 10 pulses per sample 10. Each case runs for the fast
//! deque search and for the naive scan, `s = 100` (the paper's `r = 2 %`).
//!
//! The peer estimators (docs/method.rst, "Peer estimators") run the same three motions at
//! `m = 10^3` and `10^4` (the window cap of FOAW; the Kalman filter and the tracking loop
//! have no window and run the same motions once per `m` for the table):
//! FOAW end-fit and best-fit with `delta = 1`, the literal `O(n^2)` FOAW
//! (`naive_foaw`) at `m = 10^3`, the Kalman filter at the preset's `q`, the
//! tracking loop at the preset's bandwidth.
//!
//! Run with `cargo bench --bench estimators`.

use divan::{black_box, Bencher};
use encoder_ctrl::estimators::{
    BackwardDifference, Euler, FixedWindow, Foaw, FoawFit, KalmanFilter, NaiveBackwardDifference,
    NaiveFoaw, TrackingLoop, VelocityEstimator,
};
use encoder_ctrl::preset;

const R: f64 = std::f64::consts::TAU / 1_024_000.0;
const T: f64 = 1e-3;
const S: i64 = 100;
const M: &[i64] = &[10, 100, 1000, 10_000];
/// Window caps of the peer table.
const PEER_M: &[i64] = &[1000, 10_000];

fn main() {
    divan::main();
}

/// Speed in 1/256 pulses per sample (a shift, not a division, in the loop).
#[derive(Clone, Copy)]
struct Speed(i64);

const STANDSTILL: Speed = Speed(0);
/// 77/256 = 0.301 pulses per sample.
const SLOW: Speed = Speed(77);
const FAST: Speed = Speed(10 * 256);

/// Warm the estimator up over `2m` samples, then time one update per iteration.
fn run(bencher: Bencher, mut est: impl VelocityEstimator, speed: Speed, m: i64) {
    let mut k: i64 = 0;
    for _ in 0..2 * m {
        est.update((k * speed.0) >> 8);
        k += 1;
    }
    bencher.bench_local(move || {
        let c = (k * speed.0) >> 8;
        k += 1;
        est.update(black_box(c))
    });
}

mod backward {
    use super::*;

    #[divan::bench(args = M)]
    fn standstill(b: Bencher, m: i64) {
        run(
            b,
            BackwardDifference::new(R, T, S, m).unwrap(),
            STANDSTILL,
            m,
        );
    }

    #[divan::bench(args = M)]
    fn pulses_0_3_per_sample(b: Bencher, m: i64) {
        run(b, BackwardDifference::new(R, T, S, m).unwrap(), SLOW, m);
    }

    #[divan::bench(args = M)]
    fn pulses_10_per_sample(b: Bencher, m: i64) {
        run(b, BackwardDifference::new(R, T, S, m).unwrap(), FAST, m);
    }
}

mod naive_scan {
    use super::*;

    #[divan::bench(args = M)]
    fn standstill(b: Bencher, m: i64) {
        run(
            b,
            NaiveBackwardDifference::new(R, T, S, m).unwrap(),
            STANDSTILL,
            m,
        );
    }

    #[divan::bench(args = M)]
    fn pulses_0_3_per_sample(b: Bencher, m: i64) {
        run(
            b,
            NaiveBackwardDifference::new(R, T, S, m).unwrap(),
            SLOW,
            m,
        );
    }

    #[divan::bench(args = M)]
    fn pulses_10_per_sample(b: Bencher, m: i64) {
        run(
            b,
            NaiveBackwardDifference::new(R, T, S, m).unwrap(),
            FAST,
            m,
        );
    }
}

mod peers {
    use super::*;

    #[divan::bench]
    fn euler(b: Bencher) {
        run(b, Euler::new(R, T).unwrap(), SLOW, 10);
    }

    #[divan::bench]
    fn fixed_window_3(b: Bencher) {
        run(b, FixedWindow::new(R, T, 3).unwrap(), SLOW, 10);
    }
}

/// The three motions of the table for one estimator kind, `m` in [`PEER_M`].
macro_rules! peer_benches {
    ($name:ident, |$m:ident| $make:expr) => {
        mod $name {
            use super::*;

            #[divan::bench(args = PEER_M)]
            fn standstill(b: Bencher, $m: i64) {
                run(b, $make, STANDSTILL, $m);
            }

            #[divan::bench(args = PEER_M)]
            fn pulses_0_3_per_sample(b: Bencher, $m: i64) {
                run(b, $make, SLOW, $m);
            }

            #[divan::bench(args = PEER_M)]
            fn pulses_10_per_sample(b: Bencher, $m: i64) {
                run(b, $make, FAST, $m);
            }
        }
    };
}

peer_benches!(foaw_end, |m| Foaw::new(R, T, m, 1.0, FoawFit::End).unwrap());
peer_benches!(foaw_best, |m| Foaw::new(R, T, m, 1.0, FoawFit::Best)
    .unwrap());
peer_benches!(kalman, |_m| KalmanFilter::new(
    R,
    T,
    preset::KALMAN_ACCEL_NOISE,
    None,
    None
)
.unwrap());
peer_benches!(tracking_loop, |_m| TrackingLoop::new(
    R,
    T,
    preset::TRACKING_BANDWIDTH_HZ,
    false
)
.unwrap());

/// The literal rule, `O(n^2)` per sample: only at `m = 10^3`, and only at
/// 10 pulses per sample and at 0.3 (the standstill costs `m^2/2` tests).
mod naive_foaw {
    use super::*;

    #[divan::bench(args = [1000], sample_count = 5, sample_size = 2)]
    fn pulses_0_3_per_sample(b: Bencher, m: i64) {
        run(
            b,
            NaiveFoaw::new(R, T, m, 1.0, FoawFit::End).unwrap(),
            SLOW,
            m,
        );
    }

    #[divan::bench(args = [1000], sample_count = 5, sample_size = 2)]
    fn standstill(b: Bencher, m: i64) {
        run(
            b,
            NaiveFoaw::new(R, T, m, 1.0, FoawFit::End).unwrap(),
            STANDSTILL,
            m,
        );
    }
}

/// 10^6 counts of the paper's motion (the Fig. 5 reference, 1 kHz).
fn paper_counts() -> Vec<i64> {
    (0..1_000_000)
        .map(|k| {
            let t = k as f64 * T;
            let q = 0.003 * (1.0 - (0.5 * std::f64::consts::PI * t).cos());
            (q / R).floor() as i64
        })
        .collect()
}

/// Bulk `process` over 10^6 counts of the paper's motion (s = 100, m = 1000):
/// the Rust side of the Python `process()` target.
#[divan::bench(sample_count = 10)]
fn process_paper_motion_1e6(b: Bencher) {
    let counts = paper_counts();
    b.bench_local(|| {
        let mut est = BackwardDifference::new(R, T, S, 1000).unwrap();
        est.process(black_box(&counts))
    });
}

/// The same into reused output buffers: the search alone, without the page
/// faults of 24 MB of fresh output.
#[divan::bench(sample_count = 10)]
fn process_paper_motion_1e6_reused_output(b: Bencher) {
    let counts = paper_counts();
    let mut out = encoder_ctrl::Estimates::with_capacity(counts.len());
    b.bench_local(|| {
        let mut est = BackwardDifference::new(R, T, S, 1000).unwrap();
        out.velocity.clear();
        out.window.clear();
        out.bound.clear();
        est.process_into(black_box(&counts), &mut out);
    });
}

//! Cost of one kernel update in firmware terms (ns per update on the host;
//! divan prints time per iteration, one iteration is one `update`).
//!
//! The backward difference in inline storage, `BackwardDifference<F, 256>`
//! (`m = 255`, `s = 100`), in `f32` and in `f64`, at standstill, at 0.3 pulses
//! per sample (the deque search) and at 10 pulses per sample (the plain
//! scan); the tracking loop and the steady-state Kalman (alpha-beta) form;
//! the decomposition law with `libm`'s exponential at the paper's gains;
//! and the longest single update, the deques' rebuild after a slowdown.
//!
//! Run with `cargo bench -p encoder_ctrl_kernel --bench kernel`.

use divan::{black_box, Bencher};
use encoder_ctrl_kernel::{
    AlphaBeta, BackwardDifference, DecompositionLaw, Gains, Libm, Real, Reference, StaticFriction,
};

fn main() {
    divan::main();
}

const M: usize = 256;
const STEPS: usize = 255;
const S: u64 = 100;
/// Speeds in 1/256 pulses per sample: standstill, 0.3, 10.
const SPEEDS: [i64; 3] = [0, 77, 2560];

fn r<F: Real>() -> F {
    F::from_f64(std::f64::consts::TAU / 1_024_000.0)
}

fn t<F: Real>() -> F {
    F::from_f64(1e-3)
}

/// Warm up over `2 m` samples, then time one update per iteration.
fn run<F: Real>(bencher: Bencher, mut update: impl FnMut(i64) -> F, speed: i64) {
    let mut k: i64 = 0;
    for _ in 0..2 * STEPS {
        update((k * speed) >> 8);
        k += 1;
    }
    bencher.bench_local(move || {
        let c = (k * speed) >> 8;
        k += 1;
        update(black_box(c))
    });
}

#[divan::bench(types = [f32, f64], args = SPEEDS)]
fn backward<F: Real>(b: Bencher, speed: i64) {
    let mut e = BackwardDifference::<F, M>::new(r(), t(), S, STEPS).unwrap();
    run(b, |c| e.update(c), speed);
}

#[divan::bench(types = [f32, f64], args = SPEEDS)]
fn tracking_loop<F: Real>(b: Bencher, speed: i64) {
    let mut e = AlphaBeta::<F>::tracking(r(), t(), F::from_f64(50.0), false).unwrap();
    run(b, |c| e.update(c), speed);
}

#[divan::bench(types = [f32, f64], args = SPEEDS)]
fn alpha_beta<F: Real>(b: Bencher, speed: i64) {
    let (alpha, beta) = (F::from_f64(0.1), F::from_f64(0.005));
    let mut e = AlphaBeta::<F>::steady_state(r(), t(), alpha, beta).unwrap();
    run(b, |c| e.update(c), speed);
}

#[divan::bench(types = [f32, f64])]
fn decomposition_law<F: Real>(b: Bencher)
where
    Libm: encoder_ctrl_kernel::Exp<F>,
{
    let f = F::from_f64;
    let nominal = StaticFriction::<F, Libm>::new(f(3.67), f(2.64), f(5.27), f(40.0)).unwrap();
    let gains = Gains {
        error_pole: f(200.0),
        adaptation_gain: f(160.0),
        boundary_layer: f(0.1),
        param_boundary_layers: [f(0.05); 4],
        nonparametric_bound: f(1.0),
        variation_bounds: [f(0.367), f(0.264), f(0.527), f(4.0)],
        adaptive: true,
        robust: true,
        torque_limit: None,
    };
    let mut law = DecompositionLaw::new(f(0.76), nominal, t(), gains).unwrap();
    let mut k = 0u32;
    b.bench_local(move || {
        k = k.wrapping_add(1);
        let x = F::from_u64(u64::from(k % 1000)) * f(1e-3);
        let reference = Reference {
            position: x,
            velocity: f(0.5),
            acceleration: f(0.0),
        };
        law.update(black_box(x + f(1e-5)), black_box(f(0.49)), &reference)
    });
}

/// The longest single update of the backward difference: the motion slows
/// down after a fast stretch, so the deques are rebuilt from the whole
/// history (`m = 255` pushes into each) and then searched. It happens at most
/// once per `m` samples.
#[divan::bench(types = [f32, f64])]
fn backward_rebuild<F: Real>(b: Bencher) {
    let mut e = BackwardDifference::<F, M>::new(r(), t(), S, STEPS).unwrap();
    let mut c = 0i64;
    for _ in 0..2 * STEPS {
        c += 10;
        e.update(c);
    }
    for _ in 0..16 {
        e.update(c);
    }
    b.with_inputs(|| e.clone())
        .bench_local_refs(|e| e.update(black_box(c + 1)));
}

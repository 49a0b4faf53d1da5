//! Cost of one closed-loop control step (encoder, backward search with
//! s = 100 and m = 200, the decomposition law, the plant's RK4 sub-steps with
//! located stops), in ns per step: one divan iteration is one step of the
//! paper's experiment. Run with `cargo bench --bench simulation`.

use divan::Bencher;
use encoder_ctrl::controllers::DecompositionController;
use encoder_ctrl::estimators::BackwardDifference;
use encoder_ctrl::friction::{FrictionParams, Ripple};
use encoder_ctrl::plant::{Plant, PlantOptions};
use encoder_ctrl::preset as p;
use encoder_ctrl::references::CosineReference;
use encoder_ctrl::simulation::{AnyController, AnyEstimator, AnyReference, Simulation};
use encoder_ctrl::Encoder;

fn main() {
    divan::main();
}

fn paper(substeps: i64) -> Simulation {
    let enc = Encoder::ideal(p::PULSES_PER_REV as i64).unwrap();
    let est = BackwardDifference::new(
        enc.resolution(),
        p::PERIOD,
        p::MIN_PULSES as i64,
        p::MAX_STEPS as i64,
    )
    .unwrap();
    let plant = Plant::new(
        p::INERTIA,
        FrictionParams::paper(),
        PlantOptions {
            ripple: Ripple::paper(),
            substeps,
            ..PlantOptions::default()
        },
    )
    .unwrap();
    Simulation::new(
        enc,
        AnyEstimator::Backward(est),
        AnyController::Decomposition(DecompositionController::paper()),
        plant,
        AnyReference::Cosine(CosineReference::paper()),
        p::PERIOD,
    )
    .unwrap()
}

/// One step of the paper's loop, cycling through the 8 s experiment (the
/// simulation restarts every 8000 steps so every phase of the motion counts).
#[divan::bench(args = [10, 4, 2, 1])]
fn paper_step(b: Bencher, substeps: i64) {
    let fresh = paper(substeps);
    let mut sim = fresh.clone();
    b.bench_local(move || {
        if sim.step_index() == 8000 {
            sim = fresh.clone();
        }
        sim.step().unwrap()
    });
}

/// The whole 8 s experiment through `run`, records included.
#[divan::bench(sample_count = 20)]
fn paper_run_8s(b: Bencher) {
    let fresh = paper(p::SUBSTEPS as i64);
    b.bench_local(|| fresh.clone().run(8000).unwrap());
}

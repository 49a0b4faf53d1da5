//! Cost of one closed-loop control step (encoder, backward search with
//! s = 100 and m = 200, the decomposition law, the plant's RK4 sub-steps with
//! located stops), in ns per step: one divan iteration is one step of the
//! paper's experiment. Run with `cargo bench --bench simulation`.

use divan::Bencher;
use encoder_ctrl::preset as p;
use encoder_ctrl::simulation::Simulation;

fn main() {
    divan::main();
}

fn paper(substeps: i64) -> Simulation {
    Simulation::paper_rk4(substeps).unwrap()
}

/// One step of the paper's loop, cycling through the 8 s experiment (the
/// simulation restarts every 8000 steps so every phase of the motion counts).
#[divan::bench(args = [10, 5, 3])]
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

/// The whole 8 s experiment through `run`, records included (divide by
/// 8000 for ns per step), at the default and at 10 sub-steps.
#[divan::bench(sample_count = 20, args = [p::SUBSTEPS as i64, 10])]
fn paper_run_8s(b: Bencher, substeps: i64) {
    let fresh = paper(substeps);
    b.bench_local(|| fresh.clone().run(8000).unwrap());
}

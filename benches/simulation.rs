//! Cost of the closed loop of the paper's experiment (encoder, backward
//! search with s = 100 and m = 200, the decomposition law, the plant), per
//! integrator: the default Taylor series (`taylor`), RK4 on the paper preset's 10
//! sub-steps (`rk4/10`) and on 5 sub-steps (`rk4/5`); and the same loop on a
//! LuGre plant (`lugre`: Table 1 with `sigma0 = 1e5` and the default
//! damping, the LuGre kind's default tolerance 2e-10 rad bounding its RODAS4
//! integrator's error; `lugre/1e-10`, `lugre/1e-11`, `lugre/1e-13` at those
//! tolerances, 1e-13 being the static plant's); and the Taylor loop behind a
//! first-order torque loop (`torque/1000`: `plant.torque_bandwidth_hz` =
//! 1 kHz; against `taylor`, the torque loop's cost).
//! Run with `cargo bench --bench simulation`.
//!
//! * `paper_run_8s` — the whole 8 s experiment through `run`, records
//!   included: divide by 8000 for ns per step; `paper_run_block_8s` the same
//!   through `run_block` (one allocation for the records, as Python's
//!   `Simulation.run` keeps them, without its summary).
//! * `paper_step` — one `step` per iteration (no records), cycling through
//!   the experiment.
//! * `split::*` — the cost split of one 8 s run (divide by 8000): each part
//!   replays what it did in the closed loop on its own: `plant` the run's
//!   torques, `estimator` its counts, `controller` its positions and
//!   estimates against the reference (reference included), `encoder` its
//!   positions, `recording` its 8000 records pushed into fresh columns.
//!   The parts add up to about `paper_run_8s` (the loop itself is the rest).
//!   `plant_lanes`: the plants of four runs side by side, as the batch steps
//!   them (divide by 4 x 8000).
//! * `batch` — [`run_batch`] of 64 paper runs of 8 s (seeds 0..64, metrics
//!   only, no records) on 1 and 2 threads; divan's throughput is run-steps
//!   per second (64 x 8000 items): divide 8000 by it for seconds per run,
//!   3600 x its value / 8000 for runs per hour.

use divan::{black_box, Bencher};
use encoder_ctrl::batch::run_batch;
use encoder_ctrl::config::{
    Config, FrictionConfig, IntegratorConfig, LuGreFrictionConfig, Rk4Config, TaylorConfig,
};
use encoder_ctrl::controllers::Controller;
use encoder_ctrl::estimators::VelocityEstimator;
use encoder_ctrl::records::{Records, StepRecord, STEP_COLUMNS};
use encoder_ctrl::references::Reference;
use encoder_ctrl::simulation::Simulation;

const INTEGRATORS: &[&str] = &[
    "taylor",
    "rk4/10",
    "rk4/5",
    "lugre",
    "lugre/1e-10",
    "lugre/1e-11",
    "lugre/1e-13",
    "torque/1000",
];
const STEPS: u64 = 8000;

fn main() {
    divan::main();
}

fn config(integrator: &str) -> Config {
    let mut config = Config::paper();
    if let Some(hz) = integrator.strip_prefix("torque/") {
        config.plant.torque_bandwidth_hz = Some(hz.parse().unwrap());
        return config;
    }
    if let Some(rest) = integrator.strip_prefix("lugre") {
        config.plant.friction = FrictionConfig::LuGre(LuGreFrictionConfig::default());
        if let Some(tolerance) = rest.strip_prefix('/') {
            config.plant.integrator = IntegratorConfig::Taylor(TaylorConfig {
                tolerance: Some(tolerance.parse().unwrap()),
            });
        }
        return config;
    }
    config.plant.integrator = match integrator.split_once('/') {
        Some(("rk4", substeps)) => IntegratorConfig::Rk4(Rk4Config {
            substeps: substeps.parse().unwrap(),
        }),
        _ => IntegratorConfig::default(),
    };
    config
}

fn paper(integrator: &str) -> Simulation {
    Simulation::from_config(&config(integrator)).unwrap()
}

/// The whole 8 s experiment through `run`, records included.
#[divan::bench(sample_count = 40, args = INTEGRATORS)]
fn paper_run_8s(b: Bencher, integrator: &str) {
    let fresh = paper(integrator);
    b.bench_local(|| fresh.clone().run(STEPS).unwrap());
}

/// The same through `run_block` (one allocation for all columns, as
/// Python's `Simulation.run` keeps them).
#[divan::bench(sample_count = 40, args = INTEGRATORS)]
fn paper_run_block_8s(b: Bencher, integrator: &str) {
    let fresh = paper(integrator);
    b.bench_local(|| fresh.clone().run_block(STEPS).unwrap());
}

/// One step of the paper's loop, cycling through the 8 s experiment (the
/// simulation restarts every 8000 steps so every phase of the motion counts).
#[divan::bench(args = INTEGRATORS)]
fn paper_step(b: Bencher, integrator: &str) {
    let fresh = paper(integrator);
    let mut sim = fresh.clone();
    b.bench_local(move || {
        if sim.step_index() == STEPS {
            sim = fresh.clone();
        }
        sim.step().unwrap()
    });
}

/// 64 paper runs (seeds 0..64) through the batch on `threads` threads.
#[divan::bench(sample_count = 10, args = [1, 2])]
fn batch(b: Bencher, threads: usize) {
    const RUNS: usize = 64;
    let configs: Vec<Config> = (0..RUNS as i64)
        .map(|seed| Config {
            seed,
            ..Config::paper()
        })
        .collect();
    b.counter(divan::counter::ItemsCount::new(RUNS * STEPS as usize))
        .bench_local(|| {
            let rows = run_batch(&configs, threads, &mut |_| true).unwrap();
            assert!(rows.iter().all(|r| r.error.is_none() && r.steps == STEPS));
            rows
        });
}

mod split {
    use super::*;

    /// The run's records, and the parts it was built from.
    fn recorded(integrator: &str) -> (Records, encoder_ctrl::config::Parts) {
        let c = config(integrator);
        let records = Simulation::from_config(&c).unwrap().run(STEPS).unwrap();
        (records, c.build().unwrap())
    }

    #[divan::bench(sample_count = 40, args = INTEGRATORS)]
    fn plant(b: Bencher, integrator: &str) {
        let (rec, parts) = recorded(integrator);
        b.bench_local(|| {
            let mut p = parts.plant.clone();
            for &tau in &rec.torque {
                p.step(tau, parts.period).unwrap();
            }
            p.position()
        });
    }

    /// The plants of four runs stepped side by side (`step_lanes`, what
    /// the batch does), lane `l` under the run's torques shifted by `l`
    /// quarters of the run (so the lanes differ): divide by 4 x 8000 for
    /// ns per plant step, against `plant/taylor`.
    #[divan::bench(sample_count = 40)]
    fn plant_lanes(b: Bencher) {
        let (rec, parts) = recorded("taylor");
        let n = rec.torque.len();
        let torques: Vec<[f64; 4]> = (0..n)
            .map(|k| std::array::from_fn(|l| rec.torque[(k + l * n / 4) % n]))
            .collect();
        b.bench_local(|| {
            let mut plants: [_; 4] = std::array::from_fn(|_| parts.plant.clone());
            let mut errors: [Option<encoder_ctrl::error::CoreError>; 4] = Default::default();
            for tau in &torques {
                let mut it = plants.iter_mut();
                encoder_ctrl::plant::step_lanes(
                    std::array::from_fn(|l| Some((it.next().unwrap(), tau[l], parts.period))),
                    &mut errors,
                );
            }
            assert!(errors.iter().all(Option::is_none));
            plants[0].position()
        });
    }

    #[divan::bench(sample_count = 40)]
    fn estimator(b: Bencher) {
        let (rec, parts) = recorded("taylor");
        b.bench_local(|| {
            let mut e = parts.estimator.clone();
            for &c in &rec.count {
                black_box(e.update(c));
                black_box(e.window());
            }
        });
    }

    /// The reference by the wide series from a libm origin (`series`, what
    /// the loop uses) or by libm at every step (`libm`, for comparison).
    #[divan::bench(sample_count = 40, args = ["series", "libm"])]
    fn controller(b: Bencher, reference: &str) {
        let (rec, parts) = recorded("taylor");
        let resolution = parts.encoder.resolution();
        let series = reference == "series";
        b.bench_local(|| {
            let mut c = parts.controller.clone();
            let mut origin = None;
            for k in 0..STEPS as usize {
                let t = k as f64 * parts.period;
                let reference = match &parts.reference {
                    encoder_ctrl::config::AnyReference::Cosine(r) if series => {
                        r.at_from(t, &mut origin)
                    }
                    other => other.at(t),
                };
                let theta = rec.count[k] as f64 * resolution;
                black_box(c.update(theta, rec.velocity_estimate[k], &reference));
            }
        });
    }

    #[divan::bench(sample_count = 40)]
    fn encoder(b: Bencher) {
        let (rec, parts) = recorded("taylor");
        b.bench_local(|| {
            for &q in &rec.position {
                black_box(parts.encoder.count(black_box(q)).unwrap());
            }
        });
    }

    /// The 8000 records into 13 fresh column vectors (`columns`, `run`) or
    /// one fresh block (`block`, `run_block`).
    #[divan::bench(sample_count = 40, args = ["columns", "block"])]
    fn recording(b: Bencher, into: &str) {
        let (rec, _) = recorded("taylor");
        let rows: Vec<StepRecord> = (0..rec.len())
            .map(|k| StepRecord {
                t: rec.t[k],
                position: rec.position[k],
                velocity: rec.velocity[k],
                count: rec.count[k],
                velocity_estimate: rec.velocity_estimate[k],
                window: rec.window[k],
                torque: rec.torque[k],
                ref_position: rec.ref_position[k],
                ref_velocity: rec.ref_velocity[k],
                error: rec.error[k],
                stuck: rec.stuck[k],
                link_position: rec.link_position[k],
                link_velocity: rec.link_velocity[k],
            })
            .collect();
        if into == "block" {
            b.bench_local(|| {
                let n = rows.len();
                let mut data = vec![0u64; STEP_COLUMNS.len() * n];
                let mut columns = data.chunks_exact_mut(n);
                let mut next = || columns.next().unwrap();
                let (t, q, v, c, ve, w, tau) =
                    (next(), next(), next(), next(), next(), next(), next());
                let (rp, rv, e, st, lq, lv) = (next(), next(), next(), next(), next(), next());
                for (k, r) in rows.iter().enumerate() {
                    let r = black_box(r);
                    t[k] = r.t.to_bits();
                    q[k] = r.position.to_bits();
                    v[k] = r.velocity.to_bits();
                    c[k] = r.count as u64;
                    ve[k] = r.velocity_estimate.to_bits();
                    w[k] = r.window as u64;
                    tau[k] = r.torque.to_bits();
                    rp[k] = r.ref_position.to_bits();
                    rv[k] = r.ref_velocity.to_bits();
                    e[k] = r.error.to_bits();
                    st[k] = u64::from(r.stuck);
                    lq[k] = r.link_position.to_bits();
                    lv[k] = r.link_velocity.to_bits();
                }
                data
            });
        } else {
            b.bench_local(|| {
                let mut out = Records::with_capacity(rows.len());
                for r in &rows {
                    out.push(black_box(r));
                }
                out
            });
        }
    }
}

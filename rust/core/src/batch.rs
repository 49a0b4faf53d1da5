//! Many closed-loop runs in one call: each configuration runs for its
//! `duration` on a thread of an explicit rayon pool, keeping no step
//! record, and gives the metrics of [`Summary::metrics`].
//!
//! * Every configuration is checked before any runs: the first invalid one
//!   (lowest index) fails the call as [`CoreError::InRun`] naming its index.
//! * Results come back in input order, one row per configuration.
//! * A run that fails (the loop went unstable) gives an error in its own
//!   row; the others still run.
//! * Deterministic: a run depends on its configuration only (every random
//!   element is seeded by `Config::seed`), so its metrics are bit-identical
//!   whatever the thread count, the order or the other configurations.
//! * The caller's `progress(done)` is asked on the calling thread every few
//!   milliseconds while the pool works (a Python caller checks for Ctrl-C
//!   there and draws a progress bar); when it says no, every worker stops
//!   within one check of its run ([`CHECK_EVERY`] steps) and the call
//!   returns [`CoreError::Interrupted`] with the runs completed.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use rayon::prelude::*;

use crate::chunks::Pacer;
use crate::config::{AnyController, Config};
use crate::controllers::lanes::{DecompositionLanes, LawInputs};
use crate::error::{CoreError, CoreResult};
use crate::plant::{step_lanes_in_loop, LaneScratch};
use crate::records::StepRecord;
pub use crate::simulation::CHECK_EVERY;
use crate::simulation::{non_finite_torque, Recording, Simulation};
use crate::summary::{Summary, SummaryLanes};

/// What one run of a batch gave.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchRow {
    /// Steps run (all of `duration`, or those before a failure).
    pub steps: u64,
    /// The metrics in [`metric_names`] order; `None` when no step ran.
    pub metrics: Option<Vec<f64>>,
    /// Why the configuration could not be built or its run failed.
    pub error: Option<CoreError>,
}

/// The metric names of every row, in column order.
pub fn metric_names() -> Vec<&'static str> {
    let s = Summary {
        steps: 1,
        ..Summary::default()
    };
    s.metrics(1.0)
        .expect("one step has metrics")
        .into_iter()
        .map(|(name, _)| name)
        .collect()
}

/// How often `progress` is asked while the pool works.
const POLL: Duration = Duration::from_millis(5);

/// Check every configuration, in parallel on `threads` threads, before any
/// runs; the first invalid one (lowest index) as [`CoreError::InRun`].
pub fn validate(configs: &[Config], threads: usize) -> CoreResult<()> {
    check_all(&pool(threads)?, configs)
}

fn check_all(pool: &rayon::ThreadPool, configs: &[Config]) -> CoreResult<()> {
    let first = pool.install(|| {
        configs
            .par_iter()
            .enumerate()
            .filter_map(|(i, c)| c.validate().err().map(|e| (i, e)))
            .min_by_key(|(i, _)| *i)
    });
    first.map_or(Ok(()), |(i, e)| Err(e.in_run(i)))
}

/// Check every configuration ([`validate`]), then run each on a pool of
/// `threads` threads (>= 1). Returns one row per configuration in input
/// order, the first invalid configuration as [`CoreError::InRun`] (nothing
/// ran), or [`CoreError::Interrupted`] (with the runs completed) when
/// `progress` said stop.
pub fn run_batch(
    configs: &[Config],
    threads: usize,
    progress: &mut dyn FnMut(usize) -> bool,
) -> CoreResult<Vec<BatchRow>> {
    let pool = pool(threads)?;
    check_all(&pool, configs)?;
    let stop = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let (finished_tx, finished) = mpsc::channel::<Vec<Option<BatchRow>>>();
    let rows = std::thread::scope(|scope| {
        let (stop, done) = (&stop, &done);
        scope.spawn(move || {
            let rows: Vec<Option<BatchRow>> = pool.install(|| {
                configs
                    .par_chunks(LANES)
                    .flat_map_iter(|pack| {
                        if stop.load(Ordering::Relaxed) {
                            return vec![None; pack.len()];
                        }
                        run_pack(pack, &mut || !stop.load(Ordering::Relaxed), done)
                    })
                    .collect()
            });
            // The receiver waits for this; it cannot be gone.
            let _ = finished_tx.send(rows);
        });
        loop {
            match finished.recv_timeout(POLL) {
                Ok(rows) => break rows,
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if !stop.load(Ordering::Relaxed) && !progress(done.load(Ordering::Relaxed)) {
                        stop.store(true, Ordering::Relaxed);
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    unreachable!("the batch thread sends before it ends")
                }
            }
        }
    });
    let completed = rows.iter().filter(|r| r.is_some()).count();
    if stop.load(Ordering::Relaxed) {
        return Err(CoreError::Interrupted {
            context: "run_batch",
            done: completed as u64,
        });
    }
    progress(completed);
    Ok(rows
        .into_iter()
        .map(|r| r.expect("every run completed"))
        .collect())
}

/// Runs a pack steps side by side ([`crate::plant::step_lanes`]).
pub const LANES: usize = 4;

/// A row that failed before any step.
fn failed(error: CoreError) -> BatchRow {
    BatchRow {
        steps: 0,
        metrics: None,
        error: Some(error),
    }
}

/// The row of a run's summary, ended by `error` if any.
fn row(summary: &Summary, resolution: f64, error: Option<CoreError>) -> BatchRow {
    BatchRow {
        steps: summary.steps,
        metrics: summary
            .metrics(resolution)
            .map(|m| m.into_iter().map(|(_, v)| v).collect()),
        error,
    }
}

/// One configuration run for its duration; `None` when interrupted.
fn run_one(config: &Config, keep_going: &mut dyn FnMut() -> bool) -> Option<BatchRow> {
    let mut sim = match Simulation::from_config(config) {
        Ok(sim) => sim,
        Err(e) => return Some(failed(e)),
    };
    let resolution = sim.encoder().resolution();
    let steps = match sim.steps_for(config.duration) {
        Ok(n) => n,
        Err(e) => return Some(failed(e)),
    };
    Some(match sim.run_with(steps, Recording::None, keep_going) {
        Ok(out) => row(&out.summary, resolution, None),
        Err(failure) if matches!(failure.error, CoreError::Interrupted { .. }) => return None,
        Err(failure) => row(&failure.output.summary, resolution, Some(failure.error)),
    })
}

/// A run of a pack in progress.
struct Lane {
    /// Its index in the pack.
    index: usize,
    sim: Simulation,
    steps: u64,
    resolution: f64,
}

/// Up to [`LANES`] configurations, each run for its duration as
/// [`run_one`] runs it (the same rows, bit for bit), side by side: every
/// control step of the pack steps each run's loop up to its plant, then
/// the plants together ([`step_lanes`]), then ends each run's step. A
/// plant that stops inside a step ([`crate::plant::Plant::stops_midway`],
/// RK4 on many sub-steps) is run alone by [`run_one`]. `None` rows: not
/// completed when `keep_going` said stop.
fn run_pack(
    configs: &[Config],
    keep_going: &mut dyn FnMut() -> bool,
    done: &AtomicUsize,
) -> Vec<Option<BatchRow>> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { run_pack_avx2(configs, keep_going, done) };
    }
    run_pack_in(configs, keep_going, done)
}

/// [`run_pack`] compiled for AVX2 (the same IEEE operations, no fused
/// multiply-add): the lanes' parts inline in it.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_pack_avx2(
    configs: &[Config],
    keep_going: &mut dyn FnMut() -> bool,
    done: &AtomicUsize,
) -> Vec<Option<BatchRow>> {
    run_pack_in(configs, keep_going, done)
}

#[inline(always)]
fn run_pack_in(
    configs: &[Config],
    keep_going: &mut dyn FnMut() -> bool,
    done: &AtomicUsize,
) -> Vec<Option<BatchRow>> {
    let mut rows: Vec<Option<BatchRow>> = vec![None; configs.len()];
    let mut lanes: [Option<Lane>; LANES] = std::array::from_fn(|_| None);
    let finish = |rows: &mut Vec<Option<BatchRow>>, index: usize, r: BatchRow| {
        rows[index] = Some(r);
        done.fetch_add(1, Ordering::Relaxed);
    };
    for (index, config) in configs.iter().enumerate() {
        let sim = match Simulation::from_config(config) {
            Ok(sim) => sim,
            Err(e) => {
                finish(&mut rows, index, failed(e));
                continue;
            }
        };
        let steps = match sim.steps_for(config.duration) {
            Ok(n) => n,
            Err(e) => {
                finish(&mut rows, index, failed(e));
                continue;
            }
        };
        if sim.plant().stops_midway() {
            match run_one(config, keep_going) {
                Some(r) => finish(&mut rows, index, r),
                None => return rows,
            }
            continue;
        }
        lanes[index] = Some(Lane {
            index,
            resolution: sim.encoder().resolution(),
            sim,
            steps,
        });
    }
    // The decomposition laws side by side (those acting as the first
    // one's); a lane not holding one updates its own controller.
    let mut laws = {
        let mut it = lanes.iter();
        DecompositionLanes::of(std::array::from_fn(|_| {
            match it
                .next()
                .and_then(|l| l.as_ref())
                .map(|l| l.sim.controller())
            {
                Some(AnyController::Decomposition(c)) => Some(c),
                _ => None,
            }
        }))
    };
    let mut law_inputs = LawInputs::<LANES>::default();
    // Each lane's summary, added side by side (a lane whose run ended is
    // added what its record holds, and never read again).
    let mut summaries = SummaryLanes::new(std::array::from_fn(|l| {
        lanes[l].as_ref().and_then(|lane| lane.sim.window_cap())
    }));
    let mut pacer = Pacer::new(CHECK_EVERY);
    let mut started = false;
    // Each lane's step so far (valid where `begun[l]`), and the plants'
    // errors.
    let mut records = [StepRecord::default(); LANES];
    let mut begun = [false; LANES];
    let mut errors: [Option<CoreError>; LANES] = Default::default();
    let mut scratch = LaneScratch::new();
    loop {
        for (l, slot) in lanes.iter_mut().enumerate() {
            if let Some(lane) = slot.as_ref().filter(|lane| summaries.steps() == lane.steps) {
                finish(
                    &mut rows,
                    lane.index,
                    row(&summaries.summary(l), lane.resolution, None),
                );
                *slot = None;
            }
        }
        let Some(left) = lanes
            .iter()
            .flatten()
            .map(|lane| lane.steps - summaries.steps())
            .min()
        else {
            return rows;
        };
        if started && !keep_going() {
            return rows;
        }
        started = true;
        for _ in 0..left.min(pacer.size()) {
            let mut shared = None;
            for l in 0..LANES {
                begun[l] = false;
                let Some(lane) = &mut lanes[l] else {
                    continue;
                };
                let r = &mut records[l];
                match lane.sim.sense_sharing(&mut shared, r) {
                    Ok((theta, reference)) => {
                        begun[l] = true;
                        match &laws {
                            Some(laws) if laws.holds(l) => {
                                law_inputs.set(l, theta, r.velocity_estimate, &reference);
                            }
                            _ => r.torque = lane.sim.act(theta, r, &reference),
                        }
                    }
                    Err(e) => {
                        let r = row(&summaries.summary(l), lane.resolution, Some(e));
                        finish(&mut rows, lane.index, r);
                        lanes[l] = None;
                    }
                }
            }
            if let Some(laws) = &mut laws {
                let computed = laws.update(&law_inputs);
                for l in 0..LANES {
                    if let (Some(lane), true) = (&mut lanes[l], begun[l] && laws.holds(l)) {
                        records[l].torque = lane.sim.applied(computed[l]);
                    }
                }
            }
            {
                let mut it = lanes.iter_mut().enumerate();
                let plants = std::array::from_fn(|_| match it.next() {
                    Some((l, Some(lane))) if begun[l] && records[l].torque.is_finite() => {
                        let period = lane.sim.period();
                        Some((lane.sim.plant_mut(), records[l].torque, period))
                    }
                    _ => None,
                });
                step_lanes_in_loop::<LANES>(plants, &mut errors, &mut scratch);
            }
            for l in 0..LANES {
                let (Some(lane), true) = (&mut lanes[l], begun[l]) else {
                    continue;
                };
                let r = &records[l];
                let stepped = match errors[l].take() {
                    Some(e) => Err(e),
                    None if !r.torque.is_finite() => Err(non_finite_torque(r.torque)),
                    None => Ok(()),
                };
                match lane.sim.end_step_in_place(r, stepped) {
                    Ok(()) => {}
                    Err(e) => {
                        let r = row(&summaries.summary(l), lane.resolution, Some(e));
                        finish(&mut rows, lane.index, r);
                        lanes[l] = None;
                    }
                }
            }
            summaries.add(&records);
        }
        pacer.chunk_done();
    }
}

/// Most threads a batch's pool may have: far more than any machine's cores,
/// and few enough that starting them cannot exhaust the process.
pub const MAX_THREADS: usize = 1024;

/// A pool of exactly `threads` threads, in `[1, MAX_THREADS]` (refused
/// before any thread starts).
fn pool(threads: usize) -> CoreResult<rayon::ThreadPool> {
    if !(1..=MAX_THREADS).contains(&threads) {
        return Err(CoreError::invalid(
            "run_batch",
            "threads",
            format!("an integer in [1, {MAX_THREADS}]"),
            threads,
        ));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("encoder_ctrl-batch-{i}"))
        .build()
        .map_err(|e| CoreError::Numerical {
            context: "run_batch",
            message: format!("cannot start {threads} threads: {e}"),
        })
}

/// Threads of the machine (the default pool size).
pub fn available_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn configs(n: usize) -> Vec<Config> {
        (0..n)
            .map(|i| {
                let mut c = Config::paper();
                c.duration = 0.2;
                c.seed = i as i64;
                if let crate::config::ControllerConfig::Decomposition(d) = &mut c.controller {
                    d.error_pole = 10.0 + i as f64;
                }
                c
            })
            .collect()
    }

    #[test]
    fn rows_in_order_and_bit_identical_whatever_the_threads_or_order() {
        let cs = configs(9);
        let one = run_batch(&cs, 1, &mut |_| true).unwrap();
        let two = run_batch(&cs, 2, &mut |_| true).unwrap();
        let mut reversed = cs.clone();
        reversed.reverse();
        let mut back = run_batch(&reversed, 3, &mut |_| true).unwrap();
        back.reverse();
        assert_eq!(one.len(), 9);
        for ((a, b), c) in one.iter().zip(&two).zip(&back) {
            let bits = |r: &BatchRow| {
                r.metrics
                    .as_ref()
                    .unwrap()
                    .iter()
                    .map(|v| v.to_bits())
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(a), bits(b));
            assert_eq!(bits(a), bits(c));
            assert_eq!(a.steps, 200);
            assert!(a.error.is_none());
        }
        // Each row is its own configuration's run, as a single run gives it.
        let mut sim = Simulation::from_config(&cs[4]).unwrap();
        let out = sim.run_with(200, Recording::None, &mut || true).unwrap();
        let single: Vec<f64> = out
            .summary
            .metrics(sim.encoder().resolution())
            .unwrap()
            .into_iter()
            .map(|(_, v)| v)
            .collect();
        assert_eq!(one[4].metrics.as_ref().unwrap(), &single);
        assert_ne!(one[3].metrics, one[4].metrics);
        assert_eq!(metric_names().len(), single.len());
    }

    /// Bits of a row (metrics to the bit, steps, error text).
    fn row_bits(r: &BatchRow) -> (u64, Option<Vec<u64>>, Option<String>) {
        (
            r.steps,
            r.metrics
                .as_ref()
                .map(|m| m.iter().map(|v| v.to_bits()).collect()),
            r.error.as_ref().map(|e| e.to_string()),
        )
    }

    #[test]
    fn packs_mixing_laws_give_each_run_alone() {
        // Packs whose laws go side by side only in part: the baselines (PD,
        // the nominal law), a decomposition law with other switches than
        // the pack's first (left to update alone), one with a torque limit
        // that clips, and a pack whose first law has no adaptive term (so
        // the paper's law is the one left out). Every row is its run alone.
        use crate::config::controller::{DecompositionConfig, NominalConfig, PdConfig};
        use crate::config::ControllerConfig;
        let mut cs = configs(8);
        cs[1].controller = ControllerConfig::Pd(PdConfig::default());
        cs[2].controller = ControllerConfig::Decomposition(DecompositionConfig {
            robust: false,
            ..DecompositionConfig::default()
        });
        cs[3].controller = ControllerConfig::Nominal(NominalConfig::default());
        cs[4].controller = ControllerConfig::Decomposition(DecompositionConfig {
            adaptive: false,
            ..DecompositionConfig::default()
        });
        cs[6].controller = ControllerConfig::Decomposition(DecompositionConfig {
            adaptive: false,
            torque_limit: Some(0.5),
            ..DecompositionConfig::default()
        });
        cs[7].controller = ControllerConfig::Pd(PdConfig {
            torque_limit: Some(0.5),
            ..PdConfig::default()
        });
        let rows = run_batch(&cs, 1, &mut |_| true).unwrap();
        for (i, (c, r)) in cs.iter().zip(&rows).enumerate() {
            let alone = run_one(c, &mut || true).unwrap();
            assert_eq!(row_bits(r), row_bits(&alone), "configs[{i}]");
            assert!(r.error.is_none(), "configs[{i}]: {:?}", r.error);
        }
        // The laws differ: no two rows alike.
        for i in 1..rows.len() {
            assert_ne!(row_bits(&rows[i]), row_bits(&rows[0]), "configs[{i}]");
        }
    }

    #[test]
    fn packs_of_mixed_runs_give_each_run_alone() {
        // Packs mixing every kind a lane steps alone or together: the
        // paper's loop at other gains, a small joint at 4 kHz, RK4 (10
        // sub-steps, and 5000, which stops midway so runs alone), LuGre, a
        // flexible mode, a torque loop, a drive delay, another estimator,
        // other lengths, and a run that fails midway. Every row is the
        // row of its configuration run alone, to the bit.
        use crate::config::{
            EstimatorConfig, FlexibleConfig, FrictionConfig, IntegratorConfig, LuGreFrictionConfig,
            Rk4Config, StaticFrictionConfig,
        };
        let mut cs = configs(16);
        cs[1].plant.inertia = 0.01;
        cs[1].plant.friction = FrictionConfig::Static(StaticFrictionConfig {
            viscous: 0.01,
            coulomb: 0.08,
            r#static: 0.04,
            stribeck: 50.0,
        });
        if let crate::config::ControllerConfig::Decomposition(d) = &mut cs[1].controller {
            d.inertia = Some(0.01);
        }
        cs[1].period = 2.5e-4;
        cs[2].plant.integrator = IntegratorConfig::Rk4(Rk4Config { substeps: 10 });
        cs[3].plant.friction = FrictionConfig::LuGre(LuGreFrictionConfig::default());
        cs[4].plant.flexible = Some(FlexibleConfig::default());
        cs[5].plant.torque_bandwidth_hz = Some(300.0);
        cs[6].delay_steps = 2;
        cs[7].estimator = EstimatorConfig::Kalman(Default::default());
        cs[8].duration = 0.05;
        cs[9].duration = 0.35;
        cs[10].plant.integrator = IntegratorConfig::Rk4(Rk4Config { substeps: 5000 });
        cs[10].duration = 0.02;
        if let crate::config::ControllerConfig::Decomposition(d) = &mut cs[11].controller {
            d.error_pole = 1e6;
        }
        cs[12].plant.ripple_amplitude = Some(0.0);
        cs[13].duration = 0.0;
        // A law whose torque overflows: the run fails at its first step
        // with the non-finite torque named.
        if let crate::config::ControllerConfig::Decomposition(d) = &mut cs[0].controller {
            d.error_pole = 1e200;
        }
        // Other references in a pack after a paper loop (cs[12]): another
        // amplitude, then another frequency at that amplitude (each one
        // field away from the reference shared before it): none shares the
        // others' samples.
        cs[14].reference =
            crate::config::ReferenceConfig::Cosine(crate::config::reference::CosineConfig {
                amplitude: 0.002,
                ..Default::default()
            });
        cs[15].reference =
            crate::config::ReferenceConfig::Cosine(crate::config::reference::CosineConfig {
                amplitude: 0.002,
                angular_frequency: 2.0,
            });
        let rows = run_batch(&cs, 2, &mut |_| true).unwrap();
        assert_eq!(rows.len(), cs.len());
        for (i, (c, r)) in cs.iter().zip(&rows).enumerate() {
            let alone = run_one(c, &mut || true).unwrap();
            assert_eq!(row_bits(r), row_bits(&alone), "configs[{i}]");
        }
        assert!(rows[11].error.is_some() && rows[11].steps < 200);
        let overflow = rows[0]
            .error
            .as_ref()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(overflow.contains("non-finite torque"), "{overflow}");
        assert_eq!((rows[8].steps, rows[9].steps, rows[13].steps), (50, 350, 0));
        assert!(rows
            .iter()
            .enumerate()
            .all(|(i, r)| i == 0 || i == 11 || r.error.is_none()));
    }

    #[test]
    fn an_invalid_configuration_is_named_before_anything_runs() {
        let mut cs = configs(4);
        cs[3].period = -1.0;
        cs[1].duration = -1.0;
        let mut asked = 0;
        let e = run_batch(&cs, 2, &mut |_| {
            asked += 1;
            true
        })
        .unwrap_err();
        assert_eq!(asked, 0);
        assert_eq!(e.run(), Some(1));
        assert_eq!(e.path(), Some("duration"));
        assert!(
            e.to_string().starts_with("configs[1]: duration: must be"),
            "{e}"
        );
        assert_eq!(validate(&cs, 2).unwrap_err(), e);
        assert!(validate(&configs(3), 1).is_ok());
    }

    #[test]
    fn a_run_that_cannot_start_fails_its_row_only() {
        // Valid, but a duration of more steps than a run may take.
        let mut cs = configs(3);
        cs[1].duration = 1e300;
        let rows = run_batch(&cs, 2, &mut |_| true).unwrap();
        assert!(rows[0].error.is_none() && rows[2].error.is_none());
        assert!(rows[1].error.is_some());
        assert_eq!((rows[1].steps, &rows[1].metrics), (0, &None));
    }

    #[test]
    fn a_run_that_fails_midway_keeps_its_steps_and_error() {
        // error_pole 1e6 is far past what the 1 kHz loop holds: the run goes
        // unstable and stops with a numerical error after some steps (the
        // RK4 plant: the joint leaves the encoder's range in 4 steps, where
        // the Taylor plant would first work through its 10^5 pieces); the
        // other rows run to the end (200 steps).
        let mut cs = configs(3);
        if let crate::config::ControllerConfig::Decomposition(d) = &mut cs[1].controller {
            d.error_pole = 1e6;
        }
        cs[1].plant.integrator = crate::config::IntegratorConfig::Rk4(Default::default());
        let rows = run_batch(&cs, 2, &mut |_| true).unwrap();
        assert_eq!((rows[0].steps, rows[2].steps), (200, 200));
        assert!(rows[0].error.is_none() && rows[2].error.is_none());
        let e = rows[1].error.as_ref().expect("the unstable run fails");
        assert!(matches!(e, CoreError::Numerical { .. }), "{e}");
        assert!(
            rows[1].steps > 0 && rows[1].steps < 200,
            "{}",
            rows[1].steps
        );
    }

    #[test]
    fn the_default_pool_is_the_machines_parallelism() {
        let n = std::thread::available_parallelism().map(|n| n.get());
        assert_eq!(available_threads(), n.unwrap_or(1));
        assert!(available_threads() >= 1);
    }

    #[test]
    fn stops_when_asked_and_refuses_no_threads() {
        let mut cs = configs(4);
        for c in &mut cs {
            c.duration = 1e5; // 10^8 steps: far longer than the test
        }
        let t = std::time::Instant::now();
        let e = run_batch(&cs, 2, &mut |_| false).unwrap_err();
        assert!(matches!(e, CoreError::Interrupted { done: 0, .. }), "{e}");
        assert!(t.elapsed() < Duration::from_secs(5));
        // So for runs whose plant stops inside a step (RK4 on 5000
        // sub-steps: run alone in their pack), beside the others.
        cs[1].plant.integrator =
            crate::config::IntegratorConfig::Rk4(crate::config::Rk4Config { substeps: 5000 });
        cs[2].plant.integrator = cs[1].plant.integrator.clone();
        let e = run_batch(&cs, 2, &mut |_| false).unwrap_err();
        assert!(matches!(e, CoreError::Interrupted { done: 0, .. }), "{e}");
        let e = run_batch(&cs, 0, &mut |_| true).unwrap_err();
        assert!(e.to_string().contains("threads"), "{e}");
    }

    #[test]
    fn a_thread_count_out_of_range_is_refused_before_any_thread_starts() {
        for threads in [0, MAX_THREADS + 1, usize::MAX] {
            let e = pool(threads).map(|_| ()).unwrap_err();
            assert_eq!(
                e.to_string(),
                format!("run_batch: threads must be an integer in [1, 1024], got {threads}")
            );
        }
        assert_eq!(
            pool(MAX_THREADS).unwrap().current_num_threads(),
            MAX_THREADS
        );
        assert_eq!(pool(1).unwrap().current_num_threads(), 1);
    }
}

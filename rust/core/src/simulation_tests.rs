//! Unit tests of `simulation.rs`.

use super::*;

use crate::controllers::PdController;
use crate::estimators::Euler;
use crate::friction::FrictionParams;
use crate::plant::tests::{build_plant, plant_config};
use crate::preset as p;
use crate::references::RampReference;

fn paper() -> Simulation {
    Simulation::paper().unwrap()
}

#[test]
fn paper_preset_tracks_within_counts() {
    let mut sim = paper();
    let rec = sim.run(8000).unwrap();
    let r = 2.0 * std::f64::consts::PI / p::PULSES_PER_REV as f64;
    let rms = (rec.error.iter().map(|e| e * e).sum::<f64>() / rec.len() as f64).sqrt() / r;
    let max = rec.error.iter().fold(0.0f64, |m, e| m.max(e.abs())) / r;
    eprintln!("paper preset: rms {rms:.2} counts, max {max:.2} counts");
    // A reference implementation of the preset gives ~10 RMS, ~50 max.
    assert!(rms < 15.0 && max < 80.0, "rms {rms} max {max} counts");
}

#[test]
fn step_equals_run() {
    let mut a = paper();
    let mut b = paper();
    let bulk = b.run(500).unwrap();
    let mut one = Records::default();
    for _ in 0..500 {
        one.push(&a.step().unwrap());
    }
    assert_eq!(bulk, one);
}

#[test]
fn run_block_equals_run() {
    let mut a = paper();
    let mut b = paper();
    let records = a.run(700).unwrap();
    let block = b.run_block(700).unwrap();
    assert_eq!(block.steps, 700);
    let column = |i: usize| &block.data[i * 700..(i + 1) * 700];
    for (i, (name, values)) in records.into_columns().into_iter().enumerate() {
        assert_eq!(name, STEP_COLUMNS[i].name);
        let bits: Vec<u64> = match values {
            Column::F64(v) => v.iter().map(|x| x.to_bits()).collect(),
            Column::I64(v) => v.iter().map(|&x| x as u64).collect(),
            Column::Bool(v) => v.iter().map(|&x| u64::from(x)).collect(),
        };
        assert_eq!(bits, column(i), "{name}");
    }
    assert_eq!(b.run_block(0).unwrap().data.len(), 0);
}

#[test]
fn mismatched_period_is_refused() {
    let enc = Encoder::ideal(1000).unwrap();
    let est = Euler::new(enc.resolution(), 2e-3).unwrap();
    let plant = build_plant(1.0, FrictionParams::paper(), plant_config()).unwrap();
    let e = Simulation::new(
        enc,
        AnyEstimator::Euler(est),
        AnyController::Pd(PdController::new(1.0, 200.0, None).unwrap()),
        plant,
        AnyReference::Ramp(RampReference::new(0.1, 0.0).unwrap()),
        1e-3,
    )
    .unwrap_err();
    assert!(e.to_string().contains("estimator.period"), "{e}");
}

#[test]
fn records_are_at_k_t_against_the_reference_there() {
    let mut sim = paper();
    assert_eq!(
        (sim.step_index(), sim.time(), sim.period()),
        (0, 0.0, p::PERIOD)
    );
    let rec = sim.run(600).unwrap();
    let reference = crate::references::CosineReference::paper();
    for k in [0usize, 1, 317, 318, 599] {
        let t = k as f64 * p::PERIOD;
        assert_eq!(rec.t[k], t);
        let r = reference.at(t);
        // The loop rotates libm's values by a series: a few ulps of A.
        assert!((rec.ref_position[k] - r.position).abs() <= 1e-18, "{k}");
        assert!((rec.ref_velocity[k] - r.velocity).abs() <= 1e-18, "{k}");
    }
    assert_eq!(sim.step_index(), 600);
    assert_eq!(sim.time(), 600.0 * p::PERIOD);
}

#[test]
fn recording_every_n_and_the_first_chunk_without_asking() {
    let mut all = paper();
    let every = all.run(10).unwrap();
    let mut thinned = paper();
    let out = thinned
        .run_with(10, Recording::Every(3), &mut || true)
        .unwrap();
    assert_eq!(
        out.records.t,
        vec![every.t[0], every.t[3], every.t[6], every.t[9]]
    );
    let mut again = paper();
    let mut summary = again.empty_summary();
    (0..10).for_each(|_| summary.add(&again.step().unwrap()));
    assert_eq!(out.summary, summary);
    assert_eq!(summary.window_cap, Some(p::MAX_STEPS as i64));
    let e = paper()
        .run_with(10, Recording::Every(0), &mut || true)
        .unwrap_err();
    assert!(e.error.to_string().contains("record"), "{}", e.error);
    // keep_going is asked between chunks only, and the first chunk is one
    // step: a run of one step ends even if it would say no, a longer one
    // stops after its first step.
    let mut short = paper();
    let out = short.run_with(1, Recording::All, &mut || false).unwrap();
    assert_eq!(out.records.len(), 1);
    let mut long = paper();
    let stopped = long
        .run_with(CHECK_EVERY + 1, Recording::None, &mut || false)
        .unwrap_err();
    assert!(matches!(
        stopped.error,
        CoreError::Interrupted { done: 1, .. }
    ));
    assert!(stopped.output.records.is_empty());
    assert_eq!(long.step_index(), 1);
    // Quick steps are asked about in chunks that grow to CHECK_EVERY.
    let mut asked = 0u64;
    paper()
        .run_with(20 * CHECK_EVERY, Recording::None, &mut || {
            asked += 1;
            true
        })
        .unwrap();
    assert!(asked < 20 * CHECK_EVERY / 2, "asked {asked} times");
}

#[test]
fn records_too_large_to_reserve_are_out_of_memory_with_their_size() {
    let mut r = Records::default();
    assert!(r.is_empty());
    let n = usize::MAX / 64;
    match r.try_reserve(n) {
        Err(CoreError::OutOfMemory { bytes, .. }) => {
            assert_eq!(bytes, n as u128 * std::mem::size_of::<StepRecord>() as u128)
        }
        other => panic!("{other:?}"),
    }
    assert!(r.is_empty());
    r.push(&paper().step().unwrap());
    assert!(!r.is_empty() && r.len() == 1);
}

#[test]
fn seconds_to_steps_up_to_the_longest_run() {
    let sim = paper();
    assert_eq!(sim.steps_for(0.0).unwrap(), 0);
    assert_eq!(sim.steps_for(8.0).unwrap(), 8000);
    assert_eq!(sim.steps_for(1.0004).unwrap(), 1000);
    // Exactly MAX_RUN_STEPS steps is accepted, one more refused.
    let longest = MAX_RUN_STEPS as f64 * p::PERIOD;
    assert_eq!(sim.steps_for(longest).unwrap(), MAX_RUN_STEPS);
    assert!(sim.steps_for(longest + 2.0 * p::PERIOD).is_err());
    assert!(sim.steps_for(1e30).is_err() && sim.steps_for(-1.0).is_err());
}

#[test]
fn the_summary_counts_the_steps_with_the_window_at_its_cap() {
    // A cap of 12 samples with 100 pulses wanted: the window sits at the
    // cap whenever the joint moves slowly.
    let mut config = Config::paper();
    config.estimator =
        crate::config::EstimatorConfig::Backward(crate::config::estimator::BackwardConfig {
            max_steps: 12,
            ..Default::default()
        });
    let mut sim = Simulation::from_config(&config).unwrap();
    assert_eq!(sim.window_cap(), Some(12));
    let out = sim.run_with(3000, Recording::All, &mut || true).unwrap();
    let at_cap = out.records.window.iter().filter(|&&j| j == 12).count() as u64;
    assert!(at_cap > 100 && at_cap < 3000, "{at_cap}");
    assert_eq!(out.summary.window_at_cap, at_cap);
    assert_eq!(
        out.summary.fraction_window_at_cap(),
        Some(at_cap as f64 / 3000.0)
    );
    // Whatever is recorded.
    let mut none = Simulation::from_config(&config).unwrap();
    let quiet = none.run_with(3000, Recording::None, &mut || true).unwrap();
    assert_eq!(quiet.summary, out.summary);
    // Another estimator has no cap: nothing is counted.
    let mut euler = Config::paper();
    euler.estimator = crate::config::EstimatorConfig::Euler(Default::default());
    let mut sim = Simulation::from_config(&euler).unwrap();
    assert_eq!(sim.window_cap(), None);
    let out = sim.run_with(100, Recording::None, &mut || true).unwrap();
    assert_eq!(
        (out.summary.window_cap, out.summary.window_at_cap),
        (None, 0)
    );
    // A refused run still hands back the loop's empty summary.
    let refused = paper()
        .run_with(10, Recording::Every(0), &mut || true)
        .unwrap_err();
    assert_eq!(refused.output.summary, paper().empty_summary());
}

#[test]
fn the_loop_feeds_its_estimator_the_counts_alone() {
    // The loop's estimates are the backward difference's over the loop's
    // counts, bit for bit.
    let mut sim = paper();
    let rec = sim.run(2000).unwrap();
    let mut fresh = match Simulation::paper().unwrap().estimator() {
        AnyEstimator::Backward(b) => b.clone(),
        other => panic!("{other:?}"),
    };
    let again = fresh.process(&rec.count);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&rec.velocity_estimate), bits(&again.velocity));
    assert_eq!(rec.window, again.window);
}

#[test]
fn a_step_stopped_midway_is_undone() {
    // Every step is 2^16 RK4 sub-steps of a sliding joint; the stop is heard
    // inside the first step of the run (the first `keep_going` of a run
    // comes from inside a step) and that step is undone.
    let mut config = Config::paper();
    config.plant.integrator = IntegratorConfig::Rk4(Rk4Config { substeps: 1 << 16 });
    config.plant.velocity = 1.0;
    let mut sim = Simulation::from_config(&config).unwrap();
    sim.run(2).unwrap();
    let mut twin = sim.clone();
    let mut asked = 0;
    let failure = sim
        .run_with(3, Recording::All, &mut || {
            asked += 1;
            false
        })
        .unwrap_err();
    assert_eq!(asked, 1);
    assert!(
        matches!(failure.error, CoreError::Interrupted { done: 0, .. }),
        "{}",
        failure.error
    );
    assert_eq!(failure.output.summary.steps, 0);
    assert_eq!(sim.step_index(), 2);
    assert_eq!(sim.run(2).unwrap(), twin.run(2).unwrap());
    // A step that can not stop midway runs whole: the first `keep_going` of
    // the run comes after it.
    let mut short = Simulation::paper_rk4(4095).unwrap();
    let mut asked = 0;
    let failure = short
        .run_with(3, Recording::None, &mut || {
            asked += 1;
            false
        })
        .unwrap_err();
    assert_eq!((asked, short.step_index()), (1, 1));
    assert!(matches!(
        failure.error,
        CoreError::Interrupted { done: 1, .. }
    ));
}

#[test]
fn a_sample_instant_is_shown_without_the_products_rounding_noise() {
    assert_eq!(super::seconds_shown(412.0 * 1e-3), "0.412"); // 0.41200000000000003
    assert_eq!(super::seconds_shown(0.0), "0");
    assert_eq!(super::seconds_shown(100.0), "100");
    assert_eq!(super::seconds_shown(2.5e-4), "0.00025");
    assert_eq!(super::seconds_shown(1.000_000_000_4), "1");
    assert_eq!(super::seconds_shown(1.234_567_891), "1.234567891");
}

/// The loop written out with a queue of `d` torques: the records' torque is
/// the one computed `d` samples earlier (zero before the first arrives).
#[test]
fn a_delayed_drive_applies_each_torque_d_samples_later() {
    let config = Config::paper();
    for d in [1usize, 3] {
        let mut sim = Simulation::from_config(&config)
            .unwrap()
            .with_delay(d as i64)
            .unwrap();
        assert_eq!(sim.delay_steps(), d);
        let parts = config.build().unwrap();
        let (encoder, mut estimator, mut controller, mut plant, reference, period) = (
            parts.encoder,
            parts.estimator,
            parts.controller,
            parts.plant,
            parts.reference,
            parts.period,
        );
        let mut origin = None;
        let mut queue = VecDeque::new();
        let mut moved = false;
        // 300 steps: with a delay, Table 2's loop chatters into a Zeno-like
        // stop later on (at 0.367 s for one of these delays), not this test's point.
        for k in 0..300u64 {
            let record = sim.step().unwrap();
            let t = k as f64 * period;
            let count = encoder.count_in_range(plant.position()).unwrap();
            let theta = count as f64 * encoder.resolution();
            let v = estimator.update_sample(&Sample {
                count,
                edge_time: None,
            });
            let r = match &reference {
                AnyReference::Cosine(c) => c.at_from(t, &mut origin),
                other => other.at(t),
            };
            queue.push_back(controller.update(theta, v, &r));
            let applied = if queue.len() > d {
                queue.pop_front().unwrap()
            } else {
                0.0
            };
            assert_eq!(
                record.torque.to_bits(),
                applied.to_bits(),
                "d = {d}, k = {k}"
            );
            assert_eq!(record.position.to_bits(), plant.position().to_bits());
            moved |= applied != 0.0;
            plant.step_in_loop(applied, period).unwrap();
        }
        assert!(moved);
    }
}

/// A step that may stop midway but fails for its own reason reports that
/// failure: only a stop that was heard is turned into an interruption.
#[test]
fn a_long_step_that_fails_reports_its_own_error() {
    let mut config = Config::paper();
    config.plant.integrator = IntegratorConfig::Rk4(Rk4Config {
        substeps: crate::chunks::INSIDE_EVERY as i64,
    });
    config.plant.velocity = 1e14; // the first step leaves the encoder's range
    let mut sim = Simulation::from_config(&config).unwrap();
    assert!(sim.plant.stops_midway());
    let failure = sim.run_with(3, Recording::All, &mut || true).unwrap_err();
    assert!(
        failure
            .error
            .to_string()
            .contains("left the encoder's range"),
        "{}",
        failure.error
    );
    assert_eq!(failure.output.summary.steps, 1);
}

/// A torque that is not finite (here from an error pole of 1e200, whose
/// square overflows) fails the step that computes it, under a delay too: it
/// is never queued to fail `d` samples later.
#[test]
fn a_non_finite_torque_fails_where_it_is_computed_under_a_delay() {
    for delay in [0i64, 2] {
        let enc = Encoder::ideal(1000).unwrap();
        let est = Euler::new(enc.resolution(), 1e-3).unwrap();
        let plant = build_plant(1.0, FrictionParams::paper(), plant_config()).unwrap();
        let mut sim = Simulation::new(
            enc,
            AnyEstimator::Euler(est),
            AnyController::Pd(PdController::new(1.0, 1e200, None).unwrap()),
            plant,
            AnyReference::Ramp(RampReference::new(0.0, 1.0).unwrap()),
            1e-3,
        )
        .unwrap()
        .with_delay(delay)
        .unwrap();
        let e = sim.step().unwrap_err();
        assert!(
            e.to_string().contains("non-finite torque"),
            "delay {delay}: {e}"
        );
        assert_eq!(sim.step_index(), 0);
    }
}

#[test]
fn a_run_into_one_block_keeps_what_a_run_into_columns_keeps() {
    // The same run, its records kept in columns and in one block: the same
    // records and summary, to the bit, recording all, every 7th or none;
    // and so for a run interrupted after its first chunk and for one that
    // fails midway (what each completed).
    for recording in [Recording::All, Recording::Every(7), Recording::None] {
        let (mut a, mut b) = (paper(), paper());
        let columns = a.run_with(3000, recording, &mut || true).unwrap();
        let block = b.run_with_block(3000, recording, &mut || true).unwrap();
        assert_eq!(block.records.to_records(), columns.records);
        assert_eq!(block.summary, columns.summary);
    }
    let (mut a, mut b) = (paper(), paper());
    let columns = a.run_with(5000, Recording::All, &mut || false).unwrap_err();
    let block = b
        .run_with_block(5000, Recording::All, &mut || false)
        .unwrap_err();
    assert!(matches!(block.error, CoreError::Interrupted { .. }));
    assert!(block.output.records.steps > 0 && block.output.records.steps < 5000);
    assert_eq!(block.output.records.to_records(), columns.output.records);
    let unstable = || {
        let mut c = Config::paper();
        if let crate::config::ControllerConfig::Decomposition(d) = &mut c.controller {
            d.error_pole = 1e6;
        }
        c.plant.integrator = IntegratorConfig::Rk4(Rk4Config { substeps: 10 });
        Simulation::from_config(&c).unwrap()
    };
    let columns = unstable()
        .run_with(200, Recording::All, &mut || true)
        .unwrap_err();
    let block = unstable()
        .run_with_block(200, Recording::All, &mut || true)
        .unwrap_err();
    assert_eq!(block.error, columns.error);
    assert!(block.output.records.steps > 0 && block.output.records.steps < 200);
    assert_eq!(block.output.records.to_records(), columns.output.records);
    assert_eq!(block.output.summary, columns.output.summary);
}

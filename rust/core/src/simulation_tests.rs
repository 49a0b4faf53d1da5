//! Unit tests of `simulation.rs`.

use super::*;
use crate::controllers::PdController;
use crate::estimators::Euler;
use crate::friction::FrictionParams;
use crate::plant::PlantOptions;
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
    let plant = Plant::new(1.0, FrictionParams::paper(), PlantOptions::default()).unwrap();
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

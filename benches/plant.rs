//! Cost of one plant step (dt = 1 ms), in ns per step (divan prints time per
//! iteration; one iteration is one `step`), per integrator: the default
//! Taylor series (`taylor`) and RK4 on 3, 5 and 10 sub-steps (`rk4/N`).
//!
//! * `sliding` — steady sliding at 0.5 rad/s (torque = friction there), paper
//!   friction and ripple: every sub-step pays the RK4 stages (exp and sin).
//! * `sliding_slow_no_ripple` — steady creep at 5e-3 rad/s (below the Stribeck
//!   peak), the paper's slow-motion regime; without the ripple, whose hills
//!   would stop the creep.
//! * `stuck` — 5 N m at rest, below breakaway.
//! * `reversal` — from 1e-3 rad/s under -20 N m: the velocity crosses zero
//!   inside the step, the stop is located and the joint slips back (includes
//!   one `set_state` per iteration to start each step moving forward again).
//! * `flexible_*` — the same with the paper's flexible mode.
//!
//! Run with `cargo bench --bench plant`; `benches/c_reference/run.sh` times the
//! straightforward C loop doing the same arithmetic as `sliding`.

use divan::{black_box, Bencher};
use encoder_ctrl::config::{IntegratorConfig, PlantConfig, Rk4Config};
use encoder_ctrl::friction::{friction_torque, FrictionParams, Ripple};
use encoder_ctrl::plant::{FlexibleMode, Plant};
use encoder_ctrl::preset;

const DT: f64 = preset::PERIOD;
const SUBSTEPS: &[&str] = &["taylor", "rk4/3", "rk4/5", "rk4/10"];

fn main() {
    divan::main();
}

/// The paper's plant section (without its ripple) with the integrator of a
/// label: `taylor` or `rk4/N`.
fn options(integrator: &str) -> PlantConfig {
    let integrator = match integrator.split_once('/') {
        Some((_, n)) => IntegratorConfig::Rk4(Rk4Config {
            substeps: n.parse().unwrap(),
        }),
        None => IntegratorConfig::default(),
    };
    PlantConfig {
        ripple_amplitude: Some(0.0),
        integrator,
        ..PlantConfig::default()
    }
}

fn plant(velocity: f64, integrator: &str, flexible: Option<FlexibleMode>) -> Plant {
    let ripple = Ripple::paper();
    PlantConfig {
        ripple_amplitude: Some(ripple.amplitude()),
        ripple_period: ripple.period(),
        ripple_phase: ripple.phase(),
        velocity,
        flexible: flexible.map(|f| f.config()),
        ..options(integrator)
    }
    .build("")
    .unwrap()
}

/// Torque that holds steady sliding at `v` (ripple averaged out).
fn steady_torque(v: f64) -> f64 {
    friction_torque(v, 0.0, &FrictionParams::paper(), &Ripple::none())
}

fn run_steady(b: Bencher, v: f64, integrator: &str, flexible: Option<FlexibleMode>) {
    let mut p = plant(v, integrator, flexible);
    let tau = steady_torque(v);
    b.bench_local(move || {
        p.step(black_box(tau), DT).unwrap();
        p.position()
    });
}

#[divan::bench(args = SUBSTEPS)]
fn sliding(b: Bencher, integrator: &str) {
    run_steady(b, 0.5, integrator, None);
}

#[divan::bench(args = SUBSTEPS)]
fn sliding_slow_no_ripple(b: Bencher, integrator: &str) {
    let mut p = PlantConfig {
        velocity: 5e-3,
        ..options(integrator)
    }
    .build("")
    .unwrap();
    let tau = steady_torque(5e-3);
    b.bench_local(move || {
        p.step(black_box(tau), DT).unwrap();
        p.position()
    });
}

#[divan::bench(args = SUBSTEPS)]
fn stuck(b: Bencher, integrator: &str) {
    let mut p = plant(0.0, integrator, None);
    b.bench_local(move || {
        p.step(black_box(5.0), DT).unwrap();
        p.position()
    });
}

#[divan::bench(args = SUBSTEPS)]
fn reversal(b: Bencher, integrator: &str) {
    let mut p = plant(1e-3, integrator, None);
    b.bench_local(move || {
        p.set_state(0.0, 1e-3).unwrap();
        p.step(black_box(-20.0), DT).unwrap();
        p.velocity()
    });
}

/// `set_state` alone, to subtract from `reversal`.
#[divan::bench]
fn set_state_only(b: Bencher) {
    let mut p = plant(1e-3, "rk4/10", None);
    b.bench_local(move || {
        p.set_state(black_box(0.0), 1e-3).unwrap();
        p.velocity()
    });
}

#[divan::bench(args = ["taylor", "rk4/10"])]
fn flexible_sliding(b: Bencher, integrator: &str) {
    run_steady(b, 0.5, integrator, Some(FlexibleMode::paper()));
}

#[divan::bench(args = ["taylor", "rk4/10"])]
fn flexible_stuck(b: Bencher, integrator: &str) {
    // The link rings (and decays) against the stuck motor side.
    let mut p = plant(0.01, integrator, Some(FlexibleMode::paper()));
    b.bench_local(move || {
        p.step(black_box(0.0), DT).unwrap();
        p.link_position()
    });
}

/// 10^6 steps of a 10 N m, 1 Hz sinusoid (stick, slip and reversals): the
/// Rust side of the Python `simulate()` target.
#[divan::bench(sample_count = 5, sample_size = 1, args = ["taylor", "rk4/10"])]
fn simulate_sinusoid_1e6(b: Bencher, integrator: &str) {
    let torques: Vec<f64> = (0..1_000_000)
        .map(|k| 10.0 * (std::f64::consts::TAU * k as f64 * DT).sin())
        .collect();
    b.bench_local(|| {
        let mut p = plant(0.0, integrator, None);
        p.simulate(black_box(&torques), DT).unwrap()
    });
}

/// LuGre friction (Table 1, `sigma0` 1e5, default damping) with the
/// default Taylor tolerance, which bounds the local error of its RODAS4
/// integrator.
mod lugre {
    use super::*;
    use encoder_ctrl::config::{FrictionConfig, LuGreFrictionConfig};

    fn lugre_plant(velocity: f64, flexible: Option<FlexibleMode>) -> Plant {
        PlantConfig {
            friction: FrictionConfig::LuGre(LuGreFrictionConfig::default()),
            velocity,
            flexible: flexible.map(|f| f.config()),
            ..PlantConfig::default()
        }
        .build("")
        .unwrap()
    }

    /// Settled presliding: 5 N m at rest, below breakaway (the static
    /// plant's `stuck`).
    #[divan::bench]
    fn presliding_hold(b: Bencher) {
        let mut p = lugre_plant(0.0, None);
        for _ in 0..2000 {
            p.step(5.0, DT).unwrap();
        }
        b.bench_local(move || {
            p.step(black_box(5.0), DT).unwrap();
            p.position()
        });
    }

    /// Steady sliding at 0.5 rad/s (the static plant's `sliding`, no ripple).
    #[divan::bench]
    fn sliding(b: Bencher) {
        let mut p = lugre_plant(0.5, None);
        let tau = steady_torque(0.5);
        for _ in 0..2000 {
            p.step(tau, DT).unwrap();
        }
        b.bench_local(move || {
            p.step(black_box(tau), DT).unwrap();
            p.position()
        });
    }

    /// 10^5 steps of a 10 N m, 1 Hz sinusoid (presliding, breakaway,
    /// sliding and reversals), per step: divide by 10^5.
    #[divan::bench(sample_count = 5, sample_size = 1)]
    fn simulate_sinusoid_1e5(b: Bencher) {
        let torques: Vec<f64> = (0..100_000)
            .map(|k| 10.0 * (std::f64::consts::TAU * k as f64 * DT).sin())
            .collect();
        b.bench_local(|| {
            let mut p = lugre_plant(0.0, None);
            p.simulate(black_box(&torques), DT).unwrap()
        });
    }
}

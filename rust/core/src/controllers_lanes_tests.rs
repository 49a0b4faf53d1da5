//! The laws side by side against each law alone, to the bit.

use super::*;
use crate::config::controller::DecompositionConfig;
use crate::controllers::Controller;
use crate::friction::FrictionParams;
use crate::plant::tests::Numbers;

/// A law of random gains and model (its torque limit, if any, small enough
/// to clip), with the adaptive and robust switches given.
fn law(rng: &mut Numbers, adaptive: bool, robust: bool) -> DecompositionController {
    let nominal = FrictionParams::new(
        rng.log(0.01, 10.0),
        rng.log(0.01, 5.0),
        rng.log(0.01, 5.0),
        rng.log(1.0, 1e4),
    )
    .unwrap();
    let gains = DecompositionConfig {
        error_pole: rng.log(1.0, 1e3),
        adaptation_gain: rng.log(1e-3, 1e3),
        boundary_layer: rng.log(1e-3, 1.0),
        param_boundary_layers: std::array::from_fn(|_| rng.log(1e-3, 1.0)),
        nonparametric_bound: rng.log(1e-3, 10.0),
        param_variation_bounds: Some(std::array::from_fn(|_| rng.log(1e-3, 10.0))),
        torque_limit: (rng.next() < 0.5).then(|| rng.log(0.1, 10.0)),
        adaptive,
        robust,
        ..DecompositionConfig::default()
    };
    DecompositionController::new(rng.log(1e-3, 10.0), nominal, rng.log(1e-4, 1e-2), gains).unwrap()
}

/// One step's inputs for a lane: a velocity that often repeats or is a
/// signed zero, positions and references that put the saturations on
/// either side of their boundary layers.
fn inputs(rng: &mut Numbers, last_velocity: f64) -> (f64, f64, RefSample) {
    let u = rng.next();
    let velocity = if u < 0.3 {
        last_velocity
    } else if u < 0.4 {
        0.0
    } else if u < 0.45 {
        -0.0
    } else {
        (2.0 * rng.next() - 1.0) * rng.log(1e-5, 1.0)
    };
    let position = (2.0 * rng.next() - 1.0) * rng.log(1e-7, 1e-1);
    let reference = RefSample {
        position: (2.0 * rng.next() - 1.0) * 1e-2,
        velocity: (2.0 * rng.next() - 1.0) * 1e-2,
        acceleration: (2.0 * rng.next() - 1.0),
    };
    (position, velocity, reference)
}

/// [`DecompositionLanes::update`] compiled for AVX2 where the CPU has it,
/// as the batch's pack compiles it (else the baseline body).
fn update_as_the_pack_compiles_it(
    lanes: &mut DecompositionLanes<4>,
    inputs: &LawInputs<4>,
) -> [f64; 4] {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[target_feature(enable = "avx2")]
        fn avx2(lanes: &mut DecompositionLanes<4>, inputs: &LawInputs<4>) -> [f64; 4] {
            lanes.update(inputs)
        }
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { avx2(lanes, inputs) };
    }
    lanes.update(inputs)
}

/// `steps` updates of four lanes (lane 2 without a law, lane 3 a law
/// whose switches differ from the first's, so left out) against each law
/// alone, through the CPU's body (`avx`) or the baseline one.
fn check(seed: u64, adaptive: bool, robust: bool, avx: bool) {
    let mut rng = Numbers(seed);
    let mut alone = [
        law(&mut rng, adaptive, robust),
        law(&mut rng, adaptive, robust),
        law(&mut rng, adaptive, robust),
        law(&mut rng, !adaptive, robust),
    ];
    let mut lanes =
        DecompositionLanes::<4>::of([Some(&alone[0]), Some(&alone[1]), None, Some(&alone[3])])
            .unwrap();
    assert_eq!(
        [0, 1, 2, 3].map(|l| lanes.holds(l)),
        [true, true, false, false]
    );
    let mut inputs_now = LawInputs::<4>::default();
    let mut velocity = [0.0; 4];
    for step in 0..3000 {
        let mut want = [0.0; 4];
        // After step 1500 lane 1's run has ended: it goes on from its last
        // inputs, unread, while lane 0 goes on.
        let moving: &[usize] = if step > 1500 { &[0] } else { &[0, 1] };
        for &l in moving {
            let (q, v, r) = inputs(&mut rng, velocity[l]);
            velocity[l] = v;
            inputs_now.set(l, q, v, &r);
            want[l] = alone[l].update(q, v, &r);
        }
        let got = if avx {
            update_as_the_pack_compiles_it(&mut lanes, &inputs_now)
        } else {
            lanes.update(&inputs_now)
        };
        for &l in moving {
            assert_eq!(
                got[l].to_bits(),
                want[l].to_bits(),
                "seed {seed}, step {step}, lane {l}: {} vs {}",
                got[l],
                want[l]
            );
        }
    }
}

#[test]
fn the_laws_side_by_side_give_each_laws_torques_to_the_bit() {
    for (seed, adaptive, robust) in [
        (1, true, true),
        (2, true, false),
        (3, false, true),
        (4, false, false),
        (5, true, true),
    ] {
        check(seed, adaptive, robust, true);
        check(seed, adaptive, robust, false);
    }
}

#[test]
fn the_paper_law_side_by_side_at_and_beside_the_boundary_layer() {
    // r = edot exactly (no position error): at |r| = eps, and one ulp
    // inside and outside it, in each lane as the kernel gives it alone
    // (at eps itself both of the saturation's cases give 1).
    let c = DecompositionController::paper();
    let mut lanes = DecompositionLanes::<4>::of([Some(&c), Some(&c), Some(&c), Some(&c)]).unwrap();
    let eps = c.gains().boundary_layer;
    let mut alone = [c.clone(), c.clone(), c.clone(), c.clone()];
    let mut inputs = LawInputs::<4>::default();
    let reference = RefSample {
        position: 0.0,
        velocity: 0.0,
        acceleration: 0.0,
    };
    let below = f64::from_bits(eps.to_bits() - 1);
    let above = f64::from_bits(eps.to_bits() + 1);
    let velocities = [eps, -eps, below, -above];
    for (l, v) in velocities.into_iter().enumerate() {
        inputs.set(l, 0.0, v, &reference);
    }
    let got = update_as_the_pack_compiles_it(&mut lanes, &inputs);
    for l in 0..4 {
        let want = alone[l].update(0.0, velocities[l], &reference);
        assert_eq!(got[l].to_bits(), want.to_bits(), "lane {l}");
    }
}

#[test]
fn no_law_in_any_lane_gives_no_lanes() {
    assert!(DecompositionLanes::<4>::of([None, None, None, None]).is_none());
}

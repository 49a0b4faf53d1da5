//! Tests of `step_lanes`: every lane is stepped bit for bit as
//! `Plant::step` steps it alone, whatever the other lanes hold.

use super::*;
use crate::config::{
    Config, FlexibleConfig, FrictionConfig, IntegratorConfig, LuGreFrictionConfig, Rk4Config,
    StaticFrictionConfig, TaylorConfig,
};
use crate::plant::tests::Numbers;

/// The plant of the paper's configuration as `edit` changes it.
fn plant(edit: impl FnOnce(&mut Config)) -> Plant {
    let mut c = Config::paper();
    edit(&mut c);
    c.build().unwrap().plant
}

/// A joint unlike the paper's: 0.01 kg m^2, about 0.1 N m of friction.
fn small_joint(c: &mut Config) {
    c.plant.inertia = 0.01;
    c.plant.friction = FrictionConfig::Static(StaticFrictionConfig {
        viscous: 0.01,
        coulomb: 0.08,
        r#static: 0.04,
        stribeck: 50.0,
    });
}

/// Everything of a plant's state, to the bit (`Debug` of the floats gives
/// their shortest round trip: distinct bits, distinct text).
fn bits(p: &Plant) -> String {
    format!("{:?} applied {:?}", p.state, p.applied.to_bits())
}

/// A torque sequence of `n` steps around the breakaway `breakaway` [N m]:
/// a random walk that reverses, holds (sticks) and pushes past the
/// breakaway (slips), so that the periods cover stick, slip, stops
/// inside a period and reversals.
fn torques(seed: u64, n: usize, breakaway: f64) -> Vec<f64> {
    let mut rng = Numbers(seed);
    let mut tau = 0.0;
    (0..n)
        .map(|_| {
            let u = rng.next();
            tau = if u < 0.02 {
                // A jump anywhere within twice the breakaway.
                breakaway * (4.0 * rng.next() - 2.0)
            } else if u < 0.2 {
                tau
            } else {
                (tau + 0.05 * breakaway * (2.0 * rng.next() - 1.0))
                    .clamp(-2.0 * breakaway, 2.0 * breakaway)
            };
            tau
        })
        .collect()
}

/// Step `plants` together for every step of `torques[l]` (lane `l`'s; a
/// `None` plant is a `None` lane), each lane against a copy stepped alone
/// by `Plant::step`; every state and error must agree to the bit. Returns
/// the number of lane steps that slid (neither stuck all period nor
/// failed), stops found, and steps failed.
#[allow(clippy::needless_range_loop)]
fn agree<const K: usize>(
    mut plants: [Option<Plant>; K],
    torques: [Vec<f64>; K],
    dt: [f64; K],
    unchecked: bool,
) -> (usize, usize, usize) {
    let mut alone: [Option<Plant>; K] = plants.clone();
    let mut scratch = LaneScratch::<K>::new();
    let n = torques.iter().map(Vec::len).max().unwrap();
    let (mut slid, mut stops, mut failed) = (0, 0, 0);
    for k in 0..n {
        let mut expected: [Option<String>; K] = std::array::from_fn(|_| None);
        for l in 0..K {
            if let Some(p) = &mut alone[l] {
                let was_moving = p.velocity() != 0.0;
                if let Err(e) = p.step(torques[l][k], dt[l]) {
                    expected[l] = Some(e.to_string());
                    failed += 1;
                } else if p.velocity() != 0.0 {
                    slid += 1;
                } else if was_moving {
                    stops += 1;
                }
            }
        }
        let mut errors: [Option<CoreError>; K] = std::array::from_fn(|_| None);
        let mut it = plants.iter_mut().enumerate();
        let lanes = std::array::from_fn(|_| {
            let (l, p) = it.next().unwrap();
            p.as_mut().map(|p| (p, torques[l][k], dt[l]))
        });
        if unchecked {
            // One scratch for the whole run: each step over what the last left.
            step_lanes_in_loop(lanes, &mut errors, &mut scratch);
        } else {
            step_lanes(lanes, &mut errors);
        }
        for l in 0..K {
            assert_eq!(
                errors[l].as_ref().map(|e| e.to_string()),
                expected[l],
                "lane {l}, step {k}"
            );
            match (&plants[l], &alone[l]) {
                (Some(a), Some(b)) => assert_eq!(bits(a), bits(b), "lane {l}, step {k}"),
                (None, None) => {}
                _ => unreachable!(),
            }
        }
    }
    (slid, stops, failed)
}

#[test]
fn each_lane_is_stepped_as_it_is_alone() {
    // Four different joints side by side, each with its own torques: the
    // paper's (ripple and Stribeck), without ripple, without static
    // friction, and a small joint at 4 kHz.
    let plants = [
        Some(plant(|_| {})),
        Some(plant(|c| c.plant.ripple_amplitude = Some(0.0))),
        Some(plant(|c| {
            c.plant.friction = FrictionConfig::Static(StaticFrictionConfig {
                r#static: 0.0,
                ..Default::default()
            });
        })),
        Some(plant(small_joint)),
    ];
    let n = 6000;
    let t = [
        torques(1, n, 7.9),
        torques(2, n, 7.9),
        torques(3, n, 5.0),
        torques(4, n, 0.12),
    ];
    for unchecked in [false, true] {
        let (slid, stops, failed) = agree(
            plants.clone(),
            t.clone(),
            [1e-3, 1e-3, 1e-3, 2.5e-4],
            unchecked,
        );
        // The torques exercised every path: sliding periods, stops inside
        // a period (the lanes' event path), and no failure.
        assert!(slid > n, "{slid}");
        assert!(stops > 50, "{stops}");
        assert_eq!(failed, 0);
    }
}

#[test]
fn identical_lanes_and_the_closed_loops_torques() {
    // The paper's closed loop's own torques in all four lanes (the lanes
    // then agree on every order and stop), and shifted copies of them.
    let c = Config::paper();
    let rec = crate::simulation::Simulation::from_config(&c)
        .unwrap()
        .run(8000)
        .unwrap();
    let shifted = |by: usize| -> Vec<f64> {
        rec.torque
            .iter()
            .cycle()
            .skip(by)
            .take(rec.torque.len())
            .copied()
            .collect()
    };
    let p = plant(|_| {});
    LANE_PATHS.with(|c| c.set([0; 3]));
    let (slid, stops, _) = agree(
        [
            Some(p.clone()),
            Some(p.clone()),
            Some(p.clone()),
            Some(p.clone()),
        ],
        [
            rec.torque.clone(),
            rec.torque.clone(),
            shifted(1),
            shifted(977),
        ],
        [1e-3; 4],
        false,
    );
    assert!(slid > 4 * 4000 && stops > 4 * 100, "{slid} {stops}");
    // The fast way is the one taken: of the periods that slide, most end
    // in the lanes; the continuation takes those that may stop, and alone
    // go those whose fast expansion is not accepted. A lane sent the slow
    // way gives the same bits, so only this count shows the fast path
    // working (measured: 91.5 %, 7.9 % and 0.7 %).
    // The torques are fixed, so the counts are this code's own: 19706,
    // 1693 and 142 of 21541 when measured; each is held within a few
    // percent of that (a change that sends lanes another way, more or
    // fewer, moves them further).
    let [fast, continued, alone] = LANE_PATHS.with(|c| c.get());
    println!("lane paths: fast {fast}, continued {continued}, alone {alone}");
    assert_eq!(fast + continued + alone, 21541);
    assert!((19500..=19900).contains(&fast), "{fast}");
    assert!((1600..=1800).contains(&continued), "{continued}");
    assert!((120..=165).contains(&alone), "{alone}");
}

#[test]
fn lanes_not_ready_or_left_out_are_stepped_alone() {
    // RK4, LuGre, a flexible mode and a torque loop go alone; a `None`
    // lane is left out; a Taylor lane with a looser tolerance rides along.
    let rk4 = plant(|c| c.plant.integrator = IntegratorConfig::Rk4(Rk4Config { substeps: 10 }));
    let lugre = plant(|c| c.plant.friction = FrictionConfig::LuGre(LuGreFrictionConfig::default()));
    let flexible = plant(|c| c.plant.flexible = Some(FlexibleConfig::default()));
    let torque_loop = plant(|c| c.plant.torque_bandwidth_hz = Some(300.0));
    let loose = plant(|c| {
        c.plant.integrator = IntegratorConfig::Taylor(TaylorConfig {
            tolerance: Some(1e-9),
        })
    });
    for p in [&rk4, &lugre, &flexible, &torque_loop] {
        assert!(!p.lane_ready());
    }
    assert!(loose.lane_ready() && plant(|_| {}).lane_ready());
    let n = 1500;
    agree(
        [Some(rk4), Some(lugre), None, Some(loose.clone())],
        [
            torques(5, n, 7.9),
            torques(6, n, 7.9),
            vec![],
            torques(7, n, 7.9),
        ],
        [1e-3; 4],
        false,
    );
    agree(
        [Some(flexible), Some(torque_loop), Some(loose), None],
        [
            torques(8, n, 7.9),
            torques(9, n, 7.9),
            torques(10, n, 7.9),
            vec![],
        ],
        [1e-3; 4],
        false,
    );
}

#[test]
fn a_failing_or_refused_lane_keeps_its_plant_and_gets_its_error() {
    // A torque far past what the state can hold (the velocity overflows)
    // fails its lane only, with the error `Plant::step` gives, the plant
    // as it was; a non-finite torque and a bad period are refused.
    let p = plant(|_| {});
    let mut t = [
        torques(11, 50, 7.9),
        torques(12, 50, 7.9),
        torques(13, 50, 7.9),
        torques(14, 50, 7.9),
    ];
    t[1][20] = 1e308;
    t[1][21] = 1e308;
    t[2][30] = f64::NAN;
    t[3][40] = f64::INFINITY;
    let (_, _, failed) = agree(
        [
            Some(p.clone()),
            Some(p.clone()),
            Some(p.clone()),
            Some(p.clone()),
        ],
        t,
        [1e-3; 4],
        false,
    );
    assert!(failed >= 3, "{failed}");
    let (_, _, failed) = agree(
        [Some(p.clone()), Some(p.clone()), None, None],
        [torques(15, 3, 7.9), torques(16, 3, 7.9), vec![], vec![]],
        [1e-3, -1.0, 0.0, 0.0],
        false,
    );
    assert_eq!(failed, 3);
}

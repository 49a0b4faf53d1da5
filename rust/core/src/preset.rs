//! The paper preset (SPEC section 7): the single source of truth for every
//! default that reproduces section 4 of Liu, Goldenberg & Zhang (2004).
//!
//! Values the paper gives are used as given; the others are this project's
//! documented choices. Python reads these constants through
//! `encoder_ctrl.preset`; nothing else in the project repeats the numbers.

/// Encoder pulses per revolution `N` (paper, section 4).
pub const PULSES_PER_REV: u64 = 1_024_000;
/// Sampling period `T` [s] (paper: 1 kHz loop).
pub const PERIOD: f64 = 1e-3;

/// Table 1: inertia `M` [kg m^2].
pub const INERTIA: f64 = 0.76;
/// Table 1: static (breakaway excess) friction `Fs` [N m].
pub const STATIC_FRICTION: f64 = 5.27;
/// Table 1: Coulomb friction `Fc` [N m].
pub const COULOMB_FRICTION: f64 = 2.64;
/// Table 1: viscous friction `B` [N m s/rad].
pub const VISCOUS_FRICTION: f64 = 3.67;
/// Table 1: Stribeck shape `Ft` [s^2/rad^2].
pub const STRIBECK: f64 = 40.0;

/// Table 2: error pole `lambda` [1/s].
pub const ERROR_POLE: f64 = 200.0;
/// Table 2: adaptation gain `kappa`.
pub const ADAPTATION_GAIN: f64 = 160.0;
/// Table 2: boundary layer `eps` of the non-parametric robust term.
pub const BOUNDARY_LAYER: f64 = 0.1;
/// Table 2: boundary layers `eps_p1..4` of the parametric robust terms.
pub const PARAM_BOUNDARY_LAYERS: [f64; 4] = [0.05, 0.05, 0.05, 0.05];
/// Project choice: non-parametric bound `rho` [N m].
pub const NONPARAMETRIC_BOUND: f64 = 1.0;
/// Project choice: variation bounds `rho_1..4`, 10 % of the nominal
/// magnitudes of `B, Fc, Fs, Ft`.
pub const PARAM_VARIATION_BOUNDS: [f64; 4] = [
    0.1 * VISCOUS_FRICTION,
    0.1 * COULOMB_FRICTION,
    0.1 * STATIC_FRICTION,
    0.1 * STRIBECK,
];

/// Reference amplitude `A` [rad] of `q_ref = A (1 - cos(w t))` (section 4).
pub const REFERENCE_AMPLITUDE: f64 = 0.003;
/// Reference angular frequency `w` [rad/s].
pub const REFERENCE_ANGULAR_FREQUENCY: f64 = 0.5 * std::f64::consts::PI;
/// Experiment duration [s] (two periods of the reference).
pub const DURATION: f64 = 8.0;

/// Project choice: estimator pulses `s` (relative accuracy `r = 2 %`).
pub const MIN_PULSES: u64 = 100;
/// Project choice: relative accuracy `r` matching [`MIN_PULSES`].
pub const REL_ACCURACY: f64 = 0.02;
/// Project choice: largest backward window `m` [steps].
pub const MAX_STEPS: usize = 200;

/// Project choice: position-dependent friction amplitude `w` [N m].
pub const RIPPLE_AMPLITUDE: f64 = 0.1;
/// Project choice: position-dependent friction spatial period `L` [rad].
pub const RIPPLE_PERIOD: f64 = 1e-3;
/// Project choice: position-dependent friction phase `phi` [rad].
pub const RIPPLE_PHASE: f64 = 0.0;

/// Project choice: encoder edge phase (ideal encoder).
pub const ENCODER_PHASE: f64 = 0.0;
/// Project choice: encoder edge tolerance (ideal encoder).
pub const EDGE_TOLERANCE: f64 = 0.0;

/// RK4 sub-steps per control period: 5.
///
/// SPEC section 7 lists 10; the plant issue asks for the cheapest setting
/// that still agrees with the high-accuracy reference to 1e-3 encoder count,
/// and that is 5 (3 for a rigid joint, 5 with the flexible mode; 4 misses
/// with 2e-3 count). In the paper's closed loop 5 and 10 give the same
/// counts at every step (positions within 7e-8 count). Benchmarks run both.
pub const SUBSTEPS: usize = 5;

/// Project choice (vibration experiment only): link fraction `beta`.
pub const LINK_FRACTION: f64 = 0.5;
/// Project choice: locked-rotor frequency `f` [Hz].
pub const FLEX_FREQUENCY_HZ: f64 = 80.0;
/// Project choice: damping ratio `zeta`.
pub const FLEX_DAMPING_RATIO: f64 = 0.02;

/// Project choice: drive differentiator cut-off `fc` [Hz].
pub const DIFFERENTIATOR_CUTOFF_HZ: f64 = 100.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variation_bounds_match_spec_table() {
        let spec = [0.367, 0.264, 0.527, 4.0];
        for (a, b) in PARAM_VARIATION_BOUNDS.iter().zip(spec) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn rel_accuracy_matches_min_pulses() {
        assert_eq!((2.0 / REL_ACCURACY).round() as u64, MIN_PULSES);
    }
}

//! The paper preset: the single source of truth for every
//! default that reproduces section 4 of Liu, Goldenberg & Zhang (2004).
//!
//! Values the paper gives are used as given; the others are this project's
//! documented choices, each with its provenance in its doc. The list is
//! written once, in the `preset!` invocation below: it defines the
//! constants and [`entries`], through which Python reads them
//! (`encoder_ctrl.preset.PAPER`, keys in lower case); nothing else in the
//! project repeats the numbers.

/// One preset value.
#[derive(Debug, Clone, PartialEq)]
pub enum PresetValue {
    Float(f64),
    Int(u64),
    Floats(Vec<f64>),
    /// A name (the integrator).
    Str(&'static str),
}

impl From<f64> for PresetValue {
    fn from(v: f64) -> Self {
        PresetValue::Float(v)
    }
}
impl From<u64> for PresetValue {
    fn from(v: u64) -> Self {
        PresetValue::Int(v)
    }
}
impl From<usize> for PresetValue {
    fn from(v: usize) -> Self {
        PresetValue::Int(v as u64)
    }
}
impl From<&'static str> for PresetValue {
    fn from(v: &'static str) -> Self {
        PresetValue::Str(v)
    }
}
impl From<[f64; 4]> for PresetValue {
    fn from(v: [f64; 4]) -> Self {
        PresetValue::Floats(v.to_vec())
    }
}

/// A preset constant: its name, doc (with provenance) and value.
#[derive(Debug, Clone, PartialEq)]
pub struct PresetEntry {
    /// The constant's name, e.g. `PULSES_PER_REV`.
    pub name: &'static str,
    /// Its doc comment.
    pub doc: &'static str,
    pub value: PresetValue,
}

impl PresetEntry {
    /// The name in lower case, as Python's `PAPER` keys it.
    pub fn key(&self) -> String {
        self.name.to_ascii_lowercase()
    }
}

/// Defines each constant once and the table [`entries`] of all of them.
macro_rules! preset {
    ($( $(#[doc = $doc:literal])* $name:ident : $ty:ty = $value:expr; )*) => {
        $( $(#[doc = $doc])* pub const $name: $ty = $value; )*

        /// Every preset constant, in the order of this file.
        pub fn entries() -> Vec<PresetEntry> {
            vec![$(PresetEntry {
                name: stringify!($name),
                doc: crate::config::macros::doc_text!($($doc, "\n"),*),
                value: PresetValue::from($name),
            }),*]
        }
    };
}

preset! {
/// Encoder pulses per revolution `N` (paper, section 4).
PULSES_PER_REV: u64 = 1_024_000;
/// Sampling period `T` \[s\] (paper: 1 kHz loop).
PERIOD: f64 = 1e-3;

/// Table 1: inertia `M` [kg m^2].
INERTIA: f64 = 0.76;
/// Table 1: static (breakaway excess) friction `Fs` [N m].
STATIC_FRICTION: f64 = 5.27;
/// Table 1: Coulomb friction `Fc` [N m].
COULOMB_FRICTION: f64 = 2.64;
/// Table 1: viscous friction `B` [N m s/rad].
VISCOUS_FRICTION: f64 = 3.67;
/// Table 1: Stribeck shape `Ft` [s^2/rad^2].
STRIBECK: f64 = 40.0;

/// Table 2: error pole `lambda` [1/s].
ERROR_POLE: f64 = 200.0;
/// Table 2: adaptation gain `kappa`.
ADAPTATION_GAIN: f64 = 160.0;
/// Table 2: boundary layer `eps` of the non-parametric robust term.
BOUNDARY_LAYER: f64 = 0.1;
/// Table 2: boundary layers `eps_p1..4` of the parametric robust terms.
PARAM_BOUNDARY_LAYERS: [f64; 4] = [0.05, 0.05, 0.05, 0.05];
/// Project choice: non-parametric bound `rho` [N m].
NONPARAMETRIC_BOUND: f64 = 1.0;
/// Project choice: variation bounds `rho_1..4`, 10 % of the nominal
/// magnitudes of `B, Fc, Fs, Ft`.
PARAM_VARIATION_BOUNDS: [f64; 4] = [
    0.1 * VISCOUS_FRICTION,
    0.1 * COULOMB_FRICTION,
    0.1 * STATIC_FRICTION,
    0.1 * STRIBECK,
];

/// Reference amplitude `A` \[rad\] of `q_ref = A (1 - cos(w t))` (section 4).
REFERENCE_AMPLITUDE: f64 = 0.003;
/// Reference angular frequency `w` [rad/s].
REFERENCE_ANGULAR_FREQUENCY: f64 = 0.5 * std::f64::consts::PI;
/// Experiment duration \[s\] (two periods of the reference).
DURATION: f64 = 8.0;

/// Project choice: estimator pulses `s` (relative accuracy `r = 2 %`).
MIN_PULSES: u64 = 100;
/// Project choice: relative accuracy `r` matching [`MIN_PULSES`].
REL_ACCURACY: f64 = 0.02;
/// Project choice: largest backward window `m` \[steps\].
MAX_STEPS: usize = 200;

/// Project choice: position-dependent friction amplitude `w` [N m].
RIPPLE_AMPLITUDE: f64 = 0.1;
/// Project choice: position-dependent friction spatial period `L` \[rad\].
RIPPLE_PERIOD: f64 = 1e-3;
/// Project choice: position-dependent friction phase `phi` \[rad\].
RIPPLE_PHASE: f64 = 0.0;

/// Project choice: encoder edge phase (ideal encoder).
ENCODER_PHASE: f64 = 0.0;
/// Project choice: encoder edge tolerance (ideal encoder).
EDGE_TOLERANCE: f64 = 0.0;

/// Project choice: the plant's integrator, the error-controlled Taylor
/// series (`plant/taylor.rs`).
///
/// The method's discrete-time semantics (docs/method.rst) integrate with
/// classical RK4 on sub-steps; that is the integrator kind `"rk4"` with
/// [`SUBSTEPS`]. The Taylor integrator keeps every other rule of those
/// semantics (exact stick and slip, located sign changes) and is as exact (the paper run's torques open loop: within
/// 1.2e-8 count of the DOP853 reference, RK4 with 10 sub-steps 4.6e-9; every
/// reference case below 2e-5 count) and several times cheaper: one step per
/// period while the motion is smooth. In the paper's closed loop it gives
/// the counts of RK4 with 10 sub-steps at every step.
INTEGRATOR: &str = "taylor";
/// Project choice: local error allowed per Taylor step, 1e-13 rad
/// (1.6e-8 of a count of the paper's encoder).
///
/// With it every DOP853 reference case of the plant (rigid and flexible)
/// and the paper run's torques stay below 2e-5 count (worst:
/// `spring_400_ripple`), and the paper's closed loop gives the counts of RK4
/// with 10 sub-steps at every step. 1e-12 would still keep the cases below
/// 1e-4 count (8.5e-5), 1e-11 below 1e-3 (8.7e-4), but from 1e-12 on the
/// closed loop's counts differ from RK4's at a few hundred steps (metrics
/// within 1e-5); 1e-13 costs about 4 ns per step more than 1e-12
/// (`benches/bench_plant.py --study`).
TOLERANCE: f64 = 1e-13;
/// RK4 sub-steps per control period for the integrator kind `"rk4"`: 10,
/// the value the method's discrete-time semantics fix (docs/method.rst).
///
/// The cheapest count within 1e-3 count of the reference is 3 for a rigid
/// joint and 5 with the flexible mode; the paper run gives 10.28 counts RMS
/// with 5, with 10 and with the Taylor integrator.
SUBSTEPS: usize = 10;

/// Project choice (vibration experiment only): link fraction `beta`.
LINK_FRACTION: f64 = 0.5;
/// Project choice: locked-rotor frequency `f` \[Hz\].
FLEX_FREQUENCY_HZ: f64 = 80.0;
/// Project choice: damping ratio `zeta`.
FLEX_DAMPING_RATIO: f64 = 0.02;

/// Project choice: drive differentiator cut-off `fc` \[Hz\].
DIFFERENTIATOR_CUTOFF_HZ: f64 = 100.0;

/// Project choice: window `n` \[steps\] of the fixed-window difference.
FIXED_WINDOW_STEPS: usize = 3;

/// FOAW noise band `delta` \[counts\]: one count, the quantisation step
/// (the default of the peer estimators' semantics, docs/method.rst).
FOAW_NOISE_BAND: f64 = 1.0;
/// Project choice: Kalman acceleration noise density `q` [rad^2/s^3], with
/// the default `r = R^2/12`: a delay of 18 ms on the paper's slow motion
/// (the delay measure of docs/method.rst), the class of FOAW's 24 ms at `m = 200`,
/// `delta = 1` (`encoder-ctrl compare` sweeps it).
KALMAN_ACCEL_NOISE: f64 = 1e-7;
/// Project choice: tracking-loop bandwidth `f_bw` \[Hz\]: a delay of about
/// 20 ms on the paper's slow motion, as the Kalman default (ODrive and
/// moteus run faster loops on coarser encoders; the limit at 1 kHz is
/// 131.85 Hz).
TRACKING_BANDWIDTH_HZ: f64 = 15.0;
}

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
    fn entries_list_every_constant_once() {
        let e = entries();
        assert_eq!(e.len(), 35);
        assert_eq!(e[0].key(), "pulses_per_rev");
        assert_eq!(e[0].value, PresetValue::Int(PULSES_PER_REV));
        let mut keys: Vec<String> = e.iter().map(PresetEntry::key).collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), e.len());
        assert!(e.iter().all(|x| !x.doc.trim().is_empty()));
    }

    #[test]
    fn rel_accuracy_matches_min_pulses() {
        assert_eq!((2.0 / REL_ACCURACY).round() as u64, MIN_PULSES);
    }
}

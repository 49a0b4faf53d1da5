//! Metrics of a closed-loop run accumulated step by step, in constant
//! memory, whatever is recorded: a run of 10^9 steps that keeps no record
//! still reports every metric over all its steps. It is the one source of
//! `SimResult.metrics()` and of the batch's metrics, and counts the steps
//! with the backward difference's window at its cap `m` (Python's
//! `WindowAtCapWarning`).
//!
//! Sums of squares use Neumaier's compensated summation, so a long run's
//! RMS does not drift with its length (a plain running sum of 10^9 terms
//! loses about 9 digits in the worst case; the compensated one stays within
//! a few ulps of the exact sum).

use crate::error::{CoreError, CoreResult};
use crate::lanes;
use crate::records::{Records, StepRecord};

/// A compensated running sum (Neumaier).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sum {
    sum: f64,
    compensation: f64,
}

impl Sum {
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.compensation += (self.sum - t) + x;
        } else {
            self.compensation += (x - t) + self.sum;
        }
        self.sum = t;
    }

    /// [`Sum::add`] of `x[l]` to `sums[l]` in each lane: both of its cases
    /// formed and one chosen, so that it runs across lanes; the same
    /// operations, so the same bits.
    #[inline(always)]
    fn add_lanes<const K: usize>(sums: &mut [f64; K], compensations: &mut [f64; K], x: [f64; K]) {
        let s = *sums;
        let t = lanes::add(s, x);
        let big = lanes::add(lanes::sub(s, t), x);
        let small = lanes::add(lanes::sub(x, t), s);
        let sum_bigger = std::array::from_fn(|l| s[l].abs() >= x[l].abs());
        *compensations = lanes::add(*compensations, lanes::select(sum_bigger, big, small));
        *sums = t;
    }

    /// The sum.
    pub fn value(&self) -> f64 {
        self.sum + self.compensation
    }

    fn merged(&self, other: &Sum) -> Sum {
        let mut s = *self;
        s.add(other.sum);
        s.add(other.compensation);
        s
    }
}

/// Everything the metrics of a run need, over every step of it (its state
/// serialises, so a result can be pickled).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// Steps summarised.
    pub steps: u64,
    /// Sum of `(q - q_ref)^2` [rad^2] (the true tracking error).
    pub sum_sq_error: Sum,
    /// Largest `|q - q_ref|` \[rad\].
    pub max_abs_error: f64,
    /// Sum of `(theta - q_ref)^2` [rad^2] (the error the controller sees).
    pub sum_sq_measured_error: Sum,
    /// Largest `|theta - q_ref|` \[rad\].
    pub max_abs_measured_error: f64,
    /// Sum of `(v - qd)^2` [rad^2/s^2] (estimate against the true velocity).
    pub sum_sq_velocity_error: Sum,
    /// Sum of `(tau(k) - tau(k-1))^2` [N^2 m^2] over consecutive steps.
    pub sum_sq_torque_step: Sum,
    /// Torque of the first and the last step [N m].
    pub first_torque: f64,
    pub last_torque: f64,
    /// Steps with the joint stuck.
    pub stuck_steps: u64,
    /// Stuck -> sliding changes between consecutive steps.
    pub stick_slip_transitions: u64,
    /// Whether the first and the last step were stuck.
    pub first_stuck: bool,
    pub last_stuck: bool,
    /// Sum of `(link - motor position)^2` [rad^2].
    pub sum_sq_link_deflection: Sum,
    /// The estimator's window cap `m` \[samples\] the steps are counted
    /// against (the backward difference's `max_steps`); `None`: not counted.
    pub window_cap: Option<i64>,
    /// Steps with the estimator's window `j` at the cap `m`.
    pub window_at_cap: u64,
}

impl Summary {
    /// An empty summary that counts the steps with the window at `cap`
    /// (`None`: counts none).
    pub fn with_window_cap(cap: Option<i64>) -> Summary {
        Summary {
            window_cap: cap,
            ..Summary::default()
        }
    }

    /// The summary of every record of `records`, the window counted
    /// against `cap`. Columns of different lengths are refused, naming the
    /// first that differs from `t`.
    pub fn of_records(records: &Records, cap: Option<i64>) -> CoreResult<Summary> {
        if let Some((name, len)) = records.ragged_column() {
            return Err(CoreError::invalid(
                "SimResult",
                name,
                format!("{} values, as many as t", records.len()),
                format!("{len} values"),
            ));
        }
        let mut s = Summary::with_window_cap(cap);
        (0..records.len()).for_each(|k| s.add(&records.record(k)));
        Ok(s)
    }

    /// Add the next step.
    #[inline]
    pub fn add(&mut self, r: &StepRecord) {
        let true_error = r.position - r.ref_position;
        self.sum_sq_error.add(true_error * true_error);
        self.max_abs_error = self.max_abs_error.max(true_error.abs());
        self.sum_sq_measured_error.add(r.error * r.error);
        self.max_abs_measured_error = self.max_abs_measured_error.max(r.error.abs());
        let dv = r.velocity_estimate - r.velocity;
        self.sum_sq_velocity_error.add(dv * dv);
        let deflection = r.link_position - r.position;
        self.sum_sq_link_deflection.add(deflection * deflection);
        if self.steps > 0 {
            let d = r.torque - self.last_torque;
            self.sum_sq_torque_step.add(d * d);
        }
        self.add_counts(r);
    }

    /// [`Summary::add`]'s counts and ends (all but the sums and largest
    /// errors), the step counted.
    #[inline(always)]
    fn add_counts(&mut self, r: &StepRecord) {
        self.window_at_cap += (Some(r.window) == self.window_cap) as u64;
        if self.steps == 0 {
            self.first_torque = r.torque;
            self.first_stuck = r.stuck;
        } else if self.last_stuck && !r.stuck {
            self.stick_slip_transitions += 1;
        }
        self.last_torque = r.torque;
        self.last_stuck = r.stuck;
        self.stuck_steps += r.stuck as u64;
        self.steps += 1;
    }

    /// The summary of this run followed by `later` (the next steps of the
    /// same simulation): the step between them counts too. Steps at the
    /// window cap add up when both count against the same cap; otherwise
    /// the join counts none (`window_cap` is `None`).
    pub fn then(&self, later: &Summary) -> Summary {
        if self.steps == 0 {
            return *later;
        }
        if later.steps == 0 {
            return *self;
        }
        let same_cap = self
            .window_cap
            .filter(|_| self.window_cap == later.window_cap);
        let mut torque_step = self.sum_sq_torque_step.merged(&later.sum_sq_torque_step);
        let d = later.first_torque - self.last_torque;
        torque_step.add(d * d);
        Summary {
            steps: self.steps + later.steps,
            sum_sq_error: self.sum_sq_error.merged(&later.sum_sq_error),
            max_abs_error: self.max_abs_error.max(later.max_abs_error),
            sum_sq_measured_error: self
                .sum_sq_measured_error
                .merged(&later.sum_sq_measured_error),
            max_abs_measured_error: self
                .max_abs_measured_error
                .max(later.max_abs_measured_error),
            sum_sq_velocity_error: self
                .sum_sq_velocity_error
                .merged(&later.sum_sq_velocity_error),
            sum_sq_torque_step: torque_step,
            first_torque: self.first_torque,
            last_torque: later.last_torque,
            stuck_steps: self.stuck_steps + later.stuck_steps,
            stick_slip_transitions: self.stick_slip_transitions
                + later.stick_slip_transitions
                + (self.last_stuck && !later.first_stuck) as u64,
            first_stuck: self.first_stuck,
            last_stuck: later.last_stuck,
            sum_sq_link_deflection: self
                .sum_sq_link_deflection
                .merged(&later.sum_sq_link_deflection),
            window_cap: same_cap,
            window_at_cap: if same_cap.is_some() {
                self.window_at_cap + later.window_at_cap
            } else {
                0
            },
        }
    }

    /// Share of the steps with the window at its cap; `None` when no step
    /// was summarised or no cap is counted.
    pub fn fraction_window_at_cap(&self) -> Option<f64> {
        match self.window_cap {
            Some(_) if self.steps > 0 => Some(self.window_at_cap as f64 / self.steps as f64),
            _ => None,
        }
    }

    /// The metrics of `SimResult.metrics()`, by name, for encoder
    /// resolution `R` \[rad\]; `None` when no step was summarised.
    pub fn metrics(&self, resolution: f64) -> Option<Vec<(&'static str, f64)>> {
        if self.steps == 0 {
            return None;
        }
        let n = self.steps as f64;
        let rms = |s: &Sum| (s.value() / n).sqrt();
        let torque_steps = (self.steps - 1) as f64;
        let rms_torque_step = if self.steps > 1 {
            (self.sum_sq_torque_step.value() / torque_steps).sqrt()
        } else {
            0.0
        };
        Some(vec![
            ("rms_error_rad", rms(&self.sum_sq_error)),
            ("max_error_rad", self.max_abs_error),
            ("rms_error_counts", rms(&self.sum_sq_error) / resolution),
            ("max_error_counts", self.max_abs_error / resolution),
            (
                "rms_measured_error_counts",
                rms(&self.sum_sq_measured_error) / resolution,
            ),
            (
                "max_measured_error_counts",
                self.max_abs_measured_error / resolution,
            ),
            ("rms_velocity_error", rms(&self.sum_sq_velocity_error)),
            ("rms_torque_step", rms_torque_step),
            ("fraction_stuck", self.stuck_steps as f64 / n),
            ("stick_slip_transitions", self.stick_slip_transitions as f64),
            ("rms_link_deflection", rms(&self.sum_sq_link_deflection)),
        ])
    }
}

/// The summaries of `K` runs stepped side by side (a batch's pack): each
/// lane's is the [`Summary`] its steps would give added one by one, to the
/// bit. The sums and largest errors are added across lanes, each as
/// [`Summary::add`] adds it; the counts lane by lane.
///
/// The lanes step together: every step adds a record to every lane, from
/// the lanes' first step on. A run that ends (or never was) leaves its lane
/// to be added what the caller has there, so its summary is the one
/// [`SummaryLanes::summary`] gave when it ended.
#[derive(Debug, Clone)]
pub(crate) struct SummaryLanes<const K: usize> {
    /// Steps added so far.
    steps: u64,
    /// Each lane's summary but for the sums and largest errors below.
    counts: [Summary; K],
    /// `[sum, compensation]` of the squares of the true error, the measured
    /// error, the velocity error, the torque step and the link deflection.
    sums: [[[f64; K]; 2]; 5],
    max_abs_error: [f64; K],
    max_abs_measured_error: [f64; K],
}

impl<const K: usize> SummaryLanes<K> {
    /// Lanes with no step yet, counting the steps with the window at each
    /// lane's `window_caps[l]` ([`Summary::with_window_cap`]).
    pub(crate) fn new(window_caps: [Option<i64>; K]) -> Self {
        SummaryLanes {
            steps: 0,
            counts: window_caps.map(Summary::with_window_cap),
            sums: [[[0.0; K]; 2]; 5],
            max_abs_error: [0.0; K],
            max_abs_measured_error: [0.0; K],
        }
    }

    /// Steps every lane summarised.
    #[inline(always)]
    pub(crate) fn steps(&self) -> u64 {
        self.steps
    }

    /// Lane `l`'s summary.
    pub(crate) fn summary(&self, l: usize) -> Summary {
        let sum = |i: usize| Sum {
            sum: self.sums[i][0][l],
            compensation: self.sums[i][1][l],
        };
        Summary {
            sum_sq_error: sum(0),
            sum_sq_measured_error: sum(1),
            sum_sq_velocity_error: sum(2),
            sum_sq_torque_step: sum(3),
            sum_sq_link_deflection: sum(4),
            max_abs_error: self.max_abs_error[l],
            max_abs_measured_error: self.max_abs_measured_error[l],
            ..self.counts[l]
        }
    }

    /// [`Summary::add`] of `records[l]` to each lane. Inlined into the
    /// batch's pack, it is compiled as the pack is (AVX2 where the CPU has
    /// it); the same IEEE operations either way.
    #[inline(always)]
    pub(crate) fn add(&mut self, records: &[StepRecord; K]) {
        let field =
            |f: fn(&StepRecord) -> f64| -> [f64; K] { std::array::from_fn(|l| f(&records[l])) };
        let position = field(|r| r.position);
        let error = field(|r| r.error);
        let true_error = lanes::sub(position, field(|r| r.ref_position));
        let dv = lanes::sub(field(|r| r.velocity_estimate), field(|r| r.velocity));
        let deflection = lanes::sub(field(|r| r.link_position), position);
        let [a, b, c, d, e] = &mut self.sums;
        for ([sum, compensation], x) in [(a, true_error), (b, error), (c, dv), (e, deflection)] {
            Sum::add_lanes(sum, compensation, lanes::mul(x, x));
        }
        if self.steps > 0 {
            let last_torque = std::array::from_fn(|l| self.counts[l].last_torque);
            let step = lanes::sub(field(|r| r.torque), last_torque);
            let [sum, compensation] = d;
            Sum::add_lanes(sum, compensation, lanes::mul(step, step));
        }
        let bigger = |m: [f64; K], e: [f64; K]| -> [f64; K] {
            std::array::from_fn(|l| m[l].max(e[l].abs()))
        };
        self.max_abs_error = bigger(self.max_abs_error, true_error);
        self.max_abs_measured_error = bigger(self.max_abs_measured_error, error);
        for (s, r) in self.counts.iter_mut().zip(records) {
            s.add_counts(r);
        }
        self.steps += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(k: usize) -> StepRecord {
        let x = k as f64;
        StepRecord {
            t: x * 1e-3,
            position: (0.37 * x).sin() * 1e-3,
            velocity: (0.11 * x).cos(),
            count: k as i64,
            velocity_estimate: (0.11 * x).cos() + 1e-3 * (0.5 * x).sin(),
            window: (k % 4) as i64,
            torque: (0.23 * x).sin() * 5.0,
            ref_position: 1e-3 * (0.2 * x).sin(),
            ref_velocity: 0.0,
            error: 1e-4 * (0.3 * x).cos(),
            stuck: k % 7 < 3,
            link_position: (0.37 * x).sin() * 1e-3 + 1e-6 * x.sin(),
            link_velocity: 0.0,
        }
    }

    #[test]
    fn summary_equals_a_direct_evaluation_and_splits_anywhere() {
        let records: Vec<StepRecord> = (0..1000).map(record).collect();
        let mut whole = Summary::default();
        records.iter().for_each(|r| whole.add(r));
        // Direct evaluation of each metric over the list.
        let n = records.len() as f64;
        let rms = |f: &dyn Fn(&StepRecord) -> f64| {
            (records.iter().map(|r| f(r) * f(r)).sum::<f64>() / n).sqrt()
        };
        let m = whole.metrics(1.0).unwrap();
        let get = |k: &str| m.iter().find(|(n, _)| *n == k).unwrap().1;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * b.abs().max(1e-300);
        assert!(close(
            get("rms_error_rad"),
            rms(&|r| r.position - r.ref_position)
        ));
        assert!(close(
            get("rms_velocity_error"),
            rms(&|r| r.velocity_estimate - r.velocity)
        ));
        let steps: f64 = records
            .windows(2)
            .map(|w| (w[1].torque - w[0].torque).powi(2))
            .sum();
        assert!(close(get("rms_torque_step"), (steps / (n - 1.0)).sqrt()));
        let transitions = records
            .windows(2)
            .filter(|w| w[0].stuck && !w[1].stuck)
            .count();
        assert_eq!(get("stick_slip_transitions"), transitions as f64);
        let stuck = records.iter().filter(|r| r.stuck).count() as f64;
        assert_eq!(get("fraction_stuck"), stuck / n);
        let max =
            |f: &dyn Fn(&StepRecord) -> f64| records.iter().map(|r| f(r).abs()).fold(0.0, f64::max);
        let true_error = |r: &StepRecord| r.position - r.ref_position;
        let measured = |r: &StepRecord| r.error;
        assert_eq!(get("max_error_rad"), max(&true_error));
        assert!(close(
            get("rms_link_deflection"),
            rms(&|r| r.link_position - r.position)
        ));
        // The count metrics divide by the resolution R.
        let r = 2f64.powi(-10);
        let counts = whole.metrics(r).unwrap();
        let get_counts = |k: &str| counts.iter().find(|(n, _)| *n == k).unwrap().1;
        assert!(close(get_counts("rms_error_counts"), rms(&true_error) / r));
        assert_eq!(get_counts("max_error_counts"), max(&true_error) / r);
        assert!(close(
            get_counts("rms_measured_error_counts"),
            rms(&measured) / r
        ));
        assert_eq!(get_counts("max_measured_error_counts"), max(&measured) / r);
        assert_eq!(counts.len(), m.len());
        // Cuts anywhere, including at a stick -> slip change (3, 500: record
        // k is stuck for k mod 7 < 3), which counts once across the cut.
        assert!(records[2].stuck && !records[3].stuck && !records[500].stuck);
        for cut in [0, 1, 3, 499, 500, 999, 1000] {
            let (mut a, mut b) = (Summary::default(), Summary::default());
            records[..cut].iter().for_each(|r| a.add(r));
            records[cut..].iter().for_each(|r| b.add(r));
            let joined = a.then(&b).metrics(1.0).unwrap();
            for ((name, x), (_, y)) in joined.iter().zip(&m) {
                assert!(close(*x, *y) || x == y, "cut {cut}: {name} {x} vs {y}");
            }
        }
        assert!(Summary::default().metrics(1.0).is_none());
        // One step: no torque step to average, 0 rather than 0/0.
        let mut one = Summary::default();
        one.add(&records[5]);
        let m = one.metrics(1.0).unwrap();
        assert_eq!(
            m.iter().find(|(n, _)| *n == "rms_torque_step").unwrap().1,
            0.0
        );
        assert!(m.iter().all(|(_, x)| x.is_finite()));
    }

    #[test]
    fn steps_at_the_window_cap_are_counted_and_join_across_runs() {
        let records: Vec<StepRecord> = (0..1000).map(record).collect();
        // Windows 0, 1, 2, 3, 0, ...: a cap of 3 is reached in 250 steps.
        let of = |cap: Option<i64>, rs: &[StepRecord]| {
            let mut s = Summary::with_window_cap(cap);
            rs.iter().for_each(|r| s.add(r));
            s
        };
        let whole = of(Some(3), &records);
        assert_eq!((whole.window_cap, whole.window_at_cap), (Some(3), 250));
        assert_eq!(whole.fraction_window_at_cap(), Some(0.25));
        assert_eq!(of(Some(0), &records[..7]).window_at_cap, 2);
        // No cap: nothing counted, no share; the other sums as without one.
        let uncounted = of(None, &records);
        assert_eq!(
            (uncounted.window_at_cap, uncounted.fraction_window_at_cap()),
            (0, None)
        );
        assert_eq!(uncounted.metrics(1.0), whole.metrics(1.0));
        assert_eq!(
            Summary::with_window_cap(Some(3)).fraction_window_at_cap(),
            None
        );
        let one = of(Some(3), &records[3..4]);
        assert_eq!(one.fraction_window_at_cap(), Some(1.0));
        // A join adds up the steps at the same cap; at other caps it counts none.
        for cut in [0, 1, 3, 4, 500, 1000] {
            let joined = of(Some(3), &records[..cut]).then(&of(Some(3), &records[cut..]));
            assert_eq!(
                (joined.window_cap, joined.window_at_cap),
                (Some(3), 250),
                "{cut}"
            );
        }
        let mixed = of(Some(3), &records[..500]).then(&of(Some(2), &records[500..]));
        assert_eq!((mixed.window_cap, mixed.window_at_cap), (None, 0));
        let none = of(None, &records[..500]).then(&of(None, &records[500..]));
        assert_eq!((none.window_cap, none.window_at_cap), (None, 0));
        // The summary of a run's columns is that of its steps.
        let mut columns = Records::default();
        records.iter().for_each(|r| columns.push(r));
        assert_eq!(Summary::of_records(&columns, Some(3)).unwrap(), whole);
        assert_eq!(
            Summary::of_records(&Records::default(), None).unwrap(),
            Summary::default()
        );
        columns.window.pop();
        let e = Summary::of_records(&columns, Some(3)).unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains("window") && text.contains("999 values"),
            "{text}"
        );
        assert!(text.contains("1000 values, as many as t"), "{text}");
    }

    #[test]
    fn compensated_sum_is_exact_where_a_plain_one_drifts() {
        let mut s = Sum::default();
        let mut plain = 0.0f64;
        for _ in 0..10_000_000 {
            s.add(0.1);
            plain += 0.1;
        }
        assert!((s.value() - 1e6).abs() <= 1e-9, "{}", s.value());
        assert!((plain - 1e6).abs() > 1e-6, "{plain}");
    }

    #[test]
    fn compensated_sum_keeps_the_small_terms_a_large_one_swamps() {
        // Neumaier's example: 1 + 1e100 + 1 - 1e100 = 2 exactly (a plain sum
        // and Kahan's give 0); the first 1 is kept when the larger 1e100
        // arrives (the branch |sum| < |x|).
        let mut s = Sum::default();
        for x in [1.0, 1e100, 1.0, -1e100] {
            s.add(x);
        }
        assert_eq!(s.value(), 2.0);
        // Terms k 2^-60 and alternating +-2^(k mod 13) with an exact i128 sum
        // (in units of 2^-60): the compensated sum equals it to an ulp of the
        // result, whichever of the two is larger at each addition.
        let (mut s, mut exact) = (Sum::default(), 0i128);
        for k in 1..=60i32 {
            let small = k as f64 * 2f64.powi(-60);
            let big = if k % 2 == 0 { 1.0 } else { -1.0 } * 2f64.powi(k % 13);
            for x in [small, big] {
                s.add(x);
                exact += (x * 2f64.powi(60)) as i128;
            }
        }
        let exact = exact as f64 * 2f64.powi(-60);
        assert!(
            (s.value() - exact).abs() <= f64::EPSILON * exact.abs(),
            "{} {exact}",
            s.value()
        );
    }

    /// Lane `l`'s record `k`: `record(k)` made different per lane, with
    /// squares that swamp one another (the compensation's two cases) and
    /// signed zeros.
    fn lane_record(l: usize, k: usize) -> StepRecord {
        let mut r = record(k * 3 + l);
        let scale = [1.0, 1e-8, 1e8, 1.0][l];
        r.position *= scale;
        r.error *= scale;
        r.torque = if k % 11 == l { -0.0 } else { r.torque * scale };
        if k % 17 == 0 {
            r.velocity_estimate = 1e6 * scale;
        }
        r
    }

    /// [`SummaryLanes::add`] compiled for AVX2 where the CPU has it, as the
    /// batch's pack compiles it (else the baseline body).
    fn add_as_the_pack_compiles_it(lanes: &mut SummaryLanes<4>, records: &[StepRecord; 4]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            #[target_feature(enable = "avx2")]
            fn avx2(lanes: &mut SummaryLanes<4>, records: &[StepRecord; 4]) {
                lanes.add(records)
            }
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { avx2(lanes, records) };
        }
        lanes.add(records)
    }

    #[test]
    fn summaries_side_by_side_are_each_lanes_summary_to_the_bit() {
        for (caps, steps) in [([Some(3), None, Some(0), Some(2)], 500), ([None; 4], 1)] {
            let mut lanes = SummaryLanes::<4>::new(caps);
            let mut alone = caps.map(Summary::with_window_cap);
            for k in 0..steps {
                let records: [StepRecord; 4] = std::array::from_fn(|l| lane_record(l, k));
                add_as_the_pack_compiles_it(&mut lanes, &records);
                for (s, r) in alone.iter_mut().zip(&records) {
                    s.add(r);
                }
                if k % 97 == 0 || k + 1 == steps {
                    assert_eq!(lanes.steps(), k as u64 + 1);
                    for (l, s) in alone.iter().enumerate() {
                        // Debug tells -0 from +0, which == does not.
                        assert_eq!(
                            format!("{:?}", lanes.summary(l)),
                            format!("{s:?}"),
                            "lane {l}, step {k}"
                        );
                    }
                }
            }
        }
        let empty = SummaryLanes::<4>::new([Some(5); 4]);
        assert_eq!(empty.summary(2), Summary::with_window_cap(Some(5)));
    }

    #[test]
    fn summaries_side_by_side_in_the_baseline_body_too() {
        let mut lanes = SummaryLanes::<4>::new([Some(3); 4]);
        let mut alone = [Summary::with_window_cap(Some(3)); 4];
        for k in 0..300 {
            let records: [StepRecord; 4] = std::array::from_fn(|l| lane_record(l, k));
            lanes.add(&records);
            for (s, r) in alone.iter_mut().zip(&records) {
                s.add(r);
            }
        }
        for (l, s) in alone.iter().enumerate() {
            assert_eq!(
                format!("{:?}", lanes.summary(l)),
                format!("{s:?}"),
                "lane {l}"
            );
        }
    }
}

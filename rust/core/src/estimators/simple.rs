//! The simple peers of the adaptive backward difference: the fixed window,
//! the one-step (Euler) difference and the drive's electronic differentiator.

use super::deque::History;
use super::{
    backward_velocity, check_common, check_window, inverse_window_time, VelocityEstimator,
};
use crate::encoder::edge_uniform;
use crate::error::{require_nonnegative, require_positive_finite, CoreResult};

/// Mixed into the seed of the differentiator's output noise, so its stream
/// differs from the encoder's edge errors drawn from the same seed.
const NOISE_STREAM: u64 = 0x6E6F_6973_655F_7631;

/// Fixed `n`-step backward difference; `min(k, n)` steps at start-up.
#[derive(Debug, Clone)]
pub struct FixedWindow {
    resolution: f64,
    period: f64,
    steps: usize,
    history: History,
    next: u64,
    velocity: f64,
    window: usize,
}

impl FixedWindow {
    /// * `steps` — `n` in `[1, 2^20]`.
    pub fn new(resolution: f64, period: f64, steps: i64) -> CoreResult<Self> {
        const CTX: &str = "FixedWindow";
        check_common(CTX, resolution, period)?;
        let steps = check_window(CTX, "steps", steps)?;
        Ok(FixedWindow {
            resolution,
            period,
            steps,
            history: History::new(steps),
            next: 0,
            velocity: 0.0,
            window: 0,
        })
    }

    pub fn steps(&self) -> usize {
        self.steps
    }
}

impl VelocityEstimator for FixedWindow {
    #[inline]
    fn update(&mut self, count: i64) -> f64 {
        let k = self.next;
        let j = k.min(self.steps as u64);
        if j == 0 {
            self.velocity = 0.0;
        } else {
            let old = self.history.get(k - j);
            let inv = inverse_window_time(j as usize, self.period);
            self.velocity = backward_velocity(count, old, inv, self.resolution);
        }
        self.window = j as usize;
        self.history.set(k, count);
        self.next = k + 1;
        self.velocity
    }
    fn velocity(&self) -> f64 {
        self.velocity
    }
    fn window(&self) -> usize {
        self.window
    }
    fn resolution(&self) -> f64 {
        self.resolution
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn reset(&mut self) {
        self.next = 0;
        self.velocity = 0.0;
        self.window = 0;
    }
}

/// One-step (Euler) difference `(c(k) - c(k-1)) R / T`: outputs only
/// multiples of `v_R = R/T` (the paper's eq. 7). It is the fixed window of one step.
#[derive(Debug, Clone)]
pub struct Euler(FixedWindow);

impl Euler {
    pub fn new(resolution: f64, period: f64) -> CoreResult<Self> {
        check_common("Euler", resolution, period)?;
        Ok(Euler(FixedWindow::new(resolution, period, 1)?))
    }
}

impl VelocityEstimator for Euler {
    #[inline]
    fn update(&mut self, count: i64) -> f64 {
        self.0.update(count)
    }
    fn velocity(&self) -> f64 {
        self.0.velocity()
    }
    fn window(&self) -> usize {
        self.0.window()
    }
    fn resolution(&self) -> f64 {
        self.0.resolution()
    }
    fn period(&self) -> f64 {
        self.0.period()
    }
    fn reset(&mut self) {
        self.0.reset()
    }
}

/// The motor drive's electronic differentiator (docs/method.rst,
/// "Discrete-time semantics", "Electronic differentiator"): the
/// derivative of the quantised position through a first-order low-pass,
/// `v(k) = a v(k-1) + (1 - a) (theta(k) - theta(k-1)) / T`,
/// `a = exp(-2 pi fc T)`, `v(0) = 0`.
///
/// Not a backward difference: no certified bound, so `bound` is `inf`;
/// `window` is 1 (0 on the first sample).
///
/// With `noise` `sigma > 0` \[rad/s\] the output of sample `k` is
/// `v(k) + sigma n(k)`, `n(k)` standard normal (Box-Muller on two SplitMix64
/// uniforms that depend only on `(seed, k)`): the drive's analogue output
/// noise. The filter state `v(k)` stays noise-free (the noise is on the
/// output only), `reset` restarts the stream at `k = 0`, and `sigma = 0`
/// draws nothing.
#[derive(Debug, Clone)]
pub struct Differentiator {
    resolution: f64,
    period: f64,
    cutoff_hz: f64,
    alpha: f64,
    inv_period: f64,
    previous: Option<i64>,
    /// The filter state `v(k)` (noise-free).
    state: f64,
    /// The last output `v(k) + sigma n(k)`.
    velocity: f64,
    window: usize,
    noise: f64,
    seed: i64,
    /// The seed mixed with [`NOISE_STREAM`].
    stream: u64,
    /// Index `k` of the next sample's draw.
    draws: u64,
}

impl Differentiator {
    /// * `cutoff_hz` — `fc` \[Hz\], finite, > 0 (the preset: 100 Hz).
    pub fn new(resolution: f64, period: f64, cutoff_hz: f64) -> CoreResult<Self> {
        Differentiator::with_noise(resolution, period, cutoff_hz, 0.0, 0)
    }

    /// [`Differentiator::new`] with additive Gaussian output noise:
    ///
    /// * `noise` — standard deviation `sigma` \[rad/s\], finite, >= 0;
    /// * `seed` — selects the (reproducible) noise stream; any value.
    pub fn with_noise(
        resolution: f64,
        period: f64,
        cutoff_hz: f64,
        noise: f64,
        seed: i64,
    ) -> CoreResult<Self> {
        const CTX: &str = "Differentiator";
        check_common(CTX, resolution, period)?;
        require_positive_finite(CTX, "cutoff_hz", cutoff_hz)?;
        require_nonnegative(CTX, "noise", noise)?;
        Ok(Differentiator {
            resolution,
            period,
            cutoff_hz,
            alpha: (-std::f64::consts::TAU * cutoff_hz * period).exp(),
            inv_period: inverse_window_time(1, period),
            previous: None,
            state: 0.0,
            velocity: 0.0,
            window: 0,
            noise,
            seed,
            stream: (seed as u64) ^ NOISE_STREAM,
            draws: 0,
        })
    }

    /// The same differentiator with its noise stream drawn from `seed`
    /// (restarted).
    pub fn reseeded(mut self, seed: i64) -> Self {
        self.seed = seed;
        self.stream = (seed as u64) ^ NOISE_STREAM;
        self.draws = 0;
        self
    }

    /// Standard deviation `sigma` of the output noise \[rad/s\].
    pub fn noise(&self) -> f64 {
        self.noise
    }

    /// Seed of the output noise.
    pub fn seed(&self) -> i64 {
        self.seed
    }

    /// The standard normal draw `n(k)` of sample `k` (Box-Muller).
    #[inline]
    fn normal(&self, k: u64) -> f64 {
        let u1 = edge_uniform(self.stream, (2 * k) as i64);
        let u2 = edge_uniform(self.stream, (2 * k + 1) as i64);
        (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// Cut-off `fc` \[Hz\].
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// Filter pole `a = exp(-2 pi fc T)`.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
}

impl VelocityEstimator for Differentiator {
    #[inline]
    fn update(&mut self, count: i64) -> f64 {
        if let Some(old) = self.previous {
            let raw = backward_velocity(count, old, self.inv_period, self.resolution);
            self.state = self.alpha * self.state + (1.0 - self.alpha) * raw;
            self.window = 1;
        } else {
            self.state = 0.0;
            self.window = 0;
        }
        self.previous = Some(count);
        self.velocity = if self.noise > 0.0 {
            let n = self.normal(self.draws);
            self.draws += 1;
            self.state + self.noise * n
        } else {
            self.state
        };
        self.velocity
    }
    fn velocity(&self) -> f64 {
        self.velocity
    }
    fn window(&self) -> usize {
        self.window
    }
    fn resolution(&self) -> f64 {
        self.resolution
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn bound(&self) -> f64 {
        f64::INFINITY
    }
    fn reset(&mut self) {
        self.previous = None;
        self.state = 0.0;
        self.velocity = 0.0;
        self.window = 0;
        self.draws = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimators::tests::{R, T};

    #[test]
    fn reset_forgets_history() {
        let mut f = FixedWindow::new(R, T, 3).unwrap();
        f.update(1);
        f.update(2);
        f.reset();
        assert_eq!(f.update(9), 0.0);
        let mut u = Euler::new(R, T).unwrap();
        u.update(1);
        u.reset();
        assert_eq!(u.update(5), 0.0);
        assert_eq!(u.window(), 0);
    }

    #[test]
    fn fixed_window_and_euler() {
        let mut f = FixedWindow::new(R, T, 3).unwrap();
        let mut u = Euler::new(R, T).unwrap();
        let counts = [0, 2, 4, 7, 7, 7, 1];
        let expect_j = [0, 1, 2, 3, 3, 3, 3];
        for (k, &c) in counts.iter().enumerate() {
            let vf = f.update(c);
            let vu = u.update(c);
            let j = expect_j[k];
            assert_eq!(f.window(), j);
            assert_eq!(u.window(), k.min(1));
            if k > 0 {
                let old = counts[k - j];
                assert_eq!(vf, (c - old) as f64 * R * (1.0 / (j as f64 * T)));
                assert_eq!(vu, (c - counts[k - 1]) as f64 * R * (1.0 / T));
            } else {
                assert_eq!((vf, vu), (0.0, 0.0));
            }
        }
    }

    #[test]
    fn differentiator_filters_the_one_step_difference() {
        let mut d = Differentiator::new(R, T, 100.0).unwrap();
        let a = (-std::f64::consts::TAU * 100.0 * T).exp();
        assert_eq!(d.update(5), 0.0);
        assert_eq!(d.window(), 0);
        let v1 = d.update(8);
        assert_eq!(v1, (1.0 - a) * (3.0 * R * (1.0 / T)));
        let v2 = d.update(8);
        assert_eq!(v2, a * v1);
        assert_eq!(d.bound(), f64::INFINITY);
        d.reset();
        assert_eq!((d.update(1), d.window()), (0.0, 0));
        assert!(Differentiator::new(R, T, 0.0).is_err());
        assert!(Differentiator::new(R, T, f64::NAN).is_err());
    }

    #[test]
    fn bad_parameters() {
        assert!(FixedWindow::new(R, T, 0).is_err());
        assert!(Euler::new(f64::NAN, T).is_err());
        let msg = FixedWindow::new(R, T, -2).unwrap_err().to_string();
        assert_eq!(
            msg,
            "FixedWindow: steps must be an integer in [1, 1048576], got -2"
        );
    }
}

//! Incremental encoder model (eq. 1 and Remark 3 of the paper;
//! docs/method.rst) and counter unwrapping.
//!
//! Edge `i` sits at `(i + phase + d_i) * R`, `R = 2 pi / N`. The count of a
//! position is the index of the last edge at or below it; with ideal edges
//! (`d_i = 0`) that is `floor(q / R - phase)`. With uneven edges each `d_i`
//! lies in `[-edge_tolerance, edge_tolerance)` and is a pure function of
//! `(seed, i)` (a SplitMix64 hash), so no table of edges is stored and any
//! edge index costs the same.

use crate::chunks::{in_chunks, try_filled, Stopped, CHUNK};
use crate::error::{require_in_half_open, require_int_at_least, CoreError, CoreResult, Real};

/// Largest `|q / R|` accepted, so that counts and their differences stay far
/// inside `i64` and `q / R` still resolves fractions of a count (2^52: the
/// spacing of f64 there is 1).
pub const MAX_ABS_COUNT: f64 = 4_503_599_627_370_496.0; // 2^52

/// Incremental encoder: quantises positions \[rad\] to integer counts.
#[derive(Debug, Clone, PartialEq)]
pub struct Encoder {
    pulses_per_rev: u64,
    resolution: f64,
    phase: f64,
    edge_tolerance: f64,
    seed: u64,
}

/// SplitMix64 finaliser: a fast, well-mixed 64-bit hash.
#[inline]
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Uniform number in `[0, 1)` that depends only on `(seed, index)`.
#[inline]
pub fn edge_uniform(seed: u64, index: i64) -> f64 {
    let h = splitmix64(splitmix64(seed) ^ (index as u64));
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

impl Encoder {
    /// Build an encoder.
    ///
    /// * `pulses_per_rev` — `N >= 1`; resolution `R = 2 pi / N` rad.
    /// * `phase` — in `[0, 1)`, offset of edge 0 in counts.
    /// * `edge_tolerance` — in `[0, 0.5)`, bound of each edge's displacement `d_i`.
    /// * `seed` — selects the (reproducible) edge displacements; any value.
    pub fn new(
        pulses_per_rev: i64,
        phase: f64,
        edge_tolerance: f64,
        seed: i64,
    ) -> CoreResult<Self> {
        const CTX: &str = "Encoder";
        let pulses_per_rev = require_int_at_least(CTX, "pulses_per_rev", pulses_per_rev, 1)?;
        let seed = seed as u64;
        require_in_half_open(CTX, "phase", phase, 0.0, 1.0)?;
        require_in_half_open(CTX, "edge_tolerance", edge_tolerance, 0.0, 0.5)?;
        Ok(Encoder {
            pulses_per_rev,
            resolution: std::f64::consts::TAU / pulses_per_rev as f64,
            phase,
            edge_tolerance,
            seed,
        })
    }

    /// Ideal encoder with `N` pulses per revolution.
    pub fn ideal(pulses_per_rev: i64) -> CoreResult<Self> {
        Self::new(pulses_per_rev, 0.0, 0.0, 0)
    }

    pub fn pulses_per_rev(&self) -> u64 {
        self.pulses_per_rev
    }

    /// Resolution `R = 2 pi / N` \[rad\] (eq. 1).
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Effective resolution `R_w = (1 + 2 tol) R` \[rad\] (Remark 3): the
    /// widest spacing two neighbouring edges can have.
    pub fn effective_resolution(&self) -> f64 {
        (1.0 + 2.0 * self.edge_tolerance) * self.resolution
    }

    pub fn phase(&self) -> f64 {
        self.phase
    }

    pub fn edge_tolerance(&self) -> f64 {
        self.edge_tolerance
    }

    pub fn seed(&self) -> i64 {
        self.seed as i64
    }

    /// The configuration section this encoder is built from; the seed is
    /// the configuration's ([`Encoder::seed`]).
    pub fn config(&self) -> crate::config::EncoderConfig {
        crate::config::EncoderConfig {
            pulses_per_rev: self.pulses_per_rev as i64,
            phase: self.phase,
            edge_tolerance: self.edge_tolerance,
        }
    }

    /// Displacement `d_i` of edge `i`, in counts, in `[-tol, tol)`.
    #[inline]
    pub fn edge_offset(&self, index: i64) -> f64 {
        if self.edge_tolerance == 0.0 {
            0.0
        } else {
            self.edge_tolerance * (2.0 * edge_uniform(self.seed, index) - 1.0)
        }
    }

    /// Position of edge `i` \[rad\]: `(i + phase + d_i) R`.
    pub fn edge_position(&self, index: i64) -> f64 {
        (index as f64 + self.phase + self.edge_offset(index)) * self.resolution
    }

    /// Count of `position` \[rad\]: index of the last edge at or below it.
    ///
    /// Fails for a non-finite position or one beyond `2^52` counts.
    #[inline]
    pub fn count(&self, position: f64) -> CoreResult<i64> {
        self.count_in_range(position).ok_or_else(|| {
            CoreError::invalid(
                "Encoder.count",
                "position",
                format!(
                    "finite and within +-2^52 counts (+-{:e} rad)",
                    MAX_ABS_COUNT * self.resolution
                ),
                Real(position),
            )
        })
    }

    /// [`Encoder::count`], `None` where it fails.
    #[inline(always)]
    pub fn count_in_range(&self, position: f64) -> Option<i64> {
        let x = position / self.resolution - self.phase;
        if !(x.is_finite() && x.abs() < MAX_ABS_COUNT) {
            return None;
        }
        if self.edge_tolerance == 0.0 {
            return Some(floor_to_int(x));
        }
        // Edge i lies in (i - 1/2, i + 1/2) counts. For i = round(x): edge i+1
        // is above x and edge i-1 below, so the count is i or i - 1.
        let i = floor_to_int(x + 0.5);
        if i as f64 + self.edge_offset(i) <= x {
            Some(i)
        } else {
            Some(i - 1)
        }
    }

    /// Counts of many positions, written into `out` (same length).
    pub fn count_into(&self, positions: &[f64], out: &mut [i64]) -> CoreResult<()> {
        self.count_into_with(positions, out, &mut || true)
            .map_err(|s| s.error)
    }

    /// [`Encoder::count_into`] in chunks, asking `keep_going` between them;
    /// stops at the first bad position (its index in the message).
    pub fn count_into_with(
        &self,
        positions: &[f64],
        out: &mut [i64],
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Result<(), Stopped> {
        debug_assert_eq!(positions.len(), out.len());
        in_chunks(
            positions.len(),
            CHUNK,
            "Encoder.counts",
            keep_going,
            |range| {
                for i in range {
                    let q = positions[i];
                    out[i] = self.count(q).map_err(|e| Stopped {
                        done: i,
                        error: match e {
                            CoreError::InvalidParameter { expected, .. } => CoreError::invalid(
                                "Encoder.counts",
                                "positions",
                                expected,
                                format!("{} at index {i}", Real(q)),
                            ),
                            other => other,
                        },
                    })?;
                }
                Ok(())
            },
        )
    }

    /// Counts of many positions.
    pub fn counts(&self, positions: &[f64]) -> CoreResult<Vec<i64>> {
        let mut out = vec![0; positions.len()];
        self.count_into(positions, &mut out)?;
        Ok(out)
    }
}

/// Unwrap readings of a wrapping `bits`-bit hardware counter (8, 16 or 32;
/// signed or unsigned readings) into continuous 64-bit counts.
///
/// Assumes the counter moves by less than half a wrap (`2^(bits-1)`) between
/// consecutive samples; the first reading is kept as it is. Each difference is
/// taken modulo `2^bits` into `[-2^(bits-1), 2^(bits-1))` and accumulated.
pub fn unwrap_counts(raw: &[i64], bits: i64) -> CoreResult<Vec<i64>> {
    unwrap_counts_with(raw, bits, &mut || true).map_err(|s| s.error)
}

/// [`unwrap_counts`] in chunks, asking `keep_going` between them; the
/// output is allocated fallibly ([`CoreError::OutOfMemory`]).
pub fn unwrap_counts_with(
    raw: &[i64],
    bits: i64,
    keep_going: &mut dyn FnMut() -> bool,
) -> Result<Vec<i64>, Stopped> {
    let stop = |done, error| Stopped { done, error };
    if !matches!(bits, 8 | 16 | 32) {
        let e = CoreError::invalid("unwrap_counts", "bits", "one of 8, 16, 32", bits);
        return Err(stop(0, e));
    }
    let mut out = try_filled("unwrap_counts", raw.len(), 0i64).map_err(|e| stop(0, e))?;
    let mut state = None;
    in_chunks(raw.len(), CHUNK, "unwrap_counts", keep_going, |range| {
        unwrap_range(raw, bits, range, &mut state, &mut out)
    })?;
    Ok(out)
}

fn unwrap_range(
    raw: &[i64],
    bits: i64,
    range: std::ops::Range<usize>,
    state: &mut Option<(i64, i64)>,
    out: &mut [i64],
) -> Result<(), Stopped> {
    const CTX: &str = "unwrap_counts";
    let fail = |done, error| Stopped { done, error };
    let modulus: i64 = 1 << bits;
    let half: i64 = modulus / 2;
    let (lo, hi) = (-half, modulus - 1);
    for k in range {
        let r = raw[k];
        if r < lo || r > hi {
            return Err(fail(
                k,
                CoreError::invalid(
                    CTX,
                    "raw",
                    format!("readings of a {bits}-bit counter, in [{lo}, {hi}]"),
                    format!("{r} at index {k}"),
                ),
            ));
        }
        let acc = match *state {
            None => r,
            Some((p, acc)) => {
                let d = (r - p).rem_euclid(modulus);
                let d = if d >= half { d - modulus } else { d };
                acc.checked_add(d).ok_or_else(|| {
                    fail(
                        k,
                        CoreError::invalid(
                            CTX,
                            "raw",
                            "a run whose unwrapped counts fit in int64",
                            r,
                        ),
                    )
                })?
            }
        };
        *state = Some((r, acc));
        out[k] = acc;
    }
    Ok(())
}

/// `floor(x)` as an integer for `|x| < 2^52`, without a libm call: the
/// truncation toward zero, one less where that rounded a negative non-integer
/// up. Exact, so the same integer as `x.floor() as i64`.
#[inline(always)]
pub fn floor_to_int(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t - 1
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `floor_to_int` is `floor` exactly: at the integers, just beside them
    /// (one ulp either way), at halves, near 0 and near +-2^52, and on a
    /// scrambled sweep of magnitudes.
    #[test]
    fn floor_to_int_is_floor() {
        let mut xs = vec![0.0, -0.0, 0.5, -0.5, 1e-300, -1e-300, 4503599627370495.5];
        for i in [-3i64, -2, -1, 0, 1, 2, 3, 1 << 40, (1 << 52) - 1] {
            for x in [i as f64, -(i as f64)] {
                xs.extend([x, x + 0.5, x - 0.5, f64::from_bits(x.to_bits() + 1)]);
                if x != 0.0 {
                    xs.push(f64::from_bits(x.to_bits() - 1));
                }
            }
        }
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..100_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let unit = (state >> 11) as f64 / (1u64 << 53) as f64;
            let x = (unit - 0.5) * 2f64.powi((state % 53) as i32);
            xs.push(x);
        }
        for x in xs {
            if x.abs() < MAX_ABS_COUNT {
                assert_eq!(floor_to_int(x), x.floor() as i64, "x = {x:e}");
            }
        }
    }

    #[test]
    fn the_section_given_back_builds_the_same_edges() {
        let section = crate::config::EncoderConfig {
            pulses_per_rev: 4096,
            phase: 0.25,
            edge_tolerance: 0.125,
        };
        let e = section.build(7, "encoder").unwrap();
        assert_eq!(e.config(), section);
        let again = e.config().build(e.seed(), "").unwrap();
        for i in -50..50 {
            assert_eq!(
                e.edge_position(i).to_bits(),
                again.edge_position(i).to_bits()
            );
        }
        assert_ne!(
            e.edge_position(3),
            Encoder::ideal(4096).unwrap().edge_position(3)
        );
    }

    #[test]
    fn counts_up_to_2_pow_52_and_many_at_once() {
        let e = Encoder::ideal(1000).unwrap();
        let r = e.resolution();
        // |x| < 2^52 counts: the last count is 2^52 - 1, 2^52 is refused.
        assert_eq!(
            e.count((MAX_ABS_COUNT - 1.0) * r).unwrap(),
            (1i64 << 52) - 1
        );
        assert_eq!(MAX_ABS_COUNT * r / r, MAX_ABS_COUNT);
        assert!(e.count(MAX_ABS_COUNT * r).is_err());
        assert!(e.count(-MAX_ABS_COUNT * r).is_err());
        let uneven = Encoder::new(1000, 0.3, 0.2, 9).unwrap();
        let q: Vec<f64> = (0..50).map(|i| (i as f64 - 20.0) * 0.37 * r).collect();
        let mut out = vec![i64::MIN; q.len()];
        uneven.count_into(&q, &mut out).unwrap();
        for (c, &p) in out.iter().zip(&q) {
            assert_eq!(*c, uneven.count(p).unwrap());
        }
    }

    #[test]
    fn unwrap_takes_every_reading_of_the_counter_and_no_other() {
        for bits in [8i64, 16, 32] {
            let m = 1i64 << bits;
            // Signed or unsigned readings: [-2^(bits-1), 2^bits - 1].
            let ends = [-m / 2, m - 1];
            assert!(unwrap_counts(&ends, bits).is_ok(), "{bits}");
            for bad in [-m / 2 - 1, m] {
                let e = unwrap_counts(&[0, bad], bits).unwrap_err();
                assert!(e.to_string().contains("index 1"), "{bits}: {e}");
            }
        }
        // A wrap either way, and a move of just under half a wrap.
        assert_eq!(
            unwrap_counts(&[254, 1, 255], 8).unwrap(),
            vec![254, 257, 255]
        );
        assert_eq!(
            unwrap_counts(&[0, 127, 0, -128], 8).unwrap(),
            vec![0, 127, 0, -128]
        );
        assert_eq!(unwrap_counts(&[0, 128], 8).unwrap(), vec![0, -128]);
    }

    #[test]
    fn parts_and_the_effective_resolution_of_remark_3() {
        let e = Encoder::new(2000, 0.25, 0.1, -5).unwrap();
        let r = std::f64::consts::TAU / 2000.0;
        assert_eq!(e.pulses_per_rev(), 2000);
        assert_eq!(e.resolution(), r);
        assert_eq!((e.phase(), e.edge_tolerance(), e.seed()), (0.25, 0.1, -5));
        // R_w = (1 + 2 tol) R.
        assert!((e.effective_resolution() - 1.2 * r).abs() <= 1e-18);
        let ideal = Encoder::ideal(7).unwrap();
        assert_eq!(ideal.effective_resolution(), ideal.resolution());
        // d_i = tol (2 u_i - 1) from the seed's uniform of edge i.
        for i in [-3, 0, 11] {
            let expect = 0.1 * (2.0 * edge_uniform(-5i64 as u64, i) - 1.0);
            assert_eq!(e.edge_offset(i), expect);
        }
        assert_eq!(ideal.edge_offset(3), 0.0);
    }

    #[test]
    fn splitmix64_is_the_published_generator() {
        // Vigna's splitmix64.c from state 1234567: the state advances by
        // the golden gamma and each output is the finaliser of the state.
        let expect: [u64; 5] = [
            6457827717110365317,
            3203168211198807973,
            9817491932198370423,
            4593380528125082431,
            16408922859458223821,
        ];
        let mut x: u64 = 1234567;
        for e in expect {
            assert_eq!(splitmix64(x), e);
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        }
        // So a seed's edges stay the same from version to version
        // (the values of a transcription of the rule in Python).
        assert_eq!(edge_uniform(0, 0), 0.6524484863740322);
        assert_eq!(edge_uniform(42, -1), 0.7976691066913028);
        assert_eq!(edge_uniform(7, 123456789), 0.3304357143372547);
    }

    #[test]
    fn ideal_count_is_floor() {
        let enc = Encoder::ideal(1000).unwrap();
        let r = enc.resolution();
        assert_eq!(enc.count(0.0).unwrap(), 0);
        assert_eq!(enc.count(0.5 * r).unwrap(), 0);
        assert_eq!(enc.count(1.5 * r).unwrap(), 1);
        assert_eq!(enc.count(-0.5 * r).unwrap(), -1);
        assert_eq!(enc.count(-1e-300).unwrap(), -1);
    }

    #[test]
    fn phase_shifts_edges() {
        let enc = Encoder::new(1000, 0.25, 0.0, 0).unwrap();
        let r = enc.resolution();
        assert_eq!(enc.count(0.2 * r).unwrap(), -1);
        assert_eq!(enc.count(0.3 * r).unwrap(), 0);
    }

    #[test]
    fn uneven_edges_are_monotone_bounded_and_reproducible() {
        let enc = Encoder::new(4096, 0.3, 0.45, 7).unwrap();
        let again = Encoder::new(4096, 0.3, 0.45, 7).unwrap();
        let other = Encoder::new(4096, 0.3, 0.45, 8).unwrap();
        let r = enc.resolution();
        let mut differs = false;
        for i in -2000..2000i64 {
            let d = enc.edge_offset(i);
            assert!((-0.45..0.45).contains(&d));
            assert_eq!(d, again.edge_offset(i));
            differs |= d != other.edge_offset(i);
            // Just above an edge the count is that edge; just below it, one less.
            let e = enc.edge_position(i);
            assert_eq!(enc.count(e + 1e-9 * r).unwrap(), i, "above edge {i}");
            assert_eq!(enc.count(e - 1e-9 * r).unwrap(), i - 1, "below edge {i}");
        }
        assert!(differs);
        // Far edges cost the same and still work.
        let i = 1_i64 << 40;
        let e = enc.edge_position(i);
        assert_eq!(enc.count(e + 1e-3 * r).unwrap(), i);
    }

    #[test]
    fn bad_parameters_and_positions() {
        assert!(Encoder::new(0, 0.0, 0.0, 0).is_err());
        assert!(Encoder::new(10, 1.0, 0.0, 0).is_err());
        assert!(Encoder::new(10, -0.1, 0.0, 0).is_err());
        assert!(Encoder::new(10, 0.0, 0.5, 0).is_err());
        assert!(Encoder::new(10, 0.0, f64::NAN, 0).is_err());
        let enc = Encoder::ideal(10).unwrap();
        assert!(enc.count(f64::NAN).is_err());
        assert!(enc.count(f64::INFINITY).is_err());
        assert!(enc.count(1e300).is_err());
        let msg = enc.count(f64::NAN).unwrap_err().to_string();
        assert!(
            msg.starts_with("Encoder.count: position must be finite"),
            "{msg}"
        );
    }

    #[test]
    fn unwrap_16_bit_signed_and_unsigned() {
        // Unsigned counter going up through the wrap and back.
        let raw = [65530, 65535, 3, 10, 65534, 65500];
        assert_eq!(
            unwrap_counts(&raw, 16).unwrap(),
            vec![65530, 65535, 65539, 65546, 65534, 65500]
        );
        // Signed counter: the same motion read as int16.
        let raw = [32760, 32767, -32766, -32760, 32767];
        assert_eq!(
            unwrap_counts(&raw, 16).unwrap(),
            vec![32760, 32767, 32770, 32776, 32767]
        );
        assert!(unwrap_counts(&raw, 12).is_err());
        assert!(unwrap_counts(&[70000], 16).is_err());
        assert!(unwrap_counts(&[-129], 8).is_err());
        assert_eq!(unwrap_counts(&[], 32).unwrap(), Vec::<i64>::new());
    }

    #[test]
    fn unwrap_32_bit_long_run() {
        let modulus = 1i64 << 32;
        let truth: Vec<i64> = (0..10_000).map(|k| k * 1_000_003 - 7).collect();
        let raw: Vec<i64> = truth.iter().map(|c| c.rem_euclid(modulus)).collect();
        let un = unwrap_counts(&raw, 32).unwrap();
        let off = truth[0] - un[0];
        assert!(un.iter().zip(&truth).all(|(u, t)| u + off == *t));
    }
}

//! Why a closed loop went unstable: the likeliest cause among the error pole
//! times the period `lambda T`, the adaptation gain `kappa`, the boundary
//! layer `eps` and the period `T`, each scored against the paper's gains
//! scaled to the joint's inertia and period (the rule of
//! `encoder_ctrl.scaled_gains`, see the user guide's "Choosing the gains").

use crate::config::{Config, ControllerConfig};
use crate::error::CoreError;
use crate::preset as p;

/// The paper's error pole, adaptation gain and boundary layer scaled to the
/// inertia `m` and the period `t` (both finite and > 0; else `None`):
/// `lambda' = min(lambda, 0.2 / T')` (only a period above the paper's 1 ms
/// lowers it), `kappa' = kappa (M'/M) (lambda'/lambda)^2`, `eps' = eps (M
/// lambda) / (M' lambda')`.
pub fn scaled_gains(m: f64, t: f64) -> Option<(f64, f64, f64)> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !(positive(m) && positive(t)) {
        return None;
    }
    let (lam0, kappa0, m0) = (p::ERROR_POLE, p::ADAPTATION_GAIN, p::INERTIA);
    let lam = lam0.min(0.2 / t);
    let damping = (m0 * lam0) / (m * lam);
    let ratio = lam / lam0;
    Some((
        lam,
        kappa0 * (m / m0) * (ratio * ratio),
        p::BOUNDARY_LAYER * damping,
    ))
}

impl Config {
    /// Each cause's score (its gain over the scaled paper gain's, or the
    /// period over 2 ms), in the order error pole, adaptation gain and
    /// boundary layer (decomposition only), period; and the sentences
    /// naming the values to check.
    fn cause_scores(&self) -> (Vec<(&'static str, f64)>, Vec<String>) {
        let (inertia, error_pole) = match &self.controller {
            ControllerConfig::Decomposition(c) => (c.inertia, c.error_pole),
            ControllerConfig::Pd(c) => (c.inertia, c.error_pole),
            ControllerConfig::Nominal(c) => (c.inertia, c.error_pole),
        };
        let t = self.period;
        let inertia = inertia.unwrap_or(self.plant.inertia);
        let lam_t = error_pole * t;
        let mut parts = vec![format!(
            "lambda T = {} (error_pole {} 1/s x period {} s; \
             keep lambda near 200 1/s and lambda T at 0.2 or below)",
            py_g(lam_t, 3),
            py_g(error_pole, 6),
            py_g(t, 6)
        )];
        let mut scores: Vec<(&'static str, f64)> = vec![("error_pole", lam_t / 0.2)];
        if let Some((lam, kappa, eps)) = scaled_gains(inertia, t) {
            scores[0].1 = scores[0].1.max(error_pole / lam);
            if let ControllerConfig::Decomposition(c) = &self.controller {
                scores.push(("adaptation_gain", c.adaptation_gain / kappa));
                scores.push(("boundary_layer", eps / c.boundary_layer.max(1e-300)));
                parts.push(format!(
                    "kappa = {} (about {} for this inertia and period), eps = {} (about {}; \
                     a thinner layer makes the robust term chatter)",
                    py_g(c.adaptation_gain, 6),
                    py_g(kappa, 3),
                    py_g(c.boundary_layer, 6),
                    py_g(eps, 3)
                ));
            }
        }
        scores.push(("period", t / 2e-3));
        parts.push(format!("the period T = {} s", py_g(t, 6)));
        (scores, parts)
    }

    /// The likeliest cause of a divergence of this configuration, as its
    /// tag and a sentence naming it with the values to check: the cause of
    /// the largest score (the first of equal ones) when that score is above
    /// 1 (the value beyond its usual range); when none is, the tag is
    /// `"unknown"` and the sentence says that no gain and not the period is
    /// out of range (the paper's own gains and period are not blamed).
    pub fn likely_cause(&self) -> (&'static str, String) {
        let (scores, parts) = self.cause_scores();
        let mut tag = scores[0];
        for s in &scores[1..] {
            if s.1 > tag.1 {
                tag = *s;
            }
        }
        if tag.1.is_nan() || tag.1 <= 1.0 {
            tag = ("unknown", tag.1);
        }
        let name = match tag.0 {
            "error_pole" => "the error pole lambda too large",
            "adaptation_gain" => "kappa too large",
            "boundary_layer" => "eps too small",
            "period" => "the period too long",
            _ => {
                "none of the gains or the period: each is within its usual range, so look \
                 at the plant and the reference (friction or speeds the controller's model \
                 does not expect)"
            }
        };
        (
            tag.0,
            format!(
                "likely cause: {name}. Check {}. \
                 encoder_ctrl.scaled_gains(inertia, period) scales the paper's gains to this joint.",
                parts.join("; ")
            ),
        )
    }

    /// `error` of a closed-loop run of this configuration: a numerical
    /// failure becomes [`CoreError::Diverged`] with its likely cause; any
    /// other error is returned as it is.
    pub fn diverged(&self, error: CoreError) -> CoreError {
        match error {
            CoreError::Numerical { .. } => {
                let (cause, hint) = self.likely_cause();
                CoreError::Diverged {
                    error: Box::new(error),
                    cause,
                    hint,
                }
            }
            other => other,
        }
    }
}

/// `x` as Python's `format(x, f".{precision}g")` writes it: `precision`
/// significant digits, fixed notation for exponents in `[-4, precision)`,
/// else `1.5e-05`; trailing zeros dropped.
pub fn py_g(x: f64, precision: usize) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return x.to_string(); // inf, -inf
    }
    let p = precision.max(1);
    let sci = format!("{:.*e}", p - 1, x);
    let (mantissa, exp) = sci.split_once('e').expect("exponent notation has an e");
    let exp: i32 = exp.parse().expect("an integer exponent");
    if (-4..p as i32).contains(&exp) {
        let decimals = (p as i32 - 1 - exp) as usize;
        strip_zeros(&format!("{x:.decimals$}")).to_string()
    } else {
        format!("{}e{exp:+03}", strip_zeros(mantissa))
    }
}

/// `1.500` as `1.5`, `2.000` as `2`; text without a point unchanged.
fn strip_zeros(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_as_python_g() {
        // (value, precision, Python's format(value, f".{precision}g"))
        let table: &[(f64, usize, &str)] = &[
            (0.0, 6, "0"),
            (-0.0, 6, "-0"),
            (200.0, 6, "200"),
            (1e-3, 6, "0.001"),
            (1e-5, 6, "1e-05"),
            (1.5e-5, 6, "1.5e-05"),
            (2e6, 6, "2e+06"),
            (123456.0, 6, "123456"),
            (1234567.0, 6, "1.23457e+06"),
            (0.2, 3, "0.2"),
            (2.0, 3, "2"),
            (0.125, 2, "0.12"),
            (0.375, 2, "0.38"),
            (2.5, 1, "2"),
            (999.5, 3, "1e+03"),
            (0.00012345, 3, "0.000123"),
            (1e100, 3, "1e+100"),
            (-4.56789, 3, "-4.57"),
            (f64::INFINITY, 3, "inf"),
            (f64::NEG_INFINITY, 6, "-inf"),
            (f64::NAN, 6, "nan"),
        ];
        for &(x, p, want) in table {
            assert_eq!(py_g(x, p), want, "{x:?} .{p}g");
        }
    }

    #[test]
    fn the_paper_gains_scale_to_themselves_and_refuse_bad_inputs() {
        let (lam, kappa, eps) = scaled_gains(p::INERTIA, p::PERIOD).unwrap();
        assert_eq!((lam, kappa, eps), (200.0, 160.0, 0.1));
        let (lam, _, _) = scaled_gains(p::INERTIA, 2e-3).unwrap();
        assert_eq!(lam, 100.0);
        for (m, t) in [
            (0.0, 1e-3),
            (f64::INFINITY, 1e-3),
            (1.0, f64::NAN),
            (1.0, -1e-3),
        ] {
            assert_eq!(scaled_gains(m, t), None, "{m} {t}");
        }
    }

    /// The paper's configuration with this period, plant inertia and controller.
    fn with(period: f64, plant_inertia: f64, controller: ControllerConfig) -> Config {
        let mut c = Config::paper();
        c.period = period;
        c.plant.inertia = plant_inertia;
        c.controller = controller;
        c
    }

    fn decomposition(
        inertia: Option<f64>,
        error_pole: f64,
        adaptation_gain: f64,
        boundary_layer: f64,
    ) -> ControllerConfig {
        ControllerConfig::Decomposition(crate::config::controller::DecompositionConfig {
            inertia,
            error_pole,
            adaptation_gain,
            boundary_layer,
            ..Default::default()
        })
    }

    #[test]
    fn scores_as_the_python_transcription_computes_them() {
        // Expected values: the Python layer's transcription (tests/
        // test_structured_errors.py) on the same configurations, repr'd.
        use crate::config::controller::{NominalConfig, PdConfig};
        let pd = ControllerConfig::Pd(PdConfig {
            inertia: Some(1e6),
            error_pole: 1e6,
            ..Default::default()
        });
        let nominal = |error_pole| {
            ControllerConfig::Nominal(NominalConfig {
                error_pole,
                ..Default::default()
            })
        };
        let cases: [(Config, &[(&str, f64)]); 5] = [
            (
                with(5e-4, 0.76, decomposition(Some(0.05), 2000.0, 10.0, 0.003)),
                &[
                    ("error_pole", 10.0),
                    ("adaptation_gain", 0.9500000000000001),
                    ("boundary_layer", 506.6666666666667),
                    ("period", 0.25),
                ],
            ),
            (
                with(1e-3, 0.76, pd),
                &[("error_pole", 5000.0), ("period", 0.5)],
            ),
            (
                with(0.01, 3.0, decomposition(None, 200.0, 1234.5, 1e-5)),
                &[
                    ("error_pole", 10.0),
                    ("adaptation_gain", 195.46249999999998),
                    ("boundary_layer", 25333.333333333332),
                    ("period", 5.0),
                ],
            ),
            (
                with(2e-3, 2.0, nominal(150.0)),
                &[("error_pole", 1.5), ("period", 1.0)],
            ),
            // No scaled gains for an inertia of 0: lambda T alone.
            (
                with(2e-3, 0.0, decomposition(None, 150.0, 160.0, 0.1)),
                &[("error_pole", 1.4999999999999998), ("period", 1.0)],
            ),
        ];
        for (config, want) in cases {
            assert_eq!(config.cause_scores().0, want.to_vec());
        }
    }

    #[test]
    fn the_sentence_is_the_python_layers() {
        let c = with(5e-4, 0.76, decomposition(Some(0.05), 2000.0, 10.0, 0.003));
        assert_eq!(
            c.likely_cause(),
            (
                "boundary_layer",
                "likely cause: eps too small. Check lambda T = 1 (error_pole 2000 1/s x period \
                 0.0005 s; keep lambda near 200 1/s and lambda T at 0.2 or below); kappa = 10 \
                 (about 10.5 for this inertia and period), eps = 0.003 (about 1.52; a thinner \
                 layer makes the robust term chatter); the period T = 0.0005 s. \
                 encoder_ctrl.scaled_gains(inertia, period) scales the paper's gains to this \
                 joint."
                    .to_string()
            )
        );
        let pd = ControllerConfig::Pd(crate::config::controller::PdConfig {
            inertia: Some(1e6),
            error_pole: 1e6,
            ..Default::default()
        });
        assert_eq!(
            with(1e-3, 0.76, pd).likely_cause().1,
            "likely cause: the error pole lambda too large. Check lambda T = 1e+03 (error_pole \
             1e+06 1/s x period 0.001 s; keep lambda near 200 1/s and lambda T at 0.2 or below); \
             the period T = 0.001 s. encoder_ctrl.scaled_gains(inertia, period) scales the \
             paper's gains to this joint."
        );
    }

    #[test]
    fn names_the_largest_score() {
        let named = |c: &Config, tag: &str, name: &str| {
            let (t, sentence) = c.likely_cause();
            assert_eq!(t, tag);
            assert!(sentence.starts_with(&format!("likely cause: {name}")));
            assert!(sentence.contains(". Check "));
        };
        let mut c = Config::paper();
        // The paper's own gains and period (scores 1, 1, 1, 0.5): none is
        // beyond its usual range, so none is blamed.
        named(&c, "unknown", "none of the gains or the period");
        // Just beyond its range: blamed.
        if let ControllerConfig::Decomposition(d) = &mut c.controller {
            d.error_pole = 201.0;
        }
        named(&c, "error_pole", "the error pole lambda too large");
        if let ControllerConfig::Decomposition(d) = &mut c.controller {
            d.adaptation_gain = 1e4;
        }
        named(&c, "adaptation_gain", "kappa too large");
        if let ControllerConfig::Decomposition(d) = &mut c.controller {
            d.boundary_layer = 1e-6;
        }
        named(&c, "boundary_layer", "eps too small");
        c.controller = ControllerConfig::Pd(crate::config::controller::PdConfig {
            error_pole: 0.1,
            ..Default::default()
        });
        c.period = 1.0;
        named(&c, "period", "the period too long");
        let numerical = CoreError::Numerical {
            context: "Simulation",
            message: "x".into(),
        };
        let e = c.diverged(numerical);
        assert_eq!(e.cause(), Some("period"));
        assert!(e
            .to_string()
            .starts_with("Simulation: x; likely cause: the period"));
        let other = CoreError::invalid("a", "b", "c", 1);
        assert_eq!(c.diverged(other.clone()), other);
    }
}

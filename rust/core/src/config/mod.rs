//! The one configuration of a closed-loop experiment, owned by the core.
//!
//! A [`Config`] is a tree of serde structs: encoder, estimator (a kind),
//! plant, controller (a kind), reference (a kind), period, duration and
//! seed. Every field's type, default (read from [`preset`](crate::preset))
//! and doc are written once, where the field is declared
//! (`config/macros.rs`); every range is checked once, by the constructor of the
//! object its section builds, and reported at the field's path:
//! `plant.friction.coulomb: must be a finite number >= 0, got -1`.
//!
//! [`Config::paper`] is the one place the paper's experiment is assembled;
//! [`Simulation::from_config`](crate::simulation::Simulation::from_config)
//! builds the whole loop from a configuration, and Python hands one across
//! once (a dict, converted by serde).
//!
//! A new estimator, controller or reference kind is its module, one line
//! in the `kinds!` registration of [`estimator`], [`controller`] or
//! [`reference`](mod@reference) and its section with a [`Build`] impl (its
//! build arm).

mod content;
#[macro_use]
pub(crate) mod macros;
pub mod controller;
pub mod estimator;
pub mod plant;
pub mod reference;

use serde::de::{DeserializeSeed, MapAccess};
use serde::{Deserializer, Serialize};

use crate::encoder::Encoder;
use crate::error::{
    require_int_in, require_nonnegative, require_positive_finite, CoreError, CoreResult,
};
use crate::friction::FrictionParams;
use crate::plant::Plant;
use crate::preset as p;

pub use controller::{AnyController, ControllerConfig};
pub use estimator::{AnyEstimator, EstimatorConfig};
pub use plant::{
    AnyFriction, AnyIntegrator, FlexibleConfig, FrictionConfig, IntegratorConfig,
    LuGreFrictionConfig, PlantConfig, Rk4Config, StaticFrictionConfig, TaylorConfig,
};
pub use reference::{AnyReference, ReferenceConfig};

/// One field of a section: its name, its Rust type and its doc.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldSchema {
    pub name: &'static str,
    pub type_name: &'static str,
    pub doc: &'static str,
}

/// A section's doc and fields, in declaration order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SectionSchema {
    pub doc: &'static str,
    pub fields: Vec<FieldSchema>,
}

/// One registered kind: its tag, doc, fields and default configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KindSchema<C> {
    pub kind: &'static str,
    pub doc: &'static str,
    pub section: SectionSchema,
    pub default: C,
}

/// A configuration section declared by `section!`.
pub trait Section: Default {
    fn schema() -> SectionSchema;
}

/// What every kind's build arm may need besides its own section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BuildContext {
    /// Encoder resolution `R` \[rad\].
    pub resolution: f64,
    /// Control period `T` \[s\].
    pub period: f64,
    /// The plant's inertia `M` [kg m^2]: a controller's nominal inertia
    /// when its section gives none.
    pub plant_inertia: f64,
    /// The plant's friction: a controller's nominal friction when its
    /// section gives none.
    pub plant_friction: FrictionParams,
}

impl BuildContext {
    /// The nominal inertia: `given`, or the plant's when none.
    pub fn nominal_inertia(&self, given: Option<f64>) -> f64 {
        given.unwrap_or(self.plant_inertia)
    }

    /// The nominal friction: `given` (built, errors at `path`), or the
    /// plant's when none.
    pub fn nominal_friction(
        &self,
        given: Option<&FrictionConfig>,
        path: &str,
    ) -> CoreResult<FrictionParams> {
        match given {
            Some(f) => f.params(path),
            None => Ok(self.plant_friction),
        }
    }
}

/// `error` located at the field path `path`; with an empty path (an object
/// built directly, not from a configuration) it keeps naming the
/// constructor's parameter: `Plant: inertia must be ...`.
pub fn locate(error: CoreError, path: &str) -> CoreError {
    if path.is_empty() {
        error
    } else {
        error.at(path)
    }
}

/// `path.name`, or empty under an empty `path` (see [`locate`]).
pub fn subpath(path: &str, name: &str) -> String {
    if path.is_empty() {
        String::new()
    } else {
        format!("{path}.{name}")
    }
}

/// The build arm of a kind: its section builds the object from what it
/// needs besides (`C`: the [`BuildContext`] of the loop, or nothing).
pub trait Build<C = BuildContext> {
    type Output;
    /// Build the object; errors name the field under `path`.
    fn build(&self, context: &C, path: &str) -> CoreResult<Self::Output>;
}

section! {
    /// The incremental encoder (the paper's eq. 1; docs/method.rst). Uneven edges draw on
    /// the configuration's `seed`.
    EncoderConfig {
        /// Pulses per revolution `N`; resolution `R = 2 pi / N` rad (eq. 1).
        pulses_per_rev: i64 = p::PULSES_PER_REV as i64,
        /// Offset of edge 0 in counts, in `[0, 1)`.
        phase: f64 = p::ENCODER_PHASE,
        /// Bound of each edge's error in counts, in `[0, 0.5)` (Remark 3).
        edge_tolerance: f64 = p::EDGE_TOLERANCE,
    }
}

impl EncoderConfig {
    pub fn build(&self, seed: i64, path: &str) -> CoreResult<Encoder> {
        Encoder::new(self.pulses_per_rev, self.phase, self.edge_tolerance, seed)
            .map_err(|e| locate(e, path))
    }
}

section! {
    /// A whole closed-loop experiment: the loop of docs/method.rst with one
    /// section per part. The defaults are the paper preset.
    Config {
        /// The encoder.
        encoder: EncoderConfig = EncoderConfig::default(),
        /// The velocity estimator.
        estimator: EstimatorConfig = EstimatorConfig::default(),
        /// The true joint.
        plant: PlantConfig = PlantConfig::default(),
        /// The control law and its model of the joint.
        controller: ControllerConfig = ControllerConfig::default(),
        /// The reference trajectory.
        reference: ReferenceConfig = ReferenceConfig::default(),
        /// Control period `T` \[s\], > 0 (1 ms in the paper).
        period: f64 = p::PERIOD,
        /// Length of a whole run \[s\], >= 0 (8 s: two periods of the reference).
        duration: f64 = p::DURATION,
        /// Seed of every random element (the encoder's edge errors and the
        /// differentiator's output noise, each in a stream of its own).
        seed: i64 = 0,
        /// Drive delay \[samples\], in `[0, MAX_DELAY_STEPS]`: the torque
        /// computed from sample `k` reaches the plant from sample
        /// `k + delay_steps` on (zero torque before the first computed one
        /// arrives); 0: applied at once.
        delay_steps: i64 = 0,
    }
}

/// Largest drive delay accepted \[samples\] (`Config::delay_steps`): 2^20,
/// about 17 minutes at 1 kHz (the queue holds one number per sample).
pub const MAX_DELAY_STEPS: i64 = 1 << 20;

/// The parts a configuration builds, consistent with each other (the
/// estimator and controller use the encoder's resolution and the period).
#[derive(Debug, Clone)]
pub struct Parts {
    pub encoder: Encoder,
    pub estimator: AnyEstimator,
    pub plant: Plant,
    pub controller: AnyController,
    pub reference: AnyReference,
    /// Control period `T` \[s\].
    pub period: f64,
    /// Drive delay \[samples\] (`Config::delay_steps`).
    pub delay_steps: usize,
}

/// The schema of the whole tree, for Python's dataclasses and docs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConfigSchema {
    pub config: SectionSchema,
    pub encoder: SectionSchema,
    pub friction: Vec<KindSchema<FrictionConfig>>,
    pub integrator: Vec<KindSchema<IntegratorConfig>>,
    pub flexible: SectionSchema,
    pub plant: SectionSchema,
    pub estimator: Vec<KindSchema<EstimatorConfig>>,
    pub controller: Vec<KindSchema<ControllerConfig>>,
    pub reference: Vec<KindSchema<ReferenceConfig>>,
    /// The paper preset, [`Config::paper`].
    pub paper: Config,
    /// The default of the flexible mode (absent from the paper preset,
    /// whose joint is rigid).
    pub flexible_default: FlexibleConfig,
}

impl Config {
    /// The paper's experiment with the paper preset: decomposition
    /// controller, backward estimator with `s = 100`, `m = 200`, the Table 1
    /// plant with the position-dependent friction, the cosine reference,
    /// 8 s at 1 kHz. The one place it is assembled: every default of every
    /// section is the preset.
    pub fn paper() -> Self {
        Config::default()
    }

    /// Read a configuration from any serde deserializer (a Python dict, a
    /// TOML or JSON table). Missing fields take their defaults; unknown
    /// fields, unknown kinds and wrong types are refused with the field path.
    /// Ranges are checked by [`Config::validate`].
    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> CoreResult<Config> {
        deserialize_section(deserializer, "")
    }

    /// Check every value by building every part; the first error names its field.
    pub fn validate(&self) -> CoreResult<()> {
        self.build().map(|_| ())
    }

    /// Build every part of the loop, each from its section, in the order
    /// encoder, plant, estimator, controller, reference. The first invalid
    /// value is refused with its field path.
    ///
    /// A controller whose `inertia` or `nominal` friction is none takes the
    /// plant's: the joint is described once, in `plant`.
    pub fn build(&self) -> CoreResult<Parts> {
        require_positive_finite("Config", "period", self.period).map_err(|e| e.at(""))?;
        require_nonnegative("Config", "duration", self.duration).map_err(|e| e.at(""))?;
        let delay_steps = require_int_in(
            "Config",
            "delay_steps",
            self.delay_steps,
            0,
            MAX_DELAY_STEPS,
        )
        .map_err(|e| e.at(""))?;
        let encoder = self.encoder.build(self.seed, "encoder")?;
        let plant = self.plant.build("plant")?;
        let context = BuildContext {
            resolution: encoder.resolution(),
            period: self.period,
            plant_inertia: self.plant.inertia,
            plant_friction: self.plant.friction.params("plant.friction")?,
        };
        let estimator = match self.estimator.build(&context, "estimator")? {
            AnyEstimator::Differentiator(d) => AnyEstimator::Differentiator(d.reseeded(self.seed)),
            other => other,
        };
        Ok(Parts {
            estimator,
            plant,
            controller: self.controller.build(&context, "controller")?,
            reference: self.reference.build(&context, "reference")?,
            encoder,
            period: self.period,
            delay_steps,
        })
    }

    /// The schema of every section and kind, with the paper preset.
    pub fn full_schema() -> ConfigSchema {
        ConfigSchema {
            config: <Config as Section>::schema(),
            encoder: EncoderConfig::schema(),
            friction: FrictionConfig::schema(),
            integrator: IntegratorConfig::schema(),
            flexible: FlexibleConfig::schema(),
            plant: <PlantConfig as Section>::schema(),
            estimator: EstimatorConfig::schema(),
            controller: ControllerConfig::schema(),
            reference: ReferenceConfig::schema(),
            paper: Config::paper(),
            flexible_default: FlexibleConfig::default(),
        }
    }
}

/// Read any section from a serde deserializer (a Python dict, a TOML or
/// JSON table): missing fields take their defaults; unknown fields, unknown
/// kinds and wrong types are refused with the field path under `prefix`
/// (`plant` for a [`PlantConfig`] read alone).
pub fn deserialize_section<'de, T, D>(deserializer: D, prefix: &str) -> CoreResult<T>
where
    T: serde::Deserialize<'de>,
    D: Deserializer<'de>,
{
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let full = e.inner().to_string();
        // An error in an entry read before its table's `kind` carries the
        // rest of its path at the front of the message.
        let (kept, message) = content::split_path(&full);
        let message = message.to_string();
        // serde says "invalid type: ..."; a Python source says
        // "TypeError: ..." or "unexpected type: ..." / "unsupported type ...".
        let wrong_type = [
            "invalid type",
            "TypeError",
            "unexpected type",
            "unsupported type",
        ]
        .iter()
        .any(|p| message.starts_with(p));
        let message = message
            .strip_prefix("TypeError: ")
            .unwrap_or(&message)
            .to_string();
        // (The reader may have noted the path of a kept entry already: an
        // entry it could not read ends there.)
        let inner = match (e.path().to_string(), kept) {
            (inner, None) => inner,
            (inner, Some(kept)) if inner == "." => kept.to_string(),
            (inner, Some(kept)) if inner == kept || inner.ends_with(&format!(".{kept}")) => inner,
            (inner, Some(kept)) => format!("{inner}.{kept}"),
        };
        let path = match (prefix, inner.as_str()) {
            ("", inner) => inner.to_string(),
            (prefix, ".") => prefix.to_string(),
            (prefix, inner) => format!("{prefix}.{inner}"),
        };
        CoreError::Schema {
            path,
            wrong_type,
            message,
        }
    })
}

/// Reads a `kind` tag and refuses one that is not registered, so the error
/// is reported at the tag's own path (`estimator.kind`).
pub struct TagSeed(pub &'static [&'static str]);

impl<'de> DeserializeSeed<'de> for TagSeed {
    type Value = String;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<String, D::Error> {
        let tag = <String as serde::Deserialize>::deserialize(d)?;
        if self.0.contains(&tag.as_str()) {
            Ok(tag)
        } else {
            Err(serde::de::Error::unknown_variant(&tag, self.0))
        }
    }
}

pub use content::{Content, Entries, Kept};

/// Read a table's entries up to its `kind` tag (checked against `kinds`):
/// the tag (`None` when the table has none) and the entries before it, to
/// be read again ([`Kept`]) with the rest of the table once the kind is
/// known. With `kind` first (as the Python layer writes it) nothing is kept.
pub fn read_kind<'de, A: MapAccess<'de>>(
    map: &mut A,
    kinds: &'static [&'static str],
) -> Result<(Option<String>, Entries), A::Error> {
    let mut kept = Vec::new();
    while let Some(key) = map.next_key::<Content>()? {
        if key == Content::Str("kind".to_string()) {
            return Ok((Some(map.next_value_seed(TagSeed(kinds))?), kept));
        }
        // A value the input cannot read as any type (a Python int beyond
        // 128 bits) is refused when read as its field's type, with the
        // input's own words for that type.
        let value = match map.next_value::<Content>() {
            Ok(value) => value,
            Err(e) if e.to_string().starts_with(content::OVERFLOW) => {
                Content::Unreadable(e.to_string())
            }
            Err(e) => return Err(e),
        };
        kept.push((key, value));
    }
    Ok((None, kept))
}

#[cfg(test)]
mod tests;

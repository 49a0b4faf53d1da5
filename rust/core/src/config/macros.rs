//! The two macros that write a configuration schema once: [`section!`] for a
//! struct of fields, [`kinds!`] for a choice of kinds (estimators,
//! controllers, references).
//!
//! Each field's type, default and doc are written once, at the field. From
//! that one place the macros derive the serde struct, its `Default` (the
//! preset), and the [`SectionSchema`](super::SectionSchema) that Python reads
//! to build its dataclasses and their docs. Ranges are checked once, by the
//! constructor of the object a section builds; [`CoreError::at`] turns the
//! constructor's parameter into the field path.
//!
//! A doc may escape Markdown's brackets (`\[rad\]`, so that rustdoc does
//! not read a unit as a link); `doc_text!` removes those escapes from the
//! text the schema hands on, at compile time.
//!
//! [`CoreError::at`]: crate::error::CoreError::at

/// The length of `doc` without its `\[` and `\]` escapes.
pub const fn unescaped_len(doc: &str) -> usize {
    let bytes = doc.as_bytes();
    let (mut i, mut n) = (0, 0);
    while i < bytes.len() {
        if is_bracket_escape(bytes, i) {
            i += 1;
        }
        n += 1;
        i += 1;
    }
    n
}

/// `doc` with `\[` and `\]` read as `[` and `]`, in `N` bytes
/// (`N = unescaped_len(doc)`).
pub const fn unescape<const N: usize>(doc: &str) -> [u8; N] {
    let bytes = doc.as_bytes();
    let mut out = [0u8; N];
    let (mut i, mut n) = (0, 0);
    while i < bytes.len() {
        if is_bracket_escape(bytes, i) {
            i += 1;
        }
        out[n] = bytes[i];
        n += 1;
        i += 1;
    }
    out
}

/// Whether `bytes[i]` is a backslash escaping the bracket after it.
const fn is_bracket_escape(bytes: &[u8], i: usize) -> bool {
    bytes[i] == b'\\' && i + 1 < bytes.len() && (bytes[i + 1] == b'[' || bytes[i + 1] == b']')
}

/// The doc literals concatenated, with their bracket escapes removed: a
/// `&'static str` computed at compile time.
macro_rules! doc_text {
    ($($doc:expr),* $(,)?) => {{
        const RAW: &str = concat!($($doc),*);
        const BYTES: [u8; $crate::config::macros::unescaped_len(RAW)] =
            $crate::config::macros::unescape(RAW);
        const TEXT: &str = match core::str::from_utf8(&BYTES) {
            Ok(text) => text,
            Err(_) => panic!("a doc comment is not UTF-8 once unescaped"),
        };
        TEXT
    }};
}
pub(crate) use doc_text;

/// A configuration section: a struct whose fields carry their doc, type and
/// default (`name: Type = default`), deserialized with missing fields taking
/// their defaults and unknown fields refused.
macro_rules! section {
    (
        $(#[doc = $sdoc:literal])*
        $name:ident {
            $(
                $(#[doc = $fdoc:literal])*
                $field:ident : $ty:ty = $default:expr
            ),* $(,)?
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct $name {
            $( $(#[doc = $fdoc])* pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                $name { $( $field: $default, )* }
            }
        }

        impl $crate::config::Section for $name {
            fn schema() -> $crate::config::SectionSchema {
                $crate::config::SectionSchema {
                    doc: $crate::config::macros::doc_text!($($sdoc, "\n"),*),
                    fields: vec![$(
                        $crate::config::FieldSchema {
                            name: stringify!($field).trim_start_matches("r#"),
                            type_name: stringify!($ty),
                            doc: $crate::config::macros::doc_text!($($fdoc, "\n"),*),
                        }
                    ),*],
                }
            }
        }
    };
}

/// A choice of kinds: one registration line per kind,
/// `"tag" => Variant(ConfigSection, BuiltType)`.
///
/// Generates the configuration enum (serialized with its `kind` tag first,
/// then the kind's fields), the enum of built objects with a dispatch macro
/// over it, the list of tags, the schema of every kind and `build`, which
/// calls each section's [`Build`](super::Build) impl (its build arm).
///
/// Deserialization reads the table up to its `kind` (keeping the entries
/// before it) and then the kind's fields, so `kind` may come anywhere and a
/// wrong value is reported at its exact path (`estimator.max_steps`);
/// without `kind` the table is read as the default kind.
macro_rules! kinds {
    (@context) => { $crate::config::BuildContext };
    (@context $ctx:ty) => { $ctx };
    (
        $d:tt
        $(#[doc = $edoc:literal])*
        config $config:ident, built $built:ident, dispatch $dispatch:ident, default $default:ident
        $(, context $ctx:ty)?;
        $(
            $(#[doc = $vdoc:literal])*
            $tag:literal => $variant:ident($section:ty, $object:ty)
        ),* $(,)?
    ) => {
        $(#[doc = $edoc])*
        #[derive(Debug, Clone, PartialEq, serde::Serialize)]
        #[serde(tag = "kind")]
        pub enum $config {
            $( $(#[doc = $vdoc])* #[serde(rename = $tag)] $variant($section), )*
        }

        /// The objects the configuration builds, dispatched without a virtual call.
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone)]
        pub enum $built {
            $( $variant($object), )*
        }

        /// `match` over every built kind with the same body.
        #[allow(unused_macros)]
        macro_rules! $dispatch {
            ($d value:expr, $d e:ident => $d body:expr) => {
                match $d value {
                    $( $built::$variant($d e) => $d body, )*
                }
            };
        }
        #[allow(unused_imports)]
        pub(crate) use $dispatch;

        impl Default for $config {
            fn default() -> Self {
                $config::$default(Default::default())
            }
        }

        impl $config {
            /// The tags of every registered kind.
            pub const KINDS: &'static [&'static str] = &[$($tag),*];

            /// This configuration's tag.
            pub fn kind(&self) -> &'static str {
                match self {
                    $( $config::$variant(_) => $tag, )*
                }
            }

            /// The schema of every kind, in registration order.
            pub fn schema() -> Vec<$crate::config::KindSchema<$config>> {
                use $crate::config::Section;
                vec![$(
                    $crate::config::KindSchema {
                        kind: $tag,
                        doc: $crate::config::macros::doc_text!($($vdoc, "\n"),*),
                        section: <$section>::schema(),
                        default: $config::$variant(<$section>::default()),
                    }
                ),*]
            }

            /// Build the configured object; errors name the field under `path`.
            pub fn build(
                &self,
                context: &kinds!(@context $($ctx)?),
                path: &str,
            ) -> $crate::error::CoreResult<$built> {
                use $crate::config::Build;
                match self {
                    $( $config::$variant(c) => c.build(context, path).map($built::$variant), )*
                }
            }
        }

        impl<'de> serde::Deserialize<'de> for $config {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct KindVisitor;
                impl<'de> serde::de::Visitor<'de> for KindVisitor {
                    type Value = $config;
                    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                        write!(f, "a table with `kind` (one of {:?}) and its fields", $config::KINDS)
                    }
                    // A bare tag is that kind with every default: `integrator = "rk4"`.
                    fn visit_str<E: serde::de::Error>(self, tag: &str) -> Result<$config, E> {
                        match tag {
                            $( $tag => Ok($config::$variant(<$section>::default())), )*
                            other => Err(E::unknown_variant(other, $config::KINDS)),
                        }
                    }
                    fn visit_map<A: serde::de::MapAccess<'de>>(
                        self,
                        mut map: A,
                    ) -> Result<$config, A::Error> {
                        use serde::de::{Deserialize, Error};
                        let (tag, kept) = $crate::config::read_kind(&mut map, $config::KINDS)?;
                        let tag = tag.unwrap_or_else(|| $config::default().kind().to_string());
                        let rest = $crate::config::Kept::new(kept, map);
                        let fields = serde::de::value::MapAccessDeserializer::new(rest);
                        match tag.as_str() {
                            $( $tag => <$section>::deserialize(fields).map($config::$variant), )*
                            other => Err(A::Error::unknown_variant(other, $config::KINDS)),
                        }
                    }
                }
                d.deserialize_any(KindVisitor)
            }
        }
    };
}

#[cfg(test)]
mod tests {
    /// Every string of `value`, recursively.
    fn strings(value: &serde_json::Value, out: &mut Vec<String>) {
        match value {
            serde_json::Value::String(s) => out.push(s.clone()),
            serde_json::Value::Array(items) => items.iter().for_each(|v| strings(v, out)),
            serde_json::Value::Object(map) => map.values().for_each(|v| strings(v, out)),
            _ => {}
        }
    }

    #[test]
    fn doc_text_removes_only_bracket_escapes() {
        assert_eq!(doc_text!("a \\[rad\\] b", "\n"), "a [rad] b\n");
        assert_eq!(doc_text!("\\[", "s", "\\]"), "[s]");
        assert_eq!(doc_text!("µ \\[Hz\\] é"), "µ [Hz] é");
        assert_eq!(doc_text!("`a\\b` \\n [x] \\"), "`a\\b` \\n [x] \\");
        assert_eq!(doc_text!(), "");
    }

    #[test]
    fn schema_and_preset_docs_carry_no_escapes() {
        let mut docs = Vec::new();
        strings(
            &serde_json::to_value(crate::config::Config::full_schema()).unwrap(),
            &mut docs,
        );
        docs.extend(crate::preset::entries().iter().map(|e| e.doc.to_string()));
        docs.extend(
            crate::records::STEP_COLUMNS
                .iter()
                .map(|c| c.doc.to_string()),
        );
        assert!(docs
            .iter()
            .all(|d| !d.contains("\\[") && !d.contains("\\]")));
        // The units the doc comments escape reach the schema as brackets.
        for unit in ["[rad]", "[s]", "[Hz]", "[samples]"] {
            assert!(docs.iter().any(|d| d.contains(unit)), "{unit}");
        }
    }
}

//! The one error type of the core.
//!
//! Every fallible function in the core returns [`CoreError`]; the Python binding
//! converts it into `ValueError` (invalid input: `ConfigError` for a
//! configuration's field, `ParameterError` for a constructor's parameter),
//! `DivergenceError` (the closed loop went unstable) or `RuntimeError` (another
//! failure of the computation itself), with the variant's parts as the
//! exception's attributes (see [`CoreError::path`] and its neighbours).
//! Messages start with the function or class that refused the input, name
//! the parameter, say what is accepted and show the value that was given.

use std::fmt;

/// Errors raised by the encoder_ctrl core.
#[derive(Debug, Clone, PartialEq)]
pub enum CoreError {
    /// A parameter or input value outside its accepted range.
    InvalidParameter {
        /// Function or type that refused the value, e.g. `"Encoder"`.
        context: &'static str,
        /// Parameter name as the user wrote it, e.g. `"pulses_per_rev"`.
        name: &'static str,
        /// What is accepted, e.g. `"an integer >= 1"`.
        expected: String,
        /// The offending value, already formatted.
        got: String,
    },
    /// A computation that could not complete (not the caller's fault in the
    /// usual sense; e.g. an integration that failed to converge).
    Numerical {
        context: &'static str,
        message: String,
    },
    /// Stopped on request (Ctrl-C) after `done` items of work.
    Interrupted { context: &'static str, done: u64 },
    /// An allocation of `bytes` failed (mapped to `MemoryError`).
    OutOfMemory { context: &'static str, bytes: u128 },
    /// A configuration value outside its range, named by its field path
    /// (`plant.friction.coulomb`).
    InvalidField {
        /// Dotted path of the field in the configuration tree.
        path: String,
        /// What is accepted.
        expected: String,
        /// The offending value, already formatted.
        got: String,
    },
    /// A configuration that does not have the schema's shape: an unknown or
    /// missing key, an unknown kind, or a value of the wrong type.
    Schema {
        /// Dotted path of the field (`.` for the root).
        path: String,
        /// What is wrong, as the deserializer says it.
        message: String,
        /// Whether the value has the wrong type (`TypeError` in Python).
        wrong_type: bool,
    },
    /// A text file (a CSV log) that does not have the expected format,
    /// located by its line and, where one is concerned, its column. The
    /// caller adds the file's name (`log.csv, line 4, column 'count': ...`).
    Format {
        /// Line number, from 1 (the header is line 1).
        line: usize,
        /// The column's name, when the error concerns one value.
        column: Option<String>,
        /// What is wrong, with the offending text quoted.
        message: String,
    },
    /// The error of configuration `index` of a batch (`configs[3]: ...`).
    InRun { index: usize, error: Box<CoreError> },
    /// The closed loop went numerically unstable: the numerical `error`,
    /// the tag of its likeliest cause (`"error_pole"`, `"adaptation_gain"`,
    /// `"boundary_layer"` or `"period"`) and a sentence naming it with the
    /// values to check (see `Config::diverged`).
    Diverged {
        error: Box<CoreError>,
        cause: &'static str,
        hint: String,
    },
}

impl CoreError {
    /// Shorthand for [`CoreError::InvalidParameter`].
    pub fn invalid(
        context: &'static str,
        name: &'static str,
        expected: impl Into<String>,
        got: impl fmt::Display,
    ) -> Self {
        CoreError::InvalidParameter {
            context,
            name,
            expected: expected.into(),
            got: got.to_string(),
        }
    }

    /// True for errors caused by invalid input (mapped to `ValueError`, or
    /// `TypeError` when [`CoreError::is_wrong_type`]).
    pub fn is_invalid_input(&self) -> bool {
        match self {
            CoreError::InRun { error, .. } => error.is_invalid_input(),
            e => matches!(
                e,
                CoreError::InvalidParameter { .. }
                    | CoreError::InvalidField { .. }
                    | CoreError::Schema { .. }
                    | CoreError::Format { .. }
            ),
        }
    }

    /// Shorthand for [`CoreError::OutOfMemory`] of `count` items of `T`.
    pub fn out_of_memory<T>(context: &'static str, count: usize) -> Self {
        CoreError::OutOfMemory {
            context,
            bytes: count as u128 * std::mem::size_of::<T>() as u128,
        }
    }

    /// True when the input has the wrong type rather than a wrong value.
    pub fn is_wrong_type(&self) -> bool {
        match self {
            CoreError::InRun { error, .. } => error.is_wrong_type(),
            e => matches!(
                e,
                CoreError::Schema {
                    wrong_type: true,
                    ..
                }
            ),
        }
    }

    /// This error as that of configuration `index` of a batch.
    pub fn in_run(self, index: usize) -> Self {
        CoreError::InRun {
            index,
            error: Box::new(self),
        }
    }

    /// The error inside [`CoreError::InRun`], or this one.
    pub fn innermost(&self) -> &CoreError {
        match self {
            CoreError::InRun { error, .. } => error.innermost(),
            e => e,
        }
    }

    /// The index of the configuration in a batch ([`CoreError::InRun`]).
    pub fn run(&self) -> Option<usize> {
        match self {
            CoreError::InRun { index, .. } => Some(*index),
            _ => None,
        }
    }

    /// The dotted field path of a configuration error (`.` for the root).
    pub fn path(&self) -> Option<&str> {
        match self.innermost() {
            CoreError::InvalidField { path, .. } | CoreError::Schema { path, .. } => Some(path),
            _ => None,
        }
    }

    /// The parameter an [`CoreError::InvalidParameter`] names, and the
    /// function or type that refused it.
    pub fn parameter(&self) -> Option<(&'static str, &'static str)> {
        match self.innermost() {
            CoreError::InvalidParameter { context, name, .. } => Some((context, name)),
            _ => None,
        }
    }

    /// What is accepted and the value given, where the error has them.
    pub fn expected_got(&self) -> Option<(&str, &str)> {
        match self.innermost() {
            CoreError::InvalidParameter { expected, got, .. }
            | CoreError::InvalidField { expected, got, .. } => Some((expected, got)),
            _ => None,
        }
    }

    /// What is wrong, without the path or the context that locates it
    /// (`must be a finite number >= 0, got -1`).
    pub fn reason(&self) -> String {
        match self.innermost() {
            CoreError::InvalidParameter {
                name,
                expected,
                got,
                ..
            } => format!("{name} must be {expected}, got {got}"),
            CoreError::InvalidField { expected, got, .. } => {
                format!("must be {expected}, got {got}")
            }
            CoreError::Schema { message, .. } => message.clone(),
            e => e.to_string(),
        }
    }

    /// The tag of the likeliest cause of a [`CoreError::Diverged`].
    pub fn cause(&self) -> Option<&'static str> {
        match self.innermost() {
            CoreError::Diverged { cause, .. } => Some(cause),
            _ => None,
        }
    }

    /// The error of a constructor called for the configuration section at
    /// `prefix`: its parameter becomes the field `prefix.name`.
    pub fn at(self, prefix: &str) -> Self {
        self.at_renamed(prefix, &[])
    }

    /// As [`CoreError::at`], with the constructor's parameter names mapped
    /// to the section's field names where they differ (`(parameter, field)`).
    pub fn at_renamed(self, prefix: &str, renames: &[(&str, &str)]) -> Self {
        match self {
            CoreError::InvalidParameter {
                name,
                expected,
                got,
                ..
            } => {
                let field = renames
                    .iter()
                    .find(|(from, _)| *from == name)
                    .map_or(name, |(_, to)| *to);
                CoreError::InvalidField {
                    path: join_path(prefix, field),
                    expected,
                    got,
                }
            }
            CoreError::InvalidField {
                path,
                expected,
                got,
            } => CoreError::InvalidField {
                path: join_path(prefix, &path),
                expected,
                got,
            },
            other => other,
        }
    }
}

/// `prefix.name`, or `name` at the root.
fn join_path(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

impl fmt::Display for CoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CoreError::InvalidParameter {
                context,
                name,
                expected,
                got,
            } => write!(f, "{context}: {name} must be {expected}, got {got}"),
            CoreError::Numerical { context, message } => write!(f, "{context}: {message}"),
            CoreError::Interrupted { context, done } => {
                write!(f, "{context}: interrupted after {done} items")
            }
            CoreError::OutOfMemory { context, bytes } => write!(
                f,
                "{context}: cannot allocate {bytes} bytes ({:.3} GB) for the result",
                *bytes as f64 / 1e9
            ),
            CoreError::InvalidField {
                path,
                expected,
                got,
            } => write!(f, "{path}: must be {expected}, got {got}"),
            CoreError::Schema { path, message, .. } => write!(f, "{path}: {message}"),
            CoreError::Format {
                line,
                column: Some(column),
                message,
            } => write!(f, "line {line}, column {}: {message}", quoted(column)),
            CoreError::Format {
                line,
                column: None,
                message,
            } => write!(f, "line {line}: {message}"),
            CoreError::InRun { index, error } => write!(f, "configs[{index}]: {error}"),
            CoreError::Diverged { error, hint, .. } => write!(f, "{error}; {hint}"),
        }
    }
}

impl std::error::Error for CoreError {}

/// An `f64` shown as Python's `repr` would, near enough: the shortest
/// round-trip digits, exponent notation for large and small values
/// (`1e308`, not 309 digits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Real(pub f64);

impl fmt::Display for Real {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.0)
    }
}

/// Longest text [`quoted`] shows in full; longer text is cut with `...`.
const QUOTE_MAX_CHARS: usize = 40;

/// `text` in single quotes as Python's `repr` shows a string: quotes,
/// backslashes and control characters escaped, cut after 40 characters.
pub fn quoted(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(4 * QUOTE_MAX_CHARS) + 2);
    out.push('\'');
    for (i, c) in text.chars().enumerate() {
        if i == QUOTE_MAX_CHARS {
            out.push_str("...");
            break;
        }
        match c {
            '\'' => out.push_str("\\'"),
            '\\' => out.push_str("\\\\"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            '\n' => out.push_str("\\n"),
            c if c.is_control() || is_invisible(c) => {
                let code = c as u32;
                out.push_str(&if code <= 0xff {
                    format!("\\x{code:02x}")
                } else {
                    format!("\\u{code:04x}")
                });
            }
            c => out.push(c),
        }
    }
    out.push('\'');
    out
}

/// Characters that print as nothing or as a plain space (shown escaped).
fn is_invisible(c: char) -> bool {
    matches!(
        c,
        '\u{a0}' | '\u{200b}'..='\u{200f}' | '\u{2028}' | '\u{2029}' | '\u{feff}'
    )
}

/// Result alias used across the core.
pub type CoreResult<T> = Result<T, CoreError>;

/// Check that `value` is finite and strictly positive.
pub fn require_positive_finite(
    context: &'static str,
    name: &'static str,
    value: f64,
) -> CoreResult<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            context,
            name,
            "a finite number > 0",
            Real(value),
        ))
    }
}

/// Check that `value` is finite.
pub fn require_finite(context: &'static str, name: &'static str, value: f64) -> CoreResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            context,
            name,
            "a finite number",
            Real(value),
        ))
    }
}

/// Check that `value` is finite and `>= 0`.
pub fn require_nonnegative(
    context: &'static str,
    name: &'static str,
    value: f64,
) -> CoreResult<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            context,
            name,
            "a finite number >= 0",
            Real(value),
        ))
    }
}

/// Check that `lo <= value < hi` (finite).
pub fn require_in_half_open(
    context: &'static str,
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
) -> CoreResult<f64> {
    if value.is_finite() && (lo..hi).contains(&value) {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            context,
            name,
            format!("in [{lo}, {hi})"),
            Real(value),
        ))
    }
}

/// Check that `lo < value < hi` (finite).
pub fn require_in_open(
    context: &'static str,
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
) -> CoreResult<f64> {
    if value.is_finite() && value > lo && value < hi {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            context,
            name,
            format!("in ({lo}, {hi})"),
            Real(value),
        ))
    }
}

/// Check that the integer `value` is in `lo..=hi`; returns it as `usize`.
pub fn require_int_in(
    context: &'static str,
    name: &'static str,
    value: i64,
    lo: i64,
    hi: i64,
) -> CoreResult<usize> {
    if (lo..=hi).contains(&value) && lo >= 0 {
        Ok(value as usize)
    } else {
        Err(CoreError::invalid(
            context,
            name,
            format!("an integer in [{lo}, {hi}]"),
            value,
        ))
    }
}

/// Check that the integer `value` is `>= lo` (with `lo >= 0`); returns it as `u64`.
pub fn require_int_at_least(
    context: &'static str,
    name: &'static str,
    value: i64,
    lo: i64,
) -> CoreResult<u64> {
    if value >= lo && lo >= 0 {
        Ok(value as u64)
    } else {
        Err(CoreError::invalid(
            context,
            name,
            format!("an integer >= {lo}"),
            value,
        ))
    }
}

/// Check that `lo <= value <= hi` (finite).
pub fn require_in_closed(
    context: &'static str,
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
) -> CoreResult<f64> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            context,
            name,
            format!("in [{lo:e}, {hi:e}]"),
            Real(value),
        ))
    }
}

/// Check that `lo < value <= hi` (finite).
pub fn require_in_open_closed(
    context: &'static str,
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
) -> CoreResult<f64> {
    if value.is_finite() && value > lo && value <= hi {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            context,
            name,
            format!("in ({lo}, {hi}]"),
            Real(value),
        ))
    }
}

/// Check that an optional `value` is absent or `> 0` (`inf` allowed, NaN not).
pub fn require_positive_or_none(
    context: &'static str,
    name: &'static str,
    value: Option<f64>,
) -> CoreResult<Option<f64>> {
    match value {
        Some(v) if v.is_nan() || v <= 0.0 => Err(CoreError::invalid(
            context,
            name,
            "None or a number > 0 (inf allowed)",
            Real(v),
        )),
        _ => Ok(value),
    }
}

/// Check that `value` is one of `choices`; returns its index.
pub fn require_one_of(
    context: &'static str,
    name: &'static str,
    value: &str,
    choices: &[&str],
) -> CoreResult<usize> {
    choices.iter().position(|c| *c == value).ok_or_else(|| {
        let list: Vec<String> = choices.iter().map(|c| format!("{c:?}")).collect();
        CoreError::invalid(
            context,
            name,
            format!("one of {}", list.join(", ")),
            format!("{value:?}"),
        )
    })
}

/// Check that every element of `values` is finite; the error names the
/// first one that is not and its index.
pub fn require_all_finite(
    context: &'static str,
    name: &'static str,
    values: &[f64],
) -> CoreResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(CoreError::invalid(
            context,
            name,
            "finite everywhere",
            format!("{} at index {i}", values[i]),
        )),
    }
}

#[cfg(test)]
#[path = "error_tests.rs"]
mod tests;

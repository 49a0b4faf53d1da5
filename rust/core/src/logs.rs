//! A strict reader of CSV logs of encoder counts (`encoder-ctrl estimate`).
//!
//! A log is UTF-8 text (a leading byte-order mark is allowed): a header row
//! of distinct, non-empty column names, then one row per sample with exactly
//! as many comma-separated values as the header has names. Spaces and tabs
//! around names and values are ignored; lines end in LF or CRLF, the last one
//! with or without. Nothing is skipped: a blank line, a `#` comment, a
//! missing or extra value, or a value of the chosen column that is not a
//! decimal integer in the `i64` range is an error that gives the line, the
//! column and the text found ([`CoreError::Format`]), since dropping a line
//! would shift the time axis of every later sample. Only the chosen column's
//! values are parsed; the other columns may hold anything without a comma.

use std::num::IntErrorKind;

use crate::error::{quoted, CoreError, CoreResult};

/// Most names a message lists before cutting the list with `...`.
const MAX_LISTED_NAMES: usize = 20;

fn format_error(line: usize, column: Option<&str>, message: String) -> CoreError {
    CoreError::Format {
        line,
        column: column.map(str::to_string),
        message,
    }
}

/// `text` without the spaces and tabs around it.
fn trim(text: &str) -> &str {
    text.trim_matches(|c| c == ' ' || c == '\t')
}

/// `['a', 'b']`, as Python prints a list of names (cut after 20).
fn name_list(names: &[&str]) -> String {
    let mut parts: Vec<String> = names
        .iter()
        .take(MAX_LISTED_NAMES)
        .map(|n| quoted(n))
        .collect();
    if names.len() > MAX_LISTED_NAMES {
        parts.push(format!("... ({} names)", names.len()));
    }
    format!("[{}]", parts.join(", "))
}

fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("{n} {word}")
    } else {
        format!("{n} {word}s")
    }
}

/// The text as `&str`, or an error at the line of the first byte that is
/// not UTF-8.
fn decode(text: &[u8]) -> CoreResult<&str> {
    if text.starts_with(&[0xff, 0xfe]) || text.starts_with(&[0xfe, 0xff]) {
        return Err(format_error(
            1,
            None,
            format!(
                "the log is UTF-16 text (byte-order mark 0x{:02x} 0x{:02x}); save it as UTF-8",
                text[0], text[1]
            ),
        ));
    }
    std::str::from_utf8(text).map_err(|e| {
        let at = e.valid_up_to();
        let before = &text[..at];
        let line = 1 + before.iter().filter(|&&b| b == b'\n').count();
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        format_error(
            line,
            None,
            format!(
                "not UTF-8 text: byte 0x{:02x} at byte {} of the line; the log must be UTF-8 \
                 (or ASCII) text",
                text[at],
                at - line_start + 1
            ),
        )
    })
}

/// The header's names (trimmed), refused if one is empty or repeated.
fn header_names(header: &str) -> CoreResult<Vec<&str>> {
    if trim(header).is_empty() {
        return Err(format_error(
            1,
            None,
            "expected a header row of column names, got an empty line".to_string(),
        ));
    }
    let names: Vec<&str> = header.split(',').map(trim).collect();
    for (i, name) in names.iter().enumerate() {
        if name.is_empty() {
            return Err(format_error(
                1,
                None,
                format!(
                    "column {} of the header has no name; every column needs a distinct name",
                    i + 1
                ),
            ));
        }
        if let Some(first) = names[..i].iter().position(|n| n == name) {
            return Err(format_error(
                1,
                None,
                format!(
                    "column name {} appears twice (columns {} and {}); names must be distinct",
                    quoted(name),
                    first + 1,
                    i + 1
                ),
            ));
        }
    }
    Ok(names)
}

/// One value of the chosen column as `i64`.
fn parse_count(line: usize, column: &str, raw: &str) -> CoreResult<i64> {
    let value = trim(raw);
    value.parse::<i64>().map_err(|e| {
        // `parse` reports an overflow as soon as the digits so far overflow,
        // even if a non-digit follows: only all-digit text is out of range.
        let digits = value.strip_prefix(['+', '-']).unwrap_or(value);
        let all_digits = digits.bytes().all(|b| b.is_ascii_digit());
        let message = match e.kind() {
            IntErrorKind::Empty => "expected an integer, got an empty value".to_string(),
            IntErrorKind::PosOverflow | IntErrorKind::NegOverflow if all_digits => format!(
                "expected an integer in the int64 range [{}, {}], got {}",
                i64::MIN,
                i64::MAX,
                quoted(value)
            ),
            _ => format!("expected an integer, got {}", quoted(value)),
        };
        format_error(line, Some(column), message)
    })
}

/// Read the integer column `column` of the CSV log `text` (see the module
/// doc for the format). Returns one value per line after the header.
///
/// # Errors
///
/// [`CoreError::Format`] with the line (from 1, the header) and the column
/// for text that is not UTF-8, a header with an empty or repeated name, a
/// `column` the header does not name, a header without samples, a blank
/// line, a line with a missing or an extra value, a carriage return inside
/// a line, or a value of `column` that is not an integer in the `i64` range.
pub fn read_integer_column(text: &[u8], column: &str) -> CoreResult<Vec<i64>> {
    let text = decode(text)?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let body = text.strip_suffix('\n').unwrap_or(text);
    let (header, rest) = match body.split_once('\n') {
        Some((header, rest)) => (header, Some(rest)),
        None => (body, None),
    };
    let header = header.strip_suffix('\r').unwrap_or(header);
    if header.contains('\r') {
        return Err(carriage_return(1));
    }
    let names = header_names(header)?;
    let index = names
        .iter()
        .position(|&name| name == column)
        .ok_or_else(|| {
            format_error(
                1,
                None,
                format!(
                    "column must be one of the header's names {}, got {}",
                    name_list(&names),
                    quoted(column)
                ),
            )
        })?;
    let Some(rest) = rest else {
        return Err(format_error(
            2,
            None,
            "no samples; the log has a header row only".to_string(),
        ));
    };
    let layout = Layout {
        names: &names,
        index,
    };

    // One pass over the bytes: the commas of each line locate the chosen
    // value; a line that is not plainly right (as many values as names, no
    // stray carriage return, a plain integer) goes to `Layout::value`, which
    // finds and words its error.
    let bytes = rest.as_bytes();
    let mut counts = Vec::new();
    let mut line = Line::at(2, 0);
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b',' => line.comma(i, index),
            b'\r' => line.carriage_return(bytes.get(i + 1)),
            b'\n' => {
                counts.push(layout.finish(&line, i, rest, column)?);
                line = Line::at(line.number + 1, i + 1);
            }
            _ => {}
        }
    }
    counts.push(layout.finish(&line, bytes.len(), rest, column)?);
    Ok(counts)
}

/// What the scan knows of the data line being read.
struct Line {
    /// Line number in the file.
    number: usize,
    /// Offset of its first byte.
    start: usize,
    /// Fields seen so far, less one (the commas).
    commas: usize,
    /// Offset of the current field.
    field_start: usize,
    /// Offsets of the chosen value, once its comma is seen.
    value: (usize, usize),
    /// The line ends in CR LF (or in a CR at the end of the text).
    ends_cr: bool,
    /// A carriage return that does not end the line.
    stray_cr: bool,
}

impl Line {
    #[inline]
    fn at(number: usize, start: usize) -> Self {
        Line {
            number,
            start,
            commas: 0,
            field_start: start,
            value: (start, start),
            ends_cr: false,
            stray_cr: false,
        }
    }

    #[inline]
    fn comma(&mut self, at: usize, index: usize) {
        if self.commas == index {
            self.value = (self.field_start, at);
        }
        self.commas += 1;
        self.field_start = at + 1;
    }

    #[inline]
    fn carriage_return(&mut self, next: Option<&u8>) {
        if matches!(next, None | Some(b'\n')) {
            self.ends_cr = true;
        } else {
            self.stray_cr = true;
        }
    }
}

fn carriage_return(line: usize) -> CoreError {
    format_error(
        line,
        None,
        "a carriage return inside the line; lines must end in LF or CRLF".to_string(),
    )
}

/// A plain decimal integer (optional sign, at most 19 digits, spaces and
/// tabs around it) that fits `i64`; `None` for anything else, which
/// [`parse_count`] then reads or refuses with its reason.
#[inline]
fn parse_plain(text: &[u8]) -> Option<i64> {
    let mut text = text;
    while let [b' ' | b'\t', tail @ ..] = text {
        text = tail;
    }
    while let [head @ .., b' ' | b'\t'] = text {
        text = head;
    }
    let (negative, digits) = match text {
        [b'-', digits @ ..] => (true, digits),
        [b'+', digits @ ..] => (false, digits),
        digits => (false, digits),
    };
    if digits.is_empty() || digits.len() > 19 {
        return None;
    }
    // Accumulated negative, so that i64::MIN fits.
    let mut value: i64 = 0;
    for &d in digits {
        let digit = d.wrapping_sub(b'0');
        if digit > 9 {
            return None;
        }
        value = value.checked_mul(10)?.checked_sub(i64::from(digit))?;
    }
    if negative {
        Some(value)
    } else {
        value.checked_neg()
    }
}

/// The header's names and the chosen column, for reading one line slowly.
struct Layout<'a> {
    names: &'a [&'a str],
    index: usize,
}

impl Layout<'_> {
    /// The chosen value of `line`, which ends at offset `end` of `rest`.
    #[inline]
    fn finish(&self, line: &Line, end: usize, rest: &str, column: &str) -> CoreResult<i64> {
        let content_end = if line.ends_cr { end - 1 } else { end };
        let value = if line.commas == self.index {
            (line.field_start, content_end)
        } else {
            line.value
        };
        let plain = !line.stray_cr && line.commas + 1 == self.names.len();
        match plain.then(|| parse_plain(&rest.as_bytes()[value.0..value.1])) {
            Some(Some(count)) => Ok(count),
            _ => self.value(line.number, &rest[line.start..content_end], column),
        }
    }

    /// The chosen value of data line `number` (without its LF, with the CR
    /// of a CRLF removed), or the error of the line: a stray carriage
    /// return, a blank line, a missing or extra value, or a value that is
    /// not an integer in the `i64` range.
    fn value(&self, number: usize, line: &str, column: &str) -> CoreResult<i64> {
        let n = self.names.len();
        if line.contains('\r') {
            return Err(carriage_return(number));
        }
        if trim(line).is_empty() {
            return Err(format_error(
                number,
                None,
                if n == 1 {
                    "blank line; expected a value".to_string()
                } else {
                    format!("blank line; expected {n} comma-separated values, as in the header")
                },
            ));
        }
        let found = line.split(',').count();
        if found < n {
            return Err(format_error(
                number,
                Some(self.names[found]),
                format!(
                    "missing value; the line has {found} of the header's {}",
                    plural(n, "value")
                ),
            ));
        }
        if found > n {
            let extra = line.split(',').nth(n).map_or("", trim);
            return Err(format_error(
                number,
                None,
                format!(
                    "extra value {} in column {}; the header names {}",
                    quoted(extra),
                    n + 1,
                    plural(n, "column")
                ),
            ));
        }
        let raw = line.split(',').nth(self.index).unwrap_or("");
        parse_count(number, column, raw)
    }
}

#[cfg(test)]
#[path = "logs_tests.rs"]
mod tests;

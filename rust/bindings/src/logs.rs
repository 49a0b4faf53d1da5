use numpy::IntoPyArray;
use pyo3::prelude::*;

use crate::BindResult;

use super::Array1;
use encoder_ctrl::logs;

/// The integer column ``column`` of a CSV log given as its bytes, as int64.
///
/// Strict (``encoder_ctrl.logs`` in the core): UTF-8 text, an optional
/// byte-order mark, a header of distinct names, exactly one value per name
/// on every line, spaces around names and values ignored, LF or CRLF. A
/// blank line, a comment, a missing or extra value, or a value that is not
/// an integer in the int64 range raises ``ValueError`` starting with
/// ``line N, column 'name':``; the caller adds the file's name.
#[pyfunction]
pub fn read_integer_column<'py>(
    py: Python<'py>,
    text: &[u8],
    column: &str,
) -> BindResult<Array1<'py, i64>> {
    let counts = py.detach(|| logs::read_integer_column(text, column))?;
    Ok(counts.into_pyarray(py))
}

//! Bulk work in chunks, with a question between chunks: "go on?". A Python
//! caller answers it by checking for Ctrl-C, so every long call stops
//! promptly and hands back what it completed.

use std::ops::Range;

use crate::error::CoreError;

/// Items between two questions for the cheap bulk loops (estimators,
/// encoder, friction, references): about 0.1-0.3 ms of work.
pub const CHUNK: usize = 1 << 14;

/// Items between two questions for the plant (about 0.4 ms of RK4 steps).
pub const PLANT_CHUNK: usize = 1 << 10;

/// A bulk call that stopped early: how many items it completed, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Stopped {
    pub done: usize,
    pub error: CoreError,
}

/// Do `work` on `0..n` in chunks of `chunk` items, asking `keep_going`
/// before every chunk but the first. `work` returns the [`Stopped`] of a
/// failure inside its chunk (with `done` counted from 0). An interruption
/// is [`CoreError::Interrupted`] with the items done.
pub fn in_chunks(
    n: usize,
    chunk: usize,
    context: &'static str,
    keep_going: &mut dyn FnMut() -> bool,
    mut work: impl FnMut(Range<usize>) -> Result<(), Stopped>,
) -> Result<(), Stopped> {
    let mut start = 0;
    while start < n {
        if start > 0 && !keep_going() {
            return Err(Stopped {
                done: start,
                error: CoreError::Interrupted {
                    context,
                    done: start as u64,
                },
            });
        }
        let end = (start + chunk).min(n);
        work(start..end)?;
        start = end;
    }
    Ok(())
}

/// A vector of `n` copies of `value`, or [`CoreError::OutOfMemory`].
pub fn try_filled<T: Clone>(
    context: &'static str,
    n: usize,
    value: T,
) -> Result<Vec<T>, CoreError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| CoreError::out_of_memory::<T>(context, n))?;
    v.resize(n, value);
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_cover_everything_and_stop_when_asked() {
        let mut seen = Vec::new();
        in_chunks(10, 3, "t", &mut || true, |r| {
            seen.extend(r);
            Ok(())
        })
        .unwrap();
        assert_eq!(seen, (0..10).collect::<Vec<_>>());
        let mut asked = 0;
        let stop = in_chunks(
            10,
            3,
            "t",
            &mut || {
                asked += 1;
                asked < 2
            },
            |_| Ok(()),
        )
        .unwrap_err();
        assert_eq!(stop.done, 6);
        assert!(matches!(stop.error, CoreError::Interrupted { done: 6, .. }));
        let e = try_filled("t", usize::MAX / 2, 0u64).unwrap_err();
        assert!(matches!(e, CoreError::OutOfMemory { .. }), "{e}");
    }
}

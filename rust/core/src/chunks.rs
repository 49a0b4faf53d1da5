//! Bulk work in chunks, with a question between chunks: "go on?". A Python
//! caller answers it by checking for Ctrl-C, so every long call stops
//! promptly and hands back what it completed.

use std::cell::Cell;
use std::ops::Range;
use std::time::{Duration, Instant};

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

/// Time a chunk aims at: long enough that asking `keep_going` (a Python
/// caller takes the GIL for it) costs nothing, short enough that a stop is
/// heard at once.
pub const CHUNK_TIME: Duration = Duration::from_millis(1);

/// The size of the chunks of a bulk loop, fitted to their time: it starts
/// at one item, doubles while a chunk takes under [`CHUNK_TIME`] and halves
/// when one takes over twice that, never above its cap. Items that take
/// long (a FOAW best fit over a long window, a step of a million RK4
/// sub-steps) are thus asked about one by one, cheap ones in chunks of the
/// cap.
#[derive(Debug, Clone)]
pub struct Pacer {
    size: u64,
    cap: u64,
    started: Instant,
}

impl Pacer {
    /// A pacer whose chunks hold at most `cap` items.
    pub fn new(cap: u64) -> Self {
        Pacer {
            size: 1,
            cap: cap.max(1),
            started: Instant::now(),
        }
    }

    /// Items in the next chunk.
    pub fn size(&self) -> u64 {
        self.size
    }

    /// A chunk ended: fit the next one's size to its time.
    pub fn chunk_done(&mut self) {
        let now = Instant::now();
        let took = now - self.started;
        self.started = now;
        if took < CHUNK_TIME {
            self.size = (self.size * 2).min(self.cap);
        } else if took > 2 * CHUNK_TIME {
            self.size = (self.size / 2).max(1);
        }
    }
}

/// Inner iterations of one long item (RK4 sub-steps) between two looks at
/// the clock by [`keep_going_inside`]: a few microseconds of work.
pub const INSIDE_EVERY: usize = 1 << 12;

/// The `keep_going` of the bulk call in progress on this thread, for the
/// items too long to wait for ([`with_probe`], [`keep_going_inside`]).
#[derive(Clone, Copy)]
struct Probe {
    ask: *mut (dyn FnMut() -> bool + 'static),
    last: Instant,
}

thread_local! {
    static PROBE: Cell<Option<Probe>> = const { Cell::new(None) };
    /// Set when [`keep_going_inside`] heard stop; taken by
    /// [`midway_stop_heard`].
    static HEARD: Cell<bool> = const { Cell::new(false) };
}

/// Whether a long item stopped midway ([`keep_going_inside`] said stop)
/// since the last look; the look clears it.
pub fn midway_stop_heard() -> bool {
    HEARD.with(|h| h.replace(false))
}

/// Run `f` with `keep_going` as this thread's probe: a long item inside `f`
/// asks it through [`keep_going_inside`] (at most once per
/// [`CHUNK_TIME`]). The probe before the call is back when `f` returns or
/// unwinds.
pub fn with_probe<R>(keep_going: &mut dyn FnMut() -> bool, f: impl FnOnce() -> R) -> R {
    struct Restore(Option<Probe>);
    impl Drop for Restore {
        fn drop(&mut self) {
            PROBE.with(|p| p.set(self.0));
        }
    }
    let ask: *mut (dyn FnMut() -> bool + '_) = keep_going;
    // SAFETY: only the lifetime bound changes. The pointer is used by
    // `keep_going_inside` on this thread while this frame (which borrows
    // `keep_going` mutably) lives: `Restore` takes it out of the cell when
    // the frame ends, however it ends.
    let ask: *mut (dyn FnMut() -> bool + 'static) = unsafe { std::mem::transmute(ask) };
    HEARD.with(|h| h.set(false));
    let _restore = Restore(PROBE.with(|p| {
        p.replace(Some(Probe {
            ask,
            last: Instant::now(),
        }))
    }));
    f()
}

/// Asked by a long item every [`INSIDE_EVERY`] inner iterations: false when
/// the probe of the bulk call in progress ([`with_probe`]) says stop. It
/// asks at most once per [`CHUNK_TIME`] (else it only reads the clock), and
/// says go on when no probe is set.
pub fn keep_going_inside() -> bool {
    PROBE.with(|p| {
        let Some(mut probe) = p.take() else {
            return true;
        };
        let now = Instant::now();
        let go = if now - probe.last < CHUNK_TIME {
            true
        } else {
            probe.last = now;
            // SAFETY: set by `with_probe`, whose frame is live (it removes
            // the pointer when it ends). The probe is out of the cell while
            // it runs, so a nested call cannot reach it a second time.
            unsafe { (*probe.ask)() }
        };
        p.set(Some(probe));
        if !go {
            HEARD.with(|h| h.set(true));
        }
        go
    })
}

/// Do `work` on `0..n` in chunks of at most `chunk` items, asking
/// `keep_going` before every chunk but the first. The chunks are fitted to
/// their time ([`Pacer`]), so a stop is heard within a millisecond or two
/// however long one item takes (at most one item's time). `work` returns
/// the [`Stopped`] of a failure inside its chunk (with `done` counted from
/// 0). An interruption is [`CoreError::Interrupted`] with the items done;
/// `keep_going` is also the probe of the chunk's items ([`with_probe`]), so
/// a long item can stop midway (it then reports the items before it).
pub fn in_chunks(
    n: usize,
    chunk: usize,
    context: &'static str,
    keep_going: &mut dyn FnMut() -> bool,
    mut work: impl FnMut(Range<usize>) -> Result<(), Stopped>,
) -> Result<(), Stopped> {
    let mut pacer = Pacer::new(chunk as u64);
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
        let end = (start + pacer.size() as usize).min(n);
        with_probe(keep_going, || work(start..end)).map_err(|stopped| match stopped.error {
            CoreError::Interrupted { .. } => Stopped {
                done: stopped.done,
                error: CoreError::Interrupted {
                    context,
                    done: stopped.done as u64,
                },
            },
            _ => stopped,
        })?;
        pacer.chunk_done();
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
    fn a_long_item_asks_the_probe_midway_and_stops() {
        // Outside a bulk call nothing is asked.
        assert!(keep_going_inside());
        let mut asked = 0;
        let stop = in_chunks(
            3,
            8,
            "t",
            &mut || {
                asked += 1;
                false
            },
            |range| {
                for i in range {
                    let started = Instant::now();
                    while started.elapsed() < Duration::from_secs(10) {
                        if !keep_going_inside() {
                            return Err(Stopped {
                                done: i,
                                error: CoreError::Interrupted {
                                    context: "item",
                                    done: 0,
                                },
                            });
                        }
                    }
                }
                Ok(())
            },
        )
        .unwrap_err();
        assert_eq!(asked, 1);
        assert_eq!(stop.done, 0);
        assert!(matches!(
            stop.error,
            CoreError::Interrupted {
                context: "t",
                done: 0
            }
        ));
        assert!(midway_stop_heard() && !midway_stop_heard());
        // The probe is gone with the call, and asked at most once a CHUNK_TIME:
        // ask until it has been asked 3 times (within a deadline generous
        // enough for a loaded machine), then check the rate over the time
        // that took.
        assert!(keep_going_inside());
        let asked = std::cell::Cell::new(0u32);
        let started = Instant::now();
        with_probe(
            &mut || {
                asked.set(asked.get() + 1);
                true
            },
            || {
                while asked.get() < 3 && started.elapsed() < Duration::from_secs(30) {
                    assert!(keep_going_inside());
                }
            },
        );
        let elapsed = started.elapsed();
        assert_eq!(asked.get(), 3, "asked {} times in {elapsed:?}", asked.get());
        assert!(
            elapsed >= 3 * CHUNK_TIME,
            "asked 3 times in {elapsed:?}, more often than once per {CHUNK_TIME:?}"
        );
    }

    #[test]
    fn slow_items_are_asked_about_one_by_one() {
        let mut sizes = Vec::new();
        in_chunks(6, 1 << 14, "t", &mut || true, |r| {
            sizes.push(r.len());
            std::thread::sleep(3 * CHUNK_TIME);
            Ok(())
        })
        .unwrap();
        assert_eq!(sizes, vec![1; 6]);
    }

    #[test]
    fn chunks_cover_everything_and_stop_when_asked() {
        let mut seen = Vec::new();
        in_chunks(10, 3, "t", &mut || true, |r| {
            seen.extend(r);
            Ok(())
        })
        .unwrap();
        assert_eq!(seen, (0..10).collect::<Vec<_>>());
        // Chunks start at one item and never pass the cap; a stop ends the
        // call after the chunks done.
        let mut sizes = Vec::new();
        in_chunks(100, 8, "t", &mut || true, |r| {
            sizes.push(r.len());
            Ok(())
        })
        .unwrap();
        assert_eq!(sizes[0], 1);
        assert!(sizes.iter().all(|&s| (1..=8).contains(&s)), "{sizes:?}");
        assert_eq!(sizes.iter().sum::<usize>(), 100);
        let (mut asked, mut seen) = (0, 0);
        let stop = in_chunks(
            10,
            3,
            "t",
            &mut || {
                asked += 1;
                asked < 3
            },
            |r| {
                seen += r.len();
                Ok(())
            },
        )
        .unwrap_err();
        assert_eq!(stop.done, seen);
        assert!(matches!(stop.error, CoreError::Interrupted { done, .. } if done as usize == seen));
        let e = try_filled("t", usize::MAX / 2, 0u64).unwrap_err();
        assert!(matches!(e, CoreError::OutOfMemory { .. }), "{e}");
    }
}

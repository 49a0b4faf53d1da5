//! Fixed power-of-two buffers of the backward difference: the count
//! history and the monotone deques of running extremes, over storage the
//! caller provides (an array, a static buffer, or a heap slice).
//!
//! Positions are absolute counters masked by the buffer length (a power of
//! two), so addressing is an `and`, never a division. Every access goes
//! through `get`: with an array the length is a constant and the check
//! folds away; it never fails, as the mask keeps each position inside.

/// Ring buffer of the last `len` counts, addressed by absolute sample index.
#[derive(Debug, Clone)]
pub struct History<B> {
    buf: B,
}

impl<B: AsRef<[i64]> + AsMut<[i64]>> History<B> {
    /// `buf.len()` must be a power of two (checked by the estimator's
    /// constructor).
    pub(crate) fn new(buf: B) -> Self {
        History { buf }
    }

    pub(crate) fn len(&self) -> usize {
        self.buf.as_ref().len()
    }

    /// Count of sample `index` (one of the last `len` stored).
    #[inline(always)]
    pub(crate) fn get(&self, index: u64) -> i64 {
        let buf = self.buf.as_ref();
        let mask = buf.len().wrapping_sub(1);
        buf.get(index as usize & mask).copied().unwrap_or(0)
    }

    #[inline(always)]
    pub(crate) fn set(&mut self, index: u64, count: i64) {
        let buf = self.buf.as_mut();
        let mask = buf.len().wrapping_sub(1);
        if let Some(slot) = buf.get_mut(index as usize & mask) {
            *slot = count;
        }
    }
}

/// One entry of a monotone deque: a sample index and its count.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Entry {
    index: u64,
    count: i64,
}

impl Entry {
    /// The value to fill fresh deque storage with.
    pub const EMPTY: Entry = Entry { index: 0, count: 0 };
}

/// Monotone deque of the running extremes of a sliding window.
///
/// With `MAX = true` it keeps the samples that no later sample equals or
/// exceeds (counts strictly decreasing from front to back); with
/// `MAX = false`, those no later sample equals or undercuts. The most recent
/// sample at or above (below) a threshold is always among them, and the ones
/// that qualify form a prefix, so it is found by binary search.
#[derive(Debug, Clone)]
pub struct MonotoneDeque<const MAX: bool, D> {
    buf: D,
    head: u64,
    tail: u64,
    /// Absolute position of the last answer of `last_where`.
    hint: u64,
}

impl<const MAX: bool, D: AsRef<[Entry]> + AsMut<[Entry]>> MonotoneDeque<MAX, D> {
    /// Room for `buf.len()` entries, a power of two.
    pub(crate) fn new(buf: D) -> Self {
        MonotoneDeque {
            buf,
            head: 0,
            tail: 0,
            hint: 0,
        }
    }

    pub(crate) fn capacity(&self) -> usize {
        self.buf.as_ref().len()
    }

    pub(crate) fn clear(&mut self) {
        self.head = 0;
        self.tail = 0;
        self.hint = 0;
    }

    /// Entry at absolute position `pos` (`head <= pos < tail`).
    #[inline(always)]
    fn get(&self, pos: u64) -> Entry {
        let buf = self.buf.as_ref();
        let mask = buf.len().wrapping_sub(1);
        buf.get(pos as usize & mask)
            .copied()
            .unwrap_or(Entry::EMPTY)
    }

    #[inline(always)]
    fn set(&mut self, pos: u64, entry: Entry) {
        let buf = self.buf.as_mut();
        let mask = buf.len().wrapping_sub(1);
        if let Some(slot) = buf.get_mut(pos as usize & mask) {
            *slot = entry;
        }
    }

    /// Append sample `(index, count)`, dropping the entries it dominates, and
    /// drop from the front the entries older than `oldest`.
    #[inline]
    pub(crate) fn push(&mut self, index: u64, count: i64, oldest: u64) {
        while self.tail > self.head {
            let back = self.get(self.tail - 1).count;
            let dominated = if MAX { back <= count } else { back >= count };
            if !dominated {
                break;
            }
            self.tail -= 1;
            if back == count {
                // The entries before an equal one are strictly beyond it
                // (the deque is strictly monotone): none is dominated. The
                // common case in slow motion, where the count repeats.
                break;
            }
        }
        self.set(self.tail, Entry { index, count });
        self.tail += 1;
        // One sample leaves the window per push, so one check suffices.
        if self.get(self.head).index < oldest {
            self.head += 1;
        }
    }

    /// Index of the most recent entry whose count satisfies `pred`, where
    /// `pred` holds on a prefix of the deque.
    ///
    /// Exponential search from the previous answer, then binary search: an
    /// answer `d` entries away from the last one costs `O(log d)`. Smooth
    /// motion moves the answer by an entry or two per sample, so it is found
    /// in a few probes; any answer costs at most `O(log m)`.
    #[inline]
    pub(crate) fn last_where(&mut self, pred: impl Fn(i64) -> bool) -> Option<u64> {
        let (head, tail) = (self.head, self.tail);
        if head == tail || !pred(self.get(head).count) {
            return None;
        }
        // Invariant: pred holds at `lo`; it fails at `hi` (or `hi == tail`).
        let start = self.hint.max(head).min(tail - 1);
        let (mut lo, mut hi);
        if pred(self.get(start).count) {
            // Smooth motion moves the answer by one entry at most: take that
            // step as a select rather than a branch, then confirm it.
            let next = (start + 1).min(tail - 1);
            lo = if pred(self.get(next).count) {
                next
            } else {
                start
            };
            if lo + 1 == tail || !pred(self.get(lo + 1).count) {
                self.hint = lo;
                return Some(self.get(lo).index);
            }
            hi = tail;
            let mut step = 1;
            while lo + step < tail {
                let probe = lo + step;
                if pred(self.get(probe).count) {
                    lo = probe;
                    step *= 2;
                } else {
                    hi = probe;
                    break;
                }
            }
        } else {
            lo = head;
            hi = start;
            let mut step = 1;
            while hi - head > step {
                let probe = hi - step;
                if pred(self.get(probe).count) {
                    lo = probe;
                    break;
                }
                hi = probe;
                step *= 2;
            }
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if pred(self.get(mid).count) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.hint = lo;
        Some(self.get(lo).index)
    }
}

#[cfg(test)]
#[path = "ring_tests.rs"]
mod tests;

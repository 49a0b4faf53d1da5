//! Fixed power-of-two buffers of the estimators: the count history and the
//! monotone deques of running extremes.

/// Ring buffer of the last `capacity` counts, addressed by absolute sample
/// index (a power-of-two size, so addressing is a mask, not a division).
#[derive(Debug, Clone)]
pub(super) struct History {
    buf: Vec<i64>,
    mask: u64,
}

impl History {
    /// Holds at least the last `capacity` samples.
    pub(super) fn new(capacity: usize) -> Self {
        let size = capacity.next_power_of_two();
        History {
            buf: vec![0; size],
            mask: size as u64 - 1,
        }
    }

    /// Count of sample `index` (one of the last `capacity` pushed).
    #[inline]
    pub(super) fn get(&self, index: u64) -> i64 {
        self.buf[(index & self.mask) as usize]
    }

    #[inline]
    pub(super) fn set(&mut self, index: u64, count: i64) {
        self.buf[(index & self.mask) as usize] = count;
    }
}

/// One entry of a monotone deque: sample index and its count.
#[derive(Debug, Clone, Copy, Default)]
struct Entry {
    index: u64,
    count: i64,
}

/// Monotone deque of the running extremes of a sliding window.
///
/// With `MAX = true` it keeps the samples that no later sample equals or
/// exceeds (counts strictly decreasing from front to back); with
/// `MAX = false`, those no later sample equals or undercuts. The most recent
/// sample at or above (below) a threshold is always among them, and the ones
/// that qualify form a prefix, so it is found by binary search. Fixed
/// power-of-two storage, addressed by masking running head/tail counters.
#[derive(Debug, Clone)]
pub(super) struct MonotoneDeque<const MAX: bool> {
    buf: Vec<Entry>,
    mask: u64,
    head: u64,
    tail: u64,
    /// Absolute position of the last answer of `last_where`.
    hint: u64,
}

impl<const MAX: bool> MonotoneDeque<MAX> {
    /// Room for `capacity` entries.
    pub(super) fn new(capacity: usize) -> Self {
        let size = capacity.next_power_of_two();
        MonotoneDeque {
            buf: vec![Entry::default(); size],
            mask: size as u64 - 1,
            head: 0,
            tail: 0,
            hint: 0,
        }
    }

    pub(super) fn clear(&mut self) {
        self.head = 0;
        self.tail = 0;
        self.hint = 0;
    }

    /// Append sample `(index, count)`, dropping the entries it dominates, and
    /// drop from the front the entries older than `oldest`.
    #[inline]
    pub(super) fn push(&mut self, index: u64, count: i64, oldest: u64) {
        while self.tail > self.head {
            let back = self.buf[((self.tail - 1) & self.mask) as usize].count;
            let dominated = if MAX { back <= count } else { back >= count };
            if !dominated {
                break;
            }
            self.tail -= 1;
        }
        self.buf[(self.tail & self.mask) as usize] = Entry { index, count };
        self.tail += 1;
        // One sample leaves the window per push, so one check suffices.
        if self.buf[(self.head & self.mask) as usize].index < oldest {
            self.head += 1;
        }
    }

    /// Entry at absolute position `pos` (`head <= pos < tail`).
    #[inline]
    fn get(&self, pos: u64) -> Entry {
        self.buf[(pos & self.mask) as usize]
    }

    /// Index of the most recent entry whose count satisfies `pred`, where
    /// `pred` holds on a prefix of the deque.
    ///
    /// Exponential search from the previous answer, then binary search: an
    /// answer `d` entries away from the last one costs `O(log d)`. Smooth
    /// motion moves the answer by an entry or two per sample, so it is found
    /// in a few probes; any answer costs at most `O(log m)`.
    #[inline]
    pub(super) fn last_where(&mut self, pred: impl Fn(i64) -> bool) -> Option<u64> {
        let (head, tail) = (self.head, self.tail);
        if head == tail || !pred(self.get(head).count) {
            return None;
        }
        // Invariant: pred holds at `lo`; it fails at `hi` (or `hi == tail`).
        let start = self.hint.clamp(head, tail - 1);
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
#[path = "deque_tests.rs"]
mod tests;

//! The fixed power-of-two count history of the window estimators (the
//! backward difference keeps its own, with its monotone deques, in the
//! kernel crate `encoder_ctrl_kernel`).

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

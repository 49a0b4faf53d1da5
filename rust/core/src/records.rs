//! What a closed-loop run records: the step-record columns (written once,
//! in [`step_columns!`](crate::step_columns)), one step's [`StepRecord`],
//! the columns of a run ([`Records`], [`RecordBlock`]) and the
//! [`Recorder`] that keeps the steps a [`Recording`] asks for.
//!
//! The loop (`simulation`) and the metrics (`summary`) both read a
//! [`StepRecord`]; neither depends on the other.

use crate::error::{CoreError, CoreResult};

/// The step-record columns, written once: each column's doc, name and
/// type. `step_columns!(callback)` hands the list to `callback!`, which
/// defines what it needs from it: [`StepRecord`], [`Records`],
/// [`STEP_COLUMNS`] and [`RecordBlock::fill`] here, the Python
/// `StepRecord` class and the columns' conversion in the binding.
#[macro_export]
macro_rules! step_columns {
    ($callback:ident) => {
        $callback! {
            /// `t_k = k T` (s).
            t: f64,
            /// True motor-side position at `t_k` (rad).
            position: f64,
            /// True motor-side velocity at `t_k` (rad/s).
            velocity: f64,
            /// Encoder count `c(k)`.
            count: i64,
            /// Estimated velocity `v(k)` (rad/s).
            velocity_estimate: f64,
            /// Estimator window `j` (samples).
            window: i64,
            /// Torque held over `[t_k, t_k + T)` (N m).
            torque: f64,
            /// `q_ref(t_k)` (rad).
            ref_position: f64,
            /// `qd_ref(t_k)` (rad/s).
            ref_velocity: f64,
            /// `theta - q_ref` (rad), the tracking error the controller sees (`theta = c R`).
            error: f64,
            /// Whether the joint was stuck at `t_k`.
            stuck: bool,
            /// Link position at `t_k`, in rad (the position for a rigid joint).
            link_position: f64,
            /// Link velocity at `t_k`, in rad/s (the velocity for a rigid joint).
            link_velocity: f64,
        }
    };
}

/// One column of a run's records.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    F64(Vec<f64>),
    I64(Vec<i64>),
    Bool(Vec<bool>),
}

impl From<Vec<f64>> for Column {
    fn from(v: Vec<f64>) -> Self {
        Column::F64(v)
    }
}
impl From<Vec<i64>> for Column {
    fn from(v: Vec<i64>) -> Self {
        Column::I64(v)
    }
}
impl From<Vec<bool>> for Column {
    fn from(v: Vec<bool>) -> Self {
        Column::Bool(v)
    }
}

/// A column's name, numpy dtype and doc.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ColumnSchema {
    pub name: &'static str,
    pub dtype: &'static str,
    pub doc: &'static str,
}

/// numpy dtype name of a column type, and its value as the 8 bytes of a
/// [`RecordBlock`] slot.
pub trait ColumnType {
    const DTYPE: &'static str;
    fn to_bits(self) -> u64;
    /// The value of the slot `bits` (`to_bits` undone).
    fn from_bits(bits: u64) -> Self;
}
impl ColumnType for f64 {
    const DTYPE: &'static str = "float64";
    #[inline(always)]
    fn to_bits(self) -> u64 {
        f64::to_bits(self)
    }
    #[inline(always)]
    fn from_bits(bits: u64) -> Self {
        f64::from_bits(bits)
    }
}
impl ColumnType for i64 {
    const DTYPE: &'static str = "int64";
    #[inline(always)]
    fn to_bits(self) -> u64 {
        self as u64
    }
    #[inline(always)]
    fn from_bits(bits: u64) -> Self {
        bits as i64
    }
}
impl ColumnType for bool {
    const DTYPE: &'static str = "bool";
    #[inline(always)]
    fn to_bits(self) -> u64 {
        u64::from(self)
    }
    #[inline(always)]
    fn from_bits(bits: u64) -> Self {
        bits != 0
    }
}

/// The records of a run in one allocation: column `i` of [`STEP_COLUMNS`]
/// is `data[i * steps..(i + 1) * steps]`, each value in the 8 bytes of a
/// slot (`f64` and `i64` as their bit patterns, `bool` as 0 or 1).
///
/// One block instead of a vector per column: repeated runs of the same
/// length then reuse the same memory instead of asking the kernel for fresh
/// zeroed pages each time (13 separate columns of the paper's 8000 steps
/// are each small enough for the allocator to hand back to the kernel when
/// freed, and cost about 160 page faults per run).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordBlock {
    pub steps: usize,
    pub data: Vec<u64>,
}

macro_rules! define_records {
    ($( $(#[doc = $doc:literal])* $name:ident : $ty:ty ),* $(,)?) => {
        /// What one control step saw and did.
        #[derive(Debug, Clone, Copy, Default, PartialEq)]
        pub struct StepRecord {
            $( $(#[doc = $doc])* pub $name: $ty, )*
        }

        /// Columns of a run, one entry per step.
        #[derive(Debug, Clone, Default, PartialEq)]
        pub struct Records {
            $( $(#[doc = $doc])* pub $name: Vec<$ty>, )*
        }

        /// Every column, in record order.
        pub const STEP_COLUMNS: &[ColumnSchema] = &[$(
            ColumnSchema {
                name: stringify!($name),
                dtype: <$ty as ColumnType>::DTYPE,
                doc: concat!($($doc),*),
            }
        ),*];

        impl Records {
            pub fn with_capacity(n: usize) -> Self {
                Records { $( $name: Vec::with_capacity(n), )* }
            }

            #[inline]
            pub fn push(&mut self, r: &StepRecord) {
                $( self.$name.push(r.$name); )*
            }

            fn try_reserve_columns(&mut self, n: usize) -> Result<(), std::collections::TryReserveError> {
                $( self.$name.try_reserve_exact(n)?; )*
                Ok(())
            }

            /// Record `k`, from every column (`k` below every column's length).
            #[inline]
            pub fn record(&self, k: usize) -> StepRecord {
                StepRecord { $( $name: self.$name[k], )* }
            }

            /// The first column whose length differs from that of `t`, with
            /// its length; `None` when all agree.
            pub fn ragged_column(&self) -> Option<(&'static str, usize)> {
                let n = self.t.len();
                $( if self.$name.len() != n {
                    return Some((stringify!($name), self.$name.len()));
                } )*
                None
            }

            /// The columns by name, in [`STEP_COLUMNS`] order.
            pub fn into_columns(self) -> Vec<(&'static str, Column)> {
                vec![$( (stringify!($name), Column::from(self.$name)) ),*]
            }
        }

        impl BlockKeeper {
            /// Record `r` as the next of each column.
            #[inline(always)]
            fn write(&mut self, r: &StepRecord) {
                let (len, cap) = (self.len, self.capacity);
                let data = self.data.spare_capacity_mut();
                let mut at = len;
                $(
                    data[at].write(ColumnType::to_bits(r.$name));
                    #[allow(unused_assignments)]
                    { at += cap; }
                )*
                self.len = len + 1;
            }
        }

        impl RecordBlock {
            /// The columns as [`Records`] (a copy).
            pub fn to_records(&self) -> Records {
                let n = self.steps;
                let mut columns = self.data.chunks_exact(n.max(1));
                let mut next = || -> &[u64] {
                    if n == 0 { &[] } else { columns.next().expect("one slot per column") }
                };
                Records { $( $name: next().iter().map(|&b| ColumnType::from_bits(b)).collect(), )* }
            }

            /// `n` records, each from the next call of `next`, into one
            /// block; the first error of `next` ends it.
            #[inline]
            pub fn fill<E>(
                n: usize,
                mut next: impl FnMut() -> Result<StepRecord, E>,
            ) -> Result<RecordBlock, E> {
                let mut data = vec![0u64; STEP_COLUMNS.len() * n];
                if n > 0 {
                    let mut columns = data.chunks_exact_mut(n);
                    $( let $name = columns.next().expect("one slot per column"); )*
                    for k in 0..n {
                        let r = next()?;
                        $( $name[k] = ColumnType::to_bits(r.$name); )*
                    }
                }
                Ok(RecordBlock { steps: n, data })
            }
        }
    };
}

step_columns!(define_records);

impl Records {
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Room for `n` more records, or [`CoreError::OutOfMemory`] (nothing is
    /// half-reserved that matters: the records stay empty and valid).
    pub fn try_reserve(&mut self, n: usize) -> CoreResult<()> {
        let bytes_per_record = std::mem::size_of::<StepRecord>();
        self.try_reserve_columns(n)
            .map_err(|_| CoreError::OutOfMemory {
                context: "Simulation.run",
                bytes: n as u128 * bytes_per_record as u128,
            })
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Where a [`Recorder`] keeps its records: the columns of [`Records`], or
/// one block ([`BlockKeeper`], giving a [`RecordBlock`]).
pub trait Keep: Sized {
    /// What the kept records become at the end of the run (its default:
    /// none kept).
    type Kept: Default;
    /// Room for `n` records, or [`CoreError::OutOfMemory`].
    fn with_room(n: usize) -> CoreResult<Self>;
    /// Keep `r` (room for it was made by `with_room`).
    fn keep(&mut self, r: &StepRecord);
    /// The records kept so far.
    fn kept(self) -> Self::Kept;
}

impl Keep for Records {
    type Kept = Records;
    fn with_room(n: usize) -> CoreResult<Self> {
        let mut records = Records::default();
        records.try_reserve(n)?;
        Ok(records)
    }
    #[inline]
    fn keep(&mut self, r: &StepRecord) {
        self.push(r);
    }

    fn kept(self) -> Records {
        self
    }
}

/// Records kept straight into one [`RecordBlock`]: room for `capacity`
/// records in every column, allocated once and never zeroed (what Python's
/// `Simulation.run` hands to numpy without a copy; a long run's room, 104
/// bytes a step, is only touched as the run goes, so a run stopped early
/// never wrote the rest).
#[derive(Debug)]
pub struct BlockKeeper {
    capacity: usize,
    len: usize,
    /// Column `i` at slots `i * capacity..`, of which the first `len`
    /// written; the vector's own length stays 0 until [`Keep::kept`].
    data: Vec<u64>,
}

impl Keep for BlockKeeper {
    type Kept = RecordBlock;
    fn with_room(n: usize) -> CoreResult<Self> {
        let slots = n.checked_mul(STEP_COLUMNS.len());
        let mut data = Vec::new();
        match slots.map(|slots| data.try_reserve_exact(slots)) {
            Some(Ok(())) => {}
            _ => {
                return Err(CoreError::OutOfMemory {
                    context: "Simulation.run",
                    bytes: n as u128 * (8 * STEP_COLUMNS.len()) as u128,
                })
            }
        }
        Ok(BlockKeeper {
            capacity: n,
            len: 0,
            data,
        })
    }
    #[inline]
    fn keep(&mut self, r: &StepRecord) {
        debug_assert!(self.len < self.capacity);
        self.write(r);
    }

    /// The block of the records kept: when fewer than the room made (a run
    /// stopped early), each column moved down to follow the one before.
    fn kept(mut self) -> RecordBlock {
        let (len, cap) = (self.len, self.capacity);
        if len < cap {
            let slots = self.data.spare_capacity_mut();
            for i in 1..STEP_COLUMNS.len() {
                slots.copy_within(i * cap..i * cap + len, i * len);
            }
        }
        // SAFETY: slots `i * len..(i + 1) * len` of every column `i` hold
        // its `len` written records (moved down above when `len < cap`),
        // so the first `STEP_COLUMNS.len() * len` slots are initialised.
        unsafe { self.data.set_len(STEP_COLUMNS.len() * len) };
        RecordBlock {
            steps: len,
            data: self.data,
        }
    }
}

impl RecordBlock {
    /// Column `i` of [`STEP_COLUMNS`], as the bits of its values.
    pub fn column_bits(&self, i: usize) -> &[u64] {
        &self.data[i * self.steps..(i + 1) * self.steps]
    }
}

/// Which steps a run records (every step is summarised either way).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Recording {
    /// Every step.
    All,
    /// No step: only the summary (constant memory).
    None,
    /// Steps `0, n, 2n, ...` of the run.
    Every(u64),
}

/// The records of a run as a [`Recording`] asks: offered every step in
/// turn, it keeps steps `0, n, 2n, ...` (every step for
/// [`Recording::All`], none for [`Recording::None`]), in the columns of
/// [`Records`] or in one [`RecordBlock`] ([`Keep`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Recorder<K = Records> {
    /// Keep one step in `every`; `None`: keep none.
    every: Option<u64>,
    /// Steps until the next kept record: a countdown, not a division per step.
    until_record: u64,
    records: K,
}

impl<K: Keep> Recorder<K> {
    /// A recorder for a run of `steps` steps, with room reserved for every
    /// record it will keep. `Recording::Every(0)` is refused (`record`), and
    /// records too large for the memory are [`CoreError::OutOfMemory`].
    pub fn new(recording: Recording, steps: u64) -> CoreResult<Recorder<K>> {
        let every = match recording {
            Recording::All => Some(1),
            Recording::None => None,
            Recording::Every(n) if n >= 1 => Some(n),
            Recording::Every(n) => {
                return Err(CoreError::invalid(
                    "Simulation.run",
                    "record",
                    "an integer >= 1",
                    n,
                ))
            }
        };
        let kept = every.map_or(0, |n| steps.div_ceil(n));
        let room = usize::try_from(kept).map_err(|_| CoreError::OutOfMemory {
            context: "Simulation.run",
            bytes: kept as u128 * std::mem::size_of::<StepRecord>() as u128,
        })?;
        Ok(Recorder {
            every,
            until_record: 0,
            records: K::with_room(room)?,
        })
    }

    /// The next step: kept if it is one the recording asks for.
    #[inline]
    pub fn offer(&mut self, r: &StepRecord) {
        if let Some(n) = self.every {
            if self.until_record == 0 {
                self.records.keep(r);
                self.until_record = n;
            }
            self.until_record -= 1;
        }
    }

    /// The records kept so far.
    pub fn records(&self) -> &K {
        &self.records
    }

    /// The records kept.
    pub fn into_records(self) -> K::Kept {
        self.records.kept()
    }
}

#[cfg(test)]
#[path = "records_tests.rs"]
mod tests;

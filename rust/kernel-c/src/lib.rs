//! A C ABI over the kernel's backward difference ([`encoder_ctrl_kernel`]),
//! in `f64` so that a C program gets the simulation's estimates bit for bit.
//!
//! The state is opaque and caller-allocated: a block of
//! [`EC_BACKWARD_STATE_SIZE`] bytes aligned to [`EC_BACKWARD_STATE_ALIGN`]
//! (also returned by [`ec_backward_state_size`] and
//! [`ec_backward_state_align`]), for example a static array. It holds the
//! estimator and its storage for windows up to [`EC_BACKWARD_MAX_STEPS`];
//! [`ec_backward_init`] sets it up in place (no heap, nothing on the stack
//! beyond a few words) and refuses a `max_steps` beyond it. The block refers
//! to itself: it must not be moved or copied once initialised.
//!
//! Every function is total: a null or misaligned pointer, a short block or
//! a parameter out of range gives an error code, never undefined behaviour
//! nor a panic, and `ec_backward_update` cannot fail.
//!
//! The header `include/encoder_ctrl_kernel.h` is generated from this file
//! by cbindgen; the crate's tests fail when it is stale.

#![deny(
    clippy::panic,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]
#![cfg_attr(
    test,
    allow(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::indexing_slicing,
        clippy::panic
    )
)]

use core::ffi::{c_char, c_void};
use core::mem::{align_of, size_of, MaybeUninit};
use encoder_ctrl_kernel::{Backward, Entry, Error};

/// Storage capacity of a state: `max_steps` up to `EC_BACKWARD_CAPACITY - 1`.
pub const EC_BACKWARD_CAPACITY: usize = 1024;
/// The largest `max_steps` a state holds.
pub const EC_BACKWARD_MAX_STEPS: u64 = 1023;
/// Bytes of one state.
pub const EC_BACKWARD_STATE_SIZE: usize = 41136;
/// Alignment of a state in bytes.
pub const EC_BACKWARD_STATE_ALIGN: usize = 8;

/// Success.
pub const EC_OK: i32 = 0;
/// The state pointer is null or misaligned, or the block is too small.
pub const EC_ERR_MEMORY: i32 = -1;
/// `resolution` is not finite and > 0.
pub const EC_ERR_RESOLUTION: i32 = 1;
/// `period` is not finite and > 0.
pub const EC_ERR_PERIOD: i32 = 2;
/// `min_pulses` is 0.
pub const EC_ERR_MIN_PULSES: i32 = 3;
/// `max_steps` is 0 or above `EC_BACKWARD_MAX_STEPS`.
pub const EC_ERR_MAX_STEPS: i32 = 4;

// The codes are the kernel's error values.
const _: () = assert!(EC_ERR_RESOLUTION == Error::Resolution as i32);
const _: () = assert!(EC_ERR_PERIOD == Error::Period as i32);
const _: () = assert!(EC_ERR_MIN_PULSES == Error::MinPulses as i32);
const _: () = assert!(EC_ERR_MAX_STEPS == Error::MaxSteps as i32);

/// The kernel estimator over storage inside the same block.
type Estimator = Backward<f64, &'static mut [i64], &'static mut [Entry]>;

/// The opaque state: the estimator and its storage.
pub struct EcBackward {
    estimator: MaybeUninit<Estimator>,
    history: [i64; EC_BACKWARD_CAPACITY],
    maxima: [Entry; EC_BACKWARD_CAPACITY],
    minima: [Entry; EC_BACKWARD_CAPACITY],
}

const _: () = assert!(size_of::<EcBackward>() == EC_BACKWARD_STATE_SIZE);
const _: () = assert!(align_of::<EcBackward>() == EC_BACKWARD_STATE_ALIGN);
const _: () = assert!(EC_BACKWARD_MAX_STEPS as usize == EC_BACKWARD_CAPACITY - 1);

/// Bytes of one state (`EC_BACKWARD_STATE_SIZE`).
#[no_mangle]
pub extern "C" fn ec_backward_state_size() -> usize {
    size_of::<EcBackward>()
}

/// Alignment of a state (`EC_BACKWARD_STATE_ALIGN`).
#[no_mangle]
pub extern "C" fn ec_backward_state_align() -> usize {
    align_of::<EcBackward>()
}

/// Set up the backward difference in the block `mem` of `size` bytes:
/// resolution `R` (rad) and period `T` (s) finite and > 0, `min_pulses`
/// `s >= 1`, `max_steps` `m` in `[1, EC_BACKWARD_MAX_STEPS]`. On success
/// `*out` (if not null) is the state, which is `mem`, and the result is
/// `EC_OK`; otherwise an `EC_ERR_*` code and the block is not a state.
///
/// # Safety
/// `mem` must be null or point to `size` writable bytes that stay in place
/// while the state is used; `out` must be null or point to a writable
/// pointer.
#[no_mangle]
pub unsafe extern "C" fn ec_backward_init(
    mem: *mut c_void,
    size: usize,
    resolution: f64,
    period: f64,
    min_pulses: u64,
    max_steps: u64,
    out: *mut *mut EcBackward,
) -> i32 {
    let state = mem.cast::<EcBackward>();
    if state.is_null() || !state.is_aligned() || size < size_of::<EcBackward>() {
        return EC_ERR_MEMORY;
    }
    if max_steps == 0 || max_steps > EC_BACKWARD_MAX_STEPS {
        return EC_ERR_MAX_STEPS;
    }
    // SAFETY: `state` is aligned and has room for an `EcBackward`; the
    // arrays are plain integers, for which all-zero bytes are valid, and
    // they are written in place (nothing of that size on the stack). The
    // slices borrow them for as long as the caller keeps the block.
    let estimator = unsafe {
        let history = &raw mut (*state).history;
        let maxima = &raw mut (*state).maxima;
        let minima = &raw mut (*state).minima;
        history.write_bytes(0, 1);
        maxima.write_bytes(0, 1);
        minima.write_bytes(0, 1);
        Backward::with_storage(
            resolution,
            period,
            min_pulses,
            max_steps as usize,
            (*history).as_mut_slice(),
            (*maxima).as_mut_slice(),
            (*minima).as_mut_slice(),
        )
    };
    match estimator {
        Ok(e) => {
            // SAFETY: as above; the estimator is written once, here.
            unsafe { (&raw mut (*state).estimator).write(MaybeUninit::new(e)) };
            if !out.is_null() {
                // SAFETY: `out` is a writable pointer (the caller's contract).
                unsafe { out.write(state) };
            }
            EC_OK
        }
        Err(e) => e as i32,
    }
}

/// The estimator of an initialised state.
///
/// # Safety
/// `state` is null or was set up by `ec_backward_init`.
unsafe fn estimator<'a>(state: *mut EcBackward) -> Option<&'a mut Estimator> {
    if state.is_null() {
        return None;
    }
    // SAFETY: an initialised state holds an estimator (the caller's contract).
    Some(unsafe { (*state).estimator.assume_init_mut() })
}

/// Feed the count `c(k)` of the next sample; returns the estimate
/// `vhat(k)` [rad/s] (0 for a null state).
///
/// # Safety
/// `state` is null or was set up by `ec_backward_init`.
#[no_mangle]
pub unsafe extern "C" fn ec_backward_update(state: *mut EcBackward, count: i64) -> f64 {
    // SAFETY: forwarded contract.
    match unsafe { estimator(state) } {
        Some(e) => e.update(count),
        None => 0.0,
    }
}

/// The last estimate [rad/s] (0 before any sample and for a null state).
///
/// # Safety
/// `state` is null or was set up by `ec_backward_init`.
#[no_mangle]
pub unsafe extern "C" fn ec_backward_velocity(state: *mut EcBackward) -> f64 {
    // SAFETY: forwarded contract.
    unsafe { estimator(state) }.map_or(0.0, |e| e.velocity())
}

/// Window `j` of the last estimate (0 on the first sample, before any and
/// for a null state).
///
/// # Safety
/// `state` is null or was set up by `ec_backward_init`.
#[no_mangle]
pub unsafe extern "C" fn ec_backward_window(state: *mut EcBackward) -> u64 {
    // SAFETY: forwarded contract.
    unsafe { estimator(state) }.map_or(0, |e| e.window() as u64)
}

/// Certified bound `2R/(jT)` [rad/s] of the last estimate (`inf` when
/// `j = 0` and for a null state).
///
/// # Safety
/// `state` is null or was set up by `ec_backward_init`.
#[no_mangle]
pub unsafe extern "C" fn ec_backward_bound(state: *mut EcBackward) -> f64 {
    // SAFETY: forwarded contract.
    unsafe { estimator(state) }.map_or(f64::INFINITY, |e| e.bound())
}

/// Forget all history (the parameters are kept).
///
/// # Safety
/// `state` is null or was set up by `ec_backward_init`.
#[no_mangle]
pub unsafe extern "C" fn ec_backward_reset(state: *mut EcBackward) {
    // SAFETY: forwarded contract.
    if let Some(e) = unsafe { estimator(state) } {
        e.reset();
    }
}

/// The name of what an `EC_ERR_*` code refused (`"memory"`,
/// `"max_steps"`, ...), `"ok"` for `EC_OK`, `"unknown"` otherwise; a static
/// NUL-terminated string.
#[no_mangle]
pub extern "C" fn ec_error_name(code: i32) -> *const c_char {
    let name: &'static core::ffi::CStr = match code {
        EC_OK => c"ok",
        EC_ERR_MEMORY => c"memory",
        EC_ERR_RESOLUTION => c"resolution",
        EC_ERR_PERIOD => c"period",
        EC_ERR_MIN_PULSES => c"min_pulses",
        EC_ERR_MAX_STEPS => c"max_steps",
        _ => c"unknown",
    };
    name.as_ptr()
}

#[cfg(test)]
mod tests;

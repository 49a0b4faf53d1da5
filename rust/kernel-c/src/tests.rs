//! The C ABI against the kernel, and the header against cbindgen.

use super::*;
use encoder_ctrl_kernel::BackwardDifference;
use std::path::Path;

#[test]
fn the_checked_in_header_is_what_cbindgen_generates() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .unwrap()
        .write(&mut generated);
    let path = dir.join("include/encoder_ctrl_kernel.h");
    if std::env::var_os("UPDATE_HEADER").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let checked_in = std::fs::read(&path).unwrap_or_default();
    assert!(
        checked_in == generated,
        "{} is stale: regenerate it with `UPDATE_HEADER=1 cargo test -p encoder_ctrl_kernel_c`",
        path.display()
    );
}

/// A state block as C would declare it.
#[repr(C, align(8))]
struct Block([u8; EC_BACKWARD_STATE_SIZE]);

fn block() -> Box<Block> {
    Box::new(Block([0xa5; EC_BACKWARD_STATE_SIZE]))
}

#[test]
fn the_c_estimator_is_the_kernel_bit_for_bit() {
    let (r, t) = (core::f64::consts::TAU / 16384.0, 2.5e-4);
    let mut mem = block();
    let mut state = core::ptr::null_mut();
    let code = unsafe {
        ec_backward_init(
            (&raw mut *mem).cast(),
            EC_BACKWARD_STATE_SIZE,
            r,
            t,
            8,
            1023,
            &mut state,
        )
    };
    assert_eq!(code, EC_OK);
    assert_eq!(state.cast::<u8>(), (&raw mut *mem).cast::<u8>());
    let mut kernel = BackwardDifference::<f64, 1024>::new(r, t, 8, 1023).unwrap();
    assert_eq!(unsafe { ec_backward_bound(state) }, f64::INFINITY);
    let mut c = 0i64;
    for k in 0..20_000i64 {
        // Standstill, slow and fast stretches and reversals.
        c += match (k / 2000) % 4 {
            0 => 0,
            1 => i64::from(k % 7 == 0),
            2 => 25,
            _ => -3,
        };
        let v = unsafe { ec_backward_update(state, c) };
        assert_eq!(v.to_bits(), kernel.update(c).to_bits(), "k {k}");
        assert_eq!(
            unsafe { ec_backward_velocity(state) }.to_bits(),
            v.to_bits()
        );
        assert_eq!(unsafe { ec_backward_window(state) }, kernel.window() as u64);
        assert_eq!(
            unsafe { ec_backward_bound(state) }.to_bits(),
            kernel.bound().to_bits()
        );
    }
    unsafe { ec_backward_reset(state) };
    assert_eq!(unsafe { ec_backward_update(state, 5) }, 0.0);
    assert_eq!(unsafe { ec_backward_window(state) }, 0);
}

#[test]
fn bad_memory_and_parameters_give_their_codes() {
    let (r, t) = (1e-3, 1e-3);
    let mut mem = block();
    let p: *mut c_void = (&raw mut *mem).cast();
    let none = core::ptr::null_mut();
    let init = |mem, size, r, t, s, m| unsafe { ec_backward_init(mem, size, r, t, s, m, none) };
    assert_eq!(
        init(core::ptr::null_mut(), EC_BACKWARD_STATE_SIZE, r, t, 1, 1),
        EC_ERR_MEMORY
    );
    assert_eq!(
        init(p, EC_BACKWARD_STATE_SIZE - 1, r, t, 1, 1),
        EC_ERR_MEMORY
    );
    let odd = unsafe { p.cast::<u8>().add(4) }.cast();
    assert_eq!(
        init(odd, EC_BACKWARD_STATE_SIZE - 4, r, t, 1, 1),
        EC_ERR_MEMORY
    );
    assert_eq!(
        init(p, EC_BACKWARD_STATE_SIZE, 0.0, t, 1, 1),
        EC_ERR_RESOLUTION
    );
    assert_eq!(
        init(p, EC_BACKWARD_STATE_SIZE, r, f64::NAN, 1, 1),
        EC_ERR_PERIOD
    );
    assert_eq!(
        init(p, EC_BACKWARD_STATE_SIZE, r, t, 0, 1),
        EC_ERR_MIN_PULSES
    );
    assert_eq!(
        init(p, EC_BACKWARD_STATE_SIZE, r, t, 1, 0),
        EC_ERR_MAX_STEPS
    );
    assert_eq!(
        init(
            p,
            EC_BACKWARD_STATE_SIZE,
            r,
            t,
            1,
            EC_BACKWARD_MAX_STEPS + 1
        ),
        EC_ERR_MAX_STEPS
    );
    assert_eq!(
        init(p, EC_BACKWARD_STATE_SIZE, r, t, 1, EC_BACKWARD_MAX_STEPS),
        EC_OK
    );
    let name = |code| {
        unsafe { core::ffi::CStr::from_ptr(ec_error_name(code)) }
            .to_str()
            .unwrap()
    };
    assert_eq!(
        [EC_OK, EC_ERR_MEMORY, EC_ERR_MAX_STEPS, EC_ERR_PERIOD, 99].map(name),
        ["ok", "memory", "max_steps", "period", "unknown"]
    );
    // A null state: the documented neutral answers, no crash.
    let null = core::ptr::null_mut();
    unsafe {
        assert_eq!(ec_backward_update(null, 3), 0.0);
        assert_eq!(ec_backward_window(null), 0);
        assert_eq!(ec_backward_bound(null), f64::INFINITY);
        ec_backward_reset(null);
    }
    assert_eq!(ec_backward_state_size(), EC_BACKWARD_STATE_SIZE);
    assert_eq!(ec_backward_state_align(), EC_BACKWARD_STATE_ALIGN);
}

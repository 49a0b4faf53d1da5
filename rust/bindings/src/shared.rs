//! The state of a mutable object (an estimator, a controller, a plant, a
//! simulation) shared between Python threads.
//!
//! Calls on one object are serialised: a call that finds the object in use
//! by a call in another thread waits for it with the GIL released (so that
//! call can go on), checking for Ctrl-C while it waits. A call that finds it
//! in use by a call of its own thread (a signal handler or a callback run in
//! the middle of a call) cannot wait for it, and is refused naming the
//! object. No lock is held while another is taken, so two objects never
//! wait for each other.

use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard, TryLockError};
use std::time::Duration;

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use crate::{BindResult, Error};

/// A number of the calling thread, unique in the process (never 0).
fn thread_number() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    thread_local! {
        static NUMBER: Cell<u64> = const { Cell::new(0) };
    }
    NUMBER.with(|n| {
        if n.get() == 0 {
            n.set(NEXT.fetch_add(1, Ordering::Relaxed));
        }
        n.get()
    })
}

/// A value behind a lock that remembers which thread holds it.
pub struct Shared<T> {
    value: Mutex<T>,
    /// The thread number of the holder; 0 when free.
    holder: AtomicU64,
    /// The object's class, for messages.
    name: &'static str,
}

/// The value, held; the lock is released when this is dropped.
pub struct Held<'a, T> {
    guard: MutexGuard<'a, T>,
    holder: &'a AtomicU64,
}

impl<T> Drop for Held<'_, T> {
    fn drop(&mut self) {
        self.holder.store(0, Ordering::Release);
    }
}

impl<T> std::ops::Deref for Held<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.guard
    }
}

impl<T> std::ops::DerefMut for Held<'_, T> {
    fn deref_mut(&mut self) -> &mut T {
        &mut self.guard
    }
}

impl<T> Shared<T> {
    pub fn new(name: &'static str, value: T) -> Self {
        Shared {
            value: Mutex::new(value),
            holder: AtomicU64::new(0),
            name,
        }
    }

    /// The value, once no call of another thread holds it (waiting with the
    /// GIL released; Ctrl-C ends the wait with `KeyboardInterrupt`). Refused
    /// when a call of this very thread holds it.
    pub fn lock(&self, py: Python<'_>) -> BindResult<Held<'_, T>> {
        let me = thread_number();
        let mut pause = Duration::from_micros(20);
        loop {
            let guard = match self.value.try_lock() {
                Ok(guard) => Some(guard),
                // A panic in a call became a Python exception; the value is
                // as that call left it, which the call's contract allows.
                Err(TryLockError::Poisoned(p)) => Some(p.into_inner()),
                Err(TryLockError::WouldBlock) => None,
            };
            if let Some(guard) = guard {
                self.holder.store(me, Ordering::Release);
                return Ok(Held {
                    guard,
                    holder: &self.holder,
                });
            }
            if self.holder.load(Ordering::Acquire) == me {
                return Err(Error::Py(PyRuntimeError::new_err(format!(
                    "{} is in use by another call in this thread (a call made from a \
                     signal handler or a callback while the object was busy); it \
                     cannot wait for itself",
                    self.name
                ))));
            }
            py.detach(|| std::thread::sleep(pause));
            pause = (pause * 2).min(Duration::from_millis(1));
            py.check_signals()?;
        }
    }

    /// A copy of the value (taken under the lock).
    pub fn cloned(&self, py: Python<'_>) -> BindResult<T>
    where
        T: Clone,
    {
        Ok(self.lock(py)?.clone())
    }
}

/// The refusal to pickle the class `name`, whose state lives in the core
/// and is not serialised; `rebuild` is the call that makes a fresh one.
pub fn refuse_pickle(name: &str, rebuild: &str) -> Error {
    Error::Py(pyo3::exceptions::PyTypeError::new_err(format!(
        "{name} cannot be pickled: its state lives in the compiled core and is not \
         serialised. copy.deepcopy(x) copies it, state included, within a process; \
         {rebuild} builds a fresh one anywhere"
    )))
}

/// Copy the instance attributes of `from` (a Python subclass's) onto `to`:
/// deep-copied with `memo` when given, else shallow.
pub fn copy_into(
    from: &Bound<'_, PyAny>,
    to: &Bound<'_, PyAny>,
    memo: Option<&Bound<'_, PyAny>>,
) -> BindResult<()> {
    let py = from.py();
    let Ok(attrs) = from.getattr(pyo3::intern!(py, "__dict__")) else {
        return Ok(());
    };
    let attrs = match memo {
        Some(memo) => py.import("copy")?.call_method1("deepcopy", (attrs, memo))?,
        None => attrs.call_method0("copy")?,
    };
    to.getattr(pyo3::intern!(py, "__dict__"))?
        .call_method1("update", (attrs,))?;
    Ok(())
}

/// `fn copied(slf, memo)` for a pyclass whose state is `inner: Shared<T>`
/// (`T` has `config()`): a new instance of `slf`'s class (a Python subclass
/// too) built by its `from_config` from the section (`section`, the
/// name of its Python class) with the keyword arguments `key => value`
/// (`value` an expression of the copied state `s`), then given a copy of
/// the state; a subclass's attributes are copied too (deep-copied with
/// `memo`). `__copy__` and `__deepcopy__` call it.
macro_rules! copied_with_state {
    ($py_type:ty, $section:literal $(, $key:literal => |$s:ident| $value:expr)* $(,)?) => {
        impl $py_type {
            fn copied<'py>(
                slf: &pyo3::Bound<'py, Self>,
                memo: Option<&pyo3::Bound<'py, pyo3::PyAny>>,
            ) -> $crate::BindResult<pyo3::Bound<'py, pyo3::PyAny>> {
                use pyo3::types::PyAnyMethods;
                let py = slf.py();
                let state = slf.get().inner.cloned(py)?;
                let kwargs = pyo3::types::PyDict::new(py);
                $({
                    let $s = &state;
                    pyo3::types::PyDictMethods::set_item(&kwargs, $key, $value)?;
                })*
                let section = $crate::config::section_to_py(py, $section, &state.config())?;
                let new = slf
                    .get_type()
                    .call_method("from_config", (section,), Some(&kwargs))?;
                *new.cast::<Self>().map_err(pyo3::PyErr::from)?.get().inner.lock(py)? = state;
                $crate::shared::copy_into(slf.as_any(), &new, memo)?;
                Ok(new)
            }
        }
    };
}
pub(crate) use copied_with_state;

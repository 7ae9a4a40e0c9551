//! Per-call scratch for `pgsel.Robot`, shared between threads without a lock held while
//! computing; and long calls run off the calling thread so that Ctrl-C reaches them.
use std::sync::mpsc::RecvTimeoutError;
use std::sync::Mutex;

use pgsel_core::{Cancel, Data, Model};
use pyo3::prelude::*;

use crate::errors::{new_err, Failure, Kind};

/// How many idle `Data` a robot keeps for reuse (one per concurrently calling thread).
const POOL_SIZE: usize = 16;

/// A small pool of per-call scratch: a call takes one (or makes one), uses it with no
/// lock held, and gives it back, so threads calling the same robot never serialize.
#[derive(Debug)]
pub struct DataPool {
    free: Mutex<Vec<Data>>,
}

impl DataPool {
    pub fn new(model: &Model) -> Self {
        Self {
            free: Mutex::new(vec![Data::new(model)]),
        }
    }

    /// Run `f` with a scratch `Data` for `model`.
    pub fn with<T>(&self, model: &Model, f: impl FnOnce(&mut Data) -> T) -> T {
        let taken = self.free.lock().ok().and_then(|mut v| v.pop());
        let mut data = taken.unwrap_or_else(|| Data::new(model));
        let out = f(&mut data);
        // A panic inside `f` drops `data` instead of returning it here.
        if let Ok(mut v) = self.free.lock() {
            if v.len() < POOL_SIZE {
                v.push(data);
            }
        }
        out
    }
}

/// How often a long call wakes to run Python's signal handlers.
const SIGNAL_POLL: std::time::Duration = std::time::Duration::from_millis(50);

/// Run `f` on a helper thread with the GIL released, while the calling thread wakes every
/// 50 ms to run Python's signal handlers (`py.check_signals()`). When a handler raises
/// (Ctrl-C's `KeyboardInterrupt`), `cancel` is set, the call waits for `f` to return (it
/// polls `cancel`, so within an IK iteration) and the handler's exception is raised. A
/// panic in `f` that `f` did not catch becomes `pgsel.InternalError`.
pub fn run_interruptible<T: Send>(
    py: Python<'_>,
    what: &str,
    cancel: &Cancel,
    f: impl FnOnce() -> Result<T, Failure> + Send,
) -> PyResult<T> {
    std::thread::scope(|s| {
        let (tx, rx) = std::sync::mpsc::channel::<()>();
        let worker = s.spawn(move || {
            let r = f();
            // The receiver waits on this; nothing to do if it has gone.
            let _ = tx.send(());
            r
        });
        let mut interrupt: Option<PyErr> = None;
        let mut rx = rx;
        loop {
            // The receiver moves into the detached closure and back (it is not `Sync`).
            let (got, back) = py.detach(move || (rx.recv_timeout(SIGNAL_POLL), rx));
            rx = back;
            match got {
                Err(RecvTimeoutError::Timeout) => {}
                Ok(()) | Err(RecvTimeoutError::Disconnected) => break,
            }
            if interrupt.is_none() {
                if let Err(e) = py.check_signals() {
                    cancel.cancel();
                    interrupt = Some(e);
                }
            }
        }
        let joined = py.detach(|| worker.join());
        if let Some(e) = interrupt {
            return Err(e);
        }
        match joined {
            Ok(r) => r.map_err(PyErr::from),
            Err(_) => Err(new_err(
                Kind::Internal,
                format!("internal error in {what}: its thread panicked"),
            )),
        }
    })
}

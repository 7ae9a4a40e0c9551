//! Per-call scratch for `pgsel.Robot`, shared between threads without a lock held while
//! computing.
use std::sync::Mutex;

use pgsel_core::{Data, Model};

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

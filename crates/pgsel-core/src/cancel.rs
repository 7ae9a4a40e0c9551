//! Cooperative cancellation of long work (a ranking, an IK solve): a shared flag that the
//! caller sets (Ctrl-C in the CLI, `KeyboardInterrupt` in Python) and the work polls with
//! one relaxed atomic load, between grasps and inside each IK attempt.
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A cancellation flag shared between the caller and the work. The default never fires
/// (no flag: polling it costs one branch). Clones share the flag.
#[derive(Clone, Debug, Default)]
pub struct Cancel(Option<Arc<AtomicBool>>);

impl Cancel {
    /// A new flag, not set.
    pub fn new() -> Self {
        Self(Some(Arc::new(AtomicBool::new(false))))
    }

    /// A token that is never cancelled (the default).
    pub fn never() -> Self {
        Self(None)
    }

    /// Ask the work to stop. A token made by [`Cancel::never`] ignores it.
    pub fn cancel(&self) {
        if let Some(f) = &self.0 {
            f.store(true, Ordering::Relaxed);
        }
    }

    /// Whether [`Cancel::cancel`] was called (one relaxed load; no lock, no allocation).
    #[inline]
    pub fn is_cancelled(&self) -> bool {
        self.0.as_ref().is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// `Err(Error::Cancelled)` once cancelled.
    ///
    /// # Errors
    /// [`crate::Error::Cancelled`] when the flag is set.
    #[inline]
    pub fn check(&self) -> crate::Result<()> {
        if self.is_cancelled() {
            Err(crate::Error::Cancelled)
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_share_the_flag_and_never_ignores_it() {
        let c = Cancel::new();
        let d = c.clone();
        assert!(!d.is_cancelled() && d.check().is_ok());
        c.cancel();
        assert!(d.is_cancelled());
        assert!(matches!(d.check(), Err(crate::Error::Cancelled)));
        let n = Cancel::never();
        n.cancel();
        assert!(!n.is_cancelled());
        assert!(!Cancel::default().is_cancelled());
    }
}

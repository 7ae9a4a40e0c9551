//! Running third-party code that is not promised panic-free on arbitrary input (the mesh
//! parser, the hull builder) so that a panic inside it is an error of ours, not a crash
//! and not a "thread panicked" message with a backtrace on the user's terminal.
use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Once;

thread_local! {
    /// Set while [`contained`] runs on this thread: the panic hook stays quiet.
    static QUIET: Cell<bool> = const { Cell::new(false) };
}

static HOOK: Once = Once::new();

/// Install, once per process, a panic hook that is silent for panics inside
/// [`contained`] on the panicking thread and hands every other panic to the hook that
/// was installed before (so pgsel's own bugs are still reported as before).
fn install_hook() {
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(Cell::get) {
                previous(info);
            }
        }));
    });
}

/// Run `f`; a panic inside it is `Err` with its message, printed nowhere.
pub fn contained<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    install_hook();
    let was = QUIET.with(|q| q.replace(true));
    let out = catch_unwind(AssertUnwindSafe(f));
    QUIET.with(|q| q.set(was));
    out.map_err(|payload| {
        payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_inside_is_an_error_with_its_message() {
        assert_eq!(contained(|| 3), Ok(3));
        let e = contained(|| -> i32 { panic!("boom {}", 7) });
        assert_eq!(e, Err("boom 7".to_string()));
        assert!(!QUIET.with(Cell::get), "the flag is restored");
    }
}

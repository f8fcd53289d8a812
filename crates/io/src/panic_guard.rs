//! Turns panics inside vtkio into error messages.
//!
//! vtkio indexes and unwraps freely while decoding (e.g. truncated appended data, a
//! `<Piece>` without `<Points>`), so a corrupt file can panic it. Those panics are caught and
//! reported as a corrupt file. While vtkio runs on this thread the panic message is kept off
//! stderr; panics elsewhere (other threads, later code) still reach the previous panic hook.

use std::cell::Cell;
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

use crate::error::Problem;

thread_local! {
    static INSIDE_VTKIO: Cell<bool> = const { Cell::new(false) };
}

static INSTALL_HOOK: Once = Once::new();

/// Runs `f` (a vtkio call), returning `Err("{what} failed inside vtkio: {panic message}")`
/// instead of unwinding if it panics.
pub(crate) fn catch_vtkio_panic<T>(what: &str, f: impl FnOnce() -> T) -> Problem<T> {
    install_quiet_hook();
    let outer = INSIDE_VTKIO.with(|flag| flag.replace(true));
    // Nothing observes `f`'s captures after a panic except through the error we return.
    let result = panic::catch_unwind(AssertUnwindSafe(f));
    INSIDE_VTKIO.with(|flag| flag.set(outer));
    result.map_err(|payload| format!("{what} failed inside vtkio: {}", panic_text(&*payload)))
}

fn install_quiet_hook() {
    INSTALL_HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            let quiet = INSIDE_VTKIO.try_with(Cell::get).unwrap_or(false);
            if !quiet {
                previous(info);
            }
        }));
    });
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

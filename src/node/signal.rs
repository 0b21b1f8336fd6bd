//! SIGINT and SIGTERM: a flag the node's loops poll, for a clean shutdown (publishers,
//! subscriptions and the DDS participant are dropped in order; the process exits 0).

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    // Only an atomic store: async-signal-safe.
    STOP.store(true, Ordering::SeqCst);
}

/// Installs the handlers (idempotent) and returns the flag they set.
pub fn install() -> &'static AtomicBool {
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    for sig in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: `on_signal` only performs an atomic store, which is async-signal-safe;
        // `signal` replaces the default disposition for this process.
        unsafe {
            libc::signal(sig, handler);
        }
    }
    &STOP
}

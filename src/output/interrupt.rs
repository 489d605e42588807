//! Interruption of long runs by SIGINT or SIGTERM.
//!
//! The binary calls [`install`] once. The first signal sets a flag that long
//! loops poll at their safe points ([`requested`]): there they write their state
//! and stop with an error that says how to resume. A second signal ends the
//! process at once (exit status 130); the last state written stays intact,
//! because every file is written to a temporary name and renamed.

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// Registers the handlers for SIGINT and SIGTERM (once; later calls do nothing).
pub fn install() -> std::io::Result<()> {
    if FLAG.get().is_some() {
        return Ok(());
    }
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // A signal that arrives with the flag already set exits at once.
        signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&flag))?;
        signal_hook::flag::register(sig, Arc::clone(&flag))?;
    }
    let _ = FLAG.set(flag);
    Ok(())
}

/// Whether an interruption has been asked for since [`install`].
pub fn requested() -> bool {
    FLAG.get().is_some_and(|f| f.load(Ordering::Relaxed))
}

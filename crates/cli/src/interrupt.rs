//! Stopping a long command cleanly: the first SIGINT (Ctrl-C) or SIGTERM sets a flag that
//! the runs check between stretches (they then save their checkpoints and stop); a second one
//! quits at once with exit code 130. SIGHUP is left alone, so that `nohup` keeps a run going.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// The flag the first SIGINT or SIGTERM sets (the second quits).
pub fn stop_flag() -> std::io::Result<Arc<AtomicBool>> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [SIGINT, SIGTERM] {
        // The first arms the second: quit if the flag is already set, then set it.
        signal_hook::flag::register_conditional_shutdown(signal, 130, Arc::clone(&stop))?;
        signal_hook::flag::register(signal, Arc::clone(&stop))?;
    }
    Ok(stop)
}

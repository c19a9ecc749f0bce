//! Stopping a long command cleanly: the first SIGINT (Ctrl-C) or SIGTERM sets a flag that
//! the runs check between stretches (they then save their checkpoints and stop); a second one
//! quits at once with exit code 130. SIGHUP is left alone, so that `nohup` keeps a run going.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// What a sweep's stop says (`granseg sweep`, `granseg reproduce`).
pub const SWEEP_STOPPING: &str = "interrupted: stopping the points in flight at the end of their current stretch \
(their checkpoints keep the work); interrupt again to quit at once";

/// The stop request of one command: set by the first SIGINT or SIGTERM (the second quits).
pub struct Stop {
    flag: Arc<AtomicBool>,
    announced: AtomicBool,
}

impl Stop {
    /// Install the signal handlers.
    pub fn install() -> std::io::Result<Self> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let flag = Arc::new(AtomicBool::new(false));
        for signal in [SIGINT, SIGTERM] {
            // The first arms the second: quit if the flag is already set, then set it.
            signal_hook::flag::register_conditional_shutdown(signal, 130, Arc::clone(&flag))?;
            signal_hook::flag::register(signal, Arc::clone(&flag))?;
        }
        Ok(Stop {
            flag,
            announced: AtomicBool::new(false),
        })
    }

    /// Whether a signal asked to stop; the first time it is seen, `announce` says so.
    pub fn requested(&self, announce: impl FnOnce()) -> bool {
        let stop = self.flag.load(Ordering::Relaxed);
        if stop && !self.announced.swap(true, Ordering::Relaxed) {
            announce();
        }
        stop
    }
}

//! Stopping a long command cleanly: the first SIGINT (Ctrl-C) or SIGTERM sets a flag that
//! the runs check between stretches (they then save their checkpoints and stop); a second one
//! quits at once with exit code 130. SIGHUP is left alone, so that `nohup` keeps a run going.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// What a sweep's stop says (`granseg sweep`, `granseg reproduce`).
pub const SWEEP_STOPPING: &str = "interrupted: stopping the points in flight at the end of their current stretch \
(their checkpoints keep the work); interrupt again to quit at once";

/// What a sweep keeps when a second signal quits it at once.
pub const SWEEP_KEPT: &str = "the finished points are kept, and each point in flight keeps its checkpoint's last \
save (at most a minute before): the same command goes on from them";

/// The stop request of one command: set by the first SIGINT or SIGTERM (the second quits).
pub struct Stop {
    flag: Arc<AtomicBool>,
    announced: AtomicBool,
}

impl Stop {
    /// Install the signal handlers; `kept` says, on a second signal, what was kept (the
    /// command quits at once, before its next save).
    pub fn install(kept: &str) -> std::io::Result<Self> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let flag = Arc::new(AtomicBool::new(false));
        // Leaked: the handlers hold it until the process ends.
        let line: &'static [u8] = format!("\ninterrupted again: quit at once; {kept}\n").leak().as_bytes();
        for signal in [SIGINT, SIGTERM] {
            // The first arms the second: quit if the flag is already set, then set it.
            let armed = Arc::clone(&flag);
            // SAFETY: the handler only loads an atomic, writes to stderr with write(2) and
            // ends the process with _exit(2), all async-signal-safe.
            unsafe {
                signal_hook::low_level::register(signal, move || {
                    if armed.load(Ordering::Relaxed) {
                        let _ = libc::write(2, line.as_ptr().cast(), line.len());
                        signal_hook::low_level::exit(130);
                    }
                })?;
            }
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

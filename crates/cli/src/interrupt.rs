//! Stopping a long command cleanly: the first SIGINT (Ctrl-C) or SIGTERM sets a flag that
//! the runs check between stretches (they then save their checkpoints and stop); a second one
//! quits at once with exit code 130. SIGHUP is left alone, so that `nohup` keeps a run going.

use std::ffi::{CStr, CString};
use std::os::unix::ffi::OsStrExt;
use std::path::Path;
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
        Self::with_second(Second {
            line: leaked_line(kept),
            unsaved: None,
        })
    }

    /// The handlers of one run that keeps `checkpoint`: a second signal says `kept` if the
    /// checkpoint is on disk, else that nothing was kept, and then removes the run's folder
    /// `fresh` (one this process created, empty while nothing was saved).
    pub fn install_for_run(kept: &str, checkpoint: &Path, fresh: Option<&Path>) -> std::io::Result<Self> {
        let c_path = |p: &Path| {
            CString::new(p.as_os_str().as_bytes())
                .ok()
                .map(|c| &*Box::leak(c.into_boxed_c_str()))
        };
        let nothing = match fresh {
            Some(dir) => format!(
                "nothing was kept (no checkpoint had been saved yet), and {} is removed",
                dir.display()
            ),
            None => "nothing was kept (no checkpoint had been saved yet)".to_string(),
        };
        Self::with_second(Second {
            line: leaked_line(kept),
            unsaved: c_path(checkpoint).map(|path| Unsaved {
                checkpoint: path,
                saving: granseg_core::output::temporary_path(checkpoint)
                    .as_deref()
                    .and_then(c_path),
                line: leaked_line(&nothing),
                folder: fresh.and_then(c_path),
            }),
        })
    }

    fn with_second(second: Second) -> std::io::Result<Self> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let flag = Arc::new(AtomicBool::new(false));
        for signal in [SIGINT, SIGTERM] {
            // The first arms the second: quit if the flag is already set, then set it.
            let armed = Arc::clone(&flag);
            // SAFETY: the handler only loads an atomic and calls `Second::quit`, which uses
            // async-signal-safe calls alone.
            unsafe {
                signal_hook::low_level::register(signal, move || {
                    if armed.load(Ordering::Relaxed) {
                        second.quit();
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

/// What a second signal does: say what was kept, and quit.
#[derive(Clone, Copy)]
struct Second {
    line: &'static [u8],
    /// For a run: what to say and remove instead if no checkpoint was saved yet.
    unsaved: Option<Unsaved>,
}

#[derive(Clone, Copy)]
struct Unsaved {
    checkpoint: &'static CStr,
    /// The checkpoint's temporary file, removed if a first save was being written.
    saving: Option<&'static CStr>,
    line: &'static [u8],
    folder: Option<&'static CStr>,
}

impl Second {
    /// Only async-signal-safe calls: access(2), unlink(2), rmdir(2), write(2), _exit(2).
    fn quit(&self) {
        let mut line = self.line;
        if let Some(u) = &self.unsaved {
            // SAFETY: a NUL-terminated path that lives to the end of the process.
            if unsafe { libc::access(u.checkpoint.as_ptr(), libc::F_OK) } != 0 {
                line = u.line;
                if let Some(saving) = u.saving {
                    // SAFETY: as above; a file that is not there is no error to care about.
                    unsafe { libc::unlink(saving.as_ptr()) };
                }
                if let Some(folder) = u.folder {
                    // SAFETY: as above; rmdir removes the folder only if it is empty.
                    unsafe { libc::rmdir(folder.as_ptr()) };
                }
            }
        }
        // SAFETY: writes `line`, which lives to the end of the process, to stderr.
        let _ = unsafe { libc::write(2, line.as_ptr().cast(), line.len()) };
        signal_hook::low_level::exit(130);
    }
}

/// The line a second signal writes, kept to the end of the process (the handler cannot
/// allocate).
fn leaked_line(kept: &str) -> &'static [u8] {
    format!("\ninterrupted again: quit at once; {kept}\n").leak().as_bytes()
}

//! The progress of a sweep's points, for `sweep`, `reproduce` and `experiment --simulate`: on a
//! terminal a bar (points done, running, and an ETA from the measured cost of the points run
//! so far), otherwise a log line as each point starts and ends.

use crate::interrupt::{Stop, SWEEP_STOPPING};
use granseg_sim::sweep::{PointDone, SweepObserver};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Duration;

/// The observer of a sweep's points.
pub struct Points {
    bar: Option<ProgressBar>,
    quiet: bool,
    /// How a point is called in the log lines ("point", "experiment point").
    what: &'static str,
    /// Points run at once.
    jobs: usize,
    /// Seconds and count of the points run to their end in this process.
    cost: Mutex<(f64, usize)>,
    /// Points done so far (found done included).
    done: AtomicUsize,
    stop: Stop,
}

impl Points {
    /// `total` points, `jobs` at once (default: all cores); no bar and no lines if `quiet`.
    pub fn new(total: usize, jobs: Option<usize>, quiet: bool, what: &'static str, stop: Stop) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::new(total as u64);
            bar.set_style(
                ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} points, {msg}")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            bar.set_message("starting");
            bar.enable_steady_tick(Duration::from_secs(1));
            bar
        });
        Points {
            bar,
            quiet,
            what,
            jobs: jobs.unwrap_or_else(rayon::current_num_threads).max(1),
            cost: Mutex::new((0.0, 0)),
            done: AtomicUsize::new(0),
            stop,
        }
    }

    /// Clear the bar (before the command prints its result).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }

    /// The time left for `remaining` points: the mean cost of the points run so far, spread
    /// over the workers; `None` before the first point has run.
    fn eta(&self, remaining: usize) -> Option<f64> {
        let (seconds, count) = *self.cost.lock().expect("not poisoned");
        (count > 0).then(|| {
            let workers = self.jobs.min(remaining).max(1);
            remaining as f64 * (seconds / count as f64) / workers as f64
        })
    }

    /// "eta 3 min" for the points of `total` not done yet.
    fn eta_text(&self, total: usize) -> String {
        let remaining = total.saturating_sub(self.done.load(Ordering::SeqCst));
        self.eta(remaining)
            .map_or("eta after the first point".to_string(), |s| {
                format!("eta {}", duration_text(s))
            })
    }

    fn line(&self, text: String) {
        match &self.bar {
            Some(bar) => bar.set_message(text),
            None if !self.quiet => eprintln!("[granseg] {text}"),
            None => {}
        }
    }
}

/// Seconds as read: "45 s", "12 min", "2.5 h".
pub fn duration_text(seconds: f64) -> String {
    if seconds < 90.0 {
        format!("{seconds:.0} s")
    } else if seconds < 5400.0 {
        format!("{:.0} min", seconds / 60.0)
    } else {
        format!("{:.1} h", seconds / 3600.0)
    }
}

impl SweepObserver for Points {
    fn point_started(&self, running: usize, total: usize, label: &str) {
        match &self.bar {
            Some(bar) => {
                bar.set_length(total as u64);
                bar.set_message(format!("{running} running, {}", self.eta_text(total)));
            }
            None => self.line(format!("{} started ({running} running of {total}): {label}", self.what)),
        }
    }

    fn point_done(&self, p: PointDone) {
        if let Some(seconds) = p.seconds {
            let mut cost = self.cost.lock().expect("not poisoned");
            cost.0 += seconds;
            cost.1 += 1;
        }
        let eta = self
            .eta(p.total - p.done)
            .map_or("eta after the first point".to_string(), |s| {
                format!("eta {}", duration_text(s))
            });
        match &self.bar {
            Some(bar) => {
                bar.set_length(p.total as u64);
                bar.set_position(p.done as u64);
                bar.set_message(format!("{} running, {eta}", p.running));
            }
            None => {
                let how = match p.seconds {
                    Some(s) => format!("done in {s:.1} s"),
                    None => "already done".to_string(),
                };
                self.line(format!(
                    "{} {}/{} {how} ({} running, {eta}): {}",
                    self.what, p.done, p.total, p.running, p.label
                ))
            }
        }
    }

    /// Whether a signal asked to stop; the first time, says so.
    fn cancelled(&self) -> bool {
        self.stop.requested(|| match &self.bar {
            Some(bar) => bar.println(SWEEP_STOPPING),
            None => eprintln!("{SWEEP_STOPPING}"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eta_is_the_mean_cost_of_a_point_spread_over_the_workers() {
        let points = Points::new(10, Some(2), true, "point", Stop::install("kept").unwrap());
        assert_eq!(points.eta(8), None);
        for seconds in [10.0, 30.0] {
            points.point_done(PointDone {
                done: 1,
                running: 1,
                total: 10,
                label: "p",
                seconds: Some(seconds),
            });
        }
        // A point found done costs nothing and does not count.
        points.point_done(PointDone {
            done: 3,
            running: 1,
            total: 10,
            label: "p",
            seconds: None,
        });
        assert_eq!(points.eta(7), Some(7.0 * 20.0 / 2.0));
        assert_eq!(points.eta(1), Some(20.0));
    }

    #[test]
    fn durations_read_in_seconds_minutes_or_hours() {
        assert_eq!(duration_text(42.4), "42 s");
        assert_eq!(duration_text(720.0), "12 min");
        assert_eq!(duration_text(9000.0), "2.5 h");
    }
}

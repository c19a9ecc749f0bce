//! Checkpoint and restart: a run stopped at any stretch and resumed from its checkpoint ends
//! with the numbers of the run that was never stopped, to the last digit (DSMC and MD, walls
//! at rest and the Case II calibration, snapshot frames included); a checkpoint of another
//! input, or a damaged one, is refused.

// Shared with slab.rs, which uses the rest of it.
#[allow(dead_code)]
mod common;

use common::{input, params, run, Silent};
use granseg_core::Parameters;
use granseg_sim::{Checkpoint, CheckpointError, Observer, Outcome, Run, RunError, Stage};
use serde_json::Value;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// Asks the run to stop at its `stop_at`-th check (the checks come between stretches).
struct StopAt {
    stop_at: usize,
    checks: AtomicUsize,
}

impl Observer for StopAt {
    fn progress(&self, _: u64, _: u64, _: &str) {}
    fn message(&self, _: &str) {}
    fn cancelled(&self) -> bool {
        self.checks.fetch_add(1, Ordering::Relaxed) + 1 >= self.stop_at
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("granseg-checkpoint-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The summary without what depends on the wall clock.
fn physics(o: &Outcome) -> Value {
    let mut s = o.summary.clone();
    for key in [
        "wall_seconds",
        "collisions_per_second",
        "particle_steps_per_second",
        "events_per_second",
    ] {
        s.as_object_mut().unwrap().remove(key);
    }
    s
}

/// Stop `p` at the given checks in turn (each time resuming from the checkpoint), then run
/// it to the end; the outcome must be the uninterrupted one's.
fn assert_resumes_exactly(p: &Parameters, name: &str, stops: &[usize]) {
    let whole = run(p);
    let dir = scratch(name);
    let checkpoint = Checkpoint::at(dir.join("checkpoint.bin")).every(Duration::ZERO);
    let mut last = None;
    for &stop_at in stops {
        let run = Run::with_checkpoint(p, checkpoint.clone()).unwrap();
        assert_eq!(run.resumed_at(), last, "{name}: resumed where the last session stopped");
        let observer = StopAt {
            stop_at,
            checks: AtomicUsize::new(0),
        };
        assert!(matches!(run.execute(&observer), Err(RunError::Cancelled)), "{name}");
        assert!(
            checkpoint.path().exists(),
            "{name}: a cancelled run saves its checkpoint"
        );
        last = Run::with_checkpoint(p, checkpoint.clone()).unwrap().resumed_at();
        assert!(last.is_some(), "{name}: stop at check {stop_at} is after some work");
    }
    let resumed = Run::with_checkpoint(p, checkpoint.clone())
        .unwrap()
        .execute(&Silent)
        .unwrap();
    assert_eq!(physics(&resumed), physics(&whole), "{name}");
    assert_eq!(resumed.analysis.profiles, whole.analysis.profiles, "{name}");
    assert_eq!(resumed.snapshots, whole.snapshots, "{name}");
    std::fs::remove_dir_all(&dir).unwrap();
}

const RUN: &str = "particles = 2000\nwarmup = 10\nsample = 20\nreplicas = 2";

#[test]
fn dsmc_resumes_exactly_from_the_warmup_and_from_sampling() {
    let p = params(&input("I", 0.8, 0.8, 2.0, 10.0, 3.0, RUN, "[output]\nblocks = 4"));
    // A check comes before each stretch: stopped after 3 tenths of the warmup, then after 7,
    // then after the 2nd sampling block (3 tenths, the end of the warmup and 2 blocks later).
    assert_resumes_exactly(&p, "dsmc", &[4, 5, 7]);
}

#[test]
fn a_case_ii_calibration_resumes_exactly() {
    let p = params(&input("II", 0.9, 0.9, 2.0, 10.0, 3.0, RUN, "[output]\nblocks = 4"));
    // The calibration is one stretch: stopped after it, then after the 1st block.
    assert_resumes_exactly(&p, "case_ii", &[2, 3]);
}

#[test]
fn md_with_snapshots_resumes_exactly() {
    let text = input(
        "I",
        0.9,
        0.9,
        2.0,
        10.0,
        3.0,
        "particles = 500\nwarmup = 4\nsample = 8\nreplicas = 2",
        "",
    )
    .replace("engine = \"dsmc\"", "engine = \"md\"")
        + "[md]\nimpurities = 100\n[output]\nblocks = 4\nsnapshots = true\n";
    let p = params(&text);
    // Stopped after 5, 6 and 8 tenths of the warmup, then after the 1st block (the frame at
    // the start of sampling is then in the checkpoint).
    assert_resumes_exactly(&p, "md", &[6, 2, 3, 5]);
}

#[test]
fn a_checkpoint_of_another_input_or_a_damaged_one_is_refused() {
    let p = params(&input("I", 0.8, 0.8, 2.0, 10.0, 3.0, RUN, ""));
    let dir = scratch("refused");
    let checkpoint = Checkpoint::at(dir.join("checkpoint.bin"));
    let stop = StopAt {
        stop_at: 2,
        checks: AtomicUsize::new(0),
    };
    let stopped = Run::with_checkpoint(&p, checkpoint.clone()).unwrap().execute(&stop);
    assert!(matches!(stopped, Err(RunError::Cancelled)));
    assert_eq!(
        Run::with_checkpoint(&p, checkpoint.clone()).unwrap().resumed_at(),
        Some(Stage::Warmup { tenths: 1 })
    );

    let mut other = p.clone();
    other.mechanics.alpha = 0.7;
    match Run::with_checkpoint(&other, checkpoint.clone()) {
        Err(RunError::Checkpoint(e @ CheckpointError::OtherInput { .. })) => {
            let text = e.to_string();
            assert!(
                text.contains("`[gas] alpha = 0.7` in this input, `[gas] alpha = 0.8` in the checkpoint's"),
                "{text}"
            );
        }
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("a checkpoint of another input was taken"),
    }

    std::fs::write(checkpoint.path(), b"not a checkpoint").unwrap();
    assert!(matches!(
        Run::with_checkpoint(&p, checkpoint.clone()),
        Err(RunError::Checkpoint(CheckpointError::Unreadable { .. }))
    ));
    checkpoint.remove().unwrap();
    checkpoint.remove().unwrap();
    assert_eq!(Run::with_checkpoint(&p, checkpoint).unwrap().resumed_at(), None);
    std::fs::remove_dir_all(&dir).unwrap();
}

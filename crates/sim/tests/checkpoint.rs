//! Checkpoint and restart: a run stopped at any stretch and resumed from its checkpoint ends
//! with the numbers of the run that was never stopped, to the last digit (DSMC and MD, walls
//! at rest and the Case II calibration, snapshot frames included); a checkpoint of another
//! input, or a damaged one, is refused.

// Shared with slab.rs, which uses the rest of it.
mod common;

use common::{input, params, run, Silent};
use granseg_core::Parameters;
use granseg_sim::{Checkpoint, CheckpointError, Observer, Outcome, Run, RunError, Stage};
use serde_json::Value;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// Asks the run to stop at its `stop_at`-th check (the checks come between stretches and
/// between calibration rounds), counting only from the first message that contains `arm_on`
/// if one is given.
struct StopAt {
    stop_at: usize,
    arm_on: Option<&'static str>,
    armed: AtomicBool,
    checks: AtomicUsize,
}

impl StopAt {
    fn new(stop_at: usize, arm_on: Option<&'static str>) -> Self {
        StopAt {
            stop_at,
            arm_on,
            armed: AtomicBool::new(arm_on.is_none()),
            checks: AtomicUsize::new(0),
        }
    }
}

impl Observer for StopAt {
    fn progress(&self, _: u64, _: u64, _: &str) {}
    fn message(&self, line: &str) {
        if self.arm_on.is_some_and(|arm| line.contains(arm)) {
            self.armed.store(true, Ordering::Relaxed);
        }
    }
    fn cancelled(&self) -> bool {
        self.armed.load(Ordering::Relaxed) && self.checks.fetch_add(1, Ordering::Relaxed) + 1 >= self.stop_at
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
    let mut s = serde_json::to_value(&o.summary).unwrap();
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

/// Stop `p` with the given observers in turn (each time resuming from the checkpoint), then
/// run it to the end; the outcome must be the uninterrupted one's.
fn assert_resumes_exactly(p: &Parameters, name: &str, stops: &[StopAt]) {
    let whole = run(p);
    let dir = scratch(name);
    let checkpoint = Checkpoint::at(dir.join("checkpoint.bin")).every(Duration::ZERO);
    let mut last = None;
    for observer in stops {
        let run = Run::with_checkpoint(p, checkpoint.clone()).unwrap();
        assert_eq!(run.resumed_at(), last, "{name}: resumed where the last session stopped");
        let stopped = run.execute(observer);
        assert!(matches!(stopped, Err(RunError::Cancelled { not_kept: None })), "{name}");
        assert!(
            checkpoint.path().exists(),
            "{name}: a cancelled run saves its checkpoint"
        );
        let now = Run::with_checkpoint(p, checkpoint.clone()).unwrap().resumed_at();
        assert!(now.is_some() && now != last, "{name}: each stop is after more work");
        last = now;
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
    let stops = [4, 5, 7].map(|k| StopAt::new(k, None));
    assert_resumes_exactly(&p, "dsmc", &stops);
}

/// With a target error the run stops at the first block whose errors meet it: stopped and
/// resumed, it stops at the same block, with the same numbers.
#[test]
fn a_run_to_a_target_error_stops_at_the_same_block_when_resumed() {
    let run = "particles = 2000\nwarmup = 50\nsample = 400\nreplicas = 2\nblock = 5\ntarget_lambda_err = 0.06";
    let p = params(&input("I", 0.8, 0.8, 2.0, 10.0, 3.0, run, ""));
    let whole = common::run(&p);
    // Between the fewest blocks (10, 50 collisions per particle) and the cap (400).
    assert_eq!(whole.summary.sampled, 240.0);
    assert!(whole.summary.target.is_some_and(|t| t.reached));
    // Stopped in the warmup, then twice while sampling (the 11th check starts it).
    let stops = [4, 15, 20].map(|k| StopAt::new(k, None));
    assert_resumes_exactly(&p, "target", &stops);
}

#[test]
fn a_case_ii_calibration_resumes_exactly() {
    let p = params(&input("II", 0.9, 0.9, 2.0, 10.0, 3.0, RUN, "[output]\nblocks = 4"));
    // The calibration is one stretch (with checks between its rounds): stopped after the
    // 1st sampling block (the 2nd check after the warmup), then after the 3rd.
    let stops = [StopAt::new(2, Some("warmup done")), StopAt::new(3, None)];
    assert_resumes_exactly(&p, "case_ii", &stops);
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
    let stops = [6, 2, 3, 5].map(|k| StopAt::new(k, None));
    assert_resumes_exactly(&p, "md", &stops);
}

#[test]
fn a_checkpoint_of_another_input_or_a_damaged_one_is_refused() {
    let p = params(&input("I", 0.8, 0.8, 2.0, 10.0, 3.0, RUN, ""));
    let dir = scratch("refused");
    let checkpoint = Checkpoint::at(dir.join("checkpoint.bin"));
    let stop = StopAt::new(2, None);
    let stopped = Run::with_checkpoint(&p, checkpoint.clone()).unwrap().execute(&stop);
    assert!(matches!(stopped, Err(RunError::Cancelled { not_kept: None })));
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

/// A stop between two rounds of the Case II calibration keeps nothing (the replicas are part
/// way through it) and says so; the run then starts afresh and ends as an uninterrupted one.
/// A checkpoint that cannot be written is named in the error.
#[test]
fn a_stop_during_the_calibration_or_a_failed_save_keeps_nothing_and_says_why() {
    let p = params(&input("II", 0.9, 0.9, 2.0, 10.0, 3.0, RUN, "[output]\nblocks = 4"));
    let dir = scratch("calibration");
    let checkpoint = Checkpoint::at(dir.join("checkpoint.bin")).every(Duration::ZERO);
    let stop = StopAt::new(1, Some("calibration round 1"));
    match Run::with_checkpoint(&p, checkpoint.clone()).unwrap().execute(&stop) {
        Err(e @ RunError::Cancelled { not_kept: Some(_) }) => {
            assert!(e.to_string().contains("during the Case II calibration"), "{e}")
        }
        other => panic!("{:?}", other.map(|o| o.summary)),
    }
    assert!(!checkpoint.path().exists());
    let again = Run::with_checkpoint(&p, checkpoint.clone()).unwrap();
    assert_eq!(again.resumed_at(), None);
    assert_eq!(physics(&again.execute(&Silent).unwrap()), physics(&run(&p)));

    let nowhere = Checkpoint::at(dir.join("missing").join("checkpoint.bin"));
    match Run::with_checkpoint(&p, nowhere)
        .unwrap()
        .execute(&StopAt::new(1, None))
    {
        Err(e @ RunError::Cancelled { not_kept: Some(_) }) => {
            assert!(e.to_string().contains("could not be written"), "{e}")
        }
        other => panic!("{:?}", other.map(|o| o.summary)),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A checkpoint of another granseg version or checkpoint format is refused by name, even
/// when the rest of it would not decode.
#[test]
fn a_checkpoint_of_another_version_is_refused_by_name() {
    let p = params(&input("I", 0.8, 0.8, 2.0, 10.0, 3.0, RUN, ""));
    let dir = scratch("version");
    let checkpoint = Checkpoint::at(dir.join("checkpoint.bin"));
    // postcard: a varint length, then the UTF-8 bytes; then anything.
    let old = "0.0.1 (checkpoint format 0)";
    let mut bytes = vec![old.len() as u8];
    bytes.extend_from_slice(old.as_bytes());
    bytes.extend_from_slice(&[0xff; 16]);
    std::fs::write(checkpoint.path(), bytes).unwrap();
    match Run::with_checkpoint(&p, checkpoint) {
        Err(RunError::Checkpoint(e @ CheckpointError::OtherVersion { .. })) => {
            assert!(
                e.to_string()
                    .contains("was written by granseg 0.0.1 (checkpoint format 0)"),
                "{e}"
            )
        }
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("another version's checkpoint was taken"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A checkpoint damaged anywhere (four bytes flipped at a quarter, half, three quarters or
/// near its end, a byte added, the last bytes cut off) is refused before anything is
/// restored, with the advice to remove it; the undamaged file still resumes.
#[test]
fn a_damaged_checkpoint_is_refused_whatever_the_damage() {
    let p = params(&input("II", 0.9, 0.9, 2.0, 10.0, 3.0, RUN, "[output]\nblocks = 4"));
    let dir = scratch("damaged");
    let checkpoint = Checkpoint::at(dir.join("checkpoint.bin"));
    let stop = StopAt::new(2, Some("warmup done"));
    let stopped = Run::with_checkpoint(&p, checkpoint.clone()).unwrap().execute(&stop);
    assert!(matches!(stopped, Err(RunError::Cancelled { not_kept: None })));
    let good = std::fs::read(checkpoint.path()).unwrap();
    let n = good.len();
    let flipped = |at: usize| {
        let mut bytes = good.clone();
        for b in &mut bytes[at..at + 4] {
            *b ^= 0x5a;
        }
        bytes
    };
    let damaged = [
        ("flipped at 1/4", flipped(n / 4)),
        ("flipped at 1/2", flipped(n / 2)),
        ("flipped at 3/4", flipped(3 * n / 4)),
        ("flipped near the end", flipped(n - 12)),
        ("a byte added", [&good[..], &[0]].concat()),
        ("cut short", good[..n - 3].to_vec()),
    ];
    for (what, bytes) in damaged {
        std::fs::write(checkpoint.path(), bytes).unwrap();
        match Run::with_checkpoint(&p, checkpoint.clone()) {
            Err(RunError::Checkpoint(e @ CheckpointError::Unreadable { .. })) => {
                let text = e.to_string();
                assert!(
                    text.contains("checksum") && text.contains("remove it"),
                    "{what}: {text}"
                );
            }
            Err(e) => panic!("{what}: {e}"),
            Ok(_) => panic!("{what}: a damaged checkpoint was taken"),
        }
    }
    std::fs::write(checkpoint.path(), &good).unwrap();
    let resumed = Run::with_checkpoint(&p, checkpoint).unwrap();
    assert_eq!(resumed.resumed_at(), Some(Stage::Sampling { blocks: 1 }));
    std::fs::remove_dir_all(&dir).unwrap();
}

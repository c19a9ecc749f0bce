//! A run's outputs are one set: a write that fails part way (a full disk, injected here by a
//! layer that fails as the device does) leaves the folder's earlier set as it was, names the
//! file and the OS error, and keeps the checkpoint, from which the same run writes the set
//! once there is room.

mod common;

use common::{input, params, run, Silent};
use granseg_core::output::{Disk, FileSystem, RUN_FILES};
use granseg_core::Parameters;
use granseg_sim::{Checkpoint, Run, Stage};
use std::collections::BTreeMap;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A device that fills up: the file named `file` takes `room` bytes and no more; a write past
/// them fails as a full device does (ENOSPC, "No space left on device (os error 28)").
struct FullAfter {
    file: &'static str,
    room: usize,
}

struct Filling<'a> {
    inner: &'a mut dyn Write,
    room: usize,
}

impl Write for Filling<'_> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if buf.len() > self.room {
            return Err(io::Error::from_raw_os_error(28));
        }
        self.room -= buf.len();
        self.inner.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

impl Disk for FullAfter {
    fn layer<'a>(&self, path: &Path, file: &'a mut dyn Write) -> Box<dyn Write + 'a> {
        if path.file_name().is_some_and(|n| n == self.file) {
            Box::new(Filling {
                inner: file,
                room: self.room,
            })
        } else {
            Box::new(file)
        }
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("granseg-outputs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every file in `dir` (hidden ones too) and its bytes.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let bytes = std::fs::read(&p).unwrap_or_else(|_| format!("{name} is a folder").into_bytes());
            (name, bytes)
        })
        .collect()
}

fn md_with_snapshots(seed: u64) -> Parameters {
    let text = input(
        "I",
        0.9,
        0.9,
        2.0,
        10.0,
        3.0,
        "particles = 500\nwarmup = 2\nsample = 4",
        "",
    )
    .replace("engine = \"dsmc\"", "engine = \"md\"")
    .replace("seed = 7", &format!("seed = {seed}"))
        + "[md]\nimpurities = 50\n[output]\nblocks = 2\nsnapshots = true\n";
    params(&text)
}

fn dsmc(seed: u64) -> Parameters {
    let text = input(
        "I",
        0.8,
        0.8,
        2.0,
        10.0,
        3.0,
        "particles = 2000\nwarmup = 5\nsample = 10",
        "",
    );
    params(&text.replace("seed = 7", &format!("seed = {seed}")))
}

#[test]
fn a_failed_write_leaves_the_earlier_outputs_as_they_were() {
    let dir = scratch("earlier");
    let (p1, p2) = (md_with_snapshots(1), md_with_snapshots(2));
    run(&p1).write(&dir, &p1).unwrap();
    let earlier = contents(&dir);
    assert_eq!(earlier.keys().collect::<Vec<_>>(), RUN_FILES.iter().collect::<Vec<_>>());
    let later = run(&p2);
    assert!(!later.kept, "a run without a checkpoint keeps nothing");
    // Each file of the set in turn, full at once and full part way through.
    for file in RUN_FILES {
        for room in [0, 100] {
            let e = later.write_on(&dir, &p2, &FullAfter { file, room }).unwrap_err();
            let text = e.to_string();
            let named = format!(
                "writing {}: No space left on device (os error 28)",
                dir.join(file).display()
            );
            assert_eq!(text, named, "{file} full after {room} bytes");
            assert_eq!(contents(&dir), earlier, "{file} full after {room} bytes");
        }
    }
    later.write(&dir, &p2).unwrap();
    let written = contents(&dir);
    assert_eq!(written.keys().collect::<Vec<_>>(), RUN_FILES.iter().collect::<Vec<_>>());
    let summary = String::from_utf8(written["summary.json"].clone()).unwrap();
    assert!(summary.contains("\"seed\": 2"), "{summary}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_set_without_snapshots_removes_an_earlier_runs_snapshots() {
    let dir = scratch("stale");
    let md = md_with_snapshots(1);
    run(&md).write(&dir, &md).unwrap();
    let p = dsmc(1);
    run(&p).write(&dir, &p).unwrap();
    let names: Vec<String> = contents(&dir).into_keys().collect();
    assert_eq!(names, ["profiles.csv", "summary.json"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn outputs_that_could_not_be_written_are_written_from_the_checkpoint() {
    let dir = scratch("checkpoint");
    let p = dsmc(3);
    // Saved at every stage, the last one too: the checkpoint holds the finished run.
    let checkpoint = Checkpoint::at(dir.join("checkpoint.bin")).every(Duration::from_secs(3600));
    let finished = Run::with_checkpoint(&p, checkpoint.clone())
        .unwrap()
        .execute(&Silent)
        .unwrap();
    let full = FullAfter {
        file: "summary.json",
        room: 10,
    };
    assert!(finished.kept, "the checkpoint is saved at the end");
    assert!(finished.write_on(&dir, &p, &full).is_err());
    assert!(checkpoint.path().exists());
    let again = Run::with_checkpoint(&p, checkpoint).unwrap();
    let blocks = p.output.blocks;
    assert_eq!(again.resumed_at(), Some(Stage::Sampling { blocks }));
    let outcome = again.execute(&Silent).unwrap();
    assert!(outcome.kept, "resumed from a finished run's checkpoint");
    outcome.write_on(&dir, &p, &FileSystem).unwrap();
    assert_eq!(outcome.analysis.profiles, finished.analysis.profiles);
    assert_eq!(outcome.summary.chi, finished.summary.chi);
    assert_eq!(outcome.summary.lambda, finished.summary.lambda);
    std::fs::remove_dir_all(&dir).unwrap();
}

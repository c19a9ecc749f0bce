//! One writer per folder: a run holds its output folder for its whole length (a second run
//! into it is refused, a killed run leaves no stale lock), a run is refused a sweep's folder,
//! and a sweep never runs a point that another process holds.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn granseg(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run granseg")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("granseg-locks-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A DSMC input of `particles` particles sampled for `sample` collisions per particle.
fn input(particles: u32, sample: u32) -> String {
    format!(
        "engine = \"dsmc\"\ncase = \"I\"\n[gas]\nalpha = 0.9\n[impurity]\nalpha0 = 0.9\nmu = 2.0\nomega = 1.0\n\
         [geometry]\nh = 10.0\nt_ratio = 3.0\n[run]\nparticles = {particles}\nwarmup = 2\nsample = {sample}\nreplicas = 1\n"
    )
}

/// Whether some process holds the lock of the folder `dir`.
fn held(dir: &Path) -> bool {
    let file = File::open(dir).unwrap();
    match file.try_lock() {
        Ok(()) => {
            file.unlock().unwrap();
            false
        }
        Err(_) => true,
    }
}

/// While a run writes a folder a second run into it is refused (exit code 2, one line naming
/// the folder) and leaves it alone; once the first is killed, the folder can be run again.
#[test]
fn a_second_run_into_a_held_folder_is_refused() {
    let dir = scratch("two-runs");
    let (long, short) = (dir.join("long.toml"), dir.join("short.toml"));
    std::fs::write(&long, input(20000, 100000)).unwrap();
    std::fs::write(&short, input(500, 4)).unwrap();
    let out = dir.join("out");
    let mut first = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(["run", long.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !(out.exists() && held(&out)) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the first run never took its folder"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let second = granseg(&["run", short.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains(&format!(
            "--out = {}: another granseg run is writing this folder",
            out.display()
        )),
        "{stderr}"
    );
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(!held(&out), "a killed run leaves no lock");
    let third = granseg(&[
        "run",
        short.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(third.status.success(), "{}", String::from_utf8_lossy(&third.stderr));
    assert!(out.join("summary.json").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run into a folder that holds a sweep (its sweep file or points) is refused, and writes
/// nothing there.
#[test]
fn a_run_into_a_sweep_folder_is_refused() {
    let dir = scratch("sweep-folder");
    let run_input = dir.join("in.toml");
    std::fs::write(&run_input, input(500, 4)).unwrap();
    for marker in ["sweep.toml", "points"] {
        let out = dir.join(format!("with-{marker}"));
        std::fs::create_dir_all(&out).unwrap();
        if marker == "points" {
            std::fs::create_dir(out.join(marker)).unwrap();
        } else {
            std::fs::write(out.join(marker), "").unwrap();
        }
        let o = granseg(&["run", run_input.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{marker}: {stderr}");
        assert!(stderr.contains("this folder holds a sweep"), "{marker}: {stderr}");
        assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1, "{marker}: nothing written");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A sweep leaves a point whose lock another process holds to that process (no folder of
/// it is written, and results.csv has the others), and runs it once the lock is free.
#[test]
fn a_sweep_leaves_a_held_point_to_its_holder() {
    let dir = scratch("held-point");
    let sweep = dir.join("sweep.toml");
    let base = input(500, 4).replace('[', "[base.").replace("engine", "[base]\nengine");
    std::fs::write(
        &sweep,
        format!("[sweep]\nseed = 3\n[sweep.vary]\n\"impurity.mu\" = [0.5, 2.0]\n{base}"),
    )
    .unwrap();
    let out = dir.join("out");
    // The points' ids are their folders' names: run the sweep once to learn them.
    let first = granseg(&["sweep", sweep.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    let mut ids: Vec<String> = std::fs::read_dir(out.join("points"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| !name.starts_with('.'))
        .collect();
    ids.sort();
    assert_eq!(ids.len(), 2);
    std::fs::remove_dir_all(out.join("points").join(&ids[0])).unwrap();
    let lock = File::create(out.join("points").join(format!(".{}.lock", ids[0]))).unwrap();
    lock.try_lock().unwrap();
    let second = granseg(&["sweep", sweep.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&second.stdout),
        String::from_utf8_lossy(&second.stderr),
    );
    assert!(second.status.success(), "{stderr}");
    assert!(stdout.contains("1 of 2 points finished"), "{stdout}");
    assert!(
        stderr.contains("1 points were being run by another process"),
        "{stderr}"
    );
    assert!(!out.join("points").join(&ids[0]).exists(), "the held point was not run");
    drop(lock);
    let third = granseg(&["sweep", sweep.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&third.stdout).contains("2 of 2 points finished"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A second SIGINT (or SIGTERM) quits at once with exit code 130, and says what was kept.
#[test]
fn a_second_interrupt_says_what_was_kept() {
    use std::io::{BufRead, BufReader};
    let dir = scratch("twice");
    let run_input = dir.join("in.toml");
    // Tenths of the warmup of ~0.5 s: the second signal comes before the first stops the run.
    std::fs::write(&run_input, input(20000, 100000).replace("warmup = 2", "warmup = 1000")).unwrap();
    let out = dir.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(["run", run_input.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut log = BufReader::new(child.stderr.take().unwrap()).lines();
    // The handlers are installed once the input is echoed.
    for line in log.by_ref() {
        if line.unwrap().contains("input ") {
            break;
        }
    }
    for _ in 0..2 {
        let sent = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        std::thread::sleep(Duration::from_millis(20));
    }
    let rest: Vec<String> = log.map(Result::unwrap).collect();
    assert_eq!(child.wait().unwrap().code(), Some(130), "{rest:?}");
    let said = rest.join("\n");
    assert!(said.contains("interrupted again: quit at once;"), "{said}");
    assert!(
        said.contains("checkpoint.bin holds the run up to its last save"),
        "{said}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An out-of-range seed names the seed's range, and an error echoing a huge value cuts it.
#[test]
fn messages_name_the_seeds_range_and_cut_long_values() {
    let dir = scratch("messages");
    let path = dir.join("in.toml");
    for (seed, what) in [("-1", "integer `-1`"), ("1e30", "floating point")] {
        std::fs::write(
            &path,
            input(500, 4).replace("case = \"I\"", &format!("case = \"I\"\nseed = {seed}")),
        )
        .unwrap();
        let o = granseg(&["run", path.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains(what) && stderr.contains("[0, 18446744073709551615]"),
            "{stderr}"
        );
    }
    let huge = "x".repeat(10_000_000);
    std::fs::write(
        &path,
        input(500, 4).replace("case = \"I\"", &format!("case = \"{huge}\"")),
    )
    .unwrap();
    let o = granseg(&["run", path.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr.len() < 400 && stderr.contains("xxxx…"), "{} bytes", stderr.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

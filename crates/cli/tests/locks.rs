//! One writer per folder: a run holds its output folder for its whole length (a second run
//! into it is refused, a killed run leaves no stale lock), a run is refused a sweep's folder,
//! and a sweep never runs a point that another process holds.

mod common;
use common::{granseg, scratch};
use std::fs::File;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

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

/// A second SIGINT (or SIGTERM) quits at once with exit code 130 and says what was kept:
/// before the first save, nothing, and the folder the run created is removed. The second
/// signal is sent only once the run has said it saw the first (two signals sent together
/// may reach the process as one); the first once the run is inside its first stretch (a
/// tenth of a warmup of 10^5 collisions per particle, minutes long), which cannot end in
/// between.
#[test]
fn a_second_interrupt_says_what_was_kept() {
    use std::io::{BufRead, BufReader};
    let dir = scratch("twice");
    let run_input = dir.join("in.toml");
    std::fs::write(
        &run_input,
        input(20000, 100000).replace("warmup = 2", "warmup = 100000"),
    )
    .unwrap();
    let out = dir.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(["run", run_input.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut log = BufReader::new(child.stderr.take().unwrap()).lines();
    let interrupt = || {
        let sent = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
    };
    let mut said = Vec::new();
    // The first signal once the run is inside its first stretch (it says so after its
    // first check), the second once the run says it saw the first.
    for (wait_for, then) in [("warming up", &interrupt), ("interrupted: stopping", &interrupt)] {
        for line in log.by_ref() {
            let line = line.unwrap();
            said.push(line.clone());
            if line.contains(wait_for) {
                break;
            }
        }
        then();
    }
    said.extend(log.map(Result::unwrap));
    assert_eq!(child.wait().unwrap().code(), Some(130), "{said:?}");
    let said = said.join("\n");
    assert!(
        said.contains("interrupted again: quit at once; nothing was kept (no checkpoint had been saved yet)"),
        "{said}"
    );
    assert!(!out.exists(), "the folder it made is removed: {said}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `starters` processes released at one instant (they wait for a file to appear, then run
/// `granseg args`); their outputs.
fn released_together(dir: &Path, starters: usize, args: &[&str]) -> Vec<Output> {
    let go = dir.join("go");
    let children: Vec<_> = (0..starters)
        .map(|_| {
            let script = format!(
                "while [ ! -e '{}' ]; do sleep 0.001; done; exec \"$0\" \"$@\"",
                go.display()
            );
            Command::new("sh")
                .arg("-c")
                .arg(script)
                .arg(env!("CARGO_BIN_EXE_granseg"))
                .args(args)
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    File::create(&go).unwrap();
    let outputs = children.into_iter().map(|c| c.wait_with_output().unwrap()).collect();
    std::fs::remove_file(&go).unwrap();
    outputs
}

/// Eight runs started at one instant into one folder, new or existing: exactly one writes
/// (exit 0, its outputs whole and its own), the others are refused with exit 2 and remove
/// nothing. (A folder's freshness was decided before its creation, so two runs could each
/// think they made it, and the refused one removed the winner's folder.)
fn eight_runs_one_writer(existing: bool) {
    let dir = scratch(if existing { "race-existing" } else { "race-new" });
    let run_input = dir.join("in.toml");
    std::fs::write(&run_input, input(2000, 20)).unwrap();
    let out = dir.join("out");
    if existing {
        std::fs::create_dir(&out).unwrap();
    }
    let outputs = released_together(
        &dir,
        8,
        &[
            "run",
            run_input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
    );
    let codes: Vec<Option<i32>> = outputs.iter().map(|o| o.status.code()).collect();
    let text = |o: &Output| String::from_utf8_lossy(&o.stderr).into_owned();
    let winners: Vec<&Output> = outputs.iter().filter(|o| o.status.success()).collect();
    assert_eq!(
        winners.len(),
        1,
        "{codes:?}: {:?}",
        outputs.iter().map(text).collect::<Vec<_>>()
    );
    for o in outputs.iter().filter(|o| !o.status.success()) {
        assert_eq!(o.status.code(), Some(2), "{}", text(o));
        assert!(
            text(o).contains("another granseg run is writing this folder"),
            "{}",
            text(o)
        );
    }
    let summary = std::fs::read_to_string(out.join("summary.json")).expect("the writer's summary");
    let printed = String::from_utf8_lossy(&winners[0].stdout).into_owned();
    let chi: serde_json::Value = serde_json::from_str::<serde_json::Value>(&summary).unwrap()["chi"].clone();
    assert!(
        printed.contains(&format!("chi     = {:.5}", chi.as_f64().unwrap())),
        "the outputs are the writer's: {printed} against chi = {chi}"
    );
    assert!(out.join("profiles.csv").is_file());
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "hidden files left: {left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn eight_runs_released_together_into_a_new_folder_leave_one_writer() {
    eight_runs_one_writer(false);
}

#[test]
fn eight_runs_released_together_into_an_existing_folder_leave_one_writer() {
    eight_runs_one_writer(true);
}

/// The release suite's stress: each of the two 20 times.
#[test]
#[ignore = "stress: 40 rounds of eight runs released together (about 15 s in release)"]
fn runs_released_together_leave_one_writer_20_of_20() {
    for _ in 0..20 {
        eight_runs_one_writer(false);
        eight_runs_one_writer(true);
    }
}

/// Eight sweeps released together into one new folder share its points (each point run by
/// one of them, under its lock) and all end well: sweep.toml written whole (each writer
/// through a temporary of its own), every point finished, no hidden temporaries left, and
/// the last merge holds every point.
fn eight_sweeps_share_the_points() {
    let dir = scratch("race-sweeps");
    let sweep = dir.join("sweep.toml");
    let text = common::sweep_of(
        "seed = 3\n[sweep.vary]\n\"impurity.mu\" = [0.5, 1.0, 2.0, 4.0]",
        &input(500, 4),
    );
    std::fs::write(&sweep, &text).unwrap();
    let out = dir.join("out");
    let outputs = released_together(
        &dir,
        8,
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--jobs",
            "1",
        ],
    );
    for o in &outputs {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_eq!(std::fs::read_to_string(out.join("sweep.toml")).unwrap(), text);
    let results = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let rows = results.lines().filter(|l| !l.starts_with('#')).count();
    assert_eq!(rows, 1 + 4, "{results}");
    let points = std::fs::read_dir(out.join("points")).unwrap();
    let names: Vec<String> = points.map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
    assert_eq!(names.len(), 4, "{names:?}");
    let hidden: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with('.') && n != ".results.lock")
        .collect();
    assert!(hidden.is_empty(), "{hidden:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn eight_sweeps_released_together_share_the_points() {
    eight_sweeps_share_the_points();
}

#[test]
#[ignore = "stress: 20 rounds of eight sweeps released together"]
fn sweeps_released_together_share_the_points_20_of_20() {
    for _ in 0..20 {
        eight_sweeps_share_the_points();
    }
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

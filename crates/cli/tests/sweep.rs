//! `granseg sweep`: parallel equals serial, an interrupted sweep resumes to the same numbers,
//! bad sweep files and folders of another version's points are refused before anything starts.

mod common;
use common::{granseg, scratch};
use std::path::{Path, PathBuf};
use std::process::Command;

const SWEEP: &str = r#"
[sweep]
seed = 11
cases = ["I", "II"]
[sweep.vary]
"impurity.mu" = [0.5, 2.0]
[base]
engine = "dsmc"
case = "I"
[base.gas]
alpha = 0.9
[base.impurity]
alpha0 = 0.9
mu = 1.0
omega = 1.0
[base.geometry]
h = 8.0
t_ratio = 3.0
[base.run]
particles = 1000
warmup = 4
sample = 6
replicas = 2
"#;

/// results.csv without the wall-time column (the only one that may differ between runs).
fn results(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let mut rows: Vec<String> = text.lines().filter(|l| !l.starts_with('#')).map(String::from).collect();
    let header: Vec<&str> = rows[0].split(',').collect();
    let wall = header.iter().position(|c| *c == "wall_seconds").unwrap();
    for row in rows.iter_mut() {
        let mut cells: Vec<&str> = row.split(',').collect();
        cells.remove(wall);
        *row = cells.join(",");
    }
    rows
}

fn sweep(input: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec!["sweep", input.to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = granseg(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn parallel_serial_and_resumed_sweeps_agree() {
    let dir = scratch("agree");
    let input = dir.join("sweep.toml");
    std::fs::write(&input, SWEEP).unwrap();
    let (serial, parallel, resumed) = (dir.join("serial"), dir.join("parallel"), dir.join("resumed"));
    sweep(&input, &serial, &["--jobs", "1"]);
    sweep(&input, &parallel, &["--jobs", "2"]);
    let rows = results(&serial);
    assert_eq!(rows.len(), 1 + 4, "header + 2 mass ratios x 2 cases");
    assert_eq!(rows, results(&parallel));
    // Each row's seed is the one its point ran with (its summary.json).
    let header: Vec<&str> = rows[0].split(',').collect();
    let column = |name: &str| header.iter().position(|c| *c == name).unwrap();
    for row in &rows[1..] {
        let cells: Vec<&str> = row.split(',').collect();
        let summary = serial.join("points").join(cells[column("id")]).join("summary.json");
        let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(summary).unwrap()).unwrap();
        assert_eq!(cells[column("seed")], summary["seed"].to_string());
    }
    // An interrupted sweep: half of the points done (one shard), then the whole sweep again.
    sweep(&input, &resumed, &["--shard", "0/2"]);
    assert_eq!(results(&resumed).len(), 1 + 2);
    let before: Vec<_> = std::fs::read_dir(resumed.join("points"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    sweep(&input, &resumed, &[]);
    assert_eq!(results(&resumed), rows, "resumed sweep = uninterrupted sweep");
    for p in before {
        assert!(p.join("summary.json").exists(), "finished points are kept");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A sweep takes a run's target-error keys in its base: each point samples to its target,
/// and results.csv says how far it sampled and whether it reached it (as its summary.json).
#[test]
fn a_sweep_samples_each_point_to_its_target_error() {
    let dir = scratch("target");
    let input = dir.join("sweep.toml");
    let text = SWEEP.replace("sample = 6", "sample = 60\nblock = 3\ntarget_lambda_err = 0.3");
    std::fs::write(&input, text).unwrap();
    let out = dir.join("out");
    sweep(&input, &out, &[]);
    let rows = results(&out);
    let header: Vec<&str> = rows[0].split(',').collect();
    let column = |name: &str| header.iter().position(|c| *c == name).unwrap();
    for row in &rows[1..] {
        let cells: Vec<&str> = row.split(',').collect();
        let summary = out.join("points").join(cells[column("id")]).join("summary.json");
        let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(summary).unwrap()).unwrap();
        assert_eq!(summary["target"]["lambda_err"], 0.3);
        assert_eq!(
            cells[column("target_reached")],
            summary["target"]["reached"].to_string()
        );
        let sampled: f64 = cells[column("sampled")].parse().unwrap();
        assert_eq!(sampled, summary["sampled"].as_f64().unwrap());
        assert!(
            (30.0..=60.0).contains(&sampled),
            "at least 10 blocks of 3, at most 60: {sampled}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_folder_with_another_versions_points_is_refused() {
    let dir = scratch("version");
    let input = dir.join("sweep.toml");
    std::fs::write(&input, SWEEP).unwrap();
    let out = dir.join("out");
    sweep(&input, &out, &["--shard", "0/2"]);
    let done = results(&out);
    // One finished point as an older granseg would have left it.
    let points: Vec<PathBuf> = std::fs::read_dir(out.join("points"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("summary.json").exists())
        .collect();
    assert_eq!(points.len(), 2);
    let path = points[0].join("summary.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    summary["granseg_version"] = "0.0.9".into();
    std::fs::write(&path, summary.to_string()).unwrap();
    std::fs::remove_file(out.join("sweep.toml")).unwrap();
    let o = granseg(&["sweep", input.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    let ours = env!("CARGO_PKG_VERSION");
    assert!(
        err.contains("1 finished point(s) computed by granseg 0.0.9")
            && err.contains(&format!("not by this granseg {ours}")),
        "{err}"
    );
    assert!(
        err.contains("give another output folder") && !err.contains("panicked"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    // Nothing ran or was written: the other shard's points are still missing, results.csv is
    // as it was, no sweep.toml.
    assert_eq!(results(&out), done);
    assert!(!out.join("sweep.toml").exists());
    // With the point as this version wrote it, the sweep goes on.
    std::fs::write(&path, text).unwrap();
    // An unfinished point whose checkpoint another version wrote (postcard: the length, then
    // the writer's name) is refused up front too: this version could not go on from it.
    let id = points[1].file_name().unwrap().to_string_lossy().into_owned();
    std::fs::remove_dir_all(&points[1]).unwrap();
    let writer = "0.0.9 (checkpoint format 1)";
    let checkpoint = out.join("points").join(format!(".{id}.checkpoint"));
    std::fs::write(&checkpoint, [&[writer.len() as u8], writer.as_bytes()].concat()).unwrap();
    let o = granseg(&["sweep", input.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("1 checkpoint(s) of unfinished points written by granseg 0.0.9 (checkpoint format 1)")
            && err.contains(&format!(".{id}.checkpoint")),
        "{err}"
    );
    std::fs::remove_file(&checkpoint).unwrap();
    sweep(&input, &out, &[]);
    assert_eq!(results(&out).len(), 1 + 4);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_sweep_files_are_refused_before_anything_starts() {
    let dir = scratch("bad");
    let cases = [
        (
            SWEEP.replace("\"impurity.mu\"", "\"impurity.mass\""),
            "unknown field `mass`",
        ),
        (
            SWEEP.replace("[0.5, 2.0]", "[0.5, -2.0]"),
            "impurity.mu = -2 is outside the allowed range",
        ),
        (
            SWEEP.replace("seed = 11", "seed = 11\nrepeats = 3"),
            "unknown field `repeats`",
        ),
        (
            SWEEP.replace("cases = [\"I\", \"II\"]", "cases = [\"III\"]"),
            "case = \"III\"",
        ),
    ];
    for (text, expected) in cases {
        let input = dir.join("sweep.toml");
        std::fs::write(&input, text).unwrap();
        let out = dir.join("out");
        let o = granseg(&["sweep", input.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(expected), "{stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(!out.exists(), "nothing may start for a bad sweep file");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A gas that strong gravity holds in a layer on the lower plate: its bulk is thinner than
/// two local mean free paths, which no input check can foresee.
const COLLAPSED: &str = r#"
[sweep]
cases = ["none"]
[sweep.vary]
"geometry.gravity" = [1.5]
[base]
engine = "md"
case = "none"
[base.gas]
alpha = 0.9
[base.impurity]
alpha0 = 0.9
mu = 2.0
omega = 1.0
[base.geometry]
h = 10.0
[base.run]
particles = 300
warmup = 2
sample = 3
replicas = 1
[base.md]
impurities = 30
[base.plates.bottom]
amplitude = 0.1
frequency = 1.0
[base.plates.top]
amplitude = 0.1
frequency = 0.2
restitution = 0.5
"#;

/// A sweep between vibrating plates says so in results.csv: no T+/T− (the plates set none),
/// and units whose T− no wall holds.
#[test]
fn a_plate_sweep_leaves_t_ratio_empty_and_says_what_t_minus_is() {
    let dir = scratch("plates");
    let input = dir.join("sweep.toml");
    std::fs::write(&input, COLLAPSED.replace("[1.5]", "[0.0]")).unwrap();
    let out = dir.join("out");
    sweep(&input, &out, &["--quiet"]);
    let text = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert!(text.contains("no wall is held at T-"), "{text}");
    let rows = results(&out);
    let column = rows[0].split(',').position(|c| c == "t_ratio").unwrap();
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert_eq!(rows[1].split(',').nth(column), Some(""), "{}", rows[1]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A point that runs to its end without a bulk to analyse keeps its profiles in its folder,
/// as `granseg run` does, and is not run again.
#[test]
fn a_point_without_a_bulk_keeps_its_profiles_and_is_not_run_again() {
    let dir = scratch("thin");
    let input = dir.join("sweep.toml");
    std::fs::write(&input, COLLAPSED).unwrap();
    let out = dir.join("out");
    let run = || {
        granseg(&[
            "sweep",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
    };
    let first = run();
    let stderr = String::from_utf8_lossy(&first.stderr).to_string();
    assert!(!first.status.success() && stderr.contains("holds 0 bins"), "{stderr}");
    let points: Vec<PathBuf> = std::fs::read_dir(out.join("points"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    assert_eq!(points.len(), 1, "{points:?}");
    let profiles = std::fs::read_to_string(points[0].join("profiles.csv")).unwrap();
    assert!(profiles.contains("# not analysed: the bulk region"), "{profiles}");
    assert!(!points[0].join("summary.json").exists());
    assert!(
        stderr.contains(&format!("its profiles are in {}", points[0].display())),
        "{stderr}"
    );
    let written = std::fs::metadata(points[0].join("profiles.csv"))
        .unwrap()
        .modified()
        .unwrap();
    let again = run();
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("holds 0 bins"));
    let kept = std::fs::metadata(points[0].join("profiles.csv"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(written, kept, "the point is not run again");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_killed_sweep_resumes_to_the_same_numbers() {
    interrupted_sweep_resumes("KILL");
}

/// SIGTERM (as Ctrl-C) stops the point in flight at the end of its stretch, with its
/// checkpoint, starts no more, and exits with code 130; the rerun goes on from there.
#[test]
fn a_stopped_sweep_resumes_to_the_same_numbers() {
    interrupted_sweep_resumes("TERM");
}

/// Start a sweep, send it `signal` once its first point is written, then run it again: the
/// results are those of the sweep that was never interrupted.
fn interrupted_sweep_resumes(signal: &str) {
    let dir = scratch(&format!("signal-{signal}"));
    let input = dir.join("sweep.toml");
    std::fs::write(&input, SWEEP).unwrap();
    let (whole, killed) = (dir.join("whole"), dir.join("killed"));
    sweep(&input, &whole, &["--jobs", "1"]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args([
            "sweep",
            input.to_str().unwrap(),
            "--out",
            killed.to_str().unwrap(),
            "--jobs",
            "1",
            "--quiet",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let points = killed.join("points");
    let finished = || {
        std::fs::read_dir(&points)
            .map(|d| {
                d.filter(|e| !e.as_ref().unwrap().file_name().to_string_lossy().starts_with('.'))
                    .count()
            })
            .unwrap_or(0)
    };
    let started = std::time::Instant::now();
    while finished() == 0 && started.elapsed().as_secs() < 60 && child.try_wait().unwrap().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let running = child.try_wait().unwrap().is_none();
    let sent = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status();
    assert!(sent.unwrap().success());
    let ended = child.wait_with_output().unwrap();
    if signal == "TERM" {
        let stderr = String::from_utf8_lossy(&ended.stderr);
        assert_eq!(ended.status.code(), Some(130), "{stderr}");
        assert!(
            stderr.contains("interrupted: ") && stderr.contains("points stopped or not started"),
            "{stderr}"
        );
    }
    // The resume must have had something to reuse and something left to do: the kill came
    // while the sweep ran, after its first point and before its last (of 4).
    let done = finished();
    assert!(running, "the sweep had ended before it was killed");
    assert!(
        (1..4).contains(&done),
        "{done} of 4 points were written before the kill"
    );
    sweep(&input, &killed, &["--jobs", "1"]);
    assert_eq!(results(&killed), results(&whole), "killed and resumed = uninterrupted");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Not on a terminal, a sweep logs a line as each point starts and one as it ends (its time,
/// the points running, and an ETA from the cost of the points run so far); a rerun says the
/// points are already done.
#[test]
fn a_sweep_logs_its_points_with_an_eta_when_not_on_a_terminal() {
    let dir = scratch("log");
    let input = dir.join("sweep.toml");
    std::fs::write(&input, SWEEP).unwrap();
    let out = dir.join("out");
    let args = [
        "sweep",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "1",
    ];
    let o = granseg(&args);
    assert!(o.status.success());
    let log = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = log.lines().filter(|l| l.starts_with("[granseg] point")).collect();
    assert_eq!(lines.len(), 8, "{log}");
    assert!(
        lines[0].starts_with("[granseg] point started (1 running of 4): engine = dsmc, case = I"),
        "{log}"
    );
    assert!(
        lines[1].starts_with("[granseg] point 1/4 done in ") && lines[1].contains(" s (0 running, eta "),
        "{log}"
    );
    assert!(
        lines[7].contains("point 4/4 done in ") && lines[7].contains("eta 0 s"),
        "{log}"
    );
    let again = granseg(&args);
    let log = String::from_utf8_lossy(&again.stderr);
    assert!(
        log.contains("[granseg] point 1/4 already done (0 running, eta after the first point)"),
        "{log}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

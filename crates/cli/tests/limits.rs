//! The limits a user's process really has: memory capped by `ulimit -v` (a run, a sweep and
//! the theory's largest table run or are refused in one line, never an abort in the
//! allocator), and a disk that fills up at the end of a run (the numbers reach the terminal,
//! nothing is left behind, and the exit code says so).

mod common;
use common::scratch;
use std::path::Path;
use std::process::{Command, Output};

/// `granseg args` under `ulimit -v` of `kib` (the shell's limit on the address space).
fn granseg_limited(kib: u64, args: &[&str]) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {kib} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_granseg"))
        .args(args)
        .output()
        .expect("run granseg under sh")
}

fn input(engine: &str, particles: u64) -> String {
    format!(
        "engine = \"{engine}\"\ncase = \"I\"\n[gas]\nalpha = 0.9\n[impurity]\nalpha0 = 0.9\nmu = 2.0\nomega = 1.0\n\
         [geometry]\nh = 10.0\nt_ratio = 3.0\n[run]\nparticles = {particles}\nwarmup = 2\nsample = 4\nreplicas = 2\n"
    )
}

const TWO_GB: u64 = 2_000_000;

/// One line naming the key and the limit, exit 2, nothing written.
fn assert_refused_for_memory(o: &Output, out: &Path, what: &str) {
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{what}: {stderr}");
    assert!(
        stderr.contains("run.particles = 20000000 with run.replicas = 2 needs about")
            && stderr.contains("the process's address-space limit (ulimit -v)"),
        "{what}: {stderr}"
    );
    assert_eq!(stderr.trim_end().lines().count(), 1, "{what}: {stderr}");
    assert!(!out.exists(), "{what}: nothing written");
}

/// 2e7 particles in two replicas need 7.5 GB (DSMC) or 24 GB (MD): refused under a 2 GB
/// limit before anything is allocated (they died with "memory allocation failed", exit 134,
/// when the check read only the machine's free memory).
#[test]
fn a_run_beyond_ulimit_v_is_refused_in_one_line() {
    let dir = scratch("run");
    for engine in ["dsmc", "md"] {
        let path = dir.join(format!("{engine}.toml"));
        std::fs::write(&path, input(engine, 20_000_000)).unwrap();
        let out = dir.join(format!("out-{engine}"));
        let o = granseg_limited(TWO_GB, &["run", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_refused_for_memory(&o, &out, engine);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run that fits under the limit runs (the limit's own room is what is compared).
#[test]
fn a_small_run_under_ulimit_v_runs() {
    let dir = scratch("small");
    let path = dir.join("in.toml");
    std::fs::write(&path, input("dsmc", 2000)).unwrap();
    let out = dir.join("out");
    let o = granseg_limited(
        TWO_GB,
        &["run", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("summary.json").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A sweep with a point too large for the limit is refused before any point runs; one whose
/// points fit alone but not all at once is told to lower --jobs.
#[test]
fn a_sweep_beyond_ulimit_v_is_refused_in_one_line() {
    let dir = scratch("sweep");
    let sweep = |values: &str| {
        common::sweep_of(
            &format!("[sweep.vary]\n\"run.particles\" = [{values}]"),
            &input("dsmc", 2000),
        )
    };
    let path = dir.join("sweep.toml");
    std::fs::write(&path, sweep("2000, 20000000")).unwrap();
    let out = dir.join("out");
    let o = granseg_limited(
        TWO_GB,
        &["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap()],
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("point [engine = dsmc, case = I, run.particles = 20000000]: run.particles = 20000000")
            && stderr.contains("the process's address-space limit (ulimit -v)"),
        "{stderr}"
    );
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(!out.exists());
    // 3e6 particles (1.1 GB with the impurities and two replicas) fit alone, not two at once.
    std::fs::write(&path, sweep("3000000, 3000001")).unwrap();
    let o = granseg_limited(
        TWO_GB,
        &[
            "sweep",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "2",
        ],
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--jobs = 2: the 2 largest points run at once need about 2.25 GB")
            && stderr.contains("give a lower --jobs"),
        "{stderr}"
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The theory's largest profile table (10^6 rows) in every format under the 2 GB limit: it
/// is written as it is made (it took 1.84 GB as a table of cells, and died under 1.5 GB).
#[test]
#[ignore = "about a minute in a debug build: in the release suite"]
fn the_largest_profile_table_runs_under_ulimit_v_in_every_format() {
    for format in ["table", "csv", "json"] {
        let o = granseg_limited(
            1_500_000,
            &[
                "theory", "profile", "--points", "1000000", "--case", "I", "--format", format,
            ],
        );
        assert!(o.status.success(), "{format}: {}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout);
        let rows = match format {
            "json" => text.matches('\n').count(),
            _ => text.lines().filter(|l| !l.starts_with('#')).count(),
        };
        assert!(rows > 1_000_000, "{format}: {rows} lines");
    }
}

/// A tmpfs of `kib` kB mounted on `dir` (the tests run as root where they can mount; false
/// elsewhere, where root could).
fn mount_tmpfs(dir: &Path, kib: u32) -> bool {
    let mounted = Command::new("mount")
        .args([
            "-t",
            "tmpfs",
            "-o",
            &format!("size={kib}k"),
            "tmpfs",
            dir.to_str().unwrap(),
        ])
        .output()
        .is_ok_and(|o| o.status.success());
    // SAFETY: geteuid has no preconditions.
    assert!(mounted || unsafe { libc::geteuid() } != 0, "root can mount a tmpfs");
    mounted
}

/// A sweep whose points cannot be written (a 16 kB tmpfs: the sweep file and the locks fit,
/// the points' checkpoints and outputs do not) reports the failure and leaves no hidden
/// `points/.<id>.tmp/` behind (it did until a rerun).
#[test]
fn a_full_disk_leaves_no_hidden_point_folders() {
    let dir = scratch("full-sweep");
    let disk = dir.join("disk");
    std::fs::create_dir(&disk).unwrap();
    if !mount_tmpfs(&disk, 16) {
        eprintln!("skipped: mounting a tmpfs needs root");
        return;
    }
    let path = dir.join("sweep.toml");
    let text = common::sweep_of("[sweep.vary]\n\"impurity.mu\" = [0.5, 2.0]", &input("dsmc", 2000));
    std::fs::write(&path, text).unwrap();
    let out = disk.join("sweep");
    let o = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args([
            "sweep",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    let points: Vec<String> = std::fs::read_dir(out.join("points"))
        .map(|d| d.map(|e| e.unwrap().file_name().into_string().unwrap()).collect())
        .unwrap_or_default();
    Command::new("umount").arg(&disk).status().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("No space left on device"), "{stderr}");
    assert!(points.iter().all(|n| !n.ends_with(".tmp")), "left behind: {points:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A folder on a file system of 16 kB (a tmpfs, mounted where the tests run as root): the
/// run's files and its checkpoint cannot be written. The numbers are printed first, the
/// folder the run made is removed, and the exit code is 74 (not 2: the input was good).
#[test]
fn a_full_disk_at_the_end_prints_the_result_and_leaves_nothing() {
    let dir = scratch("full");
    let disk = dir.join("disk");
    std::fs::create_dir(&disk).unwrap();
    if !mount_tmpfs(&disk, 16) {
        eprintln!("skipped: mounting a tmpfs needs root");
        return;
    }
    let path = dir.join("in.toml");
    std::fs::write(&path, input("dsmc", 2000)).unwrap();
    let out = disk.join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(["run", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    let listing: Vec<_> = std::fs::read_dir(&disk)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    Command::new("umount").arg(&disk).status().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(74), "{stderr}");
    assert!(
        stdout.contains("chi     = ") && stdout.contains("Lambda  = "),
        "{stdout}"
    );
    assert!(
        stderr.contains("No space left on device") && stderr.contains("its numbers are above"),
        "{stderr}"
    );
    assert!(listing.is_empty(), "left behind: {listing:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

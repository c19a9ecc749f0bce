//! `granseg run` and `granseg bench dsmc` as a user runs them.

mod common;
use common::{granseg, scratch};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const TINY: &str = r#"engine = "dsmc"
case = "I"
seed = 3
[gas]
alpha = 0.9
[impurity]
alpha0 = 0.9
mu = 2.0
omega = 1.0
[geometry]
h = 10.0
t_ratio = 3.0
[run]
particles = 2000
warmup = 5
sample = 10
replicas = 2
"#;

#[test]
fn a_tiny_run_writes_profiles_and_summary() {
    let dir = scratch("tiny");
    let input = dir.join("in.toml");
    std::fs::write(&input, TINY).unwrap();
    let out = dir.join("out");
    let o = granseg(&["run", input.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("chi") && stdout.contains("Lambda"));
    let log = String::from_utf8(o.stderr).unwrap();
    assert!(log.contains("[granseg]"), "log lines when stderr is not a terminal");

    let csv = std::fs::read_to_string(out.join("profiles.csv")).unwrap();
    assert!(csv.starts_with("# granseg "));
    assert!(csv.contains("# seed = 3") && csv.contains("# reduced units") && csv.contains("#   alpha = 0.9"));
    let header = csv.lines().find(|l| !l.starts_with('#')).unwrap();
    assert!(header.starts_with("y,n,u_x,T,"));
    assert_eq!(
        csv.lines().filter(|l| !l.starts_with('#')).count(),
        1 + 40,
        "header + 40 bins (4 per mean free path)"
    );

    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "chi",
        "chi_err",
        "lambda",
        "lambda_err",
        "theory",
        "heat_flux_spread",
        "pyy_spread",
        "u_plus",
        "u_minus",
        "collisions",
        "wall_seconds",
        "particle_steps_per_second",
        "collisions_per_second",
        "units",
        "seed",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    assert!(summary["theory"]["chi"].as_f64().unwrap() > 1.0);
    assert!(summary["collisions"].as_u64().unwrap() > 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `granseg run INPUT --out OUT --quiet`, which must succeed; its stderr (warnings).
fn run_quiet(input: &Path, out: &Path) -> String {
    let o = granseg(&[
        "run",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{stderr}");
    stderr
}

/// The data rows of a profiles.csv, and its resolved input (the `#   ` lines after the
/// "# resolved input" line).
fn rows_and_resolved(csv: &str) -> (Vec<&str>, String) {
    let rows = csv.lines().filter(|l| !l.starts_with('#')).collect();
    let resolved = csv
        .lines()
        .skip_while(|l| !l.starts_with("# resolved input"))
        .skip(1)
        .map_while(|l| l.strip_prefix("#   "))
        .collect::<Vec<_>>()
        .join("\n");
    (rows, resolved)
}

/// The resolved input echoed in profiles.csv is complete and runs the same simulation: the
/// same profiles to the last digit, for DSMC and MD (Case II with the calibrated walls).
#[test]
fn the_resolved_input_runs_the_same_simulation() {
    let dir = scratch("resolved");
    let md_case_ii = tiny_md().replace("case = \"I\"", "case = \"II\"") + "[md]\nimpurities = 250\n";
    for (name, text) in [("dsmc", TINY.to_string()), ("md", md_case_ii)] {
        let input = dir.join(format!("{name}.toml"));
        std::fs::write(&input, &text).unwrap();
        let first = dir.join(format!("{name}-first"));
        run_quiet(&input, &first);
        let csv = std::fs::read_to_string(first.join("profiles.csv")).unwrap();
        let (rows, resolved) = rows_and_resolved(&csv);
        for key in ["replicas = 2", "bins = 40", "blocks = 10", &format!("[{name}]")] {
            assert!(
                resolved.contains(key),
                "{name}: resolved input lacks {key}:\n{resolved}"
            );
        }
        let summary: Value =
            serde_json::from_str(&std::fs::read_to_string(first.join("summary.json")).unwrap()).unwrap();
        assert_eq!(summary["resolved"]["run"]["replicas"], 2);

        let again = dir.join(format!("{name}-resolved.toml"));
        std::fs::write(&again, &resolved).unwrap();
        let second = dir.join(format!("{name}-second"));
        run_quiet(&again, &second);
        let csv_again = std::fs::read_to_string(second.join("profiles.csv")).unwrap();
        let (rows_again, resolved_again) = rows_and_resolved(&csv_again);
        assert_eq!(rows_again, rows, "{name}: the same profiles");
        assert_eq!(resolved_again, resolved, "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// SIGTERM (as Ctrl-C's SIGINT) stops a run at the end of its current sampling block with
/// exit code 130 and its checkpoint in the output folder; the same command then goes on
/// from it and ends with the profiles of a run that was never stopped, and removes the
/// checkpoint. A checkpoint of another input in the folder is bad input.
#[test]
fn an_interrupted_run_resumes_from_its_checkpoint() {
    use std::io::{BufRead, BufReader};
    let dir = scratch("interrupted");
    // About 2 s of sampling in 10 blocks on one core.
    let text = TINY
        .replace("sample = 10", "sample = 400")
        .replace("particles = 2000", "particles = 5000");
    let input = dir.join("in.toml");
    std::fs::write(&input, &text).unwrap();
    let (whole, parts) = (dir.join("whole"), dir.join("parts"));
    let o = granseg(&["run", input.to_str().unwrap(), "--out", whole.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        !whole.join("checkpoint.bin").exists(),
        "a finished run removes its checkpoint"
    );

    let mut child = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(["run", input.to_str().unwrap(), "--out", parts.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut log = BufReader::new(child.stderr.take().unwrap()).lines();
    for line in log.by_ref() {
        if line.unwrap().contains("warmup done, sampling") {
            break;
        }
    }
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let rest: Vec<String> = log.map(Result::unwrap).collect();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{rest:?}");
    assert!(
        rest.iter().any(|l| l.contains("interrupted: the work done is kept in")),
        "{rest:?}"
    );
    assert!(!parts.join("profiles.csv").exists());
    std::fs::copy(parts.join("checkpoint.bin"), dir.join("saved.bin")).unwrap();

    let o = granseg(&["run", input.to_str().unwrap(), "--out", parts.to_str().unwrap()]);
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{log}");
    assert!(
        log.contains("resuming from") && log.contains("sampling blocks done"),
        "{log}"
    );
    assert!(!parts.join("checkpoint.bin").exists());
    let rows = |dir: &PathBuf| {
        let csv = std::fs::read_to_string(dir.join("profiles.csv")).unwrap();
        csv.lines()
            .filter(|l| !l.starts_with('#'))
            .map(String::from)
            .collect::<Vec<_>>()
    };
    assert_eq!(
        rows(&parts),
        rows(&whole),
        "the resumed run's profiles are the whole run's"
    );

    // The checkpoint of this input is refused by another one, with the difference named.
    std::fs::write(&input, text.replace("alpha = 0.9", "alpha = 0.7")).unwrap();
    let other = dir.join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::copy(dir.join("saved.bin"), other.join("checkpoint.bin")).unwrap();
    let o = granseg(&["run", input.to_str().unwrap(), "--out", other.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("is the checkpoint of a run of another input (`[gas] alpha = 0.7` in this input"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_dir(&other).unwrap().count(), 1, "nothing written");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The rows of the first markdown table after `heading` in `doc`: for each, the `names` in
/// backticks of its first cell and of its other cells.
fn doc_table(doc: &str, heading: &str) -> Vec<(Vec<String>, Vec<String>)> {
    let names = |cell: &str| -> Vec<String> { cell.split('`').skip(1).step_by(2).map(String::from).collect() };
    let after = &doc[doc
        .find(heading)
        .unwrap_or_else(|| panic!("docs/OUTPUTS.md has no {heading}"))..];
    after
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|row| {
            let cells: Vec<&str> = row.trim_matches('|').split(" | ").collect();
            (names(cells[0]), cells[1..].iter().flat_map(|c| names(c)).collect())
        })
        .collect()
}

/// The first-cell names of a table of docs/OUTPUTS.md.
fn documented(table: &[(Vec<String>, Vec<String>)]) -> std::collections::BTreeSet<String> {
    table.iter().flat_map(|(keys, _)| keys.iter().cloned()).collect()
}

/// docs/OUTPUTS.md documents summary.json, profiles.csv and results.csv both ways: every key
/// and column the program writes is in its table (a nested key in its parent's row), and
/// every key and column of the tables is written (summary keys by DSMC Case I and II, at
/// T+ = T− too, with a target error, and MD runs, between thermal walls and plates).
#[test]
fn outputs_md_documents_every_key_and_column() {
    let doc = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/OUTPUTS.md")).unwrap();
    let summary_doc = doc_table(&doc, "### `DIR/summary.json`");
    let profiles_doc = doc_table(&doc, "### `DIR/profiles.csv`");
    let results_doc = doc_table(&doc, "## `granseg sweep");
    let dir = scratch("outputs-doc");
    let runs = [
        ("dsmc", TINY.to_string()),
        ("dsmc-ii", TINY.replace("case = \"I\"", "case = \"II\"")),
        ("dsmc-isothermal", TINY.replace("t_ratio = 3.0", "t_ratio = 1.0")),
        (
            "dsmc-target",
            TINY.replace("sample = 10", "sample = 100\nblock = 5\ntarget_lambda_err = 0.5"),
        ),
        ("md", tiny_md() + "[md]\nimpurities = 250\n"),
        (
            "md-plates",
            tiny_md().replace("t_ratio = 3.0\n", "")
                + "[md]\nimpurities = 250\n[plates.bottom]\namplitude = 0.05\nfrequency = 1.0\nrestitution = 0.8\n\
                   [plates.top]\namplitude = 0.05\nfrequency = 2.5\n",
        ),
    ];
    let mut written = std::collections::BTreeSet::new();
    for (name, text) in runs {
        let input = dir.join(format!("{name}.toml"));
        std::fs::write(&input, text).unwrap();
        let out = dir.join(name);
        run_quiet(&input, &out);
        let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        for (key, value) in summary.as_object().unwrap() {
            written.insert(key.clone());
            let row = summary_doc.iter().find(|(keys, _)| keys.contains(key));
            let Some((_, meaning)) = row else {
                panic!("docs/OUTPUTS.md lacks the {name} summary key `{key}`")
            };
            // The keys of a nested object (or of the objects of a list), one level down; the
            // input's keys are those of `granseg run --help`.
            if key == "input" || key == "resolved" {
                continue;
            }
            let mut nested: Vec<&Value> = vec![value];
            nested.extend(value.as_array().into_iter().flatten());
            for inner in nested.iter().filter_map(|v| v.as_object()) {
                for (child, grandchild) in inner {
                    assert!(
                        meaning.contains(child),
                        "docs/OUTPUTS.md's row of `{key}` lacks its key `{child}`"
                    );
                    for deeper in grandchild
                        .as_array()
                        .into_iter()
                        .flatten()
                        .filter_map(|v| v.as_object())
                    {
                        for k in deeper.keys() {
                            assert!(
                                meaning.contains(k),
                                "docs/OUTPUTS.md's row of `{key}` lacks `{child}`'s key `{k}`"
                            );
                        }
                    }
                }
            }
        }
        let csv = std::fs::read_to_string(out.join("profiles.csv")).unwrap();
        let header = csv.lines().find(|l| !l.starts_with('#')).unwrap();
        let columns: std::collections::BTreeSet<String> = header.split(',').map(String::from).collect();
        assert_eq!(
            columns,
            documented(&profiles_doc),
            "profiles.csv's columns against docs/OUTPUTS.md's table"
        );
    }
    assert_eq!(
        written,
        documented(&summary_doc),
        "summary.json's keys against docs/OUTPUTS.md's table"
    );
    let results: std::collections::BTreeSet<String> = granseg_sim::sweep::RESULT_COLUMNS
        .iter()
        .map(|c| c.to_string())
        .collect();
    assert_eq!(
        results,
        documented(&results_doc),
        "results.csv's columns against docs/OUTPUTS.md's table"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The table of the engine a run does not use, and the Case I forcing's keys in Case II, get a
/// warning, also with --quiet (their values are checked, and ignored); in a sweep, once for
/// all its points.
#[test]
fn an_unused_engine_table_or_forcing_key_is_a_warning() {
    let dir = scratch("unused");
    let input = dir.join("in.toml");
    std::fs::write(
        &input,
        tiny_md() + "[md]\nimpurities = 250\n[dsmc]\nforcing_memory = 500\n",
    )
    .unwrap();
    let out = dir.join("out");
    let stderr = run_quiet(&input, &out);
    assert!(
        stderr.contains("warning: [dsmc] is not used by engine = \"md\""),
        "{stderr}"
    );
    let sweep = dir.join("sweep.toml");
    let base = TINY
        .replace("[", "[base.")
        .replace("engine = \"dsmc\"", "[base]\nengine = \"dsmc\"");
    let text = format!(
        "[sweep]\nseed = 1\ncases = [\"I\"]\n[sweep.vary]\n\"impurity.mu\" = [1.0, 2.0]\n{base}[base.md]\nphi = 0.01\n"
    );
    std::fs::write(&sweep, text).unwrap();
    let o = granseg(&[
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        dir.join("s").to_str().unwrap(),
        "--quiet",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert_eq!(
        stderr.matches("warning: [md] is not used by engine = \"dsmc\"").count(),
        1,
        "{stderr}"
    );
    // The Case I forcing's keys in Case II are ignored, and said so (not in Case I).
    let case_ii = |text: String| text.replace("case = \"I\"", "case = \"II\"");
    std::fs::write(
        &input,
        case_ii(tiny_md()) + "[md]\nimpurities = 250\nkick_interval = 0.5\n",
    )
    .unwrap();
    let stderr = run_quiet(&input, &out);
    assert!(
        stderr.contains("warning: md.kick_interval is the Case I white-noise forcing's, not used with case = \"II\""),
        "{stderr}"
    );
    assert!(!stderr.contains("md.forcing_memory"), "{stderr}");
    std::fs::write(&input, TINY.to_string() + "[dsmc]\nforcing_memory = 50\n").unwrap();
    assert!(!run_quiet(&input, &out).contains("forcing_memory"), "used in Case I");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// TINY as an MD input of 500 gas particles.
fn tiny_md() -> String {
    TINY.replace("engine = \"dsmc\"", "engine = \"md\"")
        .replace("particles = 2000", "particles = 500")
}

/// Samples that cannot be analysed (here one impurity in 40 bins, most of which it never
/// visits) are bad input, exit code 2, but the run's profiles are kept: profiles.csv with
/// the reason in its header and no bin marked as bulk.
#[test]
fn unanalysable_samples_keep_their_profiles() {
    let dir = scratch("unanalysed");
    let input = dir.join("in.toml");
    let text = tiny_md().replace("sample = 10", "sample = 2") + "[md]\nimpurities = 1\n[output]\nblocks = 2\n";
    std::fs::write(&input, text).unwrap();
    let out = dir.join("out");
    // A summary an earlier run left there must not stay beside the new profiles.
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("summary.json"), "{}").unwrap();
    let o = granseg(&[
        "run",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("saw no gas or impurity particle"), "{stderr}");
    assert!(stderr.contains("the unanalysed profiles are in"), "{stderr}");
    // One line of error, after the warning that the folder held another input's summary.
    assert!(stderr.starts_with(&format!(
        "warning: {} holds the results of another input",
        out.display()
    )));
    assert_eq!(stderr.trim_end().lines().count(), 2, "{stderr}");
    let csv = std::fs::read_to_string(out.join("profiles.csv")).unwrap();
    assert!(
        csv.lines().any(|l| l.starts_with("# not analysed: the bin at y =")),
        "{csv}"
    );
    let rows: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).skip(1).collect();
    assert_eq!(rows.len(), 40);
    assert!(rows.iter().all(|r| r.ends_with(",0")), "no bin is bulk");
    assert!(!out.join("summary.json").exists(), "the earlier summary was removed");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn md_snapshots_are_extended_xyz_frames() {
    let dir = scratch("xyz");
    let input = dir.join("in.toml");
    let text = tiny_md() + "[md]\nimpurities = 50\n[output]\nblocks = 3\nsnapshots = true\n";
    std::fs::write(&input, text).unwrap();
    let out = dir.join("out");
    let o = granseg(&["run", input.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let xyz = std::fs::read_to_string(out.join("snapshots.xyz")).unwrap();
    let lines: Vec<&str> = xyz.lines().collect();
    // 500 gas particles + 50 impurities per frame (enough for every bin to see an impurity);
    // a frame at the start of sampling and after each of the 3 blocks.
    let per_frame = 2 + 550;
    assert_eq!(lines.len(), 4 * per_frame);
    let mut times = Vec::new();
    for frame in lines.chunks(per_frame) {
        assert_eq!(frame[0], "550");
        let comment = frame[1];
        for key in [
            "Lattice=\"",
            "Origin=\"0 -",
            "pbc=\"T F T\"",
            "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1",
            "units=\"sigma=m=1",
        ] {
            assert!(comment.contains(key), "{key} missing in {comment}");
        }
        let time: f64 = comment
            .split("Time=")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        times.push(time);
        let lattice: Vec<f64> = comment
            .split('"')
            .nth(1)
            .unwrap()
            .split(' ')
            .map(|x| x.parse().unwrap())
            .collect();
        let (lx, ly, lz) = (lattice[0], lattice[4], lattice[8]);
        let (mut gas, mut impurities) = (0, 0);
        for line in &frame[2..] {
            let f: Vec<&str> = line.split(' ').collect();
            assert_eq!(f.len(), 8, "{line}");
            let x: Vec<f64> = f[1..].iter().map(|v| v.parse().unwrap()).collect();
            let radius = x[6];
            assert!(x[0] >= 0.0 && x[0] <= lx && x[2] >= 0.0 && x[2] <= lz, "{line}");
            assert!(x[1].abs() <= 0.5 * ly - radius + 1e-9, "inside the walls: {line}");
            match f[0] {
                "G" => {
                    gas += 1;
                    assert_eq!(radius, 0.5);
                }
                "I" => impurities += 1,
                other => panic!("species {other}"),
            }
        }
        assert_eq!((gas, impurities), (500, 50));
    }
    assert!(times.windows(2).all(|w| w[1] > w[0]), "{times:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// (edit of the tiny input, what the one-line message must contain)
const BAD: [(&str, &str, &str); 13] = [
    ("h = 10.0", "hh = 10.0", "unknown field `hh`"),
    ("alpha = 0.9\n[impurity]", "[impurity]", "missing field `alpha`"),
    (
        "alpha = 0.9\n[impurity]",
        "alpha = 1.5\n[impurity]",
        "gas.alpha = 1.5 is outside the allowed range: (0, 1]",
    ),
    ("mu = 2.0", "mu = -2.0", "impurity.mu = -2 is outside the allowed range"),
    (
        "particles = 2000",
        "particles = 10",
        "run.particles = 10 is outside the allowed range: [100, 100000000]",
    ),
    (
        "case = \"I\"",
        "case = \"III\"",
        "case = \"III\" is outside the allowed range: \"I\", \"II\" or \"none\"",
    ),
    (
        "engine = \"dsmc\"",
        "engine = \"lammps\"",
        "engine = \"lammps\" is outside the allowed range: \"dsmc\" or \"md\"",
    ),
    (
        "t_ratio = 3.0",
        "t_ratio = 3.0\nu_plus = 1.0\nu_minus = -1.0",
        "geometry.u_plus = 1 is outside the allowed range: only in case = \"II\"",
    ),
    ("sample = 10", "sample = \"ten\"", "invalid type"),
    (
        "replicas = 2",
        "replicas = 2\n[output]\nbulk_exclusion = 5.0",
        "output.bulk_exclusion = 5 is outside the allowed range: it leaves 0 of the 40 bins in the bulk",
    ),
    (
        "replicas = 2",
        "replicas = 2\n[output]\nsnapshots = true",
        "output.snapshots = true is outside the allowed range: false with engine = \"dsmc\"",
    ),
    (
        "t_ratio = 3.0\n",
        "",
        "geometry.t_ratio is missing: T+/T- of the thermal walls, [1e-2, 1e2] \
         (required unless [plates] replaces the walls)",
    ),
    (
        "replicas = 2",
        "replicas = 2\n[plates.bottom]\namplitude = 0.1\nfrequency = 1.0\n[plates.top]\namplitude = 0.1\nfrequency = 1.0",
        "plates = [plates] is outside the allowed range: absent with engine = \"dsmc\"",
    ),
];

#[test]
fn bad_input_is_one_line_exit_two_and_writes_nothing() {
    let dir = scratch("bad");
    for (from, to, expected) in BAD {
        assert!(TINY.contains(from), "{from}");
        let input = dir.join("in.toml");
        std::fs::write(&input, TINY.replacen(from, to, 1)).unwrap();
        let out = dir.join("out");
        let o = granseg(&["run", input.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{to}: {stderr}");
        assert!(stderr.contains(expected), "{to}: {stderr}");
        assert!(stderr.starts_with("error: ") && stderr.contains("in.toml"), "{stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(!stderr.contains("panicked") && !stderr.contains("backtrace"));
        assert!(!out.exists(), "{to}: output folder created for a bad input");
    }
    let o = granseg(&["run", dir.join("missing.toml").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.toml"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn md_inputs_that_cannot_be_built_are_bad_input() {
    let dir = scratch("md-bad");
    const PLATES: &str =
        "[plates.bottom]\namplitude = 0.1\nfrequency = 1.0\n[plates.top]\namplitude = 0.1\nfrequency = 1.0\n";
    let cases = [
        ("[md]\nphi = 0.45\n", "could place only"),
        ("[md]\nphi = 0.9\n", "md.phi = 0.9 is outside the allowed range"),
        (
            PLATES,
            "geometry.t_ratio = 3 is outside the allowed range: absent with [plates] (the plates' drive sets the temperatures",
        ),
        (
            &PLATES.replacen("amplitude = 0.1", "amplitude = 2.0", 1),
            "plates.bottom.amplitude = 2 is outside the allowed range: (0, 1.25e0]",
        ),
        (
            &PLATES.replacen("frequency = 1.0", "frequency = 1.0\nrestitution = 0.0", 1),
            "plates.bottom.restitution = 0 is outside the allowed range: (0, 1]",
        ),
        (
            &format!("[md]\ntc = 0.0\n{PLATES}"),
            "md.tc = 0 is outside the allowed range: above 0 with [plates]",
        ),
    ];
    for (table, expected) in cases {
        let mut text = TINY.replace("engine = \"dsmc\"", "engine = \"md\"") + table;
        if table.contains("amplitude = 2.0") || table.contains("restitution") || table.contains("tc = 0.0") {
            text = text.replace("t_ratio = 3.0\n", "");
        }
        let input = dir.join("in.toml");
        std::fs::write(&input, text).unwrap();
        let out = dir.join("out");
        let o = granseg(&["run", input.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(expected), "{stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(!out.exists());
    }
    // h so large for so few particles that the box is narrower than three cells.
    let text = TINY
        .replace("engine = \"dsmc\"", "engine = \"md\"")
        .replace("h = 10.0", "h = 2000.0");
    let input = dir.join("in.toml");
    std::fs::write(&input, text).unwrap();
    let o = granseg(&[
        "run",
        input.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("below the") && stderr.contains("three cells") && !stderr.contains("impurity.omega"),
        "{stderr}"
    );
    // An impurity a hundred times the gas's diameter sets the cells' width, and the message
    // says so.
    let text = TINY
        .replace("engine = \"dsmc\"", "engine = \"md\"")
        .replace("omega = 1.0", "omega = 100.0")
        .replace("particles = 2000", "particles = 200");
    std::fs::write(&input, text).unwrap();
    let o = granseg(&[
        "run",
        input.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("below the 151.500 sigma of three cells") && stderr.contains("set by impurity.omega"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An --out that cannot be a folder (a file, or under one) or be written is bad input for every
/// command that writes one: exit code 2 and one line naming the path, before any work.
#[test]
fn an_out_path_that_cannot_be_a_folder_is_bad_input() {
    let dir = scratch("out");
    let input = dir.join("in.toml");
    std::fs::write(&input, TINY).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "").unwrap();
    let sweep = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/sweep_mu.toml");
    for out in [file.clone(), file.join("sub")] {
        let out = out.to_str().unwrap();
        for args in [
            vec!["run", input.to_str().unwrap(), "--out", out],
            vec!["sweep", sweep.to_str().unwrap(), "--out", out],
            vec!["theory", "figures", "--out", out],
        ] {
            let o = granseg(&args);
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
            assert!(
                stderr.contains(&format!("--out = {out}: cannot create this folder")),
                "{stderr}"
            );
            assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
        }
    }
    // A folder that exists but takes no files (even for root: /proc) is refused before the
    // run, not when its results are written.
    if cfg!(target_os = "linux") {
        for args in [
            vec!["run", input.to_str().unwrap(), "--out", "/proc"],
            vec!["sweep", sweep.to_str().unwrap(), "--out", "/proc"],
        ] {
            let o = granseg(&args);
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
            assert!(
                stderr.starts_with("error: --out = /proc: cannot write in this folder"),
                "{stderr}"
            );
            assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A folder that holds another input's results gets a warning before the run, and no file of
/// the earlier run stays beside the new results (here the snapshots of an MD run).
#[test]
fn a_folder_with_another_inputs_results_is_a_warning_and_left_consistent() {
    let dir = scratch("reuse");
    let (md, dsmc) = (dir.join("md.toml"), dir.join("dsmc.toml"));
    std::fs::write(
        &md,
        tiny_md() + "[md]\nimpurities = 50\n[output]\nblocks = 3\nsnapshots = true\n",
    )
    .unwrap();
    std::fs::write(&dsmc, TINY).unwrap();
    let out = dir.join("out");
    let run = |input: &Path| {
        let o = granseg(&[
            "run",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    assert!(!run(&md).contains("another input"));
    assert!(out.join("snapshots.xyz").exists());
    assert!(!run(&md).contains("another input"), "the same input again: no warning");
    let stderr = run(&dsmc);
    assert!(
        stderr.contains(&format!(
            "warning: {} holds the results of another input",
            out.display()
        )),
        "{stderr}"
    );
    assert!(
        !out.join("snapshots.xyz").exists(),
        "the MD frames do not belong to the DSMC results"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Case II wall speeds given by hand that do not balance the bulk's cooling (here
/// U+ − U− = 4 against the ~11 of the calibration, TINY's h = 10) give a warning, in the
/// summary and on stderr; calibrated ones do not.
#[test]
fn unbalanced_case_ii_walls_are_a_warning() {
    let dir = scratch("imbalance");
    let input = dir.join("in.toml");
    let case_ii = TINY.replace("case = \"I\"", "case = \"II\"");
    let fixed = case_ii.replace("t_ratio = 3.0", "t_ratio = 3.0\nu_plus = 2.0\nu_minus = -2.0");
    // The calibration needs a warmup to balance the walls, the longer the smaller the system
    // (its rounds are noisy): at 2000 particles, of seeds 1-6, two had a warning after 5
    // collisions per particle (an uneven q_y), two after 60 and one after 100 (imbalances of
    // 11-16%), none after 150 (imbalances within ±7%).
    let calibrated = case_ii.replace("warmup = 5", "warmup = 150");
    let out = dir.join("out");
    for (text, warned) in [(fixed, true), (calibrated, false)] {
        std::fs::write(&input, text).unwrap();
        let stderr = run_quiet(&input, &out);
        let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        let warnings = summary["warnings"].as_array().unwrap();
        let imbalance = summary["energy_balance"]["relative_imbalance"].as_f64().unwrap();
        assert_eq!(
            warnings.len(),
            usize::from(warned),
            "imbalance {imbalance}: {warnings:?}"
        );
        assert_eq!(
            stderr.contains("warning: the bulk's viscous heating and collisional cooling differ"),
            warned,
            "{stderr}"
        );
        if warned {
            assert!(imbalance < -0.3, "the walls are too slow: {imbalance}");
            assert!(warnings[0]
                .as_str()
                .unwrap()
                .contains("leave geometry.u_plus and u_minus unset"));
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The bulk's q_y is judged flat against its noise (`heat_flux_spread_noise`). Case I with
/// 5000 particles: twelve seeds gave spread/noise 0.97 ± 0.42 for q_y (largest 1.72) and
/// 0.83 ± 0.34 for P_yy (largest 1.37), so the warning's three times the noise is about five
/// of those spreads away, and seed 3 (1.72, 0.83) stays well below it. The same Case II with
/// walls at U± = ±2 (about half the calibrated speeds) heats the bulk too little: q_y changes
/// across it by 45%, 26 times its noise, and the warning says so and what to do.
#[test]
fn a_heat_flux_that_is_not_flat_beyond_its_noise_is_a_warning() {
    let dir = scratch("flatness");
    let input = dir.join("in.toml");
    let out = dir.join("out");
    let base = TINY
        .replace("particles = 2000", "particles = 5000")
        .replace("warmup = 5", "warmup = 20")
        .replace("sample = 10", "sample = 60");
    let fixed = base
        .replace("case = \"I\"", "case = \"II\"")
        .replace("t_ratio = 3.0", "t_ratio = 3.0\nu_plus = 2.0\nu_minus = -2.0");
    // Three blocks of one replica: too few batches for a noise, so the uneven q_y is not
    // judged, and the warning says why.
    let unjudged = format!(
        "{}\n[output]\nblocks = 3\n",
        fixed.replace("replicas = 2", "replicas = 1")
    );
    std::fs::write(&input, &unjudged).unwrap();
    run_quiet(&input, &out);
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["heat_flux_flat"], Value::Null);
    assert_eq!(summary["heat_flux_spread_noise"], Value::Null);
    let warnings = summary["warnings"].to_string();
    assert!(
        warnings.contains("q_y by ") && warnings.contains("the noise is unknown: give more output.blocks"),
        "{warnings}"
    );
    for (text, flat) in [(base, true), (fixed, false)] {
        std::fs::write(&input, &text).unwrap();
        let stderr = run_quiet(&input, &out);
        let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(summary["heat_flux_flat"], Value::Bool(flat));
        assert_eq!(summary["pyy_flat"], Value::Bool(true));
        let ratio =
            |key: &str| summary[key].as_f64().unwrap() / summary[format!("{key}_noise").as_str()].as_f64().unwrap();
        let (q, pyy) = (ratio("heat_flux_spread"), ratio("pyy_spread"));
        let warned = summary["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|w| w.as_str())
            .find(|w| w.starts_with("q_y varies over the bulk"));
        assert!(
            pyy < 3.0,
            "P_yy is constant in any steady state: spread {pyy} times its noise"
        );
        if flat {
            assert!(q < 3.0, "{q}");
            assert!(warned.is_none() && !stderr.contains("q_y varies"), "{warned:?}");
        } else {
            assert!(q > 10.0, "{q}");
            let warning = warned.expect("a warning about q_y");
            assert!(
                warning.contains("times the") && warning.contains("leave geometry.u_plus and u_minus unset"),
                "{warning}"
            );
            assert!(stderr.contains("warning: q_y varies over the bulk"), "{stderr}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run too large for the machine's free memory is refused before anything is allocated or
/// written (it aborted in the allocator, or took the memory from everyone): 10^8 particles in
/// each of 1024 replicas need about 19 TB.
#[test]
fn a_run_beyond_the_free_memory_is_bad_input() {
    if granseg_core::memory::headroom(1).is_none() {
        return; // No /proc/meminfo nor limits to read: granseg cannot tell, and does not check.
    }
    let dir = scratch("huge");
    let input = dir.join("in.toml");
    let huge = TINY
        .replace("particles = 2000", "particles = 100000000")
        .replace("replicas = 2", "replicas = 1024");
    std::fs::write(&input, huge).unwrap();
    let out = dir.join("out");
    let o = granseg(&["run", input.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("run.particles = 100000000 with run.replicas = 1024 needs about 19.2 TB of memory")
            && stderr.contains("lower run.particles or run.replicas"),
        "{stderr}"
    );
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(!out.exists(), "nothing written");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn examples_are_valid_inputs() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut count = 0;
    for entry in std::fs::read_dir(root).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let text = std::fs::read_to_string(&path).unwrap();
            if text.contains("[sweep]") {
                let file = granseg_sim::sweep::SweepFile::from_toml(&text)
                    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                file.points().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            } else {
                let config =
                    granseg_core::Config::from_toml(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                granseg_core::Parameters::new(&config).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            }
            count += 1;
        }
    }
    assert!(count >= 3);
}

//! The `granseg` binary as a user runs it: every theory subcommand in every format, and
//! every kind of bad input (one-line message naming parameter, value and range; exit 2).

mod common;
use common::granseg;
use granseg_theory::{lambda, Case, Dim, Mechanics};
use serde_json::Value;

fn stdout_ok(args: &[&str]) -> String {
    let out = granseg(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The rows of a theory command's JSON, after checking that the document says what the CSV
/// header lines say: version, source, the command itself and the units.
fn json(args: &[&str]) -> Vec<Value> {
    let document: Value = serde_json::from_str(&stdout_ok(args)).unwrap();
    assert_eq!(document["granseg_version"], env!("CARGO_PKG_VERSION"));
    assert!(document["source"].as_str().unwrap().contains("VGK14"));
    assert_eq!(document["command"], format!("granseg {}", args.join(" ")));
    assert!(document["units"].as_str().unwrap().contains("sigma = m = 1"));
    assert!(!document["title"].as_str().unwrap().is_empty());
    document["rows"].as_array().unwrap().clone()
}

const SUBCOMMANDS: [&str; 6] = ["chi", "lambda", "coefficients", "marginal", "profile", "gravity"];

#[test]
fn every_subcommand_in_every_format() {
    for sub in SUBCOMMANDS {
        for format in ["table", "csv", "json"] {
            let text = stdout_ok(&["theory", sub, "--format", format]);
            match format {
                "json" => assert!(!json(&["theory", sub, "--format", format]).is_empty(), "{sub}"),
                "csv" => {
                    let mut lines = text.lines();
                    assert!(lines.next().unwrap().starts_with("# "), "{sub}");
                    assert!(text.contains("# units: "), "{sub}");
                    let header = text.lines().find(|l| !l.starts_with('#')).unwrap();
                    assert!(header.starts_with("alpha,alpha0,"), "{sub}: {header}");
                }
                _ => assert!(text.lines().nth(1).unwrap().contains("alpha"), "{sub}"),
            }
        }
    }
}

#[test]
fn lambda_json_is_the_product_with_the_documented_keys() {
    let rows = json(&[
        "theory", "lambda", "--alpha", "0.5:1:11", "--alpha0", "0.9", "--mu", "2", "--omega", "1", "--format", "json",
    ]);
    assert_eq!(rows.len(), 22, "11 alphas x 2 cases");
    for key in ["alpha", "alpha0", "mu", "omega", "dim", "case", "chi", "lambda"] {
        assert!(rows.iter().all(|r| r.get(key).is_some()), "missing {key}");
    }
    // The numbers are the library's, to the last digit.
    for row in rows {
        let m = Mechanics::new(row["alpha"].as_f64().unwrap(), 0.9, 2.0, 1.0, Dim::Three).unwrap();
        let case: Case = row["case"].as_str().unwrap().parse().unwrap();
        assert_eq!(row["lambda"].as_f64().unwrap(), lambda(&m, case).unwrap());
    }
}

#[test]
fn product_over_lists_cases_and_dimension() {
    let rows = json(&[
        "theory", "chi", "--alpha", "0.5,0.9", "--mu", "0.5,1,2", "--case", "II", "--dim", "2", "--format", "json",
    ]);
    assert_eq!(rows.len(), 6);
    assert!(rows.iter().all(|r| r["case"] == "II" && r["dim"] == 2));
    assert!(rows.iter().all(|r| r["a_star"].as_f64().unwrap() > 0.0));
}

#[test]
fn marginal_json_keys_and_mimicry_root() {
    let rows = json(&[
        "theory", "marginal", "--alpha", "0.9", "--alpha0", "0.7", "--omega", "1", "--format", "json",
    ]);
    assert_eq!(rows.len(), 2);
    for row in &rows {
        for key in ["alpha", "alpha0", "omega", "dim", "case", "mu_c", "roots"] {
            assert!(row.get(key).is_some(), "missing {key}");
        }
        let mu_c = row["mu_c"].as_f64().unwrap();
        assert!((mu_c - 1.5 / 1.9).abs() < 1e-10, "{mu_c}");
        assert_eq!(row["roots"][0].as_f64().unwrap(), mu_c);
    }
}

#[test]
fn marginal_without_root_reports_null() {
    // An elastic impurity of the gas's size: Λ(μ) = 0 only at μ = 1, outside [2, 10].
    let rows = json(&[
        "theory", "marginal", "--alpha", "1", "--alpha0", "1", "--omega", "1", "--mu-min", "2", "--mu-max", "10",
        "--case", "I", "--format", "json",
    ]);
    assert!(rows[0]["mu_c"].is_null());
    assert_eq!(rows[0]["roots"].as_array().unwrap().len(), 0);
}

#[test]
fn profile_json_has_arrays_and_wall_speed() {
    let rows = json(&["theory", "profile", "--points", "7", "--format", "json"]);
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["temperature"].as_array().unwrap().len(), 7);
    assert!(rows[0]["noise_intensity"].is_array() && rows[0]["wall_speed_difference"].is_null());
    assert!(rows[1]["flow_velocity"].is_array() && rows[1]["wall_speed_difference"].as_f64().unwrap() > 0.0);
    // The CSV holds them too: p in every row, U+ - U- in the Case II rows only.
    let csv = stdout_ok(&["theory", "profile", "--points", "7", "--format", "csv"]);
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    assert!(lines
        .next()
        .unwrap()
        .ends_with(",noise_or_flow,pressure,wall_speed_difference"));
    let csv_rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(csv_rows.len(), 14);
    for (k, row) in csv_rows.iter().enumerate() {
        let profile = &rows[k / 7];
        assert_eq!(row[13].parse::<f64>().unwrap(), profile["pressure"].as_f64().unwrap());
        match profile["wall_speed_difference"].as_f64() {
            None => assert_eq!(row[14], "", "no wall speeds in Case I"),
            Some(u) => assert_eq!(row[14].parse::<f64>().unwrap(), u),
        }
    }
}

#[test]
fn figures_print_and_write_csv() {
    let text = stdout_ok(&["theory", "figures"]);
    for fig in ["Fig. 1", "Fig. 2", "Fig. 3 (blue)", "Fig. 3 (red)", "Fig. 4"] {
        assert!(text.contains(fig), "{fig}");
    }
    let dir = std::env::temp_dir().join(format!("granseg-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let text = stdout_ok(&["theory", "figures", "--out", dir.to_str().unwrap(), "--format", "json"]);
    let document: Value = serde_json::from_str(&text).unwrap();
    assert!(document["units"].as_str().unwrap().contains("sigma = m = 1"));
    for stem in [
        "fig1_chi",
        "fig2_lambda_alpha",
        "fig3_lambda_mu",
        "fig3_lambda_omega",
        "fig4_marginal",
    ] {
        let csv = std::fs::read_to_string(dir.join(format!("{stem}.csv"))).unwrap();
        assert!(csv.starts_with("# Fig."), "{stem}");
        let rows = csv.lines().filter(|l| !l.starts_with('#')).count();
        assert!(rows > 10, "{stem}");
        assert_eq!(document["tables"][stem].as_array().unwrap().len(), rows - 1, "{stem}");
    }
    let leftovers = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with('.'))
        .count();
    assert_eq!(leftovers, 0, "temporary files left behind");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// (arguments, what the one-line message must contain)
const BAD_INPUT: [(&[&str], &str); 18] = [
    (
        &["theory", "gravity", "--gravity", "1000"],
        "--gravity = 1000 is outside the allowed range [-100, 100]",
    ),
    (
        &["theory", "gravity-profile", "/nonexistent/profiles.csv"],
        "/nonexistent/profiles.csv: No such file",
    ),
    (
        &["theory", "gravity-profile", "Cargo.toml"],
        "Cargo.toml: no \"# input:\" lines",
    ),
    (
        &["theory", "lambda", "--alpha", "1.5"],
        "alpha = 1.5 is outside the allowed range (0, 1]",
    ),
    (
        &["theory", "lambda", "--alpha0", "0"],
        "alpha0 = 0 is outside the allowed range (0, 1]",
    ),
    (
        &["theory", "chi", "--mu", "-2"],
        "mu = -2 is outside the allowed range (0, inf)",
    ),
    (
        &["theory", "chi", "--mu", "nan"],
        "mu = NaN is outside the allowed range (0, inf)",
    ),
    (
        &["theory", "coefficients", "--omega", "inf"],
        "omega = inf is outside the allowed range (0, inf)",
    ),
    (&["theory", "lambda", "--mu", "abc"], "mu = 'abc' is not a number"),
    (
        &["theory", "lambda", "--dim", "4"],
        "invalid value '4' for '--dim <DIM>': 4 is not in 2..=3",
    ),
    (
        &["theory", "lambda", "--alpha", "0.5:1:0"],
        "count = 0 is outside the allowed range [1, 1000000]",
    ),
    (
        &["theory", "lambda", "--alpha", "0.5:1:100000000"],
        "count = 100000000 is outside the allowed range [1, 1000000]",
    ),
    (
        &[
            "theory",
            "lambda",
            "--alpha",
            "0.5:1:1000",
            "--mu",
            "1:2:1000",
            "--omega",
            "1:2:10",
        ],
        "the table would hold 20000000 rows (1000 --alpha x 1000 --mu x 10 --omega x 2 cases (--case)), above the 1000000 a table may hold",
    ),
    (
        &[
            "theory",
            "marginal",
            "--alpha",
            "0.5:1:1000",
            "--alpha0",
            "0.5:1:1000",
            "--omega",
            "1,2",
        ],
        "would hold 4000000 rows",
    ),
    (
        &["theory", "lambda", "--case", "III"],
        "invalid value 'III' for '--case <CASE>' [possible values: I, II, both]",
    ),
    (
        &["theory", "lambda", "--format", "xml"],
        "invalid value 'xml' for '--format <FORMAT>' [possible values: table, csv, json]",
    ),
    (
        &["theory", "marginal", "--mu-min", "5", "--mu-max", "1"],
        "mu_max = 1 is outside the allowed range",
    ),
    (
        &["theory", "profile", "--t-ratio", "1"],
        "t_ratio = 1 is outside the allowed range",
    ),
];

#[test]
fn bad_input_is_one_line_exit_two_no_backtrace() {
    for (args, expected) in BAD_INPUT {
        let out = granseg(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: got {stderr:?}");
        assert_eq!(
            stderr.trim_end().lines().count(),
            1,
            "{args:?}: not one line: {stderr:?}"
        );
        assert!(
            !stderr.contains("backtrace") && !stderr.contains("panicked"),
            "{args:?}"
        );
        assert!(out.stdout.is_empty(), "{args:?}: printed output before failing");
    }
}

#[test]
fn help_teaches() {
    let text = stdout_ok(&["--help"]);
    assert!(text.contains("Lambda < 0") && text.contains("Examples:"));
    let text = stdout_ok(&["theory", "lambda", "--help"]);
    assert!(text.contains("start:end:count"));
}

#[test]
fn experiment_reproduces_section_v() {
    let out = granseg(&["experiment", "--format", "json"]);
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["granseg_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(v["command"], "granseg experiment --format json");
    assert!((v["height"].as_f64().unwrap() - 0.5).abs() < 1e-12, "h = 0.5 m");
    let n = v["particles"].as_f64().unwrap();
    assert!((5.5e5..7e5).contains(&n), "N of order 6e5: {n}");
    for key in ["mean_free_path", "gamma_over_g", "speed"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}");
    }
    assert_eq!(v["warnings"], serde_json::json!([]), "the paper's set-up meets sec. V");
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = stdout_ok(&["experiment"]);
    assert!(text.contains("the paper states 23") && text.contains("h^3/4"));
    // A set-up outside sec. V is still computed, with a warning on stderr and in the JSON.
    let dense = granseg(&["experiment", "--phi", "0.05", "--format", "json"]);
    assert!(dense.status.success());
    let v: Value = serde_json::from_slice(&dense.stdout).unwrap();
    assert!(v["warnings"][0]
        .as_str()
        .unwrap()
        .starts_with("phi = 0.05 is above the dilute gas"));
    assert!(String::from_utf8_lossy(&dense.stderr).starts_with("warning: phi = 0.05"));
    // The mass note speaks of the mass given, not of the paper's.
    let light = stdout_ok(&["experiment", "--mass", "1e-6"]);
    assert!(light.contains("m = 1.000e-6 kg would be a") && light.contains("0.62 mm steel ball"));
    let bad = granseg(&["experiment", "--phi", "-1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--phi = -1 is outside the allowed range"));
}

/// `experiment --simulate`'s bad input: one line naming the option, the value and the
/// range, exit code 2, nothing written; the simulation's options without --simulate too.
#[test]
fn experiment_simulate_refuses_bad_input_before_anything_runs() {
    let out = std::env::temp_dir().join(format!("granseg-experiment-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = out.to_str().unwrap();
    for (args, expected) in [
        (vec!["--quick"], "--simulate"),
        (
            vec!["--simulate", "--gamma-over-g", "3"],
            "--gamma-over-g = 3 is outside the allowed range [5.89",
        ),
        (
            vec!["--simulate", "--frequency", "20"],
            "--frequency = 20.000000 Hz gives Gamma/g = 1.6097, outside the allowed range [5.89",
        ),
        (
            vec!["--simulate", "--cold-restitution", "0"],
            "--cold-restitution = 0 is outside the allowed range (0, 1]",
        ),
        (
            vec!["--simulate", "--cold-frequency-ratio", "1.5"],
            "--cold-frequency-ratio = 1.5 is outside",
        ),
        (
            vec!["--simulate", "--impurities", "0"],
            "--impurities = 0 is outside the allowed range [1, 7815]",
        ),
        (
            vec!["--simulate", "--amplitude", "0.02"],
            "--amplitude = 0.02 m is above h/8 = 0.014731 m",
        ),
        (vec!["--simulate", "--mu", "-1"], "mu = -1"),
        (
            vec!["--simulate", "--b", "3"],
            "the box holds 0 balls (from --sigma, --phi and --b), outside the range MD takes",
        ),
    ] {
        let mut all = vec!["experiment", "--out", o];
        all.extend(&args);
        let r = granseg(&all);
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked") && !out.exists(), "{args:?}: {stderr}");
    }
}

/// A reader that goes away (`granseg theory ... | head`) ends the command quietly, with
/// success, in every format.
#[test]
fn a_closed_pipe_is_not_an_error() {
    use std::io::{BufRead, BufReader};
    for format in ["table", "csv", "json"] {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_granseg"))
            .args(["theory", "lambda", "--alpha", "0.5:1:100000", "--format", format])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut first = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut first)
            .unwrap();
        let out = child.wait_with_output().unwrap();
        assert!(!first.is_empty(), "{format}");
        assert!(
            out.status.success(),
            "{format}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.stderr.is_empty(),
            "{format}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn gravity_zero_leaves_lambda_and_profiles_compare_with_a_run() {
    // g = 0: Λ as `theory lambda` prints it, Λ_p = 1 − μ/χ, and no gravity term.
    let rows = json(&["theory", "gravity", "--mu", "0.5,2", "--format", "json"]);
    let lambdas = json(&["theory", "lambda", "--mu", "0.5,2", "--format", "json"]);
    for (g, l) in rows.iter().zip(&lambdas) {
        assert_eq!(g["lambda"], l["lambda"]);
        let (chi, mu) = (g["chi"].as_f64().unwrap(), g["mu"].as_f64().unwrap());
        assert!((g["lambda_p"].as_f64().unwrap() - (1.0 - mu / chi)).abs() < 1e-13);
        assert_eq!(g["gravity_over_thermal_middle"].as_f64(), Some(0.0));
    }
    // The theory's n0/n beside a short run's, each with mean 1 over the bulk (weights n).
    let dir = std::env::temp_dir().join(format!("granseg-gravity-profile-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("in.toml");
    std::fs::write(
        &input,
        "engine = \"dsmc\"\ndim = 3\ncase = \"I\"\nseed = 1\n[gas]\nalpha = 0.9\n[impurity]\nalpha0 = 0.9\nmu = 2.0\nomega = 1.0\n\
         [geometry]\nh = 15.0\nt_ratio = 5.0\n[run]\nparticles = 2000\nwarmup = 20\nsample = 20\n[output]\nbins = 20\n",
    )
    .unwrap();
    let out = dir.join("out");
    stdout_ok(&[
        "run",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let profiles = out.join("profiles.csv");
    let rows = json(&[
        "theory",
        "gravity-profile",
        profiles.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(rows.len() >= 2);
    for key in ["n0_over_n", "theory", "theory_no_gravity"] {
        let weighted: f64 = rows
            .iter()
            .map(|r| r["n"].as_f64().unwrap() * r[key].as_f64().unwrap())
            .sum();
        let total: f64 = rows.iter().map(|r| r["n"].as_f64().unwrap()).sum();
        assert!((weighted / total - 1.0).abs() < 1e-12, "{key}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

//! `granseg bench ...` as a user runs it: the tables' columns and formats, and bad arguments.
//! (The speeds themselves are measured by the benchmarks, never by tests.)

mod common;
use common::granseg;
use serde_json::Value;

/// `granseg bench ENGINE` on a tiny system, as JSON.
fn bench_json(engine: &str) -> Value {
    let o = granseg(&[
        "bench",
        engine,
        "--particles",
        "2000",
        "--seconds",
        "0.05",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["granseg_version"], env!("CARGO_PKG_VERSION"));
    v
}

#[test]
fn bench_md_reports_throughput() {
    let v = bench_json("md");
    let (events, collisions) = (
        v["events_per_second"].as_f64().unwrap(),
        v["collisions_per_second"].as_f64().unwrap(),
    );
    assert!(events > 0.0 && collisions > 0.0);
    // The columns are consistent: events per collision is the ratio of the two rates, and the
    // cost growth of the only (so smallest) N is 1.
    let per = v["events_per_collision"].as_f64().unwrap();
    assert!((events / collisions / per - 1.0).abs() < 1e-12, "{v}");
    assert_eq!(v["cost_growth"].as_f64(), Some(1.0), "{v}");
}

/// `--format csv` of bench and experiment is CSV after `#` lines naming the version, the
/// command and the units.
#[test]
fn bench_and_experiment_csv_have_header_lines() {
    for args in [
        &[
            "bench",
            "md",
            "--particles",
            "1000",
            "--seconds",
            "0.05",
            "--format",
            "csv",
        ][..],
        &[
            "bench",
            "dsmc",
            "--particles",
            "1000",
            "--seconds",
            "0.05",
            "--format",
            "csv",
        ],
        &["experiment", "--format", "csv"],
    ] {
        let o = granseg(args);
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout);
        let head: Vec<&str> = text.lines().filter(|l| l.starts_with('#')).collect();
        assert!(head.iter().any(|l| l.starts_with("# granseg ")), "{args:?}: {text}");
        assert!(
            head.iter().any(|l| l.starts_with("# command: granseg ")),
            "{args:?}: {text}"
        );
        assert!(head.iter().any(|l| l.starts_with("# units: ")), "{args:?}: {text}");
        let rows: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
        let columns = rows[0].split(',').count();
        assert!(columns > 3 && rows.len() == 2, "{args:?}: {text}");
        assert_eq!(rows[1].split(',').count(), columns, "{args:?}: {text}");
    }
}

/// Bad benchmark arguments are refused before anything runs: one line naming the option, the
/// value and the allowed range, exit code 2 (NaN or ∞ seconds used to time without end).
#[test]
fn bench_refuses_bad_arguments() {
    for (args, expected) in [
        (
            &["md", "--seconds", "nan"][..],
            "--seconds = NaN is outside the allowed range (0, 86400]",
        ),
        (&["md", "--seconds", "inf"], "--seconds = inf is outside"),
        (&["md", "--seconds", "-1"], "--seconds = -1 is outside"),
        (
            &["md", "--phi", "-0.1"],
            "--phi = -0.1 is outside the allowed range (0, 0.45]",
        ),
        (&["md", "--phi", "0.1,0.9"], "--phi = 0.9 is outside"),
        (
            &["md", "--particles", "10"],
            "--particles = 10 is outside the allowed range [100, 100000000]",
        ),
        (
            &["md", "--collisions", "0"],
            "--collisions = 0 is outside the allowed range [1, inf)",
        ),
        (
            &["md", "--cell-occupancy", "0"],
            "--cell-occupancy = 0 is outside the allowed range [0.01, 100]",
        ),
        (&["dsmc", "--seconds", "0"], "--seconds = 0 is outside"),
        (&["dsmc", "--particles", "10"], "run.particles = 10 is outside"),
    ] {
        let o = granseg(&[&["bench"][..], args].concat());
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    }
}

#[test]
fn bench_dsmc_reports_throughput() {
    let v = bench_json("dsmc");
    assert!(v["particle_steps_per_second"].as_f64().unwrap() > 0.0);
    assert!(v["collisions_per_second"].as_f64().unwrap() > 0.0);
}

//! `granseg experiment --simulate --quick` (release validation suite): the laboratory set-up
//! of VGK14 sec. V in MD at zero gravity, Γ/g = 100 and the paper's drive (Γ/g = 25.76),
//! walls only and with the Case I noise. What it checks is the physics of docs/EXPERIMENT.md:
//! the drive makes the plates' temperature ratio about 5, the gas's weight rests on the hot
//! plate (P_yy + weight flat), the paper's drive leaves no hydrodynamic bulk between walls
//! alone, and under the noise gravity's change of the measured Λ is the theory's pressure
//! term.

use serde_json::Value;
use std::process::Command;

#[test]
#[ignore = "release validation suite: about a minute of MD on 2 cores"]
fn the_simulated_experiment_shows_what_gravity_does() {
    let out = std::env::temp_dir().join(format!("granseg-experiment-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(["experiment", "--simulate", "--quick", "--gamma-over-g", "100", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let points = summary["points"].as_array().unwrap();
    assert_eq!(points.len(), 6, "three Γ/g, two cases");
    let point = |case: &str, gamma: Option<f64>| {
        points
            .iter()
            .find(|p| p["case"] == case && p["gamma_over_g"].as_f64().map(|g| g.round()) == gamma)
            .unwrap_or_else(|| panic!("no point {case} {gamma:?}"))
    };
    let f = |p: &Value, key: &str| p[key].as_f64().unwrap_or_else(|| panic!("{key} of {p}"));
    // The default drive (the cold plate at a sixth of the frequency, restitution 0.5) makes
    // the plates' temperature ratio about 5 without gravity, walls only (5.3 in the full run).
    let free = point("none", None);
    let ratio = f(&free["plates"], "t_hot") / f(&free["plates"], "t_cold");
    assert!((4.5..6.5).contains(&ratio), "T_hot/T_cold = {ratio}");
    // At the paper's drive, walls only, the gas lies within a few mean free paths of the hot
    // plate: nothing above it is two local mean free paths from the cold plate.
    let paper = point("none", Some(26.0));
    assert!(
        paper["not_analysed"].as_str().unwrap().contains("holds 0 bins"),
        "{paper}"
    );
    // The weight of the gas rests on the hot plate: P_yy plus the weight above is flat in the
    // bulk of every point that has one (summary.json of each point judges it).
    // Each point samples at least 10 blocks, so the flatness is known: null would be a
    // failure to judge, not a pass.
    for p in points.iter().filter(|p| p["not_analysed"].is_null()) {
        assert_eq!(p["pyy_flat"], Value::Bool(true), "{p}");
    }
    // Where gravity is strongest with a bulk left (walls only at Γ/g = 100, the noise at the
    // paper's drive), its pressure term is larger than the thermal one: the measured Λ moves
    // far from its zero-gravity value, and taking the theory's pressure term out (Λ − Λ_p s_p)
    // gives that value back, within 3 combined blocking errors. (In the full run, with errors
    // of 0.03, the thermal part under the noise is 0.28-0.33 at every Γ/g, and 0.31 without
    // gravity.)
    for (case, gamma) in [("none", 100.0), ("I", 26.0)] {
        let free = point(case, None);
        let heavy = point(case, Some(gamma));
        let (zero, zero_err) = (f(free, "lambda"), f(free, "lambda_err"));
        let (measured, err) = (f(heavy, "lambda"), f(heavy, "lambda_err"));
        let combined = err.hypot(zero_err);
        assert!(f(heavy, "gravity_share") > 1.0, "{heavy}");
        assert!(
            zero - measured > 3.0 * combined,
            "{case}: Λ = {measured} ± {err}, {zero} ± {zero_err} without gravity"
        );
        let thermal = f(heavy, "lambda_thermal");
        assert!(
            (thermal - zero).abs() < 3.0 * combined,
            "{case}: Λ − Λp sp = {thermal}, {zero} ± {zero_err} without gravity"
        );
    }
    // Every output is there, with its units.
    for file in [
        "lab.csv",
        "profiles.csv",
        "experiment.toml",
        "lambda.svg",
        "density.svg",
        "fraction_gamma_100.svg",
    ] {
        assert!(out.join(file).exists(), "{file}");
    }
    let lab = std::fs::read_to_string(out.join("lab.csv")).unwrap();
    assert!(
        lab.contains("# units: reduced: lengths in the mean free path lambda = 1.178511e-2 m"),
        "{lab}"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

//! `granseg reproduce` at a minimal size produces every figure, every CSV and the report.

use std::process::Command;

#[test]
fn smoke_reproduction_writes_every_file() {
    let dir = std::env::temp_dir().join(format!("granseg-reproduce-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(["reproduce", "--smoke", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(!log.contains("warning"), "a fresh folder: no warning");
    // Not on a terminal: a line as each simulation point starts and ends, with an ETA.
    assert!(
        log.contains("[granseg] point started (") && log.contains(" done in ") && log.contains(", eta "),
        "{log}"
    );
    for stem in ["fig1_chi", "fig2_lambda_alpha", "fig3_lambda_mu_omega", "fig4_marginal"] {
        for ext in ["svg", "png", "csv"] {
            let path = dir.join(format!("{stem}.{ext}"));
            let len = std::fs::metadata(&path)
                .unwrap_or_else(|_| panic!("{} missing", path.display()))
                .len();
            assert!(len > 200, "{} is empty", path.display());
        }
        let csv = std::fs::read_to_string(dir.join(format!("{stem}.csv"))).unwrap();
        assert!(csv.contains("\ntheory,") && csv.starts_with("# "), "{stem}.csv");
        // The header says how the points were simulated and what err is.
        for part in [
            "# simulation rows: DSMC, d = 3, T+/T- = 5",
            "sweep seed 2014",
            "# err: ",
        ] {
            assert!(csv.contains(part), "{stem}.csv lacks {part:?}");
        }
    }
    // A theory line and the simulated points of its series share the series' name.
    let fig2 = std::fs::read_to_string(dir.join("fig2_lambda_alpha.csv")).unwrap();
    assert!(fig2.contains("\ntheory,μ = 2,II,") && fig2.contains("\nsimulation,μ = 2,II,dsmc,"));
    // Fig. 2 has MD's point at μ = 2 in both cases.
    assert!(fig2.contains("\nsimulation,μ = 2,I,md,") && fig2.contains("\nsimulation,μ = 2,II,md,"));
    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    for fig in ["## Fig. 1", "## Fig. 2", "## Fig. 3"] {
        assert!(report.contains(fig), "{fig} missing from the report");
    }
    assert!(report.contains("| agrees | q_y spread |"));
    // Each simulated row's q_y spread with its noise in brackets, and the intro says so.
    let (figures, md_table) = report.split_once("## MD against DSMC").expect("an MD section");
    let spread_cells = figures
        .lines()
        .filter(|l| l.starts_with("| chi at") || l.starts_with("| Lambda at"))
        .map(|l| l.trim_end_matches(" |").rsplit("| ").next().unwrap().to_string())
        .collect::<Vec<_>>();
    assert!(!spread_cells.is_empty());
    for cell in &spread_cells {
        let (spread, noise) = cell.split_once(" (").unwrap_or_else(|| panic!("{cell:?}"));
        let number = |t: &str| t.parse::<f64>().ok().filter(|x| x.is_finite());
        assert!(
            number(spread).is_some() && number(noise.trim_end_matches(')')).is_some(),
            "{cell:?}"
        );
    }
    assert!(report.contains("in brackets the spread its noise alone would give"));
    // Figs. 2 and 3 both show Λ at α = α0 = 0.9, ω = 1 and μ = 0.5 and 2, in both cases, by
    // DSMC, and at μ = 2 by MD: six values, each counted once. The MD table's rows name
    // their values the same way and come after the figures' ("## MD against DSMC").
    let rows = |quantity: &str| figures.matches(&format!("\n| {quantity} at ")).count();
    let (lambdas, chis) = (rows("Lambda") - 6, rows("chi"));
    // MD at the paper's point in both cases: χ and Λ of each against DSMC.
    assert_eq!(md_table.matches("\n| ").count() - 1, 4, "{md_table}");
    assert!(
        md_table.contains(" of 4 values agree within two combined errors"),
        "{md_table}"
    );
    let of = |n: usize| format!(" of {n}");
    let lambda_line = report
        .split("Λ within two error bars of the theory: ")
        .nth(1)
        .unwrap_or("");
    assert!(
        lambda_line.split(';').next().unwrap().ends_with(&of(lambdas)),
        "{lambdas} Λ values: {report}"
    );
    assert!(
        report.contains(&format!("{} χ values", of(chis))),
        "{chis} χ values: {report}"
    );
    for case in ["I", "II"] {
        assert!(report.contains(&format!("Case {case} χ within ")), "{report}");
    }
    assert!(report.contains("Λ > 0, the impurity gathers at the cold wall"));
    for part in ["squares DSMC", "open Case I, filled Case II", "Run time: "] {
        assert!(report.contains(part), "the report lacks {part:?}");
    }
    let html = std::fs::read_to_string(dir.join("REPORT.html")).unwrap();
    assert!(html.contains("data:image/png;base64,") && html.contains("<table>"));
    assert!(html.contains("squares DSMC") && html.contains("|Λ_bulk − Λ_whole|"));
    assert!(dir.join("sweep").join("results.csv").exists());
    // The legend names the symbols.
    let svg = std::fs::read_to_string(dir.join("fig2_lambda_alpha.svg")).unwrap();
    assert!(svg.contains("DSMC, Case II"));
    // The same reproduction again: no warning; another level's in the folder (here: its
    // sweep.toml) is one.
    let same = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(["reproduce", "--smoke", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!String::from_utf8_lossy(&same.stderr).contains("warning"));
    std::fs::write(dir.join("sweep.toml"), "# a --full sweep\n").unwrap();
    let again = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(["reproduce", "--smoke", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(
        again.status.success() && stderr.contains("holds another reproduction"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn too_many_jobs_are_bad_input() {
    let o = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args([
            "reproduce",
            "--smoke",
            "--jobs",
            "100000",
            "--out",
            "/nonexistent/never",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("invalid value '100000' for '--jobs <JOBS>': outside the allowed range [1, 1024]"),
        "{stderr}"
    );
}

/// `reproduce --full`'s plan at Smoke's run lengths: every engine, case and figure path of
/// the full level, its target errors and MD's second impurity fraction.
#[test]
fn full_plan_at_smoke_size_writes_every_figure_with_md() {
    let dir = std::env::temp_dir().join(format!("granseg-reproduce-full-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(["reproduce", "--smoke", "--full", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    // 49 points by DSMC and 11 (and the paper's point again) by MD, in both cases.
    assert!(stdout.contains("reproduce (Full): 122 of 122 points"), "{stdout}");
    // Every figure has MD points, in both cases (Fig. 4: μ_c from MD's Λ at ω = 1).
    for stem in ["fig1_chi", "fig2_lambda_alpha", "fig3_lambda_mu_omega", "fig4_marginal"] {
        let csv = std::fs::read_to_string(dir.join(format!("{stem}.csv"))).unwrap();
        for case in ["I", "II"] {
            assert!(csv.contains(&format!(",{case},md,")), "{stem}.csv lacks Case {case} MD");
        }
        assert!(dir.join(format!("{stem}.svg")).exists() && dir.join(format!("{stem}.png")).exists());
    }
    // Fig. 2's MD at three alphas and both mass ratios.
    let fig2 = std::fs::read_to_string(dir.join("fig2_lambda_alpha.csv")).unwrap();
    for mu in ["0.5", "2"] {
        for alpha in ["0.6", "0.75", "0.9"] {
            assert!(
                fig2.contains(&format!("\nsimulation,μ = {mu},I,md,{alpha},")),
                "Fig. 2 lacks MD at μ = {mu}, α = {alpha}"
            );
        }
    }
    // Both engines sample to a target error (Smoke's, which 10 blocks meet).
    for file in ["sweep.toml", "sweep_md.toml"] {
        let text = std::fs::read_to_string(dir.join(file)).unwrap();
        assert!(text.contains("target_lambda_err = 10.0\n"), "{file}");
    }
    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    assert!(report.contains("until Λ's blocking error is at most"), "{report}");
    // The MD table: χ and Λ at 11 points in 2 cases.
    let md_table = report.split_once("## MD against DSMC").expect("an MD section").1;
    assert_eq!(md_table.matches("\n| ").count() - 1, 44, "{md_table}");
    assert!(
        md_table.contains("by a second MD run with 800 impurities instead of 400"),
        "{md_table}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

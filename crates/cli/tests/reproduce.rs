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
    }
    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    for fig in ["## Fig. 1", "## Fig. 2", "## Fig. 3"] {
        assert!(report.contains(fig), "{fig} missing from the report");
    }
    assert!(report.contains("| agrees |"));
    let html = std::fs::read_to_string(dir.join("REPORT.html")).unwrap();
    assert!(html.contains("data:image/png;base64,") && html.contains("<table>"));
    assert!(dir.join("sweep").join("results.csv").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

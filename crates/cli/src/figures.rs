//! The theory tables behind VGK14 Figs. 1-4 (d = 3, both cases).

use crate::table::Table;
use crate::theory_cmd::{lambda_rows, marginal_rows};
use anyhow::Result;
use granseg_core::grid::{linspace, logspace};
use granseg_theory::{Case, Dim, MarginalScan, Mechanics};

/// α = α0 from 0.5 to 1 in steps of 0.05, the abscissa of Figs. 1 and 2.
fn common_alpha() -> Vec<f64> {
    linspace(0.5, 1.0, 11)
}

fn both_cases(m: Mechanics) -> [(Mechanics, Case); 2] {
    Case::ALL.map(|c| (m, c))
}

fn versus_alpha(mus: &[f64]) -> Result<Vec<(Mechanics, Case)>> {
    let mut points = Vec::new();
    for &mu in mus {
        for alpha in common_alpha() {
            points.extend(both_cases(Mechanics::new(alpha, alpha, mu, 1.0, Dim::Three)?));
        }
    }
    Ok(points)
}

/// Every table, with the file stem it is written under.
pub fn tables() -> Result<Vec<(&'static str, Table)>> {
    let fig1 = lambda_rows(
        "Fig. 1: chi vs alpha = alpha0, omega = 1, mu = 1/4, 1/2, 2, 4 (dashed: Case I, solid: Case II)",
        versus_alpha(&[0.25, 0.5, 2.0, 4.0])?,
    );
    let fig2 = lambda_rows(
        "Fig. 2: Lambda vs alpha = alpha0, omega = 1, mu = 1/2, 2",
        versus_alpha(&[0.5, 2.0])?,
    );
    let mut by_mu = Vec::new();
    for mu in logspace(0.125, 8.0, 25) {
        by_mu.extend(both_cases(Mechanics::new(0.9, 0.9, mu, 1.0, Dim::Three)?));
    }
    let fig3_mu = lambda_rows("Fig. 3 (blue): Lambda vs mu, alpha = alpha0 = 0.9, omega = 1", by_mu);
    let mut by_omega = Vec::new();
    for omega in logspace(0.25, 4.0, 17) {
        by_omega.extend(both_cases(Mechanics::new(0.9, 0.9, 1.0, omega, Dim::Three)?));
    }
    let fig3_omega = lambda_rows("Fig. 3 (red): Lambda vs omega, alpha = alpha0 = 0.9, mu = 1", by_omega);
    let fig4 = marginal_rows(
        "Fig. 4: marginal curve Lambda = 0 in the (omega, mu) plane, alpha = 0.9, alpha0 = 0.7 (mu_c = lowest root)",
        &[0.9],
        &[0.7],
        &linspace(0.5, 2.0, 16),
        &Case::ALL,
        Dim::Three,
        &MarginalScan::default(),
    )?;
    Ok(vec![
        ("fig1_chi", fig1),
        ("fig2_lambda_alpha", fig2),
        ("fig3_lambda_mu", fig3_mu),
        ("fig3_lambda_omega", fig3_omega),
        ("fig4_marginal", fig4),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::Cell;

    #[test]
    fn every_figure_has_rows_and_no_missing_values() {
        for (stem, table) in tables().unwrap() {
            assert!(!table.rows.is_empty(), "{stem}");
            let chi_col = table.columns.iter().position(|c| *c == "chi" || *c == "mu_c").unwrap();
            for row in &table.rows {
                assert!(matches!(row[chi_col], Cell::Num(_)), "{stem}: {row:?}");
            }
        }
    }
}

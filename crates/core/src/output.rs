//! Output files: `profiles.csv` (one row per bin, `#` header lines with every input
//! parameter, the seed, the version and the units) and `summary.json`. Both are written
//! atomically: a temporary file in the same folder, renamed over the target.

use crate::analysis::Analysis;
use crate::params::Parameters;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// Write `path` through `fill`, atomically (temporary file + rename).
pub fn write_atomically(path: &Path, fill: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> io::Result<()> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "output path has no file name"))?
        .to_string_lossy()
        .into_owned();
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp)?);
        fill(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()
    })();
    match result {
        Ok(()) => std::fs::rename(&tmp, path),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// The columns of `profiles.csv`.
pub const PROFILE_COLUMNS: [&str; 20] = [
    "y",
    "n",
    "u_x",
    "T",
    "P_xx",
    "P_yy",
    "P_zz",
    "P_xy",
    "q_y",
    "q_y_sampled",
    "P_yy_flux",
    "P_xy_flux",
    "cooling_rate",
    "forcing_rate",
    "zeta_star",
    "n0",
    "u0_x",
    "T0",
    "chi",
    "in_bulk",
];

/// `profiles.csv`: `#` lines (title, version, seed, units, the input TOML), then one row per bin.
pub fn write_profiles(path: &Path, params: &Parameters, analysis: &Analysis) -> io::Result<()> {
    write_atomically(path, |w| {
        writeln!(
            w,
            "# granseg {} profiles, engine {:?}, case {}",
            env!("CARGO_PKG_VERSION"),
            params.engine,
            params.case.name()
        )?;
        writeln!(w, "# seed = {}", params.seed)?;
        writeln!(w, "# {}", crate::UNITS)?;
        writeln!(
            w,
            "# q_y, P_yy_flux, P_xy_flux: exact fluxes through the bin boundaries; q_y_sampled: from mid-flight moments; \
             cooling_rate, forcing_rate: per unit (d/2) n T; zeta_star = cooling_rate/nu, nu = n sigma^(d-1) sqrt(2T/m)"
        )?;
        writeln!(w, "# input:")?;
        for line in params.config.to_toml().lines() {
            writeln!(w, "#   {line}")?;
        }
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(PROFILE_COLUMNS)?;
        for (i, b) in analysis.profiles.iter().enumerate() {
            let in_bulk = i >= analysis.bulk.first && i <= analysis.bulk.last;
            let values = [
                b.y,
                b.n,
                b.u_x,
                b.temperature,
                b.p_xx,
                b.p_yy,
                b.p_zz,
                b.p_xy,
                b.q_y,
                b.q_y_sampled,
                b.p_yy_flux,
                b.p_xy_flux,
                b.cooling_rate,
                b.forcing_rate,
                b.zeta_star,
                b.n0,
                b.u0_x,
                b.t0,
                b.chi,
            ];
            let mut record: Vec<String> = values.iter().map(|v| format!("{v}")).collect();
            record.push(u8::from(in_bulk).to_string());
            csv.write_record(&record)?;
        }
        csv.flush()
    })
}

/// `summary.json`, from a finished JSON value.
pub fn write_summary(path: &Path, summary: &serde_json::Value) -> io::Result<()> {
    write_atomically(path, |w| {
        serde_json::to_writer_pretty(&mut *w, summary)?;
        writeln!(w)
    })
}

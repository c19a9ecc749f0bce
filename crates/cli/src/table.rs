//! One result table, written as an aligned text table, CSV with `#` header lines, or JSON
//! (an object with the version, command and units, and the rows as an array of objects).

use clap::ValueEnum;
use granseg_theory::number_text;
use serde_json::{Map, Value};
use std::io::Write;

/// Output format of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Aligned columns for reading.
    Table,
    /// Comma-separated values preceded by `#` lines (version, command, units).
    Csv,
    /// An object with the version, command, title and units, and the rows as an array of
    /// objects (`rows`); numbers at full precision, null where undefined.
    Json,
}

/// A cell of a table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Num(f64),
    Int(i64),
    Text(String),
    List(Vec<f64>),
    /// Not defined for this row (a Case I row has no shear rate, a root was not found).
    Null,
}

impl From<f64> for Cell {
    fn from(x: f64) -> Self {
        if x.is_finite() {
            Cell::Num(x)
        } else {
            Cell::Null
        }
    }
}

impl From<Option<f64>> for Cell {
    fn from(x: Option<f64>) -> Self {
        x.map_or(Cell::Null, Cell::from)
    }
}

impl From<&str> for Cell {
    fn from(s: &str) -> Self {
        Cell::Text(s.to_string())
    }
}

impl From<u32> for Cell {
    fn from(i: u32) -> Self {
        Cell::Int(i64::from(i))
    }
}

impl Cell {
    /// The cell as a JSON value (null where undefined).
    pub fn to_json(&self) -> Value {
        match self {
            Cell::Num(x) => Value::from(*x),
            Cell::Int(i) => Value::from(*i),
            Cell::Text(s) => Value::from(s.as_str()),
            Cell::List(v) => Value::from(v.clone()),
            Cell::Null => Value::Null,
        }
    }

    /// Full precision (shortest representation that round-trips).
    fn exact(&self) -> String {
        match self {
            Cell::Num(x) => number_text(*x),
            Cell::Int(i) => i.to_string(),
            Cell::Text(s) => s.clone(),
            Cell::List(v) => v.iter().map(|&x| number_text(x)).collect::<Vec<_>>().join(";"),
            Cell::Null => String::new(),
        }
    }

    /// Six significant digits, for reading.
    fn short(&self) -> String {
        match self {
            Cell::Num(x) => short_number(*x),
            Cell::List(v) if v.is_empty() => "-".to_string(),
            Cell::List(v) => v.iter().map(|x| short_number(*x)).collect::<Vec<_>>().join(";"),
            Cell::Null => "-".to_string(),
            other => other.exact(),
        }
    }
}

fn short_number(x: f64) -> String {
    if x == 0.0 {
        "0".to_string()
    } else if (1e-3..1e6).contains(&x.abs()) {
        let digits = (5 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.5e}")
    }
}

/// A named table: columns and rows of cells, with a title and the units it is given in.
#[derive(Debug, Clone)]
pub struct Table {
    pub title: String,
    pub columns: Vec<&'static str>,
    pub rows: Vec<Vec<Cell>>,
}

/// The units every theory table is given in.
pub const UNITS: &str = "sigma = m = 1 (gas); temperatures in units of the gas temperature T (of T- for profiles); \
rates in units of nu = n sigma^(d-1) sqrt(2T/m); pressures P* = P/(nT), impurity P0* = P0/(n0 T)";

impl Table {
    pub fn new(title: impl Into<String>, columns: Vec<&'static str>) -> Self {
        Table {
            title: title.into(),
            columns,
            rows: Vec::new(),
        }
    }

    pub fn push(&mut self, row: Vec<Cell>) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.rows.push(row);
    }

    /// The table with only `columns`, in that order (each one of its own).
    pub fn select(&self, columns: &[&'static str]) -> Table {
        let index: Vec<usize> = columns
            .iter()
            .map(|c| self.columns.iter().position(|k| k == c).expect("a column of the table"))
            .collect();
        Table {
            title: self.title.clone(),
            columns: columns.to_vec(),
            rows: self
                .rows
                .iter()
                .map(|r| index.iter().map(|&i| r[i].clone()).collect())
                .collect(),
        }
    }

    /// The rows as JSON objects.
    pub fn json_rows(&self) -> Vec<Value> {
        self.rows
            .iter()
            .map(|row| {
                let object: Map<String, Value> = self
                    .columns
                    .iter()
                    .zip(row)
                    .map(|(c, v)| (c.to_string(), v.to_json()))
                    .collect();
                Value::Object(object)
            })
            .collect()
    }

    /// Write in the given format. `command` is echoed in the CSV header.
    pub fn write(&self, out: &mut dyn Write, format: Format, command: &str, units: &str) -> std::io::Result<()> {
        match format {
            Format::Table => self.write_text(out),
            Format::Csv => self.write_csv(out, command, units),
            Format::Json => {
                let rows = Value::from(self.json_rows());
                write_json_document(out, &self.title, command, units, "rows", &rows)
            }
        }
    }

    fn write_text(&self, out: &mut dyn Write) -> std::io::Result<()> {
        write_text_rows(out, &self.title, &self.columns, || self.rows.iter().cloned())
    }

    fn write_csv(&self, out: &mut dyn Write, command: &str, units: &str) -> std::io::Result<()> {
        write_csv_rows(
            out,
            &self.title,
            &self.columns,
            self.rows.iter().cloned(),
            command,
            units,
        )
    }
}

/// Write a table whose rows are made as they are written (`rows` gives them afresh each time
/// it is called: the aligned text format reads them twice, for the widths and then to write),
/// so that no table of cells is held whatever its length. JSON is for [`Table::write`] and
/// [`write_json_document`].
pub fn write_rows<I: Iterator<Item = Vec<Cell>>>(
    out: &mut dyn Write,
    format: Format,
    title: &str,
    columns: &[&str],
    rows: impl Fn() -> I,
    command: &str,
    units: &str,
) -> std::io::Result<()> {
    match format {
        Format::Csv => write_csv_rows(out, title, columns, rows(), command, units),
        Format::Table | Format::Json => write_text_rows(out, title, columns, rows),
    }
}

fn write_text_rows<I: Iterator<Item = Vec<Cell>>>(
    out: &mut dyn Write,
    title: &str,
    columns: &[&str],
    rows: impl Fn() -> I,
) -> std::io::Result<()> {
    let mut widths: Vec<usize> = columns.iter().map(|c| c.len()).collect();
    for row in rows() {
        for (w, cell) in widths.iter_mut().zip(&row) {
            *w = (*w).max(cell.short().len());
        }
    }
    writeln!(out, "# {title}")?;
    let line = |items: &mut dyn Iterator<Item = String>| -> String {
        items
            .zip(&widths)
            .map(|(s, w)| format!("{s:>w$}"))
            .collect::<Vec<_>>()
            .join("  ")
    };
    writeln!(out, "{}", line(&mut columns.iter().map(|c| c.to_string())))?;
    for row in rows() {
        writeln!(out, "{}", line(&mut row.iter().map(Cell::short)))?;
    }
    Ok(())
}

fn write_csv_rows(
    out: &mut dyn Write,
    title: &str,
    columns: &[&str],
    rows: impl Iterator<Item = Vec<Cell>>,
    command: &str,
    units: &str,
) -> std::io::Result<()> {
    writeln!(out, "# {title}")?;
    writeln!(
        out,
        "# granseg {} (kinetic theory of VGK14, PRE 89, 052206)",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(out, "# command: {command}")?;
    writeln!(out, "# units: {units}")?;
    let mut writer = csv::Writer::from_writer(out);
    writer.write_record(columns)?;
    for row in rows {
        writer.write_record(row.iter().map(Cell::exact))?;
    }
    writer.flush()
}

/// A theory result as JSON: what the CSV header lines say (title, version, source, command,
/// units), then the data under `key`, serialised as it is written (no document is built).
pub fn write_json_document(
    out: &mut dyn Write,
    title: &str,
    command: &str,
    units: &str,
    key: &str,
    data: &impl serde::Serialize,
) -> std::io::Result<()> {
    use serde::ser::{SerializeMap, Serializer};
    let mut serializer = serde_json::Serializer::pretty(&mut *out);
    let mut document = serializer.serialize_map(None)?;
    document.serialize_entry("title", title)?;
    document.serialize_entry("granseg_version", env!("CARGO_PKG_VERSION"))?;
    document.serialize_entry("source", "kinetic theory of VGK14, PRE 89, 052206")?;
    document.serialize_entry("command", command)?;
    document.serialize_entry("units", units)?;
    document.serialize_entry(key, data)?;
    document.end()?;
    writeln!(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Table {
        let mut t = Table::new("test", vec!["alpha", "case", "chi", "roots"]);
        t.push(vec![
            0.9.into(),
            "I".into(),
            f64::NAN.into(),
            Cell::List(vec![0.5, 2.0]),
        ]);
        t
    }

    #[test]
    fn json_has_nulls_and_lists() {
        let v = serde_json::to_string(&sample().json_rows()).unwrap();
        assert_eq!(v, r#"[{"alpha":0.9,"case":"I","chi":null,"roots":[0.5,2.0]}]"#);
    }

    #[test]
    fn csv_has_comment_header() {
        let mut buf = Vec::new();
        sample().write(&mut buf, Format::Csv, "granseg x", "u").unwrap();
        let text = String::from_utf8(buf).unwrap();
        assert!(text.starts_with("# test\n# granseg "));
        assert!(text.ends_with("alpha,case,chi,roots\n0.9,I,,0.5;2\n"));
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short_number(0.123456789), "0.123457");
        assert_eq!(short_number(1224.5678), "1224.57");
        assert_eq!(short_number(1e-7), "1.00000e-7");
        assert_eq!(short_number(0.0), "0");
        assert_eq!(short_number(-0.25), "-0.250000");
    }
}

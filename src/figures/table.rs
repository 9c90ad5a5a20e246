//! The CSV beside every figure: a header and one record per drawn datum.
//!
//! Numbers are written in Rust's shortest round-trip form, so reading the CSV back gives the
//! exact `f64` that was drawn; a missing value is an empty field.

use std::path::{Path, PathBuf};

use super::FigureError;

/// One CSV field.
#[derive(Debug, Clone)]
pub(crate) enum Field {
    Text(String),
    Num(f64),
    Int(usize),
    Empty,
}

impl Field {
    pub(crate) fn opt(v: Option<f64>) -> Field {
        v.map_or(Field::Empty, Field::Num)
    }

    fn render(&self) -> String {
        match self {
            Field::Text(s) => s.clone(),
            Field::Num(v) => format!("{v}"),
            Field::Int(v) => v.to_string(),
            Field::Empty => String::new(),
        }
    }
}

impl From<&str> for Field {
    fn from(s: &str) -> Field {
        Field::Text(s.to_string())
    }
}

impl From<f64> for Field {
    fn from(v: f64) -> Field {
        Field::Num(v)
    }
}

/// Writes `<stem>.csv` with `header` and `rows` (each row as long as the header).
pub(crate) fn write_csv(
    stem: &Path,
    header: &[String],
    rows: &[Vec<Field>],
) -> Result<PathBuf, FigureError> {
    let path = super::canvas::with_extension(stem, "csv");
    let io = |e: csv::Error| FigureError::io(&path, e);
    let mut w = csv::Writer::from_path(&path).map_err(io)?;
    w.write_record(header).map_err(io)?;
    for row in rows {
        debug_assert_eq!(
            row.len(),
            header.len(),
            "CSV row length differs from its header"
        );
        w.write_record(row.iter().map(Field::render)).map_err(io)?;
    }
    w.flush().map_err(|e| FigureError::io(&path, e))?;
    Ok(path)
}

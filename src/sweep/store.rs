//! A sweep directory on disk: `sweep.json` (the grid, the shard, the configuration and its
//! hash, the rigid baseline) and `sweep.csv` (one row per finished point, appended and flushed
//! as each point finishes), read back to resume a stopped sweep or to merge shards.

use super::grid::{Shard, SpringGrid};
use crate::config::RunConfig;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Name of the header file in a sweep directory.
pub const HEADER_FILE: &str = "sweep.json";
/// Name of the results file in a sweep directory.
pub const RESULTS_FILE: &str = "sweep.csv";

/// Why a sweep directory cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("{path}: {message}")]
    Corrupt { path: String, message: String },
    /// The directory holds a different sweep (grid, shard, configuration or method).
    #[error("{path} holds a different sweep: {what} differs (use another --out, or the same command as before)")]
    Mismatch { path: String, what: String },
}

fn io(path: &Path, e: impl std::fmt::Display) -> StoreError {
    StoreError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

fn corrupt(path: &Path, message: impl Into<String>) -> StoreError {
    StoreError::Corrupt {
        path: path.display().to_string(),
        message: message.into(),
    }
}

/// How every point is solved, beyond the configuration.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Method {
    /// No warm starts: every point from the configuration's starts (static guess first).
    pub cold: bool,
    /// The model of the rigid baseline for `B`.
    pub rigid_model: String,
}

/// The rigid baseline `D_rigid` of the benefit `B = (D - D_rigid) / E_s`, solved once per
/// sweep (the same record as a single run's `summary.json` holds).
pub use crate::output::Baseline;

/// `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub grid: SpringGrid,
    pub shard: Shard,
    /// FNV-1a 64 hash of `config` (hex), for a quick look.
    pub config_hash: String,
    /// The configuration every point shares, as TOML, normalized by [`canonical_config`].
    pub config: String,
    pub method: Method,
    pub rigid: Baseline,
}

impl Header {
    /// The first field in which `self` (found in `path`) and `other` (asked for) differ, so
    /// that a resume or a merge can refuse with a reason.
    pub fn check_same_sweep(
        &self,
        other: &Header,
        path: &Path,
        shard_too: bool,
    ) -> Result<(), StoreError> {
        let what = if self.grid != other.grid {
            Some(format!(
                "the grid ({:?} there, {:?} here)",
                self.grid, other.grid
            ))
        } else if shard_too && self.shard != other.shard {
            Some(format!(
                "the shard ({}/{} there, {}/{} here)",
                self.shard.index, self.shard.count, other.shard.index, other.shard.count
            ))
        } else if self.config != other.config {
            Some(format!(
                "the configuration (hash {} there, {} here)",
                self.config_hash, other.config_hash
            ))
        } else if self.method != other.method {
            Some(format!(
                "the method ({:?} there, {:?} here)",
                self.method, other.method
            ))
        } else {
            None
        };
        match what {
            Some(what) => Err(StoreError::Mismatch {
                path: path.display().to_string(),
                what,
            }),
            None => Ok(()),
        }
    }
}

/// The configuration shared by every point, with what varies per point or does not change
/// results removed: output directory, print level, warm-start directory; the spring fixed
/// with placeholder values (each point sets its own).
pub fn canonical_config(base: &RunConfig) -> RunConfig {
    let mut c = base.clone();
    c.out = PathBuf::new();
    c.solver.print_level = 0;
    c.guess.warm_start = None;
    c.spring.mode = crate::config::SpringMode::Fixed;
    c.spring.k_s = 0.0;
    c.spring.l_rest = 0.0;
    c
}

/// FNV-1a 64-bit hash (stable across builds and platforms, unlike `std`'s hasher).
pub fn fnv1a(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// One finished grid point: a row of `sweep.csv`. Energies in J, lengths in m, `B` in m/J,
/// `CVR` as a fraction; values of the best iterate also when it did not solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Grid index (row-major by `l_rest`).
    pub point: usize,
    pub k_s: f64,
    pub l_rest: f64,
    /// The solver's status of the accepted start.
    pub status: String,
    /// The solver's convergence test passed.
    pub solved: bool,
    /// The point counts: the solver converged (`solved`) and the independent checker finds
    /// every constraint within [`super::engine::FEASIBLE_TOL`]. The maps draw these points and
    /// mark the others as failed; a best iterate of an unconverged solve never counts, however
    /// small its violation (`max_violation` has it).
    pub feasible: bool,
    #[serde(rename = "D")]
    pub d: f64,
    #[serde(rename = "E_m")]
    pub e_m: f64,
    #[serde(rename = "E_s")]
    pub e_s: f64,
    #[serde(rename = "E_k")]
    pub e_k: f64,
    #[serde(rename = "B")]
    pub b: f64,
    #[serde(rename = "CVR")]
    pub cvr: f64,
    /// Iterations of the accepted start.
    pub iterations: usize,
    /// Iterations of every solve at this point (a failed warm start plus the fallback starts).
    pub total_iterations: usize,
    /// Wall time of the point (s).
    pub seconds: f64,
    /// Largest violation the independent checker found.
    pub max_violation: f64,
    /// Whether the accepted start was a warm start.
    pub warm_started: bool,
    /// The grid point whose solution was the warm start tried first (empty if none).
    pub warm_from: Option<usize>,
    /// The accepted start: `warm`, `static` or `random <seed>`.
    pub start: String,
}

impl Row {
    /// Whether the point counts (drawn on the maps, used as a warm start, not a failure):
    /// converged and confirmed by the checker. Rows written before `feasible` required
    /// convergence are read the same way.
    pub fn counts(&self) -> bool {
        self.solved && self.feasible
    }
}

/// Read `sweep.json`, if the directory has one.
pub fn read_header(dir: &Path) -> Result<Option<Header>, StoreError> {
    let path = dir.join(HEADER_FILE);
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| io(&path, e))?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| corrupt(&path, format!("not a sweep header: {e}")))
}

/// Write `sweep.json` (creating the directory).
pub fn write_header(dir: &Path, header: &Header) -> Result<(), StoreError> {
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let path = dir.join(HEADER_FILE);
    let text = serde_json::to_string_pretty(header).map_err(|e| io(&path, e))?;
    std::fs::write(&path, text).map_err(|e| io(&path, e))
}

/// Read the finished rows of `sweep.csv` (none if absent), checking each against the grid
/// and shard of `header`: every point in range, at its grid spring, and at most once.
/// A last line without its newline (a process stopped while writing it) is not a finished
/// row and is ignored; with `repair` it is also cut from the file, so appending resumes cleanly.
pub fn read_rows(dir: &Path, header: &Header, repair: bool) -> Result<Vec<Row>, StoreError> {
    let path = dir.join(RESULTS_FILE);
    if !path.exists() {
        return Ok(Vec::new());
    }
    let bytes = std::fs::read(&path).map_err(|e| io(&path, e))?;
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
    if repair && complete < bytes.len() {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(|e| io(&path, e))?;
        f.set_len(complete as u64).map_err(|e| io(&path, e))?;
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(&bytes[..complete]);
    let mut rows: Vec<Row> = Vec::new();
    let mut seen = BTreeMap::new();
    for (n, r) in reader.deserialize::<Row>().enumerate() {
        let mut row = r.map_err(|e| corrupt(&path, format!("row {}: {e}", n + 1)))?;
        if row.point >= header.grid.len() || !header.shard.contains(row.point) {
            return Err(corrupt(
                &path,
                format!(
                    "row {}: point {} is not in this sweep's grid/shard",
                    n + 1,
                    row.point
                ),
            ));
        }
        let p = header.grid.point(row.point);
        // Rows written before the grid's interior values were rounded to 12 significant
        // digits hold the unrounded ones: the same points, taken with the grid's values.
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-11 * a.abs().max(b.abs());
        if same(p.k_s, row.k_s) && same(p.l_rest, row.l_rest) {
            (row.k_s, row.l_rest) = (p.k_s, p.l_rest);
        } else {
            return Err(corrupt(
                &path,
                format!(
                    "row {}: point {} has spring ({}, {}), the grid has ({}, {})",
                    n + 1,
                    row.point,
                    row.k_s,
                    row.l_rest,
                    p.k_s,
                    p.l_rest
                ),
            ));
        }
        if let Some(first) = seen.insert(row.point, n + 1) {
            return Err(corrupt(
                &path,
                format!(
                    "point {} appears twice (rows {first} and {})",
                    row.point,
                    n + 1
                ),
            ));
        }
        rows.push(row);
    }
    Ok(rows)
}

/// Appends rows to `sweep.csv`, each written and flushed as one line.
pub struct RowWriter {
    path: PathBuf,
    writer: csv::Writer<std::fs::File>,
}

impl RowWriter {
    /// Open `dir/sweep.csv` for appending, writing the column names if the file is new or empty.
    pub fn open(dir: &Path) -> Result<RowWriter, StoreError> {
        let path = dir.join(RESULTS_FILE);
        let fresh = std::fs::metadata(&path).map_or(true, |m| m.len() == 0);
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| io(&path, e))?;
        let writer = csv::WriterBuilder::new()
            .has_headers(fresh)
            .from_writer(file);
        Ok(RowWriter { path, writer })
    }

    /// Append one row and flush it to the file.
    pub fn append(&mut self, row: &Row) -> Result<(), StoreError> {
        self.writer.serialize(row).map_err(|e| io(&self.path, e))?;
        // Flushes csv's buffer into the (unbuffered) file: the row is written when this returns.
        self.writer.flush().map_err(|e| io(&self.path, e))
    }
}

/// Write a whole `sweep.csv` (rows in the given order), replacing any existing one.
pub fn write_rows(dir: &Path, rows: &[Row]) -> Result<(), StoreError> {
    let path = dir.join(RESULTS_FILE);
    let mut w = csv::Writer::from_path(&path).map_err(|e| io(&path, e))?;
    for r in rows {
        w.serialize(r).map_err(|e| io(&path, e))?;
    }
    w.flush().map_err(|e| io(&path, e))?;
    let mut f = w.into_inner().map_err(|e| io(&path, e.to_string()))?;
    f.flush().map_err(|e| io(&path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::grid::Axis;

    fn header() -> Header {
        let config = crate::config::RunConfig::default().to_toml();
        Header {
            grid: SpringGrid {
                k_s: Axis::parse("k", "100:200:2").unwrap(),
                l_rest: Axis::parse("l", "0.7:0.8:2").unwrap(),
            },
            shard: Shard::ALL,
            config_hash: fnv1a(&config),
            config,
            method: Method {
                cold: false,
                rigid_model: "rigid".into(),
            },
            rigid: Baseline {
                model: "rigid".into(),
                status: "Solved".into(),
                solved: true,
                d: 4.0,
                iterations: 10,
                seconds: 1.0,
            },
        }
    }

    fn row(h: &Header, p: usize) -> Row {
        let pt = h.grid.point(p);
        Row {
            point: p,
            k_s: pt.k_s,
            l_rest: pt.l_rest,
            status: "Solved".into(),
            solved: true,
            feasible: true,
            d: 4.0 + 0.1 * p as f64 + 1e-13,
            e_m: 100.0 / 3.0,
            e_s: 1.5,
            e_k: 20.0,
            b: f64::NAN,
            cvr: 0.3,
            iterations: 12,
            total_iterations: 30,
            seconds: 0.25,
            max_violation: 1e-9,
            warm_started: p > 0,
            warm_from: if p > 0 { Some(p - 1) } else { None },
            start: if p > 0 {
                "warm".into()
            } else {
                "static".into()
            },
        }
    }

    #[test]
    fn only_converged_and_checked_points_count() {
        let h = header();
        let mut r = row(&h, 0);
        assert!(r.counts());
        // A feasible best iterate of an unconverged solve (as older sweeps recorded it).
        r.solved = false;
        r.status = "MaxIterations".into();
        assert!(!r.counts());
        // Converged but rejected by the checker.
        r.solved = true;
        r.feasible = false;
        assert!(!r.counts());
    }

    #[test]
    fn rows_round_trip_exactly_and_a_torn_last_line_is_cut() {
        let dir = std::env::temp_dir().join(format!("sj-store-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let h = header();
        write_header(&dir, &h).unwrap();
        assert_eq!(read_header(&dir).unwrap().unwrap(), h);
        let mut w = RowWriter::open(&dir).unwrap();
        w.append(&row(&h, 0)).unwrap();
        w.append(&row(&h, 2)).unwrap();
        drop(w);
        // A torn row, as if the process was killed mid-write.
        let path = dir.join(RESULTS_FILE);
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(b"1,200,0.7,Sol").unwrap();
        drop(f);
        let rows = read_rows(&dir, &h, true).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].d, row(&h, 0).d);
        assert_eq!(rows[1].e_m, 100.0 / 3.0);
        assert!(rows[1].b.is_nan());
        assert_eq!(rows[1].warm_from, Some(1));
        assert_eq!(rows[0].warm_from, None);
        let mut w = RowWriter::open(&dir).unwrap();
        w.append(&row(&h, 1)).unwrap();
        drop(w);
        let rows = read_rows(&dir, &h, false).unwrap();
        assert_eq!(
            rows.iter().map(|r| r.point).collect::<Vec<_>>(),
            vec![0, 2, 1]
        );
        // A duplicated point is refused.
        let mut w = RowWriter::open(&dir).unwrap();
        w.append(&row(&h, 1)).unwrap();
        drop(w);
        let e = read_rows(&dir, &h, false).unwrap_err();
        assert!(e.to_string().contains("appears twice"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A row written before the grid's interior values were rounded (0.6 + 0.4 · 4 / 20 =
    /// 0.6799999999999999 for the grid's 0.68) is the same point and is read with the
    /// grid's value; a spring that is really elsewhere is refused.
    #[test]
    fn rows_with_the_unrounded_grid_values_still_resume() {
        let dir = std::env::temp_dir().join(format!("sj-store-unrounded-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut h = header();
        h.grid.l_rest = Axis::parse("l", "0.6:1.0:21").unwrap();
        write_header(&dir, &h).unwrap();
        let p = 4 * h.grid.k_s.count;
        let mut old = row(&h, p);
        assert_eq!(old.l_rest.to_string(), "0.68");
        old.l_rest = 0.6 + (1.0 - 0.6) * 4.0 / 20.0;
        assert_eq!(old.l_rest.to_string(), "0.6799999999999999");
        let mut w = RowWriter::open(&dir).unwrap();
        w.append(&old).unwrap();
        drop(w);
        let rows = read_rows(&dir, &h, false).unwrap();
        assert_eq!(rows[0].l_rest, 0.68);
        let mut off = row(&h, p + 1);
        off.l_rest += 1e-6;
        let mut w = RowWriter::open(&dir).unwrap();
        w.append(&off).unwrap();
        drop(w);
        let e = read_rows(&dir, &h, false).unwrap_err();
        assert!(e.to_string().contains("the grid has"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_different_grid_or_config_is_named() {
        let a = header();
        let mut b = header();
        b.grid.k_s.count = 3;
        let e = a.check_same_sweep(&b, Path::new("d"), true).unwrap_err();
        assert!(e.to_string().contains("grid"), "{e}");
        let mut c = header();
        c.config = "x".into();
        let e = a.check_same_sweep(&c, Path::new("d"), true).unwrap_err();
        assert!(e.to_string().contains("configuration"), "{e}");
        a.check_same_sweep(&header(), Path::new("d"), true).unwrap();
    }

    #[test]
    fn canonical_config_ignores_output_and_spring_values() {
        let mut a = crate::config::RunConfig::default();
        let mut b = a.clone();
        a.out = "x".into();
        b.spring.k_s = 99.0;
        b.solver.print_level = 5;
        assert_eq!(canonical_config(&a), canonical_config(&b));
        b.limits.mu = 0.5;
        assert_ne!(canonical_config(&a), canonical_config(&b));
        assert_eq!(fnv1a(""), "cbf29ce484222325");
    }
}

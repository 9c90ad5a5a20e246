//! A plain-text file format for one symmetric KKT matrix, to reproduce a factorization
//! outside the run that produced it (written when `SPINEJUMP_DUMP_KKT` is set, see
//! `solver/README.md`).
//!
//! Format: the line `kkt <n> <m> <dim> <nnz>`, then `dim + 1` column pointers, `nnz` row
//! indices and `nnz` values (upper triangle, [`SymmetricPattern`] order), whitespace
//! separated; values in Rust's shortest round-trip notation, so reading gives the same bits.

use std::io::{BufWriter, Write};
use std::path::Path;

use super::SymmetricPattern;

/// A KKT matrix with `n` primal variables and `m` constraint rows (`dim = n + m`).
#[derive(Debug, Clone, PartialEq)]
pub struct KktDump {
    pub n: usize,
    pub m: usize,
    pub pattern: SymmetricPattern,
    pub values: Vec<f64>,
}

impl KktDump {
    /// Writes the matrix to `path` (overwriting it).
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let mut w = BufWriter::new(std::fs::File::create(path)?);
        let p = &self.pattern;
        writeln!(w, "kkt {} {} {} {}", self.n, self.m, p.dim, p.nnz())?;
        for v in &p.col_ptr {
            writeln!(w, "{v}")?;
        }
        for v in &p.row_idx {
            writeln!(w, "{v}")?;
        }
        for v in &self.values {
            writeln!(w, "{v:?}")?;
        }
        w.flush()
    }

    /// Reads a matrix written by [`KktDump::write`]; a malformed file is an
    /// `InvalidData` error saying what is wrong.
    pub fn read(path: &Path) -> std::io::Result<KktDump> {
        let bad =
            |what: &str| std::io::Error::new(std::io::ErrorKind::InvalidData, what.to_string());
        let text = std::fs::read_to_string(path)?;
        let mut tokens = text.split_ascii_whitespace();
        if tokens.next() != Some("kkt") {
            return Err(bad("missing the `kkt` header"));
        }
        let mut int = |what: &str| -> std::io::Result<usize> {
            tokens
                .next()
                .and_then(|t| t.parse().ok())
                .ok_or_else(|| bad(what))
        };
        let (n, m, dim, nnz) = (int("n")?, int("m")?, int("dim")?, int("nnz")?);
        let col_ptr = (0..=dim)
            .map(|_| int("column pointer"))
            .collect::<Result<Vec<_>, _>>()?;
        let row_idx = (0..nnz)
            .map(|_| int("row index"))
            .collect::<Result<Vec<_>, _>>()?;
        let values = tokens
            .take(nnz)
            .map(|t| t.parse::<f64>().map_err(|_| bad("value")))
            .collect::<Result<Vec<_>, _>>()?;
        if values.len() != nnz || n + m != dim || col_ptr[dim] != nnz {
            return Err(bad("inconsistent sizes"));
        }
        if row_idx.iter().any(|&r| r >= dim) || col_ptr.windows(2).any(|w| w[0] > w[1]) {
            return Err(bad("index out of range"));
        }
        Ok(KktDump {
            n,
            m,
            pattern: SymmetricPattern {
                dim,
                col_ptr,
                row_idx,
            },
            values,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_bit_exact_and_garbage_is_an_error() {
        let (pattern, _) = SymmetricPattern::from_entries(3, &[(0, 0), (0, 2), (1, 1), (2, 2)]);
        let values = vec![0.1 + 0.2, -1e-300, f64::MIN_POSITIVE, 1e300];
        let dump = KktDump {
            n: 2,
            m: 1,
            pattern,
            values,
        };
        let dir = std::env::temp_dir().join(format!("kkt-dump-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("kkt.txt");
        dump.write(&path).unwrap();
        assert_eq!(KktDump::read(&path).unwrap(), dump);
        std::fs::write(&path, "kkt 2 1 3 4\n0 1").unwrap();
        assert_eq!(
            KktDump::read(&path).unwrap_err().kind(),
            std::io::ErrorKind::InvalidData
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

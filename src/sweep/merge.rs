//! `spinejump sweep merge DIR... --out OUT`: join the directories of a sharded sweep into one.
//!
//! Every input must hold the same grid, configuration, method and number of shards, with the
//! same rigid baseline; no point may appear twice. The merged directory is a whole-grid sweep
//! (shard `0/1`), so running `spinejump sweep` on it with the same flags solves any points the
//! shards did not finish.

use super::engine::SweepReport;
use super::grid::Shard;
use super::store::{self, Header, StoreError};
use super::SweepError;
use crate::figures::Optimum;
use std::path::{Path, PathBuf};

/// Merge `inputs` into `out` (which must not be one of them), writing `out/sweep.json`,
/// `out/sweep.csv` (rows by point) and, if asked, the maps.
pub fn merge(
    inputs: &[PathBuf],
    out: &Path,
    optimum: Option<Optimum>,
    figures: bool,
) -> Result<SweepReport, SweepError> {
    if inputs.is_empty() {
        return Err(SweepError::Usage(
            "sweep merge: no directory to merge".into(),
        ));
    }
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    };
    if inputs.iter().any(|d| same(d, out)) {
        return Err(SweepError::Usage(format!(
            "sweep merge: the output {} is one of the inputs",
            out.display()
        )));
    }
    let mut first: Option<(PathBuf, Header)> = None;
    let mut shards = std::collections::BTreeMap::new();
    let mut rows = Vec::new();
    let mut owner = std::collections::BTreeMap::new();
    for dir in inputs {
        let h = store::read_header(dir)?.ok_or_else(|| {
            SweepError::Usage(format!(
                "{}: no {} (not a sweep directory)",
                dir.display(),
                store::HEADER_FILE
            ))
        })?;
        let path = dir.join(store::HEADER_FILE);
        if let Some((_, f)) = &first {
            h.check_same_sweep(f, &path, false)?;
            if h.shard.count != f.shard.count {
                return Err(StoreError::Mismatch {
                    path: path.display().to_string(),
                    what: format!(
                        "the number of shards ({} there, {} in the first input)",
                        h.shard.count, f.shard.count
                    ),
                }
                .into());
            }
            let (a, b) = (&h.rigid, &f.rigid);
            if a.solved != b.solved || (a.d - b.d).abs() > 1e-9 * b.d.abs().max(1.0) {
                return Err(StoreError::Mismatch {
                    path: path.display().to_string(),
                    what: format!(
                        "the rigid baseline (D = {} there, {} in the first input)",
                        a.d, b.d
                    ),
                }
                .into());
            }
        }
        if let Some(other) = shards.insert(h.shard.index, dir.clone()) {
            return Err(SweepError::Usage(format!(
                "sweep merge: {} and {} are both shard {}/{}",
                other.display(),
                dir.display(),
                h.shard.index,
                h.shard.count
            )));
        }
        for r in store::read_rows(dir, &h, false)? {
            if let Some(o) = owner.insert(r.point, dir.clone()) {
                return Err(SweepError::Usage(format!(
                    "sweep merge: point {} is in both {} and {}",
                    r.point,
                    o.display(),
                    dir.display()
                )));
            }
            rows.push(r);
        }
        if first.is_none() {
            first = Some((dir.clone(), h));
        }
    }
    let (_, f) = first.expect("at least one input");
    let header = Header {
        shard: Shard::ALL,
        ..f
    };
    rows.sort_by_key(|r| r.point);
    store::write_header(out, &header)?;
    store::write_rows(out, &rows)?;
    let mut report = SweepReport {
        header,
        rows,
        solved_now: 0,
        figures: Vec::new(),
        figure_note: None,
    };
    if figures {
        super::maps::draw_into(&mut report, out, optimum)?;
    }
    Ok(report)
}

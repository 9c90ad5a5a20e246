//! The sweep's grid of fixed springs `(k_s, l_rest)`, its `start:stop:count` syntax, and the
//! interleaved shards that spread it over several processes or nodes.

use serde::{Deserialize, Serialize};

/// Why a grid or a shard cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// `start:stop:count` could not be read.
    #[error("{flag}: {message} (expected start:stop:count, e.g. 50:240:20)")]
    Syntax { flag: String, message: String },
    /// The axis has no point.
    #[error("{flag}: the grid is empty (count = 0)")]
    Empty { flag: String },
    /// `--shard I/N` could not be read or is out of range.
    #[error("--shard: {0}")]
    Shard(String),
}

/// One axis: `count` evenly spaced values from `start` to `stop`, both included.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub start: f64,
    pub stop: f64,
    pub count: usize,
}

impl Axis {
    /// Parse `start:stop:count` for the flag named `flag` (used in errors).
    pub fn parse(flag: &str, text: &str) -> Result<Axis, GridError> {
        let syntax = |message: String| GridError::Syntax {
            flag: flag.to_string(),
            message,
        };
        let parts: Vec<&str> = text.split(':').map(str::trim).collect();
        if parts.len() != 3 {
            return Err(syntax(format!(
                "{text:?} has {} field(s), not 3",
                parts.len()
            )));
        }
        let number = |name: &str, p: &str| -> Result<f64, GridError> {
            match p.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(syntax(format!("{name} {p:?} is not a finite number"))),
            }
        };
        let start = number("start", parts[0])?;
        let stop = number("stop", parts[1])?;
        let count: usize = parts[2]
            .parse()
            .map_err(|_| syntax(format!("count {:?} is not a whole number", parts[2])))?;
        if count == 0 {
            return Err(GridError::Empty {
                flag: flag.to_string(),
            });
        }
        if count == 1 && start != stop {
            return Err(syntax(format!(
                "count 1 needs start = stop, got {start} and {stop}"
            )));
        }
        if count > 1 && start >= stop {
            return Err(syntax(format!(
                "start {start} must be below stop {stop} for {count} points"
            )));
        }
        Ok(Axis { start, stop, count })
    }

    /// The `i`-th value. The first and last are exactly `start` and `stop`; the others are
    /// the even spacing rounded to 12 significant digits, so that `0.6:1:21` has the values
    /// 0.62, 0.64, … that a reader expects in the CSV files and tables (the plain formula
    /// gives 0.6799999999999999 for 0.68).
    pub fn value(&self, i: usize) -> f64 {
        if self.count == 1 || i == 0 {
            self.start
        } else if i + 1 == self.count {
            self.stop
        } else {
            let x = self.start + (self.stop - self.start) * i as f64 / (self.count - 1) as f64;
            format!("{x:.11e}").parse().unwrap_or(x)
        }
    }

    /// All values, increasing.
    pub fn values(&self) -> Vec<f64> {
        (0..self.count).map(|i| self.value(i)).collect()
    }
}

/// The sweep's grid: stiffness `k_s` (N/m) by rest length `l_rest` (m). Point `p` is
/// `(k_s[p % nk], l_rest[p / nk])`, row-major by `l_rest` like [`crate::figures::Grid`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpringGrid {
    pub k_s: Axis,
    pub l_rest: Axis,
}

/// One grid point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Index in the grid (row-major by `l_rest`).
    pub index: usize,
    /// Column (`k_s`) and row (`l_rest`) indices.
    pub i: usize,
    pub j: usize,
    pub k_s: f64,
    pub l_rest: f64,
}

impl SpringGrid {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.k_s.count * self.l_rest.count
    }

    /// Whether the grid has no point (never, for parsed axes).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The point with index `index < len()`.
    pub fn point(&self, index: usize) -> Point {
        let (i, j) = (index % self.k_s.count, index / self.k_s.count);
        Point {
            index,
            i,
            j,
            k_s: self.k_s.value(i),
            l_rest: self.l_rest.value(j),
        }
    }

    /// The point whose solution warm-starts point `index`: its neighbour one `l_rest` step
    /// down in the same `k_s` column, or on the first `l_rest` row its neighbour one `k_s`
    /// step down; `None` for point 0. A tree rooted at point 0 whose columns hang off the
    /// first row: each point's source is fixed before any solve, so a sweep's results do not
    /// depend on which worker finishes first, and once a column's first point is solved the
    /// column can be solved beside the others.
    pub fn warm_parent(&self, index: usize) -> Option<usize> {
        let p = self.point(index);
        if p.j > 0 {
            Some(index - self.k_s.count)
        } else if p.i > 0 {
            Some(index - 1)
        } else {
            None
        }
    }

    /// Every point, by index.
    pub fn points(&self) -> Vec<Point> {
        (0..self.len()).map(|p| self.point(p)).collect()
    }

    /// The order in which a worker pool takes the points of `indices`: a snake through the
    /// grid (along `l_rest` in each `k_s` column, alternating direction), so that consecutive
    /// points are neighbours and each can be warm-started from one solved just before.
    pub fn snake_order(&self, indices: &[usize]) -> Vec<usize> {
        let mut v = indices.to_vec();
        let key = |p: usize| {
            let pt = self.point(p);
            let j = if pt.i & 1 == 0 {
                pt.j
            } else {
                self.l_rest.count - 1 - pt.j
            };
            (pt.i, j)
        };
        v.sort_by_key(|&p| key(p));
        v
    }
}

/// `--shard I/N`: the `I`-th (0-based) of `N` interleaved slices, the points with
/// `index % N == I`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// The whole grid.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parse `I/N` with `0 <= I < N`.
    pub fn parse(text: &str) -> Result<Shard, GridError> {
        let bad = |m: String| GridError::Shard(m);
        let (a, b) = text
            .split_once('/')
            .ok_or_else(|| bad(format!("expected I/N (e.g. 0/4), got {text:?}")))?;
        let index: usize = a
            .trim()
            .parse()
            .map_err(|_| bad(format!("I = {a:?} is not a whole number")))?;
        let count: usize = b
            .trim()
            .parse()
            .map_err(|_| bad(format!("N = {b:?} is not a whole number")))?;
        if count == 0 {
            return Err(bad("N must be at least 1".into()));
        }
        if index >= count {
            return Err(bad(format!(
                "I = {index} must be below N = {count} (shards are numbered 0..N-1)"
            )));
        }
        Ok(Shard { index, count })
    }

    /// Whether the point with grid index `p` belongs to this shard.
    pub fn contains(&self, p: usize) -> bool {
        p % self.count == self.index
    }

    /// This shard's point indices in `grid`.
    pub fn indices(&self, grid: &SpringGrid) -> Vec<usize> {
        (0..grid.len()).filter(|&p| self.contains(p)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The warm-start tree: every point but 0 has a one-step neighbour as its parent, and
    /// following parents from any point reaches point 0 (no cycle), through the first row.
    #[test]
    fn the_warm_start_tree_joins_one_step_neighbours_up_to_point_0() {
        let grid = SpringGrid {
            k_s: Axis::parse("--k", "50:240:4").unwrap(),
            l_rest: Axis::parse("--lrest", "0.6:1.0:3").unwrap(),
        };
        assert_eq!(grid.warm_parent(0), None);
        for q in 1..grid.len() {
            let (p, c) = (grid.point(q), grid.point(grid.warm_parent(q).unwrap()));
            assert_eq!(p.i.abs_diff(c.i) + p.j.abs_diff(c.j), 1, "{q}");
            assert!(c.j < p.j || (c.j == 0 && p.j == 0 && c.i + 1 == p.i), "{q}");
            let mut at = q;
            for _ in 0..grid.len() {
                match grid.warm_parent(at) {
                    Some(up) => at = up,
                    None => break,
                }
            }
            assert_eq!(at, 0);
        }
        // Point (2, 1) = index 6 comes from (2, 0) = 2, which comes from (1, 0) = 1.
        assert_eq!(grid.warm_parent(6), Some(2));
        assert_eq!(grid.warm_parent(2), Some(1));
    }

    #[test]
    fn axis_is_inclusive_and_evenly_spaced() {
        let a = Axis::parse("--k", "50:240:20").unwrap();
        let v = a.values();
        assert_eq!(v.len(), 20);
        assert_eq!((v[0], v[19]), (50.0, 240.0));
        assert!((v[1] - 60.0).abs() < 1e-12);
        let b = Axis::parse("--lrest", "0.6:1.0:21").unwrap();
        assert!((b.value(10) - 0.8).abs() < 1e-12);
        assert_eq!(Axis::parse("--k", "7:7:1").unwrap().values(), vec![7.0]);
    }

    /// The interior values print as the decimals of the spacing and stay within the 12th
    /// significant digit of the exact spacing, increasing.
    #[test]
    fn interior_values_are_the_decimals_a_reader_expects() {
        let a = Axis::parse("--lrest", "0.6:1.0:21").unwrap();
        let printed: Vec<String> = a.values().iter().map(|v| v.to_string()).collect();
        let expect: Vec<String> = (0..21)
            .map(|i| format!("{}", (60 + 2 * i) as f64 / 100.0))
            .collect();
        assert_eq!(printed, expect);
        for axis in ["0.6:1.0:21", "50:240:20", "1e-3:2.7:13", "-1:1:7"] {
            let a = Axis::parse("--x", axis).unwrap();
            let v = a.values();
            for (i, x) in v.iter().enumerate() {
                let exact = a.start + (a.stop - a.start) * i as f64 / (a.count - 1) as f64;
                assert!(
                    (x - exact).abs() <= 5e-12 * exact.abs(),
                    "{axis}: {x} vs {exact}"
                );
            }
            assert!(v.windows(2).all(|w| w[0] < w[1]), "{axis}: {v:?}");
        }
    }

    #[test]
    fn syntax_errors_name_the_flag() {
        for bad in [
            "50:240", "a:2:3", "1:2:x", "1:2:-3", "3:1:4", "1:2:1", "1:inf:3", "",
        ] {
            let e = Axis::parse("--k", bad).unwrap_err();
            assert!(matches!(e, GridError::Syntax { .. }), "{bad}: {e}");
            assert!(e.to_string().starts_with("--k"), "{e}");
        }
        let e = Axis::parse("--lrest", "0.6:1:0").unwrap_err();
        assert_eq!(
            e,
            GridError::Empty {
                flag: "--lrest".into()
            }
        );
    }

    #[test]
    fn points_are_row_major_by_rest_length() {
        let g = SpringGrid {
            k_s: Axis::parse("k", "1:3:3").unwrap(),
            l_rest: Axis::parse("l", "0.6:0.7:2").unwrap(),
        };
        let p = g.point(4);
        assert_eq!((p.i, p.j, p.k_s, p.l_rest), (1, 1, 2.0, 0.7));
        let order = g.snake_order(&(0..6).collect::<Vec<_>>());
        assert_eq!(order, vec![0, 3, 4, 1, 2, 5]);
    }

    #[test]
    fn shards_partition_the_grid() {
        let g = SpringGrid {
            k_s: Axis::parse("k", "1:5:5").unwrap(),
            l_rest: Axis::parse("l", "0.6:1:3").unwrap(),
        };
        let mut all: Vec<usize> = (0..3)
            .flat_map(|i| Shard { index: i, count: 3 }.indices(&g))
            .collect();
        all.sort();
        assert_eq!(all, (0..15).collect::<Vec<_>>());
        assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
        for bad in ["4/4", "1", "a/2", "0/0", "1/x"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}

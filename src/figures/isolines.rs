//! Iso-lines of a scalar field sampled on a rectilinear grid (marching squares), joined into
//! polylines.
//!
//! The field is `values[j * xs.len() + i]` at `(xs[i], ys[j])`; a `None` is a missing sample (a
//! failed solve) and every grid cell touching it is left without lines. Inside a cell the field
//! is taken as bilinear: a crossing on an edge is placed by linear interpolation between the
//! edge's two samples, and a saddle cell (opposite corners on the same side) is resolved by the
//! mean of its four corners. A sample counts as "above" when `value >= level`.
//!
//! Each crossing is identified by the grid edge it lies on, so the two cells sharing an edge
//! produce the same point, and segments join into polylines exactly (no floating-point
//! matching). A closed polyline repeats its first point at the end.

use std::collections::HashMap;

/// A grid edge: horizontal from node `(i, j)` to `(i + 1, j)`, or vertical from `(i, j)` to
/// `(i, j + 1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Edge {
    H(usize, usize),
    V(usize, usize),
}

/// The iso-lines `f = level` of the sampled field, as polylines of `(x, y)` points.
///
/// `xs` and `ys` must be increasing and `values.len() == xs.len() * ys.len()` (the caller
/// validates; a mismatch gives no lines rather than a panic).
pub fn isolines(
    xs: &[f64],
    ys: &[f64],
    values: &[Option<f64>],
    level: f64,
) -> Vec<Vec<(f64, f64)>> {
    let (nx, ny) = (xs.len(), ys.len());
    if nx < 2 || ny < 2 || values.len() != nx * ny || !level.is_finite() {
        return Vec::new();
    }
    let at = |i: usize, j: usize| values[j * nx + i];
    let mut segments: Vec<(Edge, Edge)> = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let (Some(a), Some(b), Some(c), Some(d)) =
                (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1))
            else {
                continue;
            };
            let up = |v: f64| v >= level;
            let (bottom, right, top, left) = (
                Edge::H(i, j),
                Edge::V(i + 1, j),
                Edge::H(i, j + 1),
                Edge::V(i, j),
            );
            let crossed: Vec<Edge> = [
                (bottom, up(a) != up(b)),
                (right, up(b) != up(c)),
                (top, up(d) != up(c)),
                (left, up(a) != up(d)),
            ]
            .into_iter()
            .filter_map(|(e, x)| x.then_some(e))
            .collect();
            match crossed.len() {
                2 => segments.push((crossed[0], crossed[1])),
                4 => {
                    // Saddle: a and c on one side, b and d on the other.
                    let centre = 0.25 * (a + b + c + d);
                    if up(centre) == up(a) {
                        // a and c connect through the centre: cut off corners b and d.
                        segments.push((bottom, right));
                        segments.push((top, left));
                    } else {
                        segments.push((bottom, left));
                        segments.push((right, top));
                    }
                }
                _ => {}
            }
        }
    }

    let point = |e: Edge| -> (f64, f64) {
        let ((i0, j0), (i1, j1)) = match e {
            Edge::H(i, j) => ((i, j), (i + 1, j)),
            Edge::V(i, j) => ((i, j), (i, j + 1)),
        };
        // Both endpoints exist: the edge belongs to a cell whose four corners do.
        let (v0, v1) = (at(i0, j0).unwrap_or(level), at(i1, j1).unwrap_or(level));
        let t = if v1 != v0 {
            ((level - v0) / (v1 - v0)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        (
            xs[i0] + t * (xs[i1] - xs[i0]),
            ys[j0] + t * (ys[j1] - ys[j0]),
        )
    };

    join(&segments)
        .into_iter()
        .map(|chain| chain.into_iter().map(point).collect())
        .collect()
}

/// Joins segments that share edges into chains: open chains first (started at an edge used
/// once), then closed loops (first edge repeated at the end).
fn join(segments: &[(Edge, Edge)]) -> Vec<Vec<Edge>> {
    let mut by_edge: HashMap<Edge, Vec<usize>> = HashMap::new();
    for (k, &(p, q)) in segments.iter().enumerate() {
        by_edge.entry(p).or_default().push(k);
        by_edge.entry(q).or_default().push(k);
    }
    let mut used = vec![false; segments.len()];
    let mut chains = Vec::new();

    let walk = |start_seg: usize, start_edge: Edge, used: &mut Vec<bool>| -> Vec<Edge> {
        let mut chain = vec![start_edge];
        let (mut seg, mut at) = (start_seg, start_edge);
        loop {
            used[seg] = true;
            let (p, q) = segments[seg];
            let next = if p == at { q } else { p };
            chain.push(next);
            at = next;
            match by_edge[&at].iter().copied().find(|&s| !used[s]) {
                Some(s) => seg = s,
                None => break,
            }
        }
        chain
    };

    // Open chains: start where an edge is used by one segment only (the boundary of the
    // sampled region, or next to a missing sample). Sorted for a deterministic output.
    let mut ends: Vec<(Edge, usize)> = by_edge
        .iter()
        .filter(|(_, segs)| segs.len() == 1)
        .map(|(e, segs)| (*e, segs[0]))
        .collect();
    ends.sort_by_key(|(e, _)| edge_order(*e));
    for (edge, seg) in ends {
        if !used[seg] {
            chains.push(walk(seg, edge, &mut used));
        }
    }
    // What is left are closed loops.
    for k in 0..segments.len() {
        if !used[k] {
            chains.push(walk(k, segments[k].0, &mut used));
        }
    }
    chains
}

fn edge_order(e: Edge) -> (usize, usize, u8) {
    match e {
        Edge::H(i, j) => (j, i, 0),
        Edge::V(i, j) => (j, i, 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(xs: &[f64], ys: &[f64], f: impl Fn(f64, f64) -> f64) -> Vec<Option<f64>> {
        let mut v = Vec::new();
        for &y in ys {
            for &x in xs {
                v.push(Some(f(x, y)));
            }
        }
        v
    }

    fn axis(n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()
    }

    #[test]
    fn a_plane_gives_one_exact_straight_line() {
        let (xs, ys) = (axis(11, 0.0, 1.0), axis(9, 0.0, 2.0));
        let v = sample(&xs, &ys, |x, y| 2.0 * x + y);
        let lines = isolines(&xs, &ys, &v, 1.3);
        assert_eq!(lines.len(), 1);
        let line = &lines[0];
        assert!(line.len() > 5);
        for &(x, y) in line {
            assert!(
                (2.0 * x + y - 1.3).abs() < 1e-12,
                "({x}, {y}) is off the line"
            );
        }
        // It runs from the bottom or left border to the top or right border.
        let (a, b) = (line[0], line[line.len() - 1]);
        assert_ne!(a, b);
    }

    #[test]
    fn a_bowl_gives_a_closed_loop_near_the_circle() {
        let (xs, ys) = (axis(41, -1.0, 1.0), axis(41, -1.0, 1.0));
        let v = sample(&xs, &ys, |x, y| x * x + y * y);
        let lines = isolines(&xs, &ys, &v, 0.36);
        assert_eq!(lines.len(), 1);
        let line = &lines[0];
        assert_eq!(
            line.first(),
            line.last(),
            "a closed loop repeats its first point"
        );
        for &(x, y) in line {
            let r = (x * x + y * y).sqrt();
            assert!((r - 0.6).abs() < 0.01, "radius {r}");
        }
        // Every grid cell the circle passes through contributes a segment.
        assert!(line.len() > 40);
    }

    #[test]
    fn missing_samples_remove_the_cells_around_them() {
        let (xs, ys) = (axis(11, 0.0, 1.0), axis(11, 0.0, 1.0));
        let mut v = sample(&xs, &ys, |x, _| x);
        // Knock out a node on the line x = 0.5 (column 5), row 5.
        v[5 * 11 + 5] = None;
        let lines = isolines(&xs, &ys, &v, 0.45);
        // The vertical line x = 0.45 passes through cells of column 4, which touch the missing
        // node at rows 4 and 5: the line splits in two.
        assert_eq!(lines.len(), 2);
        for line in &lines {
            for &(x, y) in line {
                assert!((x - 0.45).abs() < 1e-12);
                assert!(!(0.4..=0.6).contains(&y) || y == 0.4 || y == 0.6, "y = {y}");
            }
        }
    }

    #[test]
    fn a_level_outside_the_data_gives_nothing() {
        let (xs, ys) = (axis(5, 0.0, 1.0), axis(5, 0.0, 1.0));
        let v = sample(&xs, &ys, |x, y| x + y);
        assert!(isolines(&xs, &ys, &v, 5.0).is_empty());
        assert!(isolines(&xs, &ys, &v, -1.0).is_empty());
        assert!(isolines(&xs, &ys, &v[..3], 1.0).is_empty());
    }

    #[test]
    fn a_saddle_is_split_by_the_centre_value() {
        // f = x * y on [-1, 1]^2 with one cell: corners -1, 1, -1, 1 (a, b, c, d order is
        // (-1,-1)=1, (1,-1)=-1, (1,1)=1, (-1,1)=-1); centre 0.
        let (xs, ys) = (vec![-1.0, 1.0], vec![-1.0, 1.0]);
        let v = sample(&xs, &ys, |x, y| x * y + 0.1);
        // Level 0: centre 0.1 >= 0 is "up", like a = 1.1: a and c connect, b and d are cut off.
        let lines = isolines(&xs, &ys, &v, 0.0);
        assert_eq!(lines.len(), 2);
        for line in &lines {
            let mid = ((line[0].0 + line[1].0) / 2.0, (line[0].1 + line[1].1) / 2.0);
            // Each segment cuts off a corner where x * y < 0.
            assert!(mid.0 * mid.1 < 0.0, "segment midpoint {mid:?}");
        }
    }
}

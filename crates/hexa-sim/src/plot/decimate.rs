//! Drawings at the drawing's resolution: a path keeps only the points that move it by more than a
//! fraction of a pixel, a time series at most four samples per pixel column, and a cloud of
//! obstacle points becomes runs of occupied cells, one path element. All in pixels: what is
//! left out could not be seen. Linear in the input, so that a run of millions of steps draws as
//! fast as it is read.

/// The simplification tolerance a path starts with, px.
pub const PATH_TOL_PX: f64 = 0.25;

/// A polyline (pixels) simplified so that every dropped point lies within `tol_px` of the drawn
/// segment that replaces it. The first and last points are kept. Linear time: each segment grows
/// from its anchor while the directions that keep every point seen within the tolerance (a cone
/// narrowed at each point) still contain the direction to the next point, and while the path
/// does not turn back on itself (a point nearer the anchor than the farthest seen by more than
/// the tolerance ends the segment).
pub fn simplify(points: &[[f64; 2]], tol_px: f64) -> Vec<[f64; 2]> {
    let mut kept = Vec::new();
    simplify_indices(points, tol_px, &mut kept);
    kept.into_iter().map(|i| points[i]).collect()
}

/// [`simplify`], as the indices into `points` of the points kept (in order), appended to `out`.
pub fn simplify_indices(points: &[[f64; 2]], tol_px: f64, out: &mut Vec<usize>) {
    let Some(&first) = points.first() else {
        return;
    };
    out.push(0);
    if points.len() == 1 {
        return;
    }
    let tol = tol_px.max(1e-9);
    let mut anchor = first;
    // The cone of allowed directions, as angles from `dir0` (rad), and the farthest distance.
    let mut dir0: Option<[f64; 2]> = None;
    let (mut lo, mut hi) = (-std::f64::consts::PI, std::f64::consts::PI);
    let mut far = 0.0f64;
    let mut prev = 0;
    let mut i = 1;
    while i < points.len() {
        let q = points[i];
        let (dx, dy) = (q[0] - anchor[0], q[1] - anchor[1]);
        let r = (dx * dx + dy * dy).sqrt();
        let fits = r >= far - tol
            && (r <= tol || {
                let d0 = *dir0.get_or_insert([dx / r, dy / r]);
                let angle = (d0[0] * dy - d0[1] * dx).atan2(d0[0] * dx + d0[1] * dy);
                let inside = angle >= lo && angle <= hi;
                if inside {
                    let half = (tol / r).asin();
                    lo = lo.max(angle - half);
                    hi = hi.min(angle + half);
                }
                inside
            });
        if fits {
            far = far.max(r);
            prev = i;
            i += 1;
            continue;
        }
        // `q` leaves the cone: the segment ends at the point before it, which anchors the next.
        out.push(prev);
        anchor = points[prev];
        dir0 = None;
        lo = -std::f64::consts::PI;
        hi = std::f64::consts::PI;
        far = 0.0;
    }
    // By value, as the drawn points are: a path that ends where its last kept point is ends there.
    if out.last().map(|&k| points[k]) != Some(points[prev]) {
        out.push(prev);
    }
}

/// A series (pixels, x increasing in time) reduced to the first, lowest, highest and last
/// sample of each pixel column, in time order: what a line drawn through all samples covers.
pub fn columns(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    let mut i = 0;
    while i < points.len() {
        let col = points[i][0].floor();
        let start = i;
        let (mut lo, mut hi) = (start, start);
        while i < points.len() && points[i][0].floor() == col {
            if points[i][1] < points[lo][1] {
                lo = i;
            }
            if points[i][1] > points[hi][1] {
                hi = i;
            }
            i += 1;
        }
        let end = i - 1;
        let mut picked = [start, lo, hi, end];
        picked.sort_unstable();
        let mut last = usize::MAX;
        for k in picked {
            if k != last {
                out.push(points[k]);
                last = k;
            }
        }
    }
    out
}

/// Runs of occupied cells: points (pixels) within `[0, width] × [0, height]` marked in a grid of
/// `cell` px and read back row by row as (x of the first cell's centre, y of the row's centre,
/// length of the run, px). At most one run per two cells, whatever the number of points.
pub fn cell_runs(
    points: impl Iterator<Item = [f64; 2]>,
    size: [f64; 2],
    cell: f64,
) -> Vec<[f64; 3]> {
    let cols = ((size[0] / cell).ceil().max(1.0) as usize).min(100_000);
    let rows = ((size[1] / cell).ceil().max(1.0) as usize).min(100_000);
    let mut grid = vec![false; cols * rows];
    for p in points {
        if !(p[0] >= 0.0 && p[1] >= 0.0 && p[0] <= size[0] && p[1] <= size[1]) {
            continue;
        }
        let c = ((p[0] / cell) as usize).min(cols - 1);
        let r = ((p[1] / cell) as usize).min(rows - 1);
        grid[r * cols + c] = true;
    }
    let mut runs = Vec::new();
    for r in 0..rows {
        let row = &grid[r * cols..(r + 1) * cols];
        let mut c = 0;
        while c < cols {
            if !row[c] {
                c += 1;
                continue;
            }
            let start = c;
            while c < cols && row[c] {
                c += 1;
            }
            runs.push([
                (start as f64 + 0.5) * cell,
                (r as f64 + 0.5) * cell,
                (c - start - 1) as f64 * cell,
            ]);
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance from p to the segment a–b.
    fn seg(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (abx, aby) = (b[0] - a[0], b[1] - a[1]);
        let len2 = abx * abx + aby * aby;
        let t = if len2 > 0.0 {
            (((p[0] - a[0]) * abx + (p[1] - a[1]) * aby) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        ((p[0] - a[0] - t * abx).powi(2) + (p[1] - a[1] - t * aby).powi(2)).sqrt()
    }

    /// Every input point lies within the tolerance of the simplified polyline (plus a margin
    /// for the cone's boundary, 1e-9 px), and the ends are kept.
    fn check(points: &[[f64; 2]], tol: f64) -> usize {
        let s = simplify(points, tol);
        assert_eq!(s.first(), points.first());
        assert_eq!(s.last(), points.last());
        for p in points {
            let d = s
                .windows(2)
                .map(|w| seg(*p, w[0], w[1]))
                .fold(f64::INFINITY, f64::min)
                .min(if s.len() == 1 {
                    seg(*p, s[0], s[0])
                } else {
                    f64::INFINITY
                });
            assert!(d <= 3.0 * tol + 1e-9, "{p:?} is {d} px off");
        }
        s.len()
    }

    #[test]
    fn a_straight_line_keeps_its_ends_a_circle_its_shape() {
        let line: Vec<[f64; 2]> = (0..100_000).map(|i| [i as f64 * 0.01, 5.0]).collect();
        assert_eq!(check(&line, 0.25), 2);
        let circle: Vec<[f64; 2]> = (0..20_000)
            .map(|i| {
                let a = i as f64 * 0.001;
                [100.0 + 50.0 * a.cos(), 100.0 + 50.0 * a.sin()]
            })
            .collect();
        let n = check(&circle, 0.25);
        assert!(n < 200, "{n} points for three turns of a circle");
        // Back and forth along one line: the turn back is kept.
        let mut there_and_back: Vec<[f64; 2]> = (0..100).map(|i| [i as f64, 0.0]).collect();
        there_and_back.extend((0..100).rev().map(|i| [i as f64, 0.0]));
        let s = simplify(&there_and_back, 0.25);
        assert!(s.iter().any(|p| p[0] >= 98.0), "{s:?}");
        // Noise below the tolerance is dropped, above it kept.
        let noisy: Vec<[f64; 2]> = (0..1000)
            .map(|i| [i as f64 * 0.1, if i % 2 == 0 { 0.0 } else { 0.1 }])
            .collect();
        assert_eq!(check(&noisy, 0.25), 2);
        check(&noisy, 0.01);
        check(&[[1.0, 1.0], [1.0, 1.0], [1.0, 1.0]], 0.25);
        check(&[[1.0, 1.0]], 0.25);
    }

    #[test]
    fn columns_keep_the_extremes_of_each_pixel() {
        let pts: Vec<[f64; 2]> = (0..10_000)
            .map(|i| [i as f64 * 0.001, if i % 2 == 0 { -1.0 } else { 1.0 }])
            .collect();
        let c = columns(&pts);
        assert!(c.len() <= 4 * 10, "{}", c.len());
        assert!(c.iter().any(|p| p[1] == -1.0) && c.iter().any(|p| p[1] == 1.0));
        assert!(c.windows(2).all(|w| w[0][0] <= w[1][0]));
    }

    #[test]
    fn cell_runs_merge_a_row_into_one_run() {
        let row = (0..1000).map(|i| [i as f64 * 0.1, 10.0]);
        let runs = cell_runs(row, [200.0, 100.0], 2.0);
        assert_eq!(runs.len(), 1);
        assert!((runs[0][2] - 98.0).abs() < 1e-9, "{runs:?}");
        let outside = [[-1.0, 0.0], [f64::NAN, 1.0], [500.0, 1.0]];
        assert!(cell_runs(outside.into_iter(), [200.0, 100.0], 2.0).is_empty());
    }
}

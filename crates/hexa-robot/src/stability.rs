//! Static stability: the support polygon (convex hull of the stance feet's ground projections) and
//! the static stability margin, the signed distance from the CoG's projection to the polygon's
//! nearest edge (m, positive inside, negative outside). Allocation-free: at most six points.

use super::geometry::LEGS;
use nalgebra::Vector2;

#[inline]
fn cross(o: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// The convex hull, counter-clockwise, of `points[..n]` (n ≤ 6), written into a fixed array; returns
/// the number of hull vertices (collinear points dropped).
pub fn convex_hull(points: &[Vector2<f64>], out: &mut [Vector2<f64>; 2 * LEGS]) -> usize {
    let mut p = [Vector2::zeros(); LEGS];
    let n = points.len().min(LEGS);
    p[..n].copy_from_slice(&points[..n]);
    let p = &mut p[..n];
    p.sort_unstable_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    if n < 3 {
        out[..n].copy_from_slice(p);
        return n;
    }
    // Andrew's monotone chain.
    let mut k = 0;
    for &q in p.iter() {
        while k >= 2 && cross(out[k - 2], out[k - 1], q) <= 0.0 {
            k -= 1;
        }
        out[k] = q;
        k += 1;
    }
    let lower = k + 1;
    for &q in p.iter().rev().skip(1) {
        while k >= lower && cross(out[k - 2], out[k - 1], q) <= 0.0 {
            k -= 1;
        }
        out[k] = q;
        k += 1;
    }
    k - 1
}

fn segment_distance(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// The static stability margin of `cog` over the support polygon of `feet` (m): inside, the distance
/// to the nearest edge; outside (or with fewer than three non-collinear feet), minus the distance to
/// the polygon. With no foot at all it is −∞.
pub fn stability_margin(cog: Vector2<f64>, feet: &[Vector2<f64>]) -> f64 {
    let mut hull = [Vector2::zeros(); 2 * LEGS];
    let n = convex_hull(feet, &mut hull);
    match n {
        0 => f64::NEG_INFINITY,
        1 => -(cog - hull[0]).norm(),
        2 => -segment_distance(cog, hull[0], hull[1]),
        _ => {
            let mut inside = true;
            let mut edge_min = f64::INFINITY;
            let mut seg_min = f64::INFINITY;
            for i in 0..n {
                let (a, b) = (hull[i], hull[(i + 1) % n]);
                let len = (b - a).norm();
                let signed = cross(a, b, cog) / len; // > 0 on the inner (left) side
                inside &= signed > 0.0;
                edge_min = edge_min.min(signed);
                seg_min = seg_min.min(segment_distance(cog, a, b));
            }
            if inside {
                edge_min
            } else {
                -seg_min
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_margins() {
        let sq = [
            Vector2::new(0.0, 0.0),
            Vector2::new(1.0, 0.0),
            Vector2::new(1.0, 1.0),
            Vector2::new(0.0, 1.0),
            Vector2::new(0.5, 0.5),
        ];
        assert!((stability_margin(Vector2::new(0.5, 0.4), &sq) - 0.4).abs() < 1e-15);
        assert!((stability_margin(Vector2::new(2.0, 0.5), &sq) + 1.0).abs() < 1e-15);
        assert!((stability_margin(Vector2::new(0.5, 2.0), &sq[..2]) + 2.0).abs() < 1e-15);
    }
}

//! Polyline geometry for the loaders: lengths, slices, centre lines,
//! projections and normal-line intersections.

/// Euclidean distance.
pub(crate) fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

/// Cumulative arc length at each vertex (`cum[0] = 0`).
pub(crate) fn cumulative(p: &[[f64; 2]]) -> Vec<f64> {
    let mut cum = Vec::with_capacity(p.len());
    let mut acc = 0.0;
    cum.push(0.0);
    for w in p.windows(2) {
        acc += dist(w[0], w[1]);
        cum.push(acc);
    }
    cum
}

/// Length of a polyline.
pub(crate) fn length(p: &[[f64; 2]]) -> f64 {
    p.windows(2).map(|w| dist(w[0], w[1])).sum()
}

/// Point at arc length `s` (clamped to the polyline).
pub(crate) fn point_at(p: &[[f64; 2]], cum: &[f64], s: f64) -> [f64; 2] {
    match p.len() {
        0 => [0.0, 0.0],
        1 => p[0],
        n => {
            let i = cum.partition_point(|&c| c <= s).clamp(1, n - 1);
            let seg = cum[i] - cum[i - 1];
            let t = if seg > 0.0 {
                ((s - cum[i - 1]) / seg).clamp(0.0, 1.0)
            } else {
                0.0
            };
            lerp(p[i - 1], p[i], t)
        }
    }
}

/// Linear interpolation.
pub(crate) fn lerp(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// The part of `p` between arc lengths `s0 < s1` (end points interpolated).
pub(crate) fn slice(p: &[[f64; 2]], s0: f64, s1: f64) -> Vec<[f64; 2]> {
    let cum = cumulative(p);
    let mut out = vec![point_at(p, &cum, s0)];
    for (q, &c) in p.iter().zip(&cum) {
        if c > s0 && c < s1 {
            out.push(*q);
        }
    }
    out.push(point_at(p, &cum, s1));
    out
}

/// `n ≥ 2` points evenly spaced by arc length along `p`.
pub(crate) fn resample_n(p: &[[f64; 2]], n: usize) -> Vec<[f64; 2]> {
    let cum = cumulative(p);
    let total = cum.last().copied().unwrap_or(0.0);
    (0..n)
        .map(|i| point_at(p, &cum, total * i as f64 / (n - 1).max(1) as f64))
        .collect()
}

/// Centre line of a lanelet: midpoints of paired bound vertices; bounds of
/// unequal vertex counts are first resampled to the larger count.
pub(crate) fn centre_line(left: &[[f64; 2]], right: &[[f64; 2]]) -> Vec<[f64; 2]> {
    if left.len() == right.len() {
        return left
            .iter()
            .zip(right)
            .map(|(a, b)| lerp(*a, *b, 0.5))
            .collect();
    }
    let n = left.len().max(right.len());
    let (l, r) = (resample_n(left, n), resample_n(right, n));
    l.iter().zip(&r).map(|(a, b)| lerp(*a, *b, 0.5)).collect()
}

/// Closest point of a polyline to `q`: `(arc length, distance)`.
pub(crate) fn project(p: &[[f64; 2]], q: [f64; 2]) -> (f64, f64) {
    if p.len() < 2 {
        return (0.0, p.first().map_or(f64::INFINITY, |a| dist(*a, q)));
    }
    let mut best = (0.0, f64::INFINITY);
    let mut acc = 0.0;
    for w in p.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let l2 = d[0] * d[0] + d[1] * d[1];
        let t = if l2 > 0.0 {
            (((q[0] - a[0]) * d[0] + (q[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let e = dist(lerp(a, b, t), q);
        let l = l2.sqrt();
        if e < best.1 {
            best = (acc + t * l, e);
        }
        acc += l;
    }
    best
}

/// Heading of the polyline at arc length `s` (of the segment holding it).
pub(crate) fn heading_at(p: &[[f64; 2]], s: f64) -> f64 {
    if p.len() < 2 {
        return 0.0;
    }
    let cum = cumulative(p);
    let i = cum.partition_point(|&c| c <= s).clamp(1, p.len() - 1);
    (p[i][1] - p[i - 1][1]).atan2(p[i][0] - p[i - 1][0])
}

/// Distance from `q` to the boundary of a closed polygon.
pub(crate) fn dist_to_boundary(poly: &[[f64; 2]], q: [f64; 2]) -> f64 {
    let mut closed = poly.to_vec();
    if let Some(first) = poly.first() {
        closed.push(*first);
    }
    project(&closed, q).1
}

/// Area centroid of a simple polygon (vertex mean if it is degenerate).
pub(crate) fn centroid(poly: &[[f64; 2]]) -> [f64; 2] {
    let n = poly.len();
    if n == 0 {
        return [0.0, 0.0];
    }
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let cross = p[0] * q[1] - q[0] * p[1];
        a += cross;
        cx += (p[0] + q[0]) * cross;
        cy += (p[1] + q[1]) * cross;
    }
    if a.abs() > 1e-12 {
        [cx / (3.0 * a), cy / (3.0 * a)]
    } else {
        let m = poly
            .iter()
            .fold([0.0, 0.0], |acc, p| [acc[0] + p[0], acc[1] + p[1]]);
        [m[0] / n as f64, m[1] / n as f64]
    }
}

/// Signed parameters `t` at which the line `o + t·n` crosses the polyline `p`.
pub(crate) fn line_hits(p: &[[f64; 2]], o: [f64; 2], n: [f64; 2]) -> Vec<f64> {
    const EPS: f64 = 1e-9;
    let mut hits = Vec::new();
    for w in p.windows(2) {
        let (a, b) = (w[0], w[1]);
        let e = [b[0] - a[0], b[1] - a[1]];
        // o + t n = a + u e  →  t n − u e = a − o
        let den = n[0] * (-e[1]) - n[1] * (-e[0]);
        if den.abs() < 1e-12 {
            continue;
        }
        let r = [a[0] - o[0], a[1] - o[1]];
        let t = (r[0] * (-e[1]) - r[1] * (-e[0])) / den;
        let u = (n[0] * r[1] - n[1] * r[0]) / den;
        if (-EPS..=1.0 + EPS).contains(&u) {
            hits.push(t);
        }
    }
    hits
}

/// Drops points closer than `tol` to the previously kept one (the last
/// point is kept, replacing a near-duplicate before it).
pub(crate) fn dedup_near(points: &[[f64; 2]], tol: f64) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        match out.last() {
            Some(q) if dist(*p, *q) < tol => {
                if i + 1 == points.len() && out.len() > 1 {
                    let k = out.len() - 1;
                    out[k] = *p;
                }
            }
            _ => out.push(*p),
        }
    }
    out
}

/// The first pair of non-adjacent segments `(i, j)`, `i < j`, of an open
/// polyline that properly cross (segment `i` runs from point `i` to
/// `i + 1`; each segment's end points lie strictly on both sides of the
/// other's line), or `None`. Touching and collinear overlaps are not
/// crossings: repeated points in real bounds make adjacent-but-one segments
/// touch. O(n²) in the points; bounds are short.
pub(crate) fn self_crossing(p: &[[f64; 2]]) -> Option<(usize, usize)> {
    fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    }
    let n = p.len();
    for i in 0..n.saturating_sub(1) {
        for j in i + 2..n - 1 {
            let (a, b, c, d) = (p[i], p[i + 1], p[j], p[j + 1]);
            if orient(a, b, c) * orient(a, b, d) < 0.0 && orient(c, d, a) * orient(c, d, b) < 0.0 {
                return Some((i, j));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn slice_and_project_agree() {
        let p = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]];
        assert_relative_eq!(length(&p), 20.0);
        let s = slice(&p, 5.0, 15.0);
        assert_eq!(s, vec![[5.0, 0.0], [10.0, 0.0], [10.0, 5.0]]);
        let (sq, d) = project(&p, [11.0, 3.0]);
        assert_relative_eq!(sq, 13.0);
        assert_relative_eq!(d, 1.0);
        assert_relative_eq!(heading_at(&p, 12.0), std::f64::consts::FRAC_PI_2);
    }

    #[test]
    fn centre_of_unequal_bounds() {
        let l = [[0.0, 1.0], [10.0, 1.0]];
        let r = [[0.0, -1.0], [5.0, -1.0], [10.0, -1.0]];
        let c = centre_line(&l, &r);
        assert_eq!(c.len(), 3);
        assert_relative_eq!(c[1][0], 5.0);
        assert_relative_eq!(c[1][1], 0.0);
    }

    #[test]
    fn normal_line_hits_segments() {
        let bound = [[0.0, 2.0], [10.0, 2.0]];
        let t = line_hits(&bound, [5.0, 0.0], [0.0, 1.0]);
        assert_eq!(t.len(), 1);
        assert_relative_eq!(t[0], 2.0);
        assert!(line_hits(&bound, [15.0, 0.0], [0.0, 1.0]).is_empty());
    }

    #[test]
    fn centroid_of_square_and_degenerate() {
        let sq = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        assert_relative_eq!(centroid(&sq)[0], 1.0);
        let line = [[0.0, 0.0], [2.0, 0.0]];
        assert_relative_eq!(centroid(&line)[0], 1.0);
        assert_relative_eq!(dist_to_boundary(&sq, [1.0, 0.5]), 0.5);
    }

    #[test]
    fn dedup_keeps_the_last_point() {
        let p = [[0.0, 0.0], [0.01, 0.0], [1.0, 0.0], [1.001, 0.0]];
        assert_eq!(dedup_near(&p, 0.05), vec![[0.0, 0.0], [1.001, 0.0]]);
    }

    #[test]
    fn self_crossing_finds_a_loop_but_not_touching_or_repeated_points() {
        let looped = [[0.0, 0.0], [10.0, 0.0], [5.0, -1.0], [5.0, 1.0]];
        assert_eq!(self_crossing(&looped), Some((0, 2)));
        let repeated = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert_eq!(self_crossing(&repeated), None);
        let zigzag = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0]];
        assert_eq!(self_crossing(&zigzag), None);
        assert_eq!(self_crossing(&[[0.0, 0.0]]), None);
        assert_eq!(self_crossing(&[]), None);
    }
}

//! Floor footprints: convex hull, area, extent and containment of body-frame polygons.
//!
//! A footprint is a convex polygon, counter-clockwise, as `[x, y]` pairs in
//! metres in the body frame (x forward, y left).

use parry2d_f64::math::Vector;
use parry2d_f64::shape::ConvexPolygon;

use crate::{Error, Result};

/// Smallest footprint area accepted, m² (a millimetre square is 1e-6 m²).
pub const MIN_AREA: f64 = 1e-9;

/// The convex hull of `points`, counter-clockwise (parry2d's
/// `convex_hull`), or `None` when a point is not finite,
/// fewer than three points are distinct, or the hull's area is below
/// [`MIN_AREA`].
#[must_use]
pub fn convex_hull(points: &[[f64; 2]]) -> Option<Vec<[f64; 2]>> {
    hull_report(points).0
}

/// Signed area of a polygon by the shoelace formula, m²: positive when the
/// vertices run counter-clockwise,
///
/// $$ A = \tfrac12 \sum_{i} (x_{i} y_{i+1} - x_{i+1} y_{i}). $$
#[must_use]
pub fn area(polygon: &[[f64; 2]]) -> f64 {
    let n = polygon.len();
    let mut twice = 0.0;
    for i in 0..n {
        let [x0, y0] = polygon[i];
        let [x1, y1] = polygon[(i + 1) % n];
        twice += x0 * y1 - x1 * y0;
    }
    0.5 * twice
}

/// Whether `p` lies inside (or within `tol` metres outside) the convex,
/// counter-clockwise `polygon`.
#[must_use]
pub fn contains(polygon: &[[f64; 2]], p: [f64; 2], tol: f64) -> bool {
    let n = polygon.len();
    if n < 3 {
        return false;
    }
    (0..n).all(|i| {
        let [ax, ay] = polygon[i];
        let [bx, by] = polygon[(i + 1) % n];
        let (ex, ey) = (bx - ax, by - ay);
        let len = ex.hypot(ey);
        // cross(e, p − a) / |e| is the signed distance to the left of the edge.
        len == 0.0 || (ex * (p[1] - ay) - ey * (p[0] - ax)) >= -tol * len
    })
}

/// The rectangle `length × width` centred at the origin, counter-clockwise
/// from the rear right corner.
#[must_use]
pub fn rectangle(length: f64, width: f64) -> Vec<[f64; 2]> {
    let (hl, hw) = (0.5 * length, 0.5 * width);
    vec![[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]]
}

/// `(length, width)`: the extent of `polygon` along x and y, m.
#[must_use]
pub fn extent(polygon: &[[f64; 2]]) -> (f64, f64) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in polygon {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if polygon.is_empty() {
        (0.0, 0.0)
    } else {
        (hi[0] - lo[0], hi[1] - lo[1])
    }
}

/// `polygon` as a parry2d convex shape with exactly these vertices, `None`
/// unless [`is_convex_ccw`].
#[must_use]
pub fn to_convex_polygon(polygon: &[[f64; 2]]) -> Option<ConvexPolygon> {
    if !is_convex_ccw(polygon) {
        return None;
    }
    ConvexPolygon::from_convex_polyline_unmodified(
        polygon.iter().map(|&[x, y]| Vector::new(x, y)).collect(),
    )
}

/// [`convex_hull`], or [`Error::DegenerateFootprint`] naming `file`.
pub(crate) fn hull_or_error(points: &[[f64; 2]], file: &str) -> Result<Vec<[f64; 2]>> {
    match hull_report(points) {
        (Some(hull), _, _) => Ok(hull),
        (None, distinct_points, area) => Err(Error::DegenerateFootprint {
            file: file.to_owned(),
            distinct_points,
            area,
        }),
    }
}

/// The hull (if proper), the number of distinct finite points and the
/// hull's area.
fn hull_report(points: &[[f64; 2]]) -> (Option<Vec<[f64; 2]>>, usize, f64) {
    let mut distinct: Vec<[f64; 2]> = points
        .iter()
        .copied()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        // `+ 0.0` turns −0.0 into 0.0 so equal points sort next to each other.
        .map(|[x, y]| [x + 0.0, y + 0.0])
        .collect();
    let all_finite = distinct.len() == points.len();
    distinct.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    distinct.dedup_by(|a, b| a[0].total_cmp(&b[0]).is_eq() && a[1].total_cmp(&b[1]).is_eq());
    let n = distinct.len();
    if n < 3 {
        return (None, n, 0.0);
    }
    // A hull inside a bounding box smaller than MIN_AREA is degenerate
    // anyway; parry's hull indexes out of bounds on such (near-collinear,
    // subnormal) input, found by `hull_never_panics_on_any_floats`.
    let (lo, hi) = distinct.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        },
    );
    if (hi[0] - lo[0]) * (hi[1] - lo[1]) < MIN_AREA {
        return (None, n, 0.0);
    }
    // parry's hull asserts at least two distinct finite points: ensured above.
    let vectors: Vec<Vector> = distinct.iter().map(|&[x, y]| Vector::new(x, y)).collect();
    // The hull is used as parry returns it: `ConvexPolygon::from_convex_polyline`
    // would also drop nearly collinear vertices (normals within √ε), which
    // can leave input points up to ~0.1 mm outside.
    // Other degenerate sets (collinear along a diagonal) may still trip it:
    // a panic there is a refused footprint, never a crash of the loader.
    let Ok(raw) = std::panic::catch_unwind(|| parry2d_f64::transformation::convex_hull(&vectors))
    else {
        return (None, n, 0.0);
    };
    let hull: Vec<[f64; 2]> = raw.iter().map(|v| [v.x, v.y]).collect();
    let a = area(&hull);
    if all_finite && hull.len() >= 3 && a >= MIN_AREA {
        (Some(hull), n, a)
    } else {
        (None, n, a)
    }
}

/// Whether `polygon` is a proper footprint: at least 3 finite vertices,
/// counter-clockwise, convex (every vertex on or left of every edge, within
/// `1e-9` m) and of area at least [`MIN_AREA`].
#[must_use]
pub fn is_convex_ccw(polygon: &[[f64; 2]]) -> bool {
    polygon.len() >= 3
        && polygon.iter().flatten().all(|c| c.is_finite())
        && area(polygon) >= MIN_AREA
        && polygon.iter().all(|p| contains(polygon, *p, 1e-9))
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    use super::*;

    #[test]
    fn hull_of_square_with_interior_points_is_the_square() {
        let pts = [
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.5],
            [0.5, 0.0],
        ];
        let hull = convex_hull(&pts).expect("square");
        assert_eq!(hull.len(), 4);
        assert_relative_eq!(area(&hull), 1.0, epsilon = 1e-12);
        assert_eq!(extent(&hull), (1.0, 1.0));
    }

    #[test]
    fn degenerate_inputs_give_none() {
        assert!(convex_hull(&[]).is_none());
        assert!(convex_hull(&[[0.0, 0.0], [1.0, 0.0]]).is_none());
        assert!(convex_hull(&[[0.0, 0.0]; 5]).is_none());
        assert!(convex_hull(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).is_none());
        assert!(convex_hull(&[[0.0, 0.0], [1.0, 0.0], [f64::NAN, 1.0]]).is_none());
        assert!(convex_hull(&[[0.0, 0.0], [1.0, 0.0], [0.0, f64::INFINITY]]).is_none());
        match hull_or_error(&[[0.0, 0.0], [1.0, 1.0]], "f.toml") {
            Err(Error::DegenerateFootprint {
                distinct_points: 2, ..
            }) => {}
            other => panic!("{other:?}"),
        }
    }

    /// parry's `from_convex_polyline` dropped the vertex 55 µm outside the
    /// far edge, leaving it outside the "hull" (found by proptest).
    #[test]
    fn hull_keeps_nearly_collinear_vertices() {
        let pts = [
            [8.746990430512872, -2.7040296209513075],
            [8.594125275774328, 4.077893676142523],
            [8.886964823070235, -8.918740880950933],
            [0.0, 0.0],
        ];
        let hull = convex_hull(&pts).expect("triangle-ish");
        assert_eq!(hull.len(), 4);
        assert!(pts.iter().all(|p| contains(&hull, *p, 1e-12)));
        assert!(to_convex_polygon(&hull).is_some());
    }

    #[test]
    fn rectangle_is_ccw_and_centred() {
        let r = rectangle(4.508, 1.61);
        assert_relative_eq!(area(&r), 4.508 * 1.61, epsilon = 1e-12);
        assert!(contains(&r, [0.0, 0.0], 0.0));
        assert!(!contains(&r, [2.3, 0.0], 0.0));
        assert!(to_convex_polygon(&r).is_some());
    }

    proptest! {
        #[test]
        fn hull_contains_its_input_and_is_ccw(
            pts in prop::collection::vec((-10.0..10.0f64, -10.0..10.0f64), 3..60)
        ) {
            let pts: Vec<[f64; 2]> = pts.into_iter().map(|(x, y)| [x, y]).collect();
            if let Some(hull) = convex_hull(&pts) {
                prop_assert!(is_convex_ccw(&hull));
                for p in &pts {
                    prop_assert!(contains(&hull, *p, 1e-9), "{p:?} outside {hull:?}");
                }
            }
        }

        #[test]
        fn hull_never_panics_on_any_floats(
            pts in prop::collection::vec((any::<f64>(), any::<f64>()), 0..20)
        ) {
            let pts: Vec<[f64; 2]> = pts.into_iter().map(|(x, y)| [x, y]).collect();
            let _ = convex_hull(&pts);
        }
    }
}

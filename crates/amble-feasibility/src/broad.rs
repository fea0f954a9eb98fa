//! Broad phase over the agents: which obstacles can come near the
//! candidates at all over the horizon, decided once per cycle from each
//! obstacle's motion bounds, before any per-step or per-sample work.
//!
//! An obstacle's *motion box* over `[t0, t1]` is the axis-aligned box of its
//! reference point over that window, grown by its bounding radius
//! ([`Obstacle::bounding_radius`]). Trajectories interpolate linearly
//! between samples ([`Obstacle::state_at`]), so the box of the positions at
//! the window's ends and at the samples inside it holds every position in
//! between: the box is exact, not an estimate from a speed bound. Any of the
//! obstacle's shapes at any instant of the window lies inside it. An
//! obstacle whose motion box misses a region therefore never meets it in
//! the window, and leaving it out changes nothing that is computed inside
//! that region ([`agents_near`]).
//!
//! [`SweptRegion`] is the candidates' side: the box of every candidate
//! sample of a batch (its swept region over the horizon) and the box of the
//! samples at each grid step.

use amble_sampling::CandidateBatch;
use amble_world::{Motion, Obstacle, World};
use parry2d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry2d_f64::math::Vector;

use crate::collision::Region;

/// Relative slack on a motion box: rounding of the interpolation and of
/// parry's boxes stays far below it.
const SLACK: f64 = 1e-9;

/// The motion box of `o` over `[t0, t1]` (module docs), or `None` if the
/// obstacle is not present at any instant of the window (or the window is
/// empty or not finite).
#[must_use]
pub fn motion_box(o: &Obstacle, t0: f64, t1: f64) -> Option<Aabb> {
    if !(t0.is_finite() && t1.is_finite() && t0 <= t1) {
        return None;
    }
    let mut b = Aabb::new_invalid();
    let mut add = |x: f64, y: f64| b.take_point(Vector::new(x, y));
    match &o.motion {
        Motion::Static(p) => add(p.x, p.y),
        Motion::Trajectory(samples) => {
            let (first, last) = (samples.first()?, samples.last()?);
            // the instants at which `state_at` answers: [first − ε, last + ε]
            const EPS: f64 = 1e-9;
            let (ta, tb) = (t0.max(first.t - EPS), t1.min(last.t + EPS));
            if ta > tb {
                return None;
            }
            for t in [ta, tb] {
                let st = o.state_at(t)?;
                add(st.pose.x, st.pose.y);
            }
            let i0 = samples.partition_point(|p| p.t <= ta);
            for p in samples[i0..].iter().take_while(|p| p.t < tb) {
                add(p.pose.x, p.pose.y);
            }
        }
    }
    let scale = [b.mins.x, b.mins.y, b.maxs.x, b.maxs.y]
        .iter()
        .fold(1.0_f64, |m, v| m.max(v.abs()));
    let grow = o.bounding_radius() + SLACK * scale;
    (b.mins.x <= b.maxs.x && grow.is_finite()).then(|| b.loosened(grow))
}

/// Writes into `out` the indices (into `world.obstacles`, ascending) of the
/// obstacles whose motion box over `[t0, t1]` meets `region`: the only
/// ones that can be inside `region` at an instant of the window. Each
/// obstacle costs one binary search and its samples inside the window.
pub fn agents_near(world: &World, t0: f64, t1: f64, region: &Region, out: &mut Vec<usize>) {
    out.clear();
    // one warm-up cycle reserves for every obstacle: no later cycle grows it
    out.reserve(world.obstacles.len());
    let r = Aabb::new(
        Vector::new(region.min[0], region.min[1]),
        Vector::new(region.max[0], region.max[1]),
    );
    for (i, o) in world.obstacles.iter().enumerate() {
        if motion_box(o, t0, t1).is_some_and(|b| b.intersects(&r)) {
            out.push(i);
        }
    }
}

/// [`agents_near`] over the square of half side `radius` around `centre`:
/// every obstacle that can come within `radius` (plus its own bounding
/// radius) of `centre` in `[t0, t1]` is listed, so a filter "within
/// `radius + r` of `centre` at `t`" applied to the listed ones gives the
/// same obstacles as applied to all.
pub fn agents_within(
    world: &World,
    t0: f64,
    t1: f64,
    centre: [f64; 2],
    radius: f64,
    out: &mut Vec<usize>,
) {
    let region = Region {
        min: [centre[0] - radius, centre[1] - radius],
        max: [centre[0] + radius, centre[1] + radius],
    };
    agents_near(world, t0, t1, &region, out);
}

/// The region a batch's candidates sweep: the box of every converted
/// candidate's Cartesian samples, and per grid step `k` the box of the
/// samples at `k`. Reused across cycles (no allocation once grown).
#[derive(Debug, Clone, Default)]
pub struct SweptRegion {
    whole: Option<Region>,
    /// Per step `[x_min, y_min, x_max, y_max]` (inverted when no sample).
    steps: Vec<[f64; 4]>,
}

impl SweptRegion {
    /// Recomputes the boxes from `batch` (converted candidates only;
    /// non-finite samples are skipped).
    pub fn build(&mut self, batch: &CandidateBatch) {
        let n = batch.samples;
        self.steps.clear();
        self.steps.resize(
            n,
            [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ],
        );
        for c in (0..batch.len()).filter(|&c| batch.converted[c]) {
            let row = batch.row(c);
            for (k, i) in row.enumerate().take(n) {
                let (x, y) = (batch.x[i], batch.y[i]);
                if !(x.is_finite() && y.is_finite()) {
                    continue;
                }
                let b = &mut self.steps[k];
                b[0] = b[0].min(x);
                b[1] = b[1].min(y);
                b[2] = b[2].max(x);
                b[3] = b[3].max(y);
            }
        }
        let mut whole: Option<Region> = None;
        for b in self.steps.iter().filter(|b| b[0] <= b[2]) {
            let w = whole.get_or_insert(Region {
                min: [b[0], b[1]],
                max: [b[2], b[3]],
            });
            w.min = [w.min[0].min(b[0]), w.min[1].min(b[1])];
            w.max = [w.max[0].max(b[2]), w.max[1].max(b[3])];
        }
        self.whole = whole;
    }

    /// The box of every sample grown by `pad` on each side; `None` without
    /// a converted candidate.
    #[must_use]
    pub fn padded(&self, pad: f64) -> Option<Region> {
        self.whole.map(|r| Region {
            min: [r.min[0] - pad, r.min[1] - pad],
            max: [r.max[0] + pad, r.max[1] + pad],
        })
    }

    /// Distance from `p` to the box of the samples at step `k`, m (0
    /// inside; ∞ for a step without samples).
    #[must_use]
    pub fn gap_at(&self, k: usize, p: [f64; 2]) -> f64 {
        let Some(b) = self.steps.get(k).filter(|b| b[0] <= b[2]) else {
            return f64::INFINITY;
        };
        let dx = (b[0] - p[0]).max(p[0] - b[2]).max(0.0);
        let dy = (b[1] - p[1]).max(p[1] - b[3]).max(0.0);
        dx.hypot(dy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use amble_world::{ObstacleKind, Pose, Shape, TimedPose};

    fn walker(points: &[(f64, f64, f64)]) -> Obstacle {
        Obstacle {
            id: 1,
            kind: ObstacleKind::Pedestrian,
            label: "pedestrian".into(),
            shapes: vec![Shape::Circle {
                radius: 0.3,
                center: [0.0, 0.0],
            }],
            motion: Motion::Trajectory(
                points
                    .iter()
                    .map(|&(t, x, y)| TimedPose {
                        t,
                        pose: Pose { x, y, theta: 0.0 },
                        v: 1.0,
                    })
                    .collect(),
            ),
        }
    }

    #[test]
    fn the_motion_box_holds_every_state_of_the_window_and_no_more() {
        // walks east 10 m in 10 s, then north 10 m
        let o = walker(&[(0.0, 0.0, 0.0), (10.0, 10.0, 0.0), (20.0, 10.0, 10.0)]);
        let b = motion_box(&o, 2.0, 12.0).expect("present");
        for i in 0..=100 {
            let t = 2.0 + 0.1 * f64::from(i);
            let p = o.state_at(t).expect("present").pose;
            assert!(b.mins.x <= p.x - 0.3 && p.x + 0.3 <= b.maxs.x, "{t}");
            assert!(b.mins.y <= p.y - 0.3 && p.y + 0.3 <= b.maxs.y, "{t}");
        }
        // tight: from x = 2 to the corner, up to y = 2 (and the radius)
        approx::assert_abs_diff_eq!(b.mins.x, 1.7, epsilon = 1e-6);
        approx::assert_abs_diff_eq!(b.maxs.x, 10.3, epsilon = 1e-6);
        approx::assert_abs_diff_eq!(b.mins.y, -0.3, epsilon = 1e-6);
        approx::assert_abs_diff_eq!(b.maxs.y, 2.3, epsilon = 1e-6);
        // a window before it appears or after it leaves: nothing
        assert!(motion_box(&o, -5.0, -1.0).is_none());
        assert!(motion_box(&o, 21.0, 25.0).is_none());
        assert!(motion_box(&o, 5.0, 4.0).is_none());
        assert!(motion_box(&o, f64::NAN, 4.0).is_none());
    }

    #[test]
    fn agents_near_keeps_those_whose_motion_reaches_the_region() {
        let near = walker(&[(0.0, 5.0, 0.0), (10.0, 5.0, 10.0)]);
        let far = walker(&[(0.0, 50.0, 0.0), (10.0, 60.0, 0.0)]);
        // crosses the region only after the window
        let late = walker(&[(0.0, 0.0, 40.0), (10.0, 0.0, 30.0), (20.0, 0.0, 0.0)]);
        let world = World {
            name: "straight".into(),
            reference: amble_path::ReferencePath::from_polyline(&[[0.0, 0.0], [40.0, 0.0]])
                .unwrap(),
            corridor: amble_world::Corridor::constant(-5.0, 5.0).unwrap(),
            obstacles: vec![far, near, late],
            surface: amble_world::SurfaceProfile::default(),
            speed_limit: None,
            dt: 0.1,
        };
        let region = Region {
            min: [0.0, -1.0],
            max: [6.0, 1.0],
        };
        let mut out = Vec::new();
        agents_near(&world, 0.0, 5.0, &region, &mut out);
        assert_eq!(out, vec![1]);
        agents_near(&world, 0.0, 20.0, &region, &mut out);
        assert_eq!(out, vec![1, 2]);
    }
}

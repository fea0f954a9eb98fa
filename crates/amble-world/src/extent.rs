//! Obstacles seen in the path frame: each one's extent along and across
//! the reference path, and whether a lateral offset is free of every
//! obstacle over a stretch of the path (ALGORITHM.md §2b item 1: the
//! nominal motion "collision-free with the safety margin").

use crate::{Obstacle, ObstacleState, Shape, World};

/// An obstacle's footprint at one instant in the path frame around its
/// projection: `s ∈ [s[0], s[1]]`, and the lateral band `[d[0], d[1]]` that
/// the device centre must avoid (the footprint widened by the clearance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathExtent {
    /// Arc-length span, m.
    pub s: [f64; 2],
    /// Lateral band the device centre must avoid, m.
    pub d: [f64; 2],
}

/// The extent of obstacle `o` in state `st`: its shapes rotated into the
/// path frame at its projection (exact for circles, vertices otherwise), so
/// a car in the next lane (bounding disc 2.4 m, half-width 0.8 m) does not
/// block the whole lane. With the obstacle's heading `θ_o` and the path's
/// `θ_r(s_o)` at its projection `(s_o, d_o)`, each body point `p` lands at
/// `(s_o, d_o) + R(θ_o − θ_r) p`; the lateral band is widened by
/// `clearance` on both sides. `s_hint` warm-starts the projection.
#[must_use]
pub fn path_extent(
    world: &World,
    o: &Obstacle,
    st: &ObstacleState,
    s_hint: f64,
    clearance: f64,
) -> PathExtent {
    let pr = world.reference.project(st.pose.x, st.pose.y, Some(s_hint));
    let rel = st.pose.theta - world.reference.eval(pr.s).theta;
    let (sn, cs) = rel.sin_cos();
    let mut s = [f64::INFINITY, f64::NEG_INFINITY];
    let mut d = [f64::INFINITY, f64::NEG_INFINITY];
    let mut add = |p: [f64; 2], r: f64| {
        let (ps, pd) = (p[0] * cs - p[1] * sn, p[0] * sn + p[1] * cs);
        s = [s[0].min(ps - r), s[1].max(ps + r)];
        d = [d[0].min(pd - r), d[1].max(pd + r)];
    };
    for shape in &o.shapes {
        match shape {
            Shape::Circle { radius, center } => add(*center, *radius),
            other => other.for_each_vertex(|v| add(v, 0.0)),
        }
    }
    if !(s[0] <= s[1] && d[0] <= d[1]) {
        let r = o.bounding_radius();
        (s, d) = ([-r, r], [-r, r]);
    }
    PathExtent {
        s: [pr.s + s[0], pr.s + s[1]],
        d: [pr.d + d[0] - clearance, pr.d + d[1] + clearance],
    }
}

/// The device at the start of a horizon, as [`PathBlockage::build`] sees
/// it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeviceOnPath {
    /// Arc length, m.
    pub s: f64,
    /// Speed along the path `ṡ`, m/s.
    pub s_d: f64,
    /// Arc length of the device's rearmost point, m (an obstacle wholly
    /// behind it and not gaining on it is left out).
    pub rear: f64,
    /// The device's half-width plus the safety margin, m: how far the
    /// device centre must keep from an obstacle's footprint.
    pub clearance: f64,
}

/// Every obstacle's [`PathExtent`] at four instants of a horizon, reused
/// across cycles: which lateral offsets are free over a stretch of the
/// path.
#[derive(Debug, Clone, Default)]
pub struct PathBlockage {
    extents: Vec<PathExtent>,
}

impl PathBlockage {
    /// Collects the extents at `t0 + i·horizon/3`, `i = 0..=3`, of every
    /// obstacle present then, except one wholly behind the device at `t0`
    /// (its far end short of `device.rear`) whose speed along the path is
    /// no more than the device's: it cannot come to block the way ahead
    /// within the horizon (a slower car following in the lane must not
    /// hold the nominal motion in the next lane after an overtake).
    pub fn build(&mut self, world: &World, t0: f64, horizon: f64, device: &DeviceOnPath) {
        self.extents.clear();
        self.extents.reserve(4 * world.obstacles.len());
        for o in &world.obstacles {
            // the extent at t0 is the first instant's too; its projection
            // warm-starts the later ones (an agent moves a metre or two
            // between instants, the device's own `s` may be tens away)
            let first = o
                .state_at(t0)
                .map(|st| (st, path_extent(world, o, &st, device.s, device.clearance)));
            if let Some((st, e)) = &first {
                let tangent = world.reference.eval(e.s[0].max(0.0)).theta;
                let along = st.velocity[0] * tangent.cos() + st.velocity[1] * tangent.sin();
                if e.s[1] < device.rear && along <= device.s_d {
                    continue;
                }
            }
            let mut hint = first.map_or(device.s, |(_, e)| 0.5 * (e.s[0] + e.s[1]));
            for i in 0..=3 {
                if let (0, Some((_, e))) = (i, first) {
                    self.extents.push(e);
                    continue;
                }
                let t = t0 + horizon * f64::from(i) / 3.0;
                if let Some(st) = o.state_at(t) {
                    let e = path_extent(world, o, &st, hint, device.clearance);
                    hint = 0.5 * (e.s[0] + e.s[1]);
                    self.extents.push(e);
                }
            }
        }
    }

    /// Whether lateral offset `d` is outside every collected extent that
    /// overlaps `[s_from, s_to]`.
    #[must_use]
    pub fn is_free(&self, d: f64, s_from: f64, s_to: f64) -> bool {
        self.extents
            .iter()
            .all(|e| e.s[1] < s_from || e.s[0] > s_to || d < e.d[0] || d > e.d[1])
    }

    /// The collected extents.
    #[must_use]
    pub fn extents(&self) -> &[PathExtent] {
        &self.extents
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Corridor, Motion, ObstacleKind, Pose, SurfaceProfile, TimedPose};
    use amble_path::ReferencePath;
    use std::f64::consts::FRAC_PI_2;

    fn straight_world(obstacles: Vec<Obstacle>) -> World {
        World {
            name: "straight".into(),
            reference: ReferencePath::from_polyline(&[[0.0, 0.0], [40.0, 0.0]]).unwrap(),
            corridor: Corridor::constant(-1.1, 1.1).unwrap(),
            obstacles,
            surface: SurfaceProfile::default(),
            speed_limit: None,
            dt: 0.1,
        }
    }

    fn car(motion: Motion) -> Obstacle {
        Obstacle {
            id: 7,
            kind: ObstacleKind::Static,
            label: "car".into(),
            shapes: vec![Shape::Rectangle {
                length: 4.5,
                width: 1.6,
                center: [0.0, 0.0],
                orientation: 0.0,
            }],
            motion,
        }
    }

    fn car_at(x: f64, y: f64, theta: f64) -> Obstacle {
        car(Motion::Static(Pose { x, y, theta }))
    }

    #[test]
    fn path_extent_uses_the_footprint_not_the_bounding_disc() {
        let world = straight_world(vec![car_at(10.0, 3.5, 0.0), car_at(20.0, 0.0, FRAC_PI_2)]);
        let extent = |i: usize| {
            let o = &world.obstacles[i];
            let st = o.state_at(0.0).unwrap();
            path_extent(&world, o, &st, 0.0, 0.5)
        };
        // aligned with the path: 4.5 m long, 1.6 m wide, widened by 0.5 m
        let e = extent(0);
        assert!(
            (e.s[0] - 7.75).abs() < 1e-9 && (e.s[1] - 12.25).abs() < 1e-9,
            "{e:?}"
        );
        assert!(
            (e.d[0] - 2.2).abs() < 1e-9 && (e.d[1] - 4.8).abs() < 1e-9,
            "{e:?}"
        );
        // across the path: the long side is lateral
        let e = extent(1);
        assert!(
            (e.s[0] - 19.2).abs() < 1e-9 && (e.s[1] - 20.8).abs() < 1e-9,
            "{e:?}"
        );
        assert!(
            (e.d[0] + 2.75).abs() < 1e-9 && (e.d[1] - 2.75).abs() < 1e-9,
            "{e:?}"
        );
    }

    /// A car driving along the path at `x0 + v t`, on the centre line.
    fn driving(x0: f64, v: f64) -> Obstacle {
        let pose = |t: f64| TimedPose {
            t,
            pose: Pose {
                x: x0 + v * t,
                y: 0.0,
                theta: 0.0,
            },
            v,
        };
        car(Motion::Trajectory(vec![pose(0.0), pose(10.0)]))
    }

    #[test]
    fn blockage_leaves_out_a_car_behind_that_does_not_gain() {
        let device = DeviceOnPath {
            s: 20.0,
            s_d: 1.0,
            rear: 19.5,
            clearance: 0.5,
        };
        let mut b = PathBlockage::default();
        // a car 5 m ahead blocks the centre line ahead, not the next lane
        b.build(
            &straight_world(vec![car_at(25.0, 0.0, 0.0)]),
            0.0,
            3.0,
            &device,
        );
        assert_eq!(b.extents().len(), 4);
        assert!(!b.is_free(0.0, 20.0, 30.0));
        assert!(b.is_free(1.4, 20.0, 30.0) && b.is_free(0.0, 28.0, 30.0));
        // behind and slower: left out; behind and faster: kept
        b.build(&straight_world(vec![driving(10.0, 0.5)]), 0.0, 3.0, &device);
        assert!(b.extents().is_empty());
        b.build(&straight_world(vec![driving(10.0, 2.0)]), 0.0, 3.0, &device);
        assert_eq!(b.extents().len(), 4);
        assert!(!b.is_free(0.0, 15.0, 17.0), "{:?}", b.extents());
    }
}

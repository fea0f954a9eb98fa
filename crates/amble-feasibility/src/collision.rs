//! Collision of the device footprint with the world's obstacles: obstacle
//! shapes as parry2d shapes, placed once per cycle at every collision
//! instant, a uniform-grid broad phase and parry's exact narrow phase.
//!
//! A cycle works like this. [`CollisionWorld::build`] converts every
//! obstacle shape to parry2d shapes in the obstacle's body frame (cached:
//! redone only when the shapes change), then places each at every collision
//! instant `t_j = t0 + j·dt/n`, `j = 0..=N·n` (`n` sub-steps per grid step)
//! from [`Obstacle::state_at`], and bins the world-frame bounding boxes into
//! one uniform grid per instant (cells at least the footprint's diameter,
//! at most 32 × 32 over the batch's region). A query
//! ([`CollisionWorld::collides`]) first rejects against the box of all
//! parts at that instant, then visits only the cells under the box of the
//! disc round the pose that holds the inflated footprint (no trigonometry
//! yet), poses the footprint only once a part's box comes within that
//! disc, keeps the parts whose box meets the posed footprint's box and its
//! bounding circle, and runs [`parry2d_f64::query::intersection_test`] on
//! the rest, but for a disc: whether its centre lies within its radius
//! plus the margin of the footprint's hull ([`Footprint::within`], the
//! same answer in closed form where parry would run GJK). The cost per query is the number of obstacle parts near the
//! device, not the number of obstacles; no buffer is reallocated once it
//! has grown to a cycle's size.
//!
//! Shapes map to parry2d as: rectangle → `Cuboid`, circle → `Ball` (exact,
//! not a polygon), convex polygon → `ConvexPolygon`, non-convex polygon →
//! `Triangle`s by ear clipping, degenerate polygon (fewer than three
//! distinct points or no area) → its edges as `Segment`s. Non-finite shapes
//! are skipped (the loaders refuse them).

use std::ops::Range;

use amble_sampling::{CandidateBatch, Grid};
use amble_world::{Obstacle, Pose, Shape as WorldShape, World};
use parry2d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry2d_f64::math::{Pose as PPose, Rotation, Vector};
use parry2d_f64::query::{distance, intersection_test};
use parry2d_f64::shape::{
    Ball, ConvexPolygon, Cuboid, RoundShape, Segment, Shape as PShape, Triangle,
};

use crate::{Error, Result};

/// The device footprint for collision queries: the convex polygon in the
/// body frame and the same polygon inflated by the safety margin `m`,
/// a parry2d `RoundShape` (the Minkowski sum with a disc of radius `m`, so
/// corners are rounded, not pushed out). A pose collides with an obstacle
/// exactly when the distance between footprint and obstacle is at most `m`.
#[derive(Debug, Clone)]
pub struct Footprint {
    vertices: Vec<[f64; 2]>,
    inflated: RoundShape<ConvexPolygon>,
    radius: f64,
    /// Centre and half extents of the vertices' bounding box (body frame),
    /// and the largest vertex distance from that centre: the broad phase's
    /// oriented box and circle.
    centre: [f64; 2],
    half: [f64; 2],
    centre_radius: f64,
}

impl Footprint {
    /// Footprint from body-frame vertices (their convex hull) and the
    /// margin `m ≥ 0`, m.
    ///
    /// # Errors
    /// [`Error::Footprint`] if the hull is degenerate or a vertex is not
    /// finite; [`Error::InvalidConfig`] for a bad margin.
    pub fn new(vertices: &[[f64; 2]], margin: f64) -> Result<Self> {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(Error::InvalidConfig {
                name: "safety_margin",
                value: margin,
                expected: "a finite number >= 0",
            });
        }
        let bad = Error::Footprint {
            vertices: vertices.len(),
        };
        if vertices
            .iter()
            .any(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(bad);
        }
        let pts: Vec<Vector> = vertices.iter().map(|p| Vector::new(p[0], p[1])).collect();
        let polygon = ConvexPolygon::from_convex_hull(&pts).ok_or(bad)?;
        let vertices: Vec<[f64; 2]> = polygon.points().iter().map(|p| [p.x, p.y]).collect();
        let radius = vertices
            .iter()
            .map(|p| p[0].hypot(p[1]))
            .fold(0.0, f64::max);
        let centre = centre(&vertices);
        let half = vertices.iter().fold([0.0_f64; 2], |h, p| {
            [
                h[0].max((p[0] - centre[0]).abs()),
                h[1].max((p[1] - centre[1]).abs()),
            ]
        });
        let centre_radius = vertices
            .iter()
            .map(|p| (p[0] - centre[0]).hypot(p[1] - centre[1]))
            .fold(0.0, f64::max);
        Ok(Self {
            vertices,
            inflated: RoundShape {
                inner_shape: polygon,
                border_radius: margin,
            },
            radius,
            centre,
            half,
            centre_radius,
        })
    }

    /// The hull's vertices, counter-clockwise, body frame, m.
    #[must_use]
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// The un-inflated footprint as a parry2d shape.
    #[must_use]
    pub fn polygon(&self) -> &ConvexPolygon {
        &self.inflated.inner_shape
    }

    /// The inflated footprint as a parry2d shape.
    #[must_use]
    pub fn inflated(&self) -> &RoundShape<ConvexPolygon> {
        &self.inflated
    }

    /// Safety margin `m`, m.
    #[must_use]
    pub fn margin(&self) -> f64 {
        self.inflated.border_radius
    }

    /// Largest distance of a vertex from the body origin, m.
    #[must_use]
    pub fn bounding_radius(&self) -> f64 {
        self.radius
    }

    /// Radius of the origin-centred disc holding the inflated footprint,
    /// `bounding_radius + margin`, m.
    #[must_use]
    pub fn query_radius(&self) -> f64 {
        self.radius + self.margin()
    }

    /// Whether the body-frame point `p` lies within `r ≥ 0` of the hull
    /// (inside it, or at most `r` from its boundary): the distance from `p`
    /// to the convex hull, `0` inside and the nearest edge's distance
    /// outside, compared with `r`. The footprint meets a disc of radius
    /// `ρ` centred at `p` under the margin `m` exactly when this holds
    /// with `r = ρ + m` (the rounded polygon is the hull grown by `m`).
    #[must_use]
    pub fn within(&self, p: [f64; 2], r: f64) -> bool {
        let v = &self.vertices;
        let mut inside = true;
        let mut near2 = f64::INFINITY;
        let mut a = v[v.len() - 1];
        for &b in v {
            let e = [b[0] - a[0], b[1] - a[1]];
            let w = [p[0] - a[0], p[1] - a[1]];
            // counter-clockwise hull: p is outside edge ab when left of it fails
            if e[0] * w[1] - e[1] * w[0] < 0.0 {
                inside = false;
            }
            let l2 = e[0] * e[0] + e[1] * e[1];
            let t = if l2 > 0.0 {
                ((w[0] * e[0] + w[1] * e[1]) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (dx, dy) = (w[0] - t * e[0], w[1] - t * e[1]);
            near2 = near2.min(dx * dx + dy * dy);
            a = b;
        }
        inside || near2 <= r * r
    }

    /// The inflated footprint's bounding circle (world centre, radius) and
    /// a world-frame box holding it (the box of its rotated body box), at
    /// `pose` with `(sn, cs) = (sin θ, cos θ)`.
    fn bounds_at(&self, pose: &Pose, sn: f64, cs: f64) -> ([f64; 2], f64, Aabb) {
        let m = self.margin();
        let [bx, by] = self.centre;
        let c = [pose.x + cs * bx - sn * by, pose.y + sn * bx + cs * by];
        let (ac, as_) = (cs.abs(), sn.abs());
        let hx = ac * self.half[0] + as_ * self.half[1] + m;
        let hy = as_ * self.half[0] + ac * self.half[1] + m;
        let aabb = Aabb::new(
            Vector::new(c[0] - hx, c[1] - hy),
            Vector::new(c[0] + hx, c[1] + hy),
        );
        (c, self.centre_radius + m, aabb)
    }
}

/// An axis-aligned box in the world frame, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Lower corner `[x, y]`.
    pub min: [f64; 2],
    /// Upper corner `[x, y]`.
    pub max: [f64; 2],
}

impl Region {
    /// The box holding every finite `(x, y)` sample of the converted rows
    /// of `batch` (a coordinate that is NaN or ±∞ is skipped), grown by
    /// `pad` on each side; `None` if no sample is finite. Each row's `x`
    /// and `y` are scanned as slices with a branch-free update, which
    /// vectorises (an iterator of points flattened from the rows did not:
    /// 2.6 % of a baseline closed loop on a T-junction).
    #[must_use]
    pub fn around_samples(batch: &CandidateBatch, pad: f64) -> Option<Region> {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for c in (0..batch.len()).filter(|&c| batch.converted[c]) {
            let row = batch.row(c);
            for (k, column) in [&batch.x[row.clone()], &batch.y[row]]
                .into_iter()
                .enumerate()
            {
                let (mut l, mut h) = (lo[k], hi[k]);
                for &v in column {
                    // NaN and infinities fail the first test and are skipped
                    let finite = v.abs() < f64::INFINITY;
                    l = if finite && v < l { v } else { l };
                    h = if finite && v > h { v } else { h };
                }
                (lo[k], hi[k]) = (l, h);
            }
        }
        (lo[0] <= hi[0] && lo[1] <= hi[1]).then(|| Region {
            min: [lo[0] - pad, lo[1] - pad],
            max: [hi[0] + pad, hi[1] + pad],
        })
    }

    fn overlaps(&self, a: &Aabb) -> bool {
        a.mins.x <= self.max[0]
            && a.maxs.x >= self.min[0]
            && a.mins.y <= self.max[1]
            && a.maxs.y >= self.min[1]
    }
}

/// A parry2d shape for one piece of an obstacle.
#[derive(Debug, Clone)]
enum PartShape {
    Ball(Ball),
    Cuboid(Cuboid),
    Convex(ConvexPolygon),
    Triangle(Triangle),
    Segment(Segment),
}

impl PartShape {
    fn shape(&self) -> &dyn PShape {
        match self {
            PartShape::Ball(s) => s,
            PartShape::Cuboid(s) => s,
            PartShape::Convex(s) => s,
            PartShape::Triangle(s) => s,
            PartShape::Segment(s) => s,
        }
    }
}

/// One convex piece of an obstacle, posed in the obstacle's body frame.
#[derive(Debug, Clone)]
struct Part {
    local: PPose,
    shape: PartShape,
}

/// A part placed in the world at one collision instant.
#[derive(Debug, Clone, Copy)]
struct Placed {
    part: u32,
    pose: PPose,
    aabb: Aabb,
    /// Cell range `[ix0, iy0, ix1, iy1]` (inclusive) of `aabb`.
    cells: [u16; 4],
}

/// Geometry of the uniform grid shared by every instant of a cycle.
#[derive(Debug, Clone, Copy)]
struct Cells {
    origin: [f64; 2],
    /// 1 / cell size, 1/m.
    inv_size: f64,
    nx: usize,
    ny: usize,
}

impl Default for Cells {
    fn default() -> Self {
        Self {
            origin: [0.0, 0.0],
            inv_size: 1.0,
            nx: 1,
            ny: 1,
        }
    }
}

impl Cells {
    /// Largest number of cells along an axis.
    const MAX_PER_AXIS: usize = 32;

    fn count(&self) -> usize {
        self.nx * self.ny
    }

    fn index(&self, v: f64, axis: usize) -> u16 {
        let n = if axis == 0 { self.nx } else { self.ny };
        // clamped, then truncated (= floor, being ≥ 0); NaN casts to 0. Far-away
        // boxes land in the border cells, which is monotone: overlapping
        // boxes still share a cell
        let u = (v - self.origin[axis]) * self.inv_size;
        let top = (n - 1) as f64;
        let u = if u > 0.0 { u } else { 0.0 };
        (if u < top { u } else { top }) as u16
    }

    fn range(&self, min: [f64; 2], max: [f64; 2]) -> [u16; 4] {
        [
            self.index(min[0], 0),
            self.index(min[1], 1),
            self.index(max[0], 0),
            self.index(max[1], 1),
        ]
    }
}

/// The obstacles of one cycle, placed at every collision instant and binned
/// for the broad phase (see the module docs). Reused across cycles.
#[derive(Debug, Clone)]
pub struct CollisionWorld {
    query_radius: f64,
    substeps: usize,
    // body-frame cache, one entry per obstacle
    cached_shapes: Vec<Vec<WorldShape>>,
    part_ranges: Vec<Range<usize>>,
    parts: Vec<Part>,
    // one cycle
    t0: f64,
    dt_sub: f64,
    instants: usize,
    placed: Vec<Placed>,
    instant_start: Vec<u32>,
    /// Per instant, the box holding every placed part.
    instant_box: Vec<Aabb>,
    cells: Cells,
    cell_start: Vec<u32>,
    cursor: Vec<u32>,
    items: Vec<u32>,
}

impl CollisionWorld {
    /// An empty world for queries of footprints within `query_radius` of
    /// their pose (sets the cell size, ≥ 2·`query_radius`), checked `substeps`
    /// times per grid step (≥ 1).
    #[must_use]
    pub fn new(query_radius: f64, substeps: usize) -> Self {
        Self {
            query_radius: if query_radius.is_finite() {
                query_radius.max(0.0)
            } else {
                0.0
            },
            substeps: substeps.max(1),
            cached_shapes: Vec::new(),
            part_ranges: Vec::new(),
            parts: Vec::new(),
            t0: 0.0,
            dt_sub: 0.0,
            instants: 0,
            placed: Vec::new(),
            instant_start: vec![0],
            instant_box: Vec::new(),
            cells: Cells::default(),
            cell_start: Vec::new(),
            cursor: Vec::new(),
            items: Vec::new(),
        }
    }

    /// Places the obstacles of `world` at the instants
    /// `t_j = t0 + j·dt/n`, `j = 0..=N·n` (`grid` gives `dt` and `N`, `n` is
    /// the sub-step count), and bins them. With a `region`, obstacle parts
    /// whose box misses it are left out and the grid spans the region:
    /// queries must then keep their footprint inside it (the
    /// [`Checker`](crate::Checker) passes the box of the batch's samples
    /// grown by the query radius). Without one the grid spans every part.
    pub fn build(&mut self, world: &World, t0: f64, grid: Grid, region: Option<Region>) {
        self.build_among(world, None, t0, grid, region);
    }

    /// [`build`](Self::build) over the obstacles of `world` listed in
    /// `among` (indices into `world.obstacles`, e.g. from
    /// [`agents_near`](crate::agents_near) over the region and the
    /// horizon); `None`: every obstacle. An obstacle left out is never
    /// placed, not even at one instant: that is the agents' broad phase.
    pub fn build_among(
        &mut self,
        world: &World,
        among: Option<&[usize]>,
        t0: f64,
        grid: Grid,
        region: Option<Region>,
    ) {
        self.refresh_parts(&world.obstacles);
        self.t0 = t0;
        self.dt_sub = grid.dt / self.substeps as f64;
        self.instants = grid.steps * self.substeps + 1;
        self.placed.clear();
        // every part at every instant at most: no warm build grows it
        self.placed.reserve(self.instants * self.parts.len());
        self.instant_start.clear();
        self.instant_start.push(0);
        self.instant_box.clear();
        for j in 0..self.instants {
            let mut all = Aabb::new_invalid();
            let t = self.time(j);
            let every = (0..world.obstacles.len()).filter(|_| among.is_none());
            let indices = among.into_iter().flatten().copied().chain(every);
            for o in indices {
                let (Some(obstacle), Some(range)) =
                    (world.obstacles.get(o), self.part_ranges.get(o))
                else {
                    continue;
                };
                let Some(state) = obstacle.state_at(t) else {
                    continue;
                };
                let body = to_pose(&state.pose);
                for (i, part) in self.parts[range.clone()].iter().enumerate() {
                    let pose = body * part.local;
                    let aabb = part.shape.shape().compute_aabb(&pose);
                    if region.is_some_and(|r| !r.overlaps(&aabb)) {
                        continue;
                    }
                    all.merge(&aabb);
                    self.placed.push(Placed {
                        part: (range.start + i) as u32,
                        pose,
                        aabb,
                        cells: [0; 4],
                    });
                }
            }
            self.instant_start.push(self.placed.len() as u32);
            self.instant_box.push(all);
        }
        self.cells = self.grid_for(region);
        self.bin();
    }

    /// Chooses the grid: over `region`, or over the union of the placed
    /// boxes; cells at least `2·query_radius` wide, at most 32 per axis.
    fn grid_for(&self, region: Option<Region>) -> Cells {
        let extent = region.or_else(|| {
            let mut it = self.placed.iter();
            let first = it.next()?;
            let mut r = Region {
                min: [first.aabb.mins.x, first.aabb.mins.y],
                max: [first.aabb.maxs.x, first.aabb.maxs.y],
            };
            for p in it {
                r.min = [r.min[0].min(p.aabb.mins.x), r.min[1].min(p.aabb.mins.y)];
                r.max = [r.max[0].max(p.aabb.maxs.x), r.max[1].max(p.aabb.maxs.y)];
            }
            Some(r)
        });
        let Some(r) = extent.filter(|r| {
            r.min.iter().chain(&r.max).all(|v| v.is_finite())
                && r.max[0] >= r.min[0]
                && r.max[1] >= r.min[1]
        }) else {
            return Cells::default();
        };
        let (wx, wy) = (r.max[0] - r.min[0], r.max[1] - r.min[1]);
        let size = (2.0 * self.query_radius)
            .max(wx.max(wy) / Cells::MAX_PER_AXIS as f64)
            .max(1e-3);
        let n = |w: f64| ((w / size).ceil() as usize).clamp(1, Cells::MAX_PER_AXIS);
        Cells {
            origin: r.min,
            inv_size: 1.0 / size,
            nx: n(wx),
            ny: n(wy),
        }
    }

    /// Counting sort of the placed parts into `(instant, cell)` buckets.
    fn bin(&mut self) {
        let nc = self.cells.count();
        let cells = self.cells;
        self.cell_start.clear();
        let needed = self.instants * nc + 1;
        // the region, and so the cell count, varies from cycle to cycle:
        // reserve headroom so that a slightly larger one does not allocate
        if self.cell_start.capacity() < needed {
            self.cell_start.reserve(2 * needed);
            self.cursor.reserve(2 * needed);
        }
        self.cell_start.resize(needed, 0);
        for j in 0..self.instants {
            let range = self.instant_start[j] as usize..self.instant_start[j + 1] as usize;
            for p in &mut self.placed[range] {
                p.cells = cells.range(
                    [p.aabb.mins.x, p.aabb.mins.y],
                    [p.aabb.maxs.x, p.aabb.maxs.y],
                );
                let [x0, y0, x1, y1] = p.cells.map(usize::from);
                for iy in y0..=y1 {
                    for ix in x0..=x1 {
                        self.cell_start[j * nc + iy * cells.nx + ix + 1] += 1;
                    }
                }
            }
        }
        for i in 1..self.cell_start.len() {
            self.cell_start[i] += self.cell_start[i - 1];
        }
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.cell_start);
        self.items.clear();
        let needed = *self.cell_start.last().unwrap_or(&0) as usize;
        // Room for every part of every obstacle at every instant in 2×2
        // cells (a part no wider than a cell, ≥ 2·query_radius, spans at
        // most that), with headroom: obstacles entering the region in a
        // later cycle then fill it without growing it.
        let bound = needed.max(4 * self.instants * self.parts.len());
        if self.items.capacity() < bound {
            self.items.reserve(2 * bound);
        }
        self.items.resize(needed, 0);
        for j in 0..self.instants {
            for p in self.instant_start[j]..self.instant_start[j + 1] {
                let [x0, y0, x1, y1] = self.placed[p as usize].cells.map(usize::from);
                for iy in y0..=y1 {
                    for ix in x0..=x1 {
                        let b = j * nc + iy * cells.nx + ix;
                        self.items[self.cursor[b] as usize] = p;
                        self.cursor[b] += 1;
                    }
                }
            }
        }
    }

    /// Rebuilds the body-frame parts if any obstacle's shapes changed.
    fn refresh_parts(&mut self, obstacles: &[Obstacle]) {
        let same = self.cached_shapes.len() == obstacles.len()
            && self
                .cached_shapes
                .iter()
                .zip(obstacles)
                .all(|(c, o)| *c == o.shapes);
        if same {
            return;
        }
        self.cached_shapes.clear();
        self.part_ranges.clear();
        self.parts.clear();
        for o in obstacles {
            let start = self.parts.len();
            for s in &o.shapes {
                push_parts(s, &mut self.parts);
            }
            self.part_ranges.push(start..self.parts.len());
            self.cached_shapes.push(o.shapes.clone());
        }
    }

    /// Number of collision instants `N·n + 1` of the last build.
    #[must_use]
    pub fn instants(&self) -> usize {
        self.instants
    }

    /// Sub-steps `n` per grid step.
    #[must_use]
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// Absolute time of instant `j`, `t0 + j·dt/n`, s.
    #[must_use]
    pub fn time(&self, j: usize) -> f64 {
        self.t0 + j as f64 * self.dt_sub
    }

    /// Number of obstacle parts placed at instant `j` (0 past the last).
    #[must_use]
    pub fn placed_at(&self, j: usize) -> usize {
        if j >= self.instants {
            return 0;
        }
        (self.instant_start[j + 1] - self.instant_start[j]) as usize
    }

    /// Whether `footprint` (inflated) at `pose` meets an obstacle at instant
    /// `j`: broad phase over the grid cells under the box of the disc that
    /// holds the inflated footprint, the footprint posed only for a part
    /// within that disc (module docs), then the exact test. A non-finite pose collides;
    /// an instant past the last meets nothing.
    #[must_use]
    pub fn collides(&self, footprint: &Footprint, pose: Pose, j: usize) -> bool {
        if j >= self.instants {
            return false;
        }
        if !(pose.x.is_finite() && pose.y.is_finite() && pose.theta.is_finite()) {
            return true;
        }
        // trig-free rejection first: the origin-centred disc vs all parts
        let q = footprint.query_radius();
        let disc = Aabb::new(
            Vector::new(pose.x - q, pose.y - q),
            Vector::new(pose.x + q, pose.y + q),
        );
        if !boxes_overlap(&disc, &self.instant_box[j]) {
            return false;
        }
        // the cells under the disc's box (at most 2 × 2: a cell is at least
        // 2q wide), and the footprint posed (sin_cos, its box) only once a
        // part comes within q of the pose: the inflated footprint lies in
        // that disc, so a part farther away cannot meet it. Measured on
        // crowd_50 (baseline, one thread): ~10 000 instants a cycle pass
        // the instant's box, and ~500 of them reach the narrow phase.
        let [qx0, qy0, qx1, qy1] = self
            .cells
            .range([disc.mins.x, disc.mins.y], [disc.maxs.x, disc.maxs.y]);
        let mut posed = None;
        let nc = self.cells.count();
        for iy in qy0..=qy1 {
            for ix in qx0..=qx1 {
                let b = j * nc + usize::from(iy) * self.cells.nx + usize::from(ix);
                let bucket = self.cell_start[b] as usize..self.cell_start[b + 1] as usize;
                for &p in &self.items[bucket] {
                    let placed = &self.placed[p as usize];
                    // each pair is tested once: in the lowest cell both cover
                    if ix != qx0.max(placed.cells[0]) || iy != qy0.max(placed.cells[1]) {
                        continue;
                    }
                    if !boxes_overlap(&disc, &placed.aabb)
                        || circle_box_gap2(pose.x, pose.y, &placed.aabb) > q * q
                    {
                        continue;
                    }
                    let (c, r, fp_box, fp_pose) = posed.get_or_insert_with(|| {
                        let (sn, cs) = pose.theta.sin_cos();
                        let (c, r, fp_box) = footprint.bounds_at(&pose, sn, cs);
                        let fp_pose = PPose::from_parts(
                            Vector::new(pose.x, pose.y),
                            Rotation::from_cos_sin_unchecked(cs, sn),
                        );
                        (c, r, fp_box, fp_pose)
                    });
                    if !boxes_overlap(fp_box, &placed.aabb)
                        || circle_box_gap2(c[0], c[1], &placed.aabb) > *r * *r
                    {
                        continue;
                    }
                    if self.narrow(footprint, fp_pose, placed) {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// [`collides`](Self::collides) without the broad phase: the exact test
    /// against every part placed at instant `j` (for testing the broad phase).
    #[must_use]
    pub fn collides_exhaustive(&self, footprint: &Footprint, pose: Pose, j: usize) -> bool {
        if j >= self.instants {
            return false;
        }
        let fp_pose = to_pose(&pose);
        let range = self.instant_start[j] as usize..self.instant_start[j + 1] as usize;
        self.placed[range]
            .iter()
            .any(|p| self.narrow(footprint, &fp_pose, p))
    }

    fn narrow(&self, footprint: &Footprint, fp_pose: &PPose, placed: &Placed) -> bool {
        let shape = &self.parts[placed.part as usize].shape;
        if let PartShape::Ball(ball) = shape {
            // a disc (a pedestrian, a bollard): its centre within `r + m`
            // of the hull, in closed form (parry's test of a ball against
            // the rounded polygon runs GJK for the same answer)
            let c = fp_pose.inverse_transform_point(placed.pose.translation);
            return footprint.within([c.x, c.y], ball.radius + footprint.margin());
        }
        // an unsupported pair cannot occur with these shapes; count it as a hit
        intersection_test(fp_pose, footprint.inflated(), &placed.pose, shape.shape())
            .map_or(true, |r| r.intersecting)
    }
}

impl Default for CollisionWorld {
    fn default() -> Self {
        Self::new(0.0, 1)
    }
}

/// Smallest distance between the (un-inflated) device footprint at `pose`
/// and any obstacle present at time `t`, m:
///
/// $$ c = \min_{i} \operatorname{dist}(F(p), O_{i}(t)), $$
///
/// with `F(p)` the convex hull of `footprint` (body-frame vertices) posed at
/// `p` and $O_{i}(t)$ obstacle `i` at `t` ([`Obstacle::state_at`]); exact
/// (parry2d `distance`, circles as circles), 0 when they touch or overlap,
/// `f64::INFINITY` when no obstacle is present, NaN when the footprint has
/// no area. Allocates; meant for metrics, not for the hot loop.
#[must_use]
pub fn clearance(world: &World, footprint: &[[f64; 2]], pose: Pose, t: f64) -> f64 {
    nearest_obstacle(world, footprint, pose, t).distance
}

/// The result of [`nearest_obstacle`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// Footprint–obstacle distance `c` of [`clearance`], m.
    pub distance: f64,
    /// Id ([`Obstacle::id`]) of the obstacle at that distance (the first in
    /// the world's order among equals, so the one touched first when
    /// several touch); `None` when no obstacle is present or the footprint
    /// has no area.
    pub id: Option<i64>,
}

/// [`clearance`] together with the obstacle that sets it: at a collision
/// (`distance` 0) the obstacle the device touches. Allocates; meant for
/// metrics, not for the hot loop.
#[must_use]
pub fn nearest_obstacle(world: &World, footprint: &[[f64; 2]], pose: Pose, t: f64) -> Nearest {
    let pts: Vec<Vector> = footprint.iter().map(|p| Vector::new(p[0], p[1])).collect();
    let Some(polygon) = ConvexPolygon::from_convex_hull(&pts) else {
        return Nearest {
            distance: f64::NAN,
            id: None,
        };
    };
    let fp_pose = to_pose(&pose);
    let mut parts = Vec::new();
    let mut best = Nearest {
        distance: f64::INFINITY,
        id: None,
    };
    for o in &world.obstacles {
        let Some(state) = o.state_at(t) else {
            continue;
        };
        let body = to_pose(&state.pose);
        parts.clear();
        for s in &o.shapes {
            push_parts(s, &mut parts);
        }
        for part in &parts {
            let d = distance(&fp_pose, &polygon, &(body * part.local), part.shape.shape())
                .map_or(0.0, |r| r.distance);
            if d < best.distance {
                best = Nearest {
                    distance: d,
                    id: Some(o.id),
                };
            }
        }
    }
    best
}

fn to_pose(p: &Pose) -> PPose {
    PPose::new(Vector::new(p.x, p.y), p.theta)
}

fn boxes_overlap(a: &Aabb, b: &Aabb) -> bool {
    a.mins.x <= b.maxs.x && b.mins.x <= a.maxs.x && a.mins.y <= b.maxs.y && b.mins.y <= a.maxs.y
}

/// Squared distance from `(x, y)` to the box (0 inside).
fn circle_box_gap2(x: f64, y: f64, b: &Aabb) -> f64 {
    let dx = (b.mins.x - x).max(x - b.maxs.x).max(0.0);
    let dy = (b.mins.y - y).max(y - b.maxs.y).max(0.0);
    dx * dx + dy * dy
}

/// Appends the parry2d parts of one obstacle shape (body frame).
fn push_parts(shape: &WorldShape, out: &mut Vec<Part>) {
    match shape {
        WorldShape::Rectangle {
            length,
            width,
            center,
            orientation,
        } => {
            let ok = [*length, *width, center[0], center[1], *orientation]
                .iter()
                .all(|v| v.is_finite());
            if ok {
                out.push(Part {
                    local: PPose::new(Vector::new(center[0], center[1]), *orientation),
                    shape: PartShape::Cuboid(Cuboid::new(Vector::new(
                        0.5 * length.abs(),
                        0.5 * width.abs(),
                    ))),
                });
            }
        }
        WorldShape::Circle { radius, center } => {
            if radius.is_finite() && center[0].is_finite() && center[1].is_finite() {
                out.push(Part {
                    local: PPose::translation(center[0], center[1]),
                    shape: PartShape::Ball(Ball::new(radius.abs())),
                });
            }
        }
        WorldShape::Polygon { points } => push_polygon(points, out),
    }
}

/// Twice the signed area of triangle `abc` (positive counter-clockwise).
fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

fn push_polygon(points: &[[f64; 2]], out: &mut Vec<Part>) {
    // clean: finite points, no repeated neighbours, no closing duplicate
    let mut p: Vec<[f64; 2]> = Vec::with_capacity(points.len());
    for q in points {
        if q[0].is_finite() && q[1].is_finite() && p.last() != Some(q) {
            p.push(*q);
        }
    }
    while p.len() > 1 && p.first() == p.last() {
        p.pop();
    }
    let scale = p
        .iter()
        .flat_map(|q| q.iter())
        .fold(1.0_f64, |m, v| m.max(v.abs()));
    let eps = 1e-12 * scale * scale;
    let twice_area: f64 = (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    if p.len() < 3 || twice_area.abs() <= eps {
        push_segments(&p, out);
        return;
    }
    if twice_area < 0.0 {
        p.reverse();
    }
    let n = p.len();
    let convex = (0..n).all(|i| orient(p[i], p[(i + 1) % n], p[(i + 2) % n]) >= -eps);
    if convex {
        let c = centre(&p);
        let local: Vec<Vector> = p
            .iter()
            .map(|q| Vector::new(q[0] - c[0], q[1] - c[1]))
            .collect();
        if let Some(poly) = ConvexPolygon::from_convex_polyline(local) {
            out.push(Part {
                local: PPose::translation(c[0], c[1]),
                shape: PartShape::Convex(poly),
            });
            return;
        }
    }
    let mut tris = Vec::new();
    triangulate(&p, eps, &mut tris);
    for t in tris {
        let c = centre(&t);
        let v = t.map(|q| Vector::new(q[0] - c[0], q[1] - c[1]));
        out.push(Part {
            local: PPose::translation(c[0], c[1]),
            shape: PartShape::Triangle(Triangle::new(v[0], v[1], v[2])),
        });
    }
}

fn push_segments(p: &[[f64; 2]], out: &mut Vec<Part>) {
    match p.len() {
        0 => {}
        1 => out.push(Part {
            local: PPose::translation(p[0][0], p[0][1]),
            shape: PartShape::Ball(Ball::new(0.0)),
        }),
        n => {
            let edges = if n == 2 { 1 } else { n };
            for i in 0..edges {
                let (a, b) = (p[i], p[(i + 1) % n]);
                let c = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
                out.push(Part {
                    local: PPose::translation(c[0], c[1]),
                    shape: PartShape::Segment(Segment::new(
                        Vector::new(a[0] - c[0], a[1] - c[1]),
                        Vector::new(b[0] - c[0], b[1] - c[1]),
                    )),
                });
            }
        }
    }
}

/// Centre of the vertices' bounding box.
fn centre(p: &[[f64; 2]]) -> [f64; 2] {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in p {
        for i in 0..2 {
            lo[i] = lo[i].min(q[i]);
            hi[i] = hi[i].max(q[i]);
        }
    }
    [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])]
}

/// Ear clipping of a simple counter-clockwise polygon into triangles.
fn triangulate(p: &[[f64; 2]], eps: f64, out: &mut Vec<[[f64; 2]; 3]>) {
    let inside = |q: [f64; 2], a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        orient(a, b, q) >= -eps && orient(b, c, q) >= -eps && orient(c, a, q) >= -eps
    };
    let mut idx: Vec<usize> = (0..p.len()).collect();
    while idx.len() > 3 {
        let m = idx.len();
        let ear = (0..m).find(|&i| {
            let (a, b, c) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            orient(p[a], p[b], p[c]) > eps
                && !idx
                    .iter()
                    .any(|&j| j != a && j != b && j != c && inside(p[j], p[a], p[b], p[c]))
        });
        if let Some(i) = ear {
            let (a, b, c) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            out.push([p[a], p[b], p[c]]);
            idx.remove(i);
            continue;
        }
        // no ear: drop a collinear vertex, else (not a simple polygon) fan
        let flat = (0..m).find(|&i| {
            orient(p[idx[(i + m - 1) % m]], p[idx[i]], p[idx[(i + 1) % m]]).abs() <= eps
        });
        if let Some(i) = flat {
            idx.remove(i);
            continue;
        }
        for i in 1..m - 1 {
            out.push([p[idx[0]], p[idx[i]], p[idx[i + 1]]]);
        }
        return;
    }
    if idx.len() == 3 && orient(p[idx[0]], p[idx[1]], p[idx[2]]).abs() > eps {
        out.push([p[idx[0]], p[idx[1]], p[idx[2]]]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(t: &[[f64; 2]; 3]) -> f64 {
        0.5 * orient(t[0], t[1], t[2])
    }

    #[test]
    fn ear_clipping_covers_an_l_shape() {
        let l = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        let mut tris = Vec::new();
        triangulate(&l, 1e-12, &mut tris);
        assert_eq!(tris.len(), 4);
        let total: f64 = tris.iter().map(area).sum();
        assert!((total - 3.0).abs() < 1e-12);
        assert!(tris.iter().all(|t| area(t) > 0.0));
        // the notch is not covered
        let covered = |q: [f64; 2]| {
            tris.iter().any(|t| {
                orient(t[0], t[1], q) >= 0.0
                    && orient(t[1], t[2], q) >= 0.0
                    && orient(t[2], t[0], q) >= 0.0
            })
        };
        assert!(covered([0.5, 1.5]) && covered([1.5, 0.5]) && !covered([1.5, 1.5]));
    }

    #[test]
    fn polygons_become_convex_triangles_or_segments() {
        let mut parts = Vec::new();
        push_polygon(
            &[[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]],
            &mut parts,
        );
        assert!(
            matches!(parts.as_slice(), [Part { shape: PartShape::Convex(c), .. }] if c.points().len() == 4)
        );
        parts.clear();
        push_polygon(&[[0.0, 0.0], [3.0, 0.0]], &mut parts);
        assert!(matches!(
            parts.as_slice(),
            [Part {
                shape: PartShape::Segment(_),
                ..
            }]
        ));
        parts.clear();
        push_polygon(
            &[
                [0.0, 0.0],
                [2.0, 0.0],
                [2.0, 1.0],
                [1.0, 1.0],
                [1.0, 2.0],
                [0.0, 2.0],
            ],
            &mut parts,
        );
        assert_eq!(parts.len(), 4);
        assert!(
            parts
                .iter()
                .all(|p| matches!(p.shape, PartShape::Triangle(_)))
        );
    }

    #[test]
    fn second_build_reuses_every_buffer() {
        use amble_path::ReferencePath;
        use amble_world::{Corridor, Motion, ObstacleKind, SurfaceProfile};
        let world = World {
            name: "t".into(),
            reference: ReferencePath::from_polyline(&[[0.0, 0.0], [50.0, 0.0]]).unwrap(),
            corridor: Corridor::constant(-3.0, 3.0).unwrap(),
            obstacles: vec![Obstacle {
                id: 1,
                kind: ObstacleKind::Static,
                label: "box".into(),
                shapes: vec![WorldShape::Circle {
                    radius: 0.5,
                    center: [0.0, 0.0],
                }],
                motion: Motion::Static(Pose {
                    x: 5.0,
                    y: 0.0,
                    theta: 0.0,
                }),
            }],
            surface: SurfaceProfile::default(),
            speed_limit: None,
            dt: 0.1,
        };
        let mut cw = CollisionWorld::new(0.5, 2);
        let grid = Grid { dt: 0.1, steps: 30 };
        let region = Some(Region {
            min: [-1.0, -3.0],
            max: [10.0, 3.0],
        });
        cw.build(&world, 0.0, grid, region);
        let caps = |c: &CollisionWorld| {
            [
                c.placed.as_ptr() as usize,
                c.items.as_ptr() as usize,
                c.cell_start.as_ptr() as usize,
                c.parts.as_ptr() as usize,
                c.placed.capacity(),
                c.items.capacity(),
            ]
        };
        let before = caps(&cw);
        cw.build(&world, 1.0, grid, region);
        assert_eq!(before, caps(&cw));
        assert_eq!(cw.instants(), 61);
        assert_eq!(cw.placed_at(60), 1);
    }
}

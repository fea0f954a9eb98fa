//! The reference path `r(s)`: a C2 natural cubic spline through a resampled,
//! smoothed polyline, re-parameterised by arc length through a fine table.

use crate::error::{Error, Result};
use crate::spline::{CubicSpline, gauss_legendre};

/// The most resampled control points a path may have (10⁷: 10 000 km at
/// the default 1 m spacing); longer polylines, or coordinates so large that
/// their length overflows, are refused with [`Error::TooLong`] rather than
/// allocating without bound.
pub const MAX_CONTROL_POINTS: usize = 10_000_000;

/// How a polyline becomes a smooth path.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PathOptions {
    /// Spacing of the resampled control points, m.
    pub spacing: f64,
    /// Passes of the `[¼, ½, ¼]` smoothing filter over the control points
    /// (end points held). Each pass widens the rounding of a corner by about
    /// `spacing/√2`.
    pub smoothing_passes: usize,
    /// Step of the arc-length table, m; the arc-length reparameterisation is
    /// a cubic Hermite interpolant of `u(s)` on this grid.
    pub table_step: f64,
    /// A vertex whose direction changes by more than this is a cusp, degrees.
    pub cusp_angle_deg: f64,
}

impl Default for PathOptions {
    fn default() -> Self {
        Self {
            spacing: 0.5,
            smoothing_passes: 4,
            table_step: 0.05,
            cusp_angle_deg: 120.0,
        }
    }
}

/// The path and its derivatives at one arc length.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PathPoint {
    /// Arc length `s`, m.
    pub s: f64,
    /// `x_r(s)`, m.
    pub x: f64,
    /// `y_r(s)`, m.
    pub y: f64,
    /// Heading `θr(s)`, rad.
    pub theta: f64,
    /// Curvature `κr(s)`, 1/m (positive turning left).
    pub kappa: f64,
    /// `κr′(s) = dκr/ds`, 1/m².
    pub dkappa: f64,
}

impl PathPoint {
    /// Point at lateral offset `d` along the left normal: `r(s) + d·n(s)`.
    #[must_use]
    pub fn offset(&self, d: f64) -> [f64; 2] {
        [self.x - d * self.theta.sin(), self.y + d * self.theta.cos()]
    }
}

/// Arc length and signed lateral offset of a point (paper eq. (1)).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Projection {
    /// Arc length of the closest point, m (negative before the start and
    /// beyond `length()` past the end, where the path continues straight).
    pub s: f64,
    /// Signed offset along the left normal, m.
    pub d: f64,
}

/// A C2 reference path parameterised by arc length.
///
/// The geometry is a natural cubic spline `r(u)` in a chord-length parameter
/// `u`; `θr`, `κr`, `κr′` come from its analytic derivatives by the chain
/// rule:
/// $$ \theta_r = \operatorname{atan2}(y_u, x_u),\quad
///    \kappa_r = \frac{x_u y_{uu} - y_u x_{uu}}{|r_u|^3},\quad
///    \kappa_r' = \frac{1}{|r_u|}\frac{d\kappa_r}{du}. $$
/// The map `u(s)` is a cubic Hermite interpolant of the exact arc length
/// (8-point Gauss–Legendre) on a grid of `table_step`, so `eval` is O(1).
/// Before `s = 0` and after `s = length()` the path continues along its end
/// tangent (the natural spline has `κ = 0` there, so the extension is C2).
#[derive(Debug, Clone)]
pub struct ReferencePath {
    sx: CubicSpline,
    sy: CubicSpline,
    tab_s: Vec<f64>,
    tab_u: Vec<f64>,
    tab_du: Vec<f64>,
    tab_seg: Vec<usize>,
    tab_x: Vec<f64>,
    tab_y: Vec<f64>,
    length: f64,
    max_abs_kappa: f64,
    control: Vec<[f64; 2]>,
    grid: NodeGrid,
    /// The path's frame at `s = 0` and at `s = length()`, `[x, y, cos θ,
    /// sin θ]`: what every projection reads for the straight extensions
    /// ([`project_extension`](Self::project_extension)), computed once.
    ends: [[f64; 4]; 2],
}

/// Uniform grid of table nodes, to confirm a warm-started projection is
/// the global one without scanning the path.
#[derive(Debug, Clone, Default)]
struct NodeGrid {
    cell: f64,
    origin: [f64; 2],
    cols: usize,
    rows: usize,
    /// Node indices sorted by cell; `starts[c]..starts[c + 1]` for cell c.
    nodes: Vec<u32>,
    starts: Vec<u32>,
}

impl NodeGrid {
    fn build(xs: &[f64], ys: &[f64], cell: f64) -> Self {
        let min_x = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let min_y = ys.iter().copied().fold(f64::INFINITY, f64::min);
        let max_x = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let max_y = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let cols = (((max_x - min_x) / cell) as usize + 1).min(4096);
        let rows = (((max_y - min_y) / cell) as usize + 1).min(4096);
        let mut g = Self {
            cell,
            origin: [min_x, min_y],
            cols,
            rows,
            ..Self::default()
        };
        let mut keyed: Vec<(usize, u32)> = (0..xs.len())
            .map(|i| (g.cell_of(xs[i], ys[i]), i as u32))
            .collect();
        keyed.sort_unstable();
        g.starts = vec![0; cols * rows + 1];
        for &(c, _) in &keyed {
            g.starts[c + 1] += 1;
        }
        for c in 0..cols * rows {
            g.starts[c + 1] += g.starts[c];
        }
        g.nodes = keyed.into_iter().map(|(_, i)| i).collect();
        g
    }

    fn clamp_col(&self, x: f64) -> usize {
        (((x - self.origin[0]) / self.cell).max(0.0) as usize).min(self.cols - 1)
    }

    fn clamp_row(&self, y: f64) -> usize {
        (((y - self.origin[1]) / self.cell).max(0.0) as usize).min(self.rows - 1)
    }

    fn cell_of(&self, x: f64, y: f64) -> usize {
        self.clamp_row(y) * self.cols + self.clamp_col(x)
    }

    /// Calls `f` for every node whose cell meets the square of half-side `r`
    /// around `(x, y)`.
    fn for_each_near(&self, x: f64, y: f64, r: f64, mut f: impl FnMut(usize)) {
        let (c0, c1) = (self.clamp_col(x - r), self.clamp_col(x + r));
        let (r0, r1) = (self.clamp_row(y - r), self.clamp_row(y + r));
        for row in r0..=r1 {
            for col in c0..=c1 {
                let c = row * self.cols + col;
                for &n in &self.nodes[self.starts[c] as usize..self.starts[c + 1] as usize] {
                    f(n as usize);
                }
            }
        }
    }
}

impl ReferencePath {
    /// Builds a path through `points` with default [`PathOptions`].
    ///
    /// # Errors
    /// Non-finite coordinates, fewer than 2 distinct points, or a cusp.
    pub fn from_polyline(points: &[[f64; 2]]) -> Result<Self> {
        Self::from_polyline_with(points, &PathOptions::default())
    }

    /// Builds a path through `points`: drops consecutive duplicates, refuses
    /// NaN/inf and cusps, resamples evenly, smooths, fits the spline and
    /// tabulates arc length.
    ///
    /// # Errors
    /// See [`Error`]: `NonFinite`, `TooFewPoints`, `Cusp`, `InvalidOption`.
    pub fn from_polyline_with(points: &[[f64; 2]], opts: &PathOptions) -> Result<Self> {
        for (name, value) in [
            ("spacing", opts.spacing),
            ("table_step", opts.table_step),
            ("cusp_angle_deg", opts.cusp_angle_deg),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidOption { name, value });
            }
        }
        for (index, p) in points.iter().enumerate() {
            if !(p[0].is_finite() && p[1].is_finite()) {
                return Err(Error::NonFinite {
                    index,
                    x: p[0],
                    y: p[1],
                });
            }
        }
        let distinct = dedup(points);
        if distinct.len() < 2 {
            return Err(Error::TooFewPoints {
                distinct: distinct.len(),
            });
        }
        check_cusps(&distinct, opts.cusp_angle_deg)?;
        let length: f64 = distinct
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .sum();
        // the points are finite, so the length is finite or +∞ (overflow)
        if length.is_infinite() || length / opts.spacing > MAX_CONTROL_POINTS as f64 {
            return Err(Error::TooLong {
                length,
                spacing: opts.spacing,
                max: MAX_CONTROL_POINTS,
            });
        }
        let mut ctrl = resample(&distinct, opts.spacing);
        smooth(&mut ctrl, opts.smoothing_passes);
        // after smoothing, points can (rarely) coincide on very short inputs
        let ctrl = dedup(&ctrl);
        if ctrl.len() < 2 {
            return Err(Error::TooFewPoints {
                distinct: ctrl.len(),
            });
        }
        let mut knots = Vec::with_capacity(ctrl.len());
        let mut acc = 0.0;
        knots.push(0.0);
        for w in ctrl.windows(2) {
            acc += (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            knots.push(acc);
        }
        let xs: Vec<f64> = ctrl.iter().map(|p| p[0]).collect();
        let ys: Vec<f64> = ctrl.iter().map(|p| p[1]).collect();
        let sx = CubicSpline::natural(&knots, &xs);
        let sy = CubicSpline::natural(&knots, &ys);
        let mut path = Self {
            sx,
            sy,
            tab_s: Vec::new(),
            tab_u: Vec::new(),
            tab_du: Vec::new(),
            tab_seg: Vec::new(),
            tab_x: Vec::new(),
            tab_y: Vec::new(),
            length: 0.0,
            max_abs_kappa: 0.0,
            control: ctrl,
            grid: NodeGrid::default(),
            ends: [[0.0; 4]; 2],
        };
        path.tabulate(opts.table_step);
        Ok(path)
    }

    fn speed_u(&self, seg: usize, u: f64) -> f64 {
        let x = self.sx.eval(seg, u);
        let y = self.sy.eval(seg, u);
        x[1].hypot(y[1])
    }

    /// Arc length from the start of spline segment `seg` to `u`.
    fn seg_arc(&self, seg: usize, u: f64) -> f64 {
        let u0 = self.sx.knots[seg];
        let mid = 0.5 * (u0 + u);
        gauss_legendre(u0, mid, |v| self.speed_u(seg, v))
            + gauss_legendre(mid, u, |v| self.speed_u(seg, v))
    }

    fn tabulate(&mut self, step: f64) {
        let nseg = self.sx.coef.len();
        let mut seg_start = Vec::with_capacity(nseg + 1);
        let mut acc = 0.0;
        seg_start.push(0.0);
        for i in 0..nseg {
            acc += self.seg_arc(i, self.sx.knots[i + 1]);
            seg_start.push(acc);
        }
        let length = acc;
        let n_nodes = ((length / step).ceil() as usize).max(1) + 1;
        let h = length / (n_nodes - 1) as f64;
        let mut seg = 0;
        for j in 0..n_nodes {
            let s = if j + 1 == n_nodes {
                length
            } else {
                j as f64 * h
            };
            while seg + 1 < nseg && seg_start[seg + 1] <= s {
                seg += 1;
            }
            let (u0, u1) = (self.sx.knots[seg], self.sx.knots[seg + 1]);
            let target = s - seg_start[seg];
            // safeguarded Newton on S_seg(u) = target
            let seg_len = seg_start[seg + 1] - seg_start[seg];
            let mut u = u0 + (u1 - u0) * (target / seg_len).clamp(0.0, 1.0);
            let (mut lo, mut hi) = (u0, u1);
            for _ in 0..50 {
                let f = self.seg_arc(seg, u) - target;
                if f > 0.0 {
                    hi = u;
                } else {
                    lo = u;
                }
                let step_u = f / self.speed_u(seg, u);
                let mut next = u - step_u;
                if !(next > lo && next < hi) {
                    next = 0.5 * (lo + hi);
                }
                if (next - u).abs() < 1e-15 * (1.0 + u.abs()) {
                    u = next;
                    break;
                }
                u = next;
            }
            let x = self.sx.eval(seg, u);
            let y = self.sy.eval(seg, u);
            self.tab_s.push(s);
            self.tab_u.push(u);
            self.tab_du.push(1.0 / x[1].hypot(y[1]));
            self.tab_seg.push(seg);
            self.tab_x.push(x[0]);
            self.tab_y.push(y[0]);
        }
        self.length = length;
        self.grid = NodeGrid::build(&self.tab_x, &self.tab_y, 1.0f64.max(step));
        self.ends = [0.0, length].map(|s_end| {
            let p = self.eval(s_end);
            [p.x, p.y, p.theta.cos(), p.theta.sin()]
        });
        self.max_abs_kappa = self
            .tab_s
            .iter()
            .map(|&s| self.eval(s).kappa.abs())
            .fold(0.0, f64::max);
    }

    /// Path length, m.
    #[must_use]
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Largest `|κr|` over the path (on the table grid), 1/m.
    #[must_use]
    pub fn max_abs_curvature(&self) -> f64 {
        self.max_abs_kappa
    }

    /// The resampled, smoothed control points the spline passes through.
    #[must_use]
    pub fn control_points(&self) -> &[[f64; 2]] {
        &self.control
    }

    /// Table interval holding `s` (clamped).
    #[inline]
    fn interval(&self, s: f64) -> usize {
        let n = self.tab_s.len();
        let h = self.tab_s[1] - self.tab_s[0];
        ((s / h) as usize).min(n - 2)
    }

    /// Spline parameter `u(s)`, `s ∈ [0, L]`, and its segment.
    #[inline]
    fn u_of_s(&self, s: f64) -> (usize, f64) {
        let j = self.interval(s);
        let (s0, s1) = (self.tab_s[j], self.tab_s[j + 1]);
        let hj = s1 - s0;
        let t = (s - s0) / hj;
        let (u0, u1) = (self.tab_u[j], self.tab_u[j + 1]);
        let (m0, m1) = (self.tab_du[j] * hj, self.tab_du[j + 1] * hj);
        let t2 = t * t;
        let t3 = t2 * t;
        let u = (2.0 * t3 - 3.0 * t2 + 1.0) * u0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * u1
            + (t3 - t2) * m1;
        let mut seg = self.tab_seg[j];
        while seg + 1 < self.sx.coef.len() && u > self.sx.knots[seg + 1] {
            seg += 1;
        }
        (seg, u)
    }

    /// Inverse of `u_of_s` on the same Hermite interpolant (so the two agree
    /// to rounding), for `u` within the spline's range.
    fn s_of_u(&self, u: f64) -> f64 {
        let n = self.tab_u.len();
        let j = match self.tab_u.binary_search_by(|v| v.total_cmp(&u)) {
            Ok(i) => i.min(n - 2),
            Err(i) => i.saturating_sub(1).min(n - 2),
        };
        let (s0, s1) = (self.tab_s[j], self.tab_s[j + 1]);
        let hj = s1 - s0;
        let (u0, u1) = (self.tab_u[j], self.tab_u[j + 1]);
        let (m0, m1) = (self.tab_du[j] * hj, self.tab_du[j + 1] * hj);
        let mut t = ((u - u0) / (u1 - u0)).clamp(0.0, 1.0);
        for _ in 0..30 {
            let t2 = t * t;
            let t3 = t2 * t;
            let h = (2.0 * t3 - 3.0 * t2 + 1.0) * u0
                + (t3 - 2.0 * t2 + t) * m0
                + (-2.0 * t3 + 3.0 * t2) * u1
                + (t3 - t2) * m1;
            let dh = (6.0 * t2 - 6.0 * t) * u0
                + (3.0 * t2 - 4.0 * t + 1.0) * m0
                + (-6.0 * t2 + 6.0 * t) * u1
                + (3.0 * t2 - 2.0 * t) * m1;
            let dt = (h - u) / dh;
            t -= dt;
            if dt.abs() < 1e-16 {
                break;
            }
        }
        s0 + t * hj
    }

    fn eval_u(&self, s: f64, seg: usize, u: f64) -> PathPoint {
        self.eval_u_frame(s, seg, u).0
    }

    /// The path point at spline parameter `u` of `seg`, with the unit
    /// tangent `(sin θr, cos θr)`.
    #[inline]
    fn eval_u_frame(&self, s: f64, seg: usize, u: f64) -> (PathPoint, [f64; 2]) {
        let [x, x1, x2, x3] = self.sx.eval(seg, u);
        let [y, y1, y2, y3] = self.sy.eval(seg, u);
        let sp2 = x1 * x1 + y1 * y1;
        let sp = sp2.sqrt();
        let sp3 = sp2 * sp;
        let cross = x1 * y2 - y1 * x2;
        let kappa = cross / sp3;
        let dk_du = (x1 * y3 - y1 * x3) / sp3 - 3.0 * cross * (x1 * x2 + y1 * y2) / (sp3 * sp2);
        let p = PathPoint {
            s,
            x,
            y,
            theta: y1.atan2(x1),
            kappa,
            dkappa: dk_du / sp,
        };
        (p, [y1 / sp, x1 / sp])
    }

    /// [`eval`](Self::eval) with `(sin θr, cos θr)`, taken from the
    /// spline's unit tangent rather than from `θr` (no trigonometric call):
    /// the batch conversion's path look-up.
    #[must_use]
    pub fn eval_frame(&self, s: f64) -> (PathPoint, [f64; 2]) {
        if s < 0.0 || s > self.length {
            let p = self.eval(s);
            let (sn, cs) = p.theta.sin_cos();
            return (p, [sn, cs]);
        }
        let (seg, u) = self.u_of_s(s);
        self.eval_u_frame(s, seg, u)
    }

    /// `r(s)`, `θr(s)`, `κr(s)`, `κr′(s)`. Outside `[0, L]` the path goes on
    /// straight along its end tangent.
    #[must_use]
    pub fn eval(&self, s: f64) -> PathPoint {
        if s < 0.0 {
            let p = self.eval_u(0.0, 0, self.tab_u[0]);
            return extend(&p, s);
        }
        if s > self.length {
            let last = self.tab_u.len() - 1;
            let p = self.eval_u(self.length, self.tab_seg[last], self.tab_u[last]);
            return extend(&p, s - self.length);
        }
        let (seg, u) = self.u_of_s(s);
        self.eval_u(s, seg, u)
    }

    /// Cartesian position of `(s, d)`: `r(s) + d·n(s)`.
    #[must_use]
    pub fn point(&self, s: f64, d: f64) -> [f64; 2] {
        self.eval(s).offset(d)
    }

    /// Closest point of the path to `(x, y)`.
    ///
    /// With a `hint` (the previous `s` of a moving point), only a window of
    /// ±(2 m + 2|d|) around it is searched, so a call costs O(1); if the
    /// closest node lies on the window's edge the search falls back to the
    /// whole path. Without a hint the whole path is searched and the best
    /// local minima refined, which is correct on tight curves.
    #[must_use]
    pub fn project(&self, x: f64, y: f64, hint: Option<f64>) -> Projection {
        let n = self.tab_s.len();
        let h = self.tab_s[1] - self.tab_s[0];
        let dist2 = |j: usize| {
            let dx = self.tab_x[j] - x;
            let dy = self.tab_y[j] - y;
            dx * dx + dy * dy
        };
        if let Some(hs) = hint.filter(|v| v.is_finite()) {
            let c = ((hs.clamp(0.0, self.length) / h) as usize).min(n - 1);
            let d0 = dist2(c).sqrt();
            let w = (((2.0 + 2.0 * d0) / h).ceil() as usize).max(4);
            let lo = c.saturating_sub(w);
            // saturating: a point 1e300 m away makes `w` saturate to usize::MAX
            let hi = c.saturating_add(w).min(n - 1);
            // the first nearest node of the window (as `min_by` under
            // `total_cmp`), each node's distance computed once
            let (mut best, mut best_d) = (lo, dist2(lo));
            for j in lo + 1..=hi {
                let dj = dist2(j);
                if best_d.total_cmp(&dj).is_gt() {
                    (best, best_d) = (j, dj);
                }
            }
            let on_edge = (best == lo && lo > 0) || (best == hi && hi < n - 1);
            if !on_edge {
                let local = self.refine(best, x, y);
                // another branch of the path may pass closer (tight curves,
                // loops): look only at nodes within |d| + h of the point
                let reach = local.d.abs() + 2.0 * h;
                let mut better: Option<usize> = None;
                self.grid.for_each_near(x, y, reach, |j| {
                    if (j < lo || j > hi)
                        && dist2(j) < reach * reach
                        && better.is_none_or(|b| dist2(j) < dist2(b))
                    {
                        better = Some(j);
                    }
                });
                if let Some(j) = better {
                    let other = self.refine(j, x, y);
                    if other.d.abs() < local.d.abs() {
                        return self.with_extensions(x, y, other);
                    }
                }
                return self.with_extensions(x, y, local);
            }
        }
        // global: refine the three best local minima of node distance (kept
        // in order, earlier nodes first on ties, without allocating)
        let mut minima = [(f64::INFINITY, usize::MAX); 3];
        // each node's distance computed once, carried as its neighbours'
        let (mut left, mut dj) = (f64::INFINITY, dist2(0));
        for j in 0..n {
            let right = if j + 1 < n {
                dist2(j + 1)
            } else {
                f64::INFINITY
            };
            if dj <= left
                && dj <= right
                && let Some(at) = minima.iter().position(|m| dj.total_cmp(&m.0).is_lt())
            {
                minima.copy_within(at..2, at + 1);
                minima[at] = (dj, j);
            }
            (left, dj) = (dj, right);
        }
        let mut best: Option<(f64, Projection)> = None;
        for &(_, j) in minima.iter().filter(|m| m.1 != usize::MAX) {
            let p = self.refine(j, x, y);
            let e = p.d.abs();
            if best.as_ref().is_none_or(|b| e < b.0) {
                best = Some((e, p));
            }
        }
        let found = best.map_or(Projection { s: 0.0, d: 0.0 }, |b| b.1);
        self.with_extensions(x, y, found)
    }

    /// The straight extensions before the start and past the end can be
    /// closer than any point of the path proper.
    fn with_extensions(&self, x: f64, y: f64, found: Projection) -> Projection {
        let mut best = found;
        let before = self.project_extension(0.0, x, y);
        if before.s < 0.0 && before.d.abs() < best.d.abs() {
            best = before;
        }
        let after = self.project_extension(self.length, x, y);
        if after.s > self.length && after.d.abs() < best.d.abs() {
            best = after;
        }
        best
    }

    /// Safeguarded Newton on `f(u) = (r(u) − p)·r′(u) = 0` near node `j`.
    fn refine(&self, j: usize, x: f64, y: f64) -> Projection {
        let n = self.tab_s.len();
        let u_lo = self.tab_u[j.saturating_sub(1)];
        let u_hi = self.tab_u[(j + 1).min(n - 1)];
        let f = |u: f64| {
            let seg = self.sx.segment(u);
            let a = self.sx.eval(seg, u);
            let b = self.sy.eval(seg, u);
            let (rx, ry) = (a[0] - x, b[0] - y);
            (
                rx * a[1] + ry * b[1],
                a[1] * a[1] + b[1] * b[1] + rx * a[2] + ry * b[2],
            )
        };
        let (f_lo, _) = f(u_lo);
        let (f_hi, _) = f(u_hi);
        // the point lies before the start / past the end of the path
        if j <= 1 && f_lo > 0.0 {
            return self.project_extension(0.0, x, y);
        }
        if j + 1 >= n - 1 && f_hi < 0.0 {
            return self.project_extension(self.length, x, y);
        }
        let u = if f_lo >= 0.0 {
            u_lo
        } else if f_hi <= 0.0 {
            u_hi
        } else {
            let (mut lo, mut hi) = (u_lo, u_hi);
            let mut u = self.tab_u[j];
            for _ in 0..60 {
                let (fu, dfu) = f(u);
                if fu > 0.0 {
                    hi = u;
                } else {
                    lo = u;
                }
                let mut next = if dfu > 0.0 {
                    u - fu / dfu
                } else {
                    0.5 * (lo + hi)
                };
                if !(next > lo && next < hi) {
                    next = 0.5 * (lo + hi);
                }
                let done = (next - u).abs() < 1e-15 * (1.0 + u.abs());
                u = next;
                if done {
                    break;
                }
            }
            u
        };
        let s = self.s_of_u(u).clamp(0.0, self.length);
        let p = self.eval(s);
        let d = (y - p.y) * p.theta.cos() - (x - p.x) * p.theta.sin();
        Projection { s, d }
    }

    /// `(x, y)` projected on the straight extension of the path past the
    /// end at `s_end` (0 or `length()`: the frame kept in `ends`).
    fn project_extension(&self, s_end: f64, x: f64, y: f64) -> Projection {
        let [px, py, c, sn] = self.ends[usize::from(s_end > 0.0)];
        let (dx, dy) = (x - px, y - py);
        Projection {
            s: s_end + dx * c + dy * sn,
            d: dy * c - dx * sn,
        }
    }

    /// Path points every `step` metres from 0 to `length()` (for drawing and
    /// corridor construction).
    #[must_use]
    pub fn sample(&self, step: f64) -> Vec<PathPoint> {
        let step = if step.is_finite() && step > 0.0 {
            step
        } else {
            self.length.max(1e-3)
        };
        let n = (self.length / step).ceil() as usize;
        (0..=n)
            .map(|i| self.eval((i as f64 * step).min(self.length)))
            .collect()
    }
}

fn extend(p: &PathPoint, ds: f64) -> PathPoint {
    PathPoint {
        s: p.s + ds,
        x: p.x + ds * p.theta.cos(),
        y: p.y + ds * p.theta.sin(),
        theta: p.theta,
        kappa: 0.0,
        dkappa: 0.0,
    }
}

fn dedup(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(points.len());
    for p in points {
        if out
            .last()
            .is_some_and(|q| (p[0] - q[0]).hypot(p[1] - q[1]) < 1e-6)
        {
            continue;
        }
        out.push(*p);
    }
    out
}

fn check_cusps(points: &[[f64; 2]], max_deg: f64) -> Result<()> {
    for (i, w) in points.windows(3).enumerate() {
        let a = [w[1][0] - w[0][0], w[1][1] - w[0][1]];
        let b = [w[2][0] - w[1][0], w[2][1] - w[1][1]];
        let cross = a[0] * b[1] - a[1] * b[0];
        let dot = a[0] * b[0] + a[1] * b[1];
        let angle_deg = cross.atan2(dot).abs().to_degrees();
        if angle_deg > max_deg {
            return Err(Error::Cusp {
                index: i + 1,
                angle_deg,
            });
        }
    }
    Ok(())
}

fn resample(points: &[[f64; 2]], spacing: f64) -> Vec<[f64; 2]> {
    let mut cum = vec![0.0];
    for w in points.windows(2) {
        let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        cum.push(cum.last().copied().unwrap_or(0.0) + l);
    }
    let total = cum.last().copied().unwrap_or(0.0);
    let n = ((total / spacing).ceil() as usize).max(1);
    let mut out = Vec::with_capacity(n + 1);
    let mut k = 0;
    for i in 0..=n {
        let s = total * i as f64 / n as f64;
        while k + 2 < cum.len() && cum[k + 1] < s {
            k += 1;
        }
        let seg = cum[k + 1] - cum[k];
        let t = if seg > 0.0 {
            ((s - cum[k]) / seg).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push([
            points[k][0] + t * (points[k + 1][0] - points[k][0]),
            points[k][1] + t * (points[k + 1][1] - points[k][1]),
        ]);
    }
    out
}

fn smooth(points: &mut [[f64; 2]], passes: usize) {
    let n = points.len();
    if n < 3 {
        return;
    }
    let mut tmp = points.to_vec();
    for _ in 0..passes {
        for i in 1..n - 1 {
            for c in 0..2 {
                tmp[i][c] = 0.25 * points[i - 1][c] + 0.5 * points[i][c] + 0.25 * points[i + 1][c];
            }
        }
        points[1..n - 1].copy_from_slice(&tmp[1..n - 1]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn circle(r: f64, n: usize, sweep: f64) -> Vec<[f64; 2]> {
        (0..=n)
            .map(|i| {
                let a = sweep * i as f64 / n as f64;
                [r * a.sin(), r * (1.0 - a.cos())]
            })
            .collect()
    }

    /// Regression (fuzz target `planner`): a polyline with 1e300 m
    /// coordinates made `resample` overflow its point count (a panic in
    /// debug, an endless loop in release).
    #[test]
    fn huge_coordinates_are_refused_not_resampled_without_bound() {
        for points in [
            [[0.0, 0.0], [1e300, 0.0]],
            [[-1.7e308, 0.0], [1.7e308, 1.0]],
            [[0.0, 0.0], [2e7, 0.0]],
        ] {
            let err = ReferencePath::from_polyline(&points).expect_err("too long");
            assert!(matches!(err, Error::TooLong { .. }), "{err}");
        }
        assert!(ReferencePath::from_polyline(&[[0.0, 0.0], [1e3, 0.0]]).is_ok());
    }

    /// Regression (fuzz target `planner`): projecting a point 1e300 m away
    /// with a hint overflowed the search window's upper end.
    #[test]
    fn projecting_a_very_distant_point_with_a_hint_does_not_overflow() {
        let path = ReferencePath::from_polyline(&[[0.0, 0.0], [30.0, 0.0]]).expect("path");
        for (x, y) in [(0.0, 1e300), (1e300, -1e300), (-1.7e308, 0.0)] {
            let p = path.project(x, y, Some(5.0));
            assert!(p.s.is_finite(), "{p:?}");
        }
    }

    #[test]
    fn straight_line_is_exact() {
        let p = ReferencePath::from_polyline(&[[0.0, 0.0], [3.0, 4.0]]).unwrap();
        assert_relative_eq!(p.length(), 5.0, epsilon = 1e-12);
        let q = p.eval(2.5);
        assert_relative_eq!(q.x, 1.5, epsilon = 1e-12);
        assert_relative_eq!(q.y, 2.0, epsilon = 1e-12);
        assert_relative_eq!(q.kappa, 0.0, epsilon = 1e-12);
    }

    #[test]
    fn circle_curvature_matches_radius() {
        let path = ReferencePath::from_polyline_with(
            &circle(5.0, 200, 1.5),
            &PathOptions {
                smoothing_passes: 0,
                ..PathOptions::default()
            },
        )
        .unwrap();
        assert_relative_eq!(path.length(), 7.5, epsilon = 1e-3);
        let mid = path.eval(3.75);
        assert_relative_eq!(mid.kappa, 0.2, epsilon = 1e-3);
        assert!(mid.dkappa.abs() < 1e-2);
    }

    #[test]
    fn dkappa_is_derivative_of_kappa() {
        let pts: Vec<[f64; 2]> = (0..40)
            .map(|i| [i as f64, (i as f64 * 0.3).sin() * 2.0])
            .collect();
        let path = ReferencePath::from_polyline(&pts).unwrap();
        for s in [3.3, 10.1, 20.7, 31.0] {
            let h = 1e-5;
            let fd = (path.eval(s + h).kappa - path.eval(s - h).kappa) / (2.0 * h);
            assert_relative_eq!(path.eval(s).dkappa, fd, epsilon = 1e-5, max_relative = 1e-4);
            let fd_th = (path.eval(s + h).theta - path.eval(s - h).theta) / (2.0 * h);
            assert_relative_eq!(
                path.eval(s).kappa,
                fd_th,
                epsilon = 1e-6,
                max_relative = 1e-5
            );
        }
    }

    #[test]
    fn arc_length_is_arc_length() {
        let pts: Vec<[f64; 2]> = (0..30)
            .map(|i| [i as f64, (i as f64 * 0.4).cos() * 1.5])
            .collect();
        let path = ReferencePath::from_polyline(&pts).unwrap();
        // |dr/ds| = 1 along the whole path
        for k in 1..200 {
            let s = path.length() * k as f64 / 200.0;
            let h = 1e-6;
            let a = path.eval(s - h);
            let b = path.eval(s + h);
            let speed = (b.x - a.x).hypot(b.y - a.y) / (2.0 * h);
            assert_relative_eq!(speed, 1.0, epsilon = 1e-6);
        }
    }

    #[test]
    fn degenerate_inputs_are_refused_or_repaired() {
        assert!(matches!(
            ReferencePath::from_polyline(&[[0.0, 0.0]]),
            Err(Error::TooFewPoints { distinct: 1 })
        ));
        assert!(matches!(
            ReferencePath::from_polyline(&[[1.0, 1.0], [1.0, 1.0], [1.0, 1.0]]),
            Err(Error::TooFewPoints { distinct: 1 })
        ));
        assert!(matches!(
            ReferencePath::from_polyline(&[[0.0, 0.0], [f64::NAN, 1.0]]),
            Err(Error::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            ReferencePath::from_polyline(&[[0.0, 0.0], [5.0, 0.0], [1.0, 0.1]]),
            Err(Error::Cusp { index: 1, .. })
        ));
        let p = ReferencePath::from_polyline(&[[0.0, 0.0], [0.0, 0.0], [4.0, 0.0], [4.0, 0.0]])
            .unwrap();
        assert_relative_eq!(p.length(), 4.0, epsilon = 1e-12);
    }

    #[test]
    fn projection_with_and_without_hint_agree_and_extend() {
        let path = ReferencePath::from_polyline(&circle(2.0, 100, 3.0)).unwrap();
        for (s, d) in [(0.5, 0.3), (2.0, -0.5), (4.0, 1.0), (5.5, -1.2)] {
            let q = path.point(s, d);
            let a = path.project(q[0], q[1], None);
            let b = path.project(q[0], q[1], Some(s + 0.3));
            assert_relative_eq!(a.s, s, epsilon = 1e-9);
            assert_relative_eq!(a.d, d, epsilon = 1e-9);
            assert_relative_eq!(b.s, s, epsilon = 1e-9);
        }
        let q = path.point(-1.5, 0.4);
        let a = path.project(q[0], q[1], None);
        assert_relative_eq!(a.s, -1.5, epsilon = 1e-9);
        assert_relative_eq!(a.d, 0.4, epsilon = 1e-9);
        let q = path.point(path.length() + 2.0, -0.3);
        let a = path.project(q[0], q[1], Some(path.length()));
        assert_relative_eq!(a.s, path.length() + 2.0, epsilon = 1e-9);
    }
}

//! From a lanelet map to what a planner follows: the route (Dijkstra through
//! successors, lane changes only as a fallback), the reference path (joined
//! centre lines, extended past the goal, smoothed) and the corridor (the
//! route's bounds crossed by the path normals).

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap, HashSet};

use amble_path::{ReferencePath, wrap_angle};
use amble_world::{Corridor, point_in_polygon};

use crate::error::{Error, Result};
use crate::geom;
use crate::{Lanelet, LoadOptions};

/// Longest reference path accepted, m.
pub(crate) const MAX_PATH_LENGTH: f64 = 50_000.0;

/// How one route lanelet is entered from the one before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Step {
    Start,
    Successor,
    LaneChange,
}

/// The result of routing: ids, lengths, path and corridor.
#[derive(Debug, Clone)]
pub(crate) struct RouteGeometry {
    pub route: Vec<i64>,
    pub route_length: f64,
    /// Arc length of the route's end (before the extension) on the path, m.
    pub route_end_s: f64,
    pub reference: ReferencePath,
    pub corridor: Corridor,
}

/// A left/right bound pair that the corridor may use.
struct Strip<'a> {
    left: std::borrow::Cow<'a, [[f64; 2]]>,
    right: std::borrow::Cow<'a, [[f64; 2]]>,
}

#[derive(Clone, Copy, PartialEq)]
struct Entry {
    cost: f64,
    node: usize,
}
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.cost.total_cmp(&self.cost)
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Lanelets containing `p`, or the nearest one if none does.
pub(crate) fn lanelets_at(lanelets: &[Lanelet], p: [f64; 2]) -> Vec<usize> {
    let inside: Vec<usize> = lanelets
        .iter()
        .enumerate()
        .filter(|(_, l)| point_in_polygon(&l.polygon(), p))
        .map(|(i, _)| i)
        .collect();
    if !inside.is_empty() {
        return inside;
    }
    lanelets
        .iter()
        .enumerate()
        .map(|(i, l)| (i, geom::dist_to_boundary(&l.polygon(), p)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| vec![i])
        .unwrap_or_default()
}

/// Start candidates at `p` heading `theta`: the lanelets at `p` whose
/// direction there is within 90° of `theta` (all of them if none is).
fn start_candidates(lanelets: &[Lanelet], p: [f64; 2], theta: f64) -> Vec<usize> {
    let at = lanelets_at(lanelets, p);
    let aligned: Vec<usize> = at
        .iter()
        .copied()
        .filter(|&i| {
            let c = &lanelets[i].centre;
            let (s, _) = geom::project(c, p);
            wrap_angle(geom::heading_at(c, s) - theta).abs() < std::f64::consts::FRAC_PI_2
        })
        .collect();
    if aligned.is_empty() { at } else { aligned }
}

/// Multi-source Dijkstra; `lane_change_penalty = None` allows successors only.
fn dijkstra(
    lanelets: &[Lanelet],
    index: &HashMap<i64, usize>,
    sources: &[(usize, f64)],
    goals: &HashSet<usize>,
    lane_change_penalty: Option<f64>,
) -> Option<Vec<(usize, Step)>> {
    let n = lanelets.len();
    let mut cost = vec![f64::INFINITY; n];
    let mut prev: Vec<Option<(usize, Step)>> = vec![None; n];
    let mut heap = BinaryHeap::new();
    for &(i, c) in sources {
        if c < cost[i] {
            cost[i] = c;
            heap.push(Entry { cost: c, node: i });
        }
    }
    let mut reached = None;
    while let Some(Entry { cost: c, node }) = heap.pop() {
        if c > cost[node] {
            continue;
        }
        if goals.contains(&node) {
            reached = Some(node);
            break;
        }
        let l = &lanelets[node];
        let mut edges: Vec<(usize, f64, Step)> = l
            .successors
            .iter()
            .filter_map(|id| index.get(id))
            .map(|&j| (j, lanelets[j].length(), Step::Successor))
            .collect();
        if let Some(pen) = lane_change_penalty {
            for adj in [l.adjacent_left, l.adjacent_right].into_iter().flatten() {
                if let (true, Some(&j)) = (adj.same_direction, index.get(&adj.id)) {
                    edges.push((j, pen, Step::LaneChange));
                }
            }
        }
        for (j, w, step) in edges {
            let nc = c + w;
            if nc < cost[j] {
                cost[j] = nc;
                prev[j] = Some((node, step));
                heap.push(Entry { cost: nc, node: j });
            }
        }
    }
    let mut node = reached?;
    let mut out = Vec::new();
    let mut guard = 0;
    while let Some((p, step)) = prev[node] {
        out.push((node, step));
        node = p;
        guard += 1;
        if guard > n {
            return None;
        }
    }
    out.push((node, Step::Start));
    out.reverse();
    Some(out)
}

/// Routes from the start to the goal lanelets and builds the path and corridor.
pub(crate) fn build(
    file: &str,
    lanelets: &[Lanelet],
    start: [f64; 2],
    start_heading: f64,
    goal_lanelets: &[usize],
    statics: &[Vec<[f64; 2]>],
    opts: &LoadOptions,
) -> Result<RouteGeometry> {
    let index: HashMap<i64, usize> = lanelets
        .iter()
        .enumerate()
        .map(|(i, l)| (l.id, i))
        .collect();
    let starts = start_candidates(lanelets, start, start_heading);
    let sources: Vec<(usize, f64)> = starts
        .iter()
        .map(|&i| {
            let c = &lanelets[i].centre;
            (i, (geom::length(c) - geom::project(c, start).0).max(0.0))
        })
        .collect();
    let goals: HashSet<usize> = goal_lanelets.iter().copied().collect();
    let route = dijkstra(lanelets, &index, &sources, &goals, None)
        .or_else(|| {
            dijkstra(
                lanelets,
                &index,
                &sources,
                &goals,
                Some(opts.lane_change_penalty),
            )
        })
        .ok_or_else(|| Error::NoRoute {
            file: file.to_owned(),
            from: starts.iter().map(|&i| lanelets[i].id).collect(),
            to: goal_lanelets.iter().map(|&i| lanelets[i].id).collect(),
        })?;
    geometry(file, lanelets, &index, &route, start, statics, opts)
}

/// Lane following for a goal with no position: from the start lanelet (of
/// the candidates at the start, the one whose direction there is closest
/// to `start_heading`), successor after successor, each time the one whose
/// end heading differs least from the current lanelet's end heading (ties:
/// the smaller id), until the chain is at least `min_length` long past the
/// start, has no successor, or would enter a lanelet it already holds.
pub(crate) fn build_following(
    file: &str,
    lanelets: &[Lanelet],
    start: [f64; 2],
    start_heading: f64,
    min_length: f64,
    statics: &[Vec<[f64; 2]>],
    opts: &LoadOptions,
) -> Result<RouteGeometry> {
    let index: HashMap<i64, usize> = lanelets
        .iter()
        .enumerate()
        .map(|(i, l)| (l.id, i))
        .collect();
    let first = start_candidates(lanelets, start, start_heading)
        .into_iter()
        .map(|i| {
            let c = &lanelets[i].centre;
            let (s, _) = geom::project(c, start);
            (
                i,
                wrap_angle(geom::heading_at(c, s) - start_heading).abs(),
                s,
            )
        })
        .min_by(|a, b| {
            a.1.total_cmp(&b.1)
                .then(lanelets[a.0].id.cmp(&lanelets[b.0].id))
        })
        .ok_or_else(|| Error::NoRoute {
            file: file.to_owned(),
            from: Vec::new(),
            to: Vec::new(),
        })?;
    let chain = follow(lanelets, &index, first.0, min_length + first.2);
    let route: Vec<(usize, Step)> = chain
        .iter()
        .enumerate()
        .map(|(k, &i)| (i, if k == 0 { Step::Start } else { Step::Successor }))
        .collect();
    geometry(file, lanelets, &index, &route, start, statics, opts)
}

/// End heading of a lanelet's centre line.
fn end_heading(l: &Lanelet) -> f64 {
    geom::heading_at(&l.centre, geom::length(&l.centre))
}

/// The lane-following chain from `first` (see [`build_following`]): at
/// least `min_length` of centre line from `first`'s start, where the map
/// allows.
fn follow(
    lanelets: &[Lanelet],
    index: &HashMap<i64, usize>,
    first: usize,
    min_length: f64,
) -> Vec<usize> {
    let mut chain = vec![first];
    let mut seen: HashSet<usize> = chain.iter().copied().collect();
    let mut length = lanelets[first].length();
    let mut cur = first;
    while length < min_length {
        let h = end_heading(&lanelets[cur]);
        let next = lanelets[cur]
            .successors
            .iter()
            .filter_map(|id| index.get(id).copied())
            .map(|j| (j, wrap_angle(end_heading(&lanelets[j]) - h).abs()))
            .min_by(|a, b| {
                a.1.total_cmp(&b.1)
                    .then(lanelets[a.0].id.cmp(&lanelets[b.0].id))
            });
        let Some((j, _)) = next else { break };
        if !seen.insert(j) {
            break;
        }
        chain.push(j);
        length += lanelets[j].length();
        cur = j;
    }
    chain
}

/// The nearest lanelet to `p`: its index, the distance from `p` to its
/// outline (0 inside) and half its width at the point of its centre line
/// nearest `p`, m. `None` without lanelets.
pub(crate) fn nearest_lanelet(lanelets: &[Lanelet], p: [f64; 2]) -> Option<(usize, f64, f64)> {
    let (i, d) = lanelets
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let d = if l.contains(p) {
                0.0
            } else {
                geom::dist_to_boundary(&l.polygon(), p)
            };
            (i, d)
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let l = &lanelets[i];
    let len = l.length();
    let frac = if len > 0.0 {
        geom::project(&l.centre, p).0 / len
    } else {
        0.0
    };
    let at = |b: &[[f64; 2]]| {
        let cum = geom::cumulative(b);
        geom::point_at(b, &cum, frac * geom::length(b))
    };
    Some((i, d, 0.5 * geom::dist(at(&l.left), at(&l.right))))
}

/// The path and corridor of a route.
fn geometry(
    file: &str,
    lanelets: &[Lanelet],
    index: &HashMap<i64, usize>,
    route: &[(usize, Step)],
    start: [f64; 2],
    statics: &[Vec<[f64; 2]>],
    opts: &LoadOptions,
) -> Result<RouteGeometry> {
    // centre polyline; a lane change crosses over between 30 % and 70 % of
    // the remaining length of the lanelet it leaves
    let mut pts: Vec<[f64; 2]> = Vec::new();
    let mut enter = 0.0;
    for (k, &(i, _)) in route.iter().enumerate() {
        let c = &lanelets[i].centre;
        let len = geom::length(c);
        let base = if k == 0 && route.get(1).is_some_and(|r| r.1 == Step::LaneChange) {
            geom::project(c, start).0
        } else {
            enter
        };
        let (leave, next_enter) = match route.get(k + 1) {
            Some(&(j, Step::LaneChange)) => {
                let rest = (len - base).max(0.0);
                let f = if len > 0.0 {
                    (base + 0.7 * rest) / len
                } else {
                    0.0
                };
                (base + 0.3 * rest, f * geom::length(&lanelets[j].centre))
            }
            _ => (len, 0.0),
        };
        let from = if k == 0 { 0.0 } else { enter };
        pts.extend(geom::slice(c, from, leave.max(from)));
        enter = next_enter;
    }
    let mut pts = geom::dedup_near(&pts, 0.05);
    let route_length = geom::length(&pts);
    if route_length > MAX_PATH_LENGTH || !route_length.is_finite() {
        return Err(Error::PathTooLong {
            file: file.to_owned(),
            length: route_length,
            max: MAX_PATH_LENGTH,
        });
    }

    let route_end = pts.last().copied().unwrap_or(start);

    // straight extension past the goal, with matching bounds
    let mut strips: Vec<Strip> = route
        .iter()
        .map(|&(i, _)| Strip {
            left: (&lanelets[i].left[..]).into(),
            right: (&lanelets[i].right[..]).into(),
        })
        .collect();
    let ext = opts.goal_extension;
    if ext > 0.0 && pts.len() >= 2 {
        let (a, b) = (pts[pts.len() - 2], pts[pts.len() - 1]);
        let l = geom::dist(a, b);
        if l > 0.0 {
            let u = [(b[0] - a[0]) / l, (b[1] - a[1]) / l];
            let far = |p: [f64; 2]| [p[0] + ext * u[0], p[1] + ext * u[1]];
            pts.push(far(b));
            if let Some(&(last, _)) = route.last() {
                let lan = &lanelets[last];
                if let (Some(&le), Some(&re)) = (lan.left.last(), lan.right.last()) {
                    strips.push(Strip {
                        left: vec![le, far(le)].into(),
                        right: vec![re, far(re)].into(),
                    });
                }
            }
        }
    }
    let reference =
        ReferencePath::from_polyline_with(&pts, &opts.path).map_err(|cause| Error::Path {
            file: file.to_owned(),
            cause,
        })?;

    // the same-direction neighbours of the route's lanelets (not theirs in
    // turn): room to sample a lane change or an evasion into; each joins
    // the corridor only where its bounds touch the route's (see `corridor`).
    // The opposite-direction neighbours across a bound not marked solid are
    // overtaking room, joined only near a static obstacle (below)
    let mut adjacent: Vec<Strip> = Vec::new();
    let mut opposite: Vec<Strip> = Vec::new();
    if opts.corridor_adjacent {
        let mut seen: HashSet<usize> = route.iter().map(|r| r.0).collect();
        for &(i, _) in route {
            let l = &lanelets[i];
            let sides = [(l.adjacent_left, true), (l.adjacent_right, false)];
            for (adj, left) in sides {
                let Some((adj, &j)) = adj.and_then(|a| index.get(&a.id).map(|j| (a, j))) else {
                    continue;
                };
                if seen.contains(&j) {
                    continue;
                }
                let n = &lanelets[j];
                if adj.same_direction {
                    seen.insert(j);
                    adjacent.push(Strip {
                        left: (&n.left[..]).into(),
                        right: (&n.right[..]).into(),
                    });
                    continue;
                }
                // the shared bound, as each lanelet records it: an
                // opposite-direction neighbour has it on the same side
                // (its left bound is the route lanelet's left one, walked
                // the other way); maps often mark it on only one of the
                // two, so it is solid when either says so
                let (mine, theirs) = if left {
                    (&l.left_marking, &n.left_marking)
                } else {
                    (&l.right_marking, &n.right_marking)
                };
                if opts.overtake_lead > 0.0
                    && !is_solid(mine.as_deref())
                    && !is_solid(theirs.as_deref())
                {
                    // joined once; one turned down here may still be
                    // joined from another route lanelet with a broken bound
                    seen.insert(j);
                    // seen from the route, its left bound is on the right
                    opposite.push(Strip {
                        left: (&n.right[..]).into(),
                        right: (&n.left[..]).into(),
                    });
                }
            }
        }
    }
    // the corridor ends where the mapped road does: the straight extension
    // past it only gives the path room beyond the goal and is not drivable
    let route_end_s = reference
        .project(route_end[0], route_end[1], None)
        .s
        .clamp(0.0, reference.length());
    let step = opts.corridor_step;
    let mut built = corridor(file, &reference, &strips, &adjacent, &[], step)?;
    if !opposite.is_empty() {
        let stretches = blocked_stretches(&reference, &built, statics, opts.overtake_lead);
        if !stretches.is_empty() {
            let room = Overtaking {
                strips: &opposite,
                stretches: &stretches,
            };
            built = corridor(file, &reference, &strips, &adjacent, &[room], step)?;
        }
    }
    let corridor = built.with_end(route_end_s);
    Ok(RouteGeometry {
        route: route.iter().map(|&(i, _)| lanelets[i].id).collect(),
        route_length,
        route_end_s,
        reference,
        corridor,
    })
}

/// A bound marked `solid` or `broad_solid`: not to be crossed to overtake.
fn is_solid(marking: Option<&str>) -> bool {
    matches!(marking, Some("solid" | "broad_solid"))
}

/// Opposite-direction lanelets beside the route, usable as overtaking room
/// along `stretches` (`[s_from, s_to]` of the reference path).
struct Overtaking<'a> {
    strips: &'a [Strip<'a>],
    stretches: &'a [(f64, f64)],
}

impl Overtaking<'_> {
    fn covers(&self, s: f64) -> bool {
        self.stretches.iter().any(|&(a, b)| (a..=b).contains(&s))
    }
}

/// Where static obstacles stand in the corridor: for each obstacle outline
/// (world frame) whose projection on the path overlaps the corridor at
/// the middle of its arc-length range `[s_min, s_max]`, the stretch
/// `[s_min − lead, s_max + lead]` (overlapping stretches merged, in
/// order). Outlines that project off the path's ends are skipped.
fn blocked_stretches(
    path: &ReferencePath,
    corridor: &Corridor,
    statics: &[Vec<[f64; 2]>],
    lead: f64,
) -> Vec<(f64, f64)> {
    let len = path.length();
    let mut out: Vec<(f64, f64)> = Vec::new();
    for outline in statics {
        let (mut s_lo, mut s_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut d_lo, mut d_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in outline {
            let f = path.project(p[0], p[1], None);
            s_lo = s_lo.min(f.s);
            s_hi = s_hi.max(f.s);
            d_lo = d_lo.min(f.d);
            d_hi = d_hi.max(f.d);
        }
        if !(s_lo.is_finite() && s_hi.is_finite()) || s_hi <= 0.0 || s_lo >= len {
            continue;
        }
        let (right, left) = corridor.bounds(0.5 * (s_lo + s_hi));
        if d_hi > right && d_lo < left {
            out.push((s_lo - lead, s_hi + lead));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, f64)> = Vec::with_capacity(out.len());
    for (a, b) in out {
        match merged.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => merged.push((a, b)),
        }
    }
    merged
}

/// Lateral interval `(d_right, d_left)` of a strip on the normal line at
/// `o` with direction `n`, from the nearest crossing of each bound.
fn strip_interval(strip: &Strip, o: [f64; 2], n: [f64; 2]) -> Option<(f64, f64)> {
    let nearest = |p: &[[f64; 2]]| {
        geom::line_hits(p, o, n)
            .into_iter()
            .min_by(|a, b| a.abs().total_cmp(&b.abs()))
    };
    let l = nearest(&strip.left)?;
    let r = nearest(&strip.right)?;
    (l - r > 1e-3).then_some((r, l))
}

/// Corridor samples every `step` of s; samples where no bound is crossed are
/// interpolated from their neighbours.
fn corridor(
    file: &str,
    path: &ReferencePath,
    strips: &[Strip],
    adjacent: &[Strip],
    overtaking: &[Overtaking],
    step: f64,
) -> Result<Corridor> {
    const TOL: f64 = 0.05;
    const NEAR: f64 = 0.5;
    let len = path.length();
    let step = if step.is_finite() && step > 0.0 {
        step
    } else {
        0.5
    };
    let mut s_list: Vec<f64> = (0..)
        .map(|k| f64::from(k) * step)
        .take_while(|&s| s < len - 1e-6)
        .collect();
    s_list.push(len);
    let mut vals: Vec<Option<(f64, f64)>> = Vec::with_capacity(s_list.len());
    for &s in &s_list {
        let p = path.eval(s);
        let o = [p.x, p.y];
        let n = [-p.theta.sin(), p.theta.cos()];
        let intervals: Vec<(f64, f64)> = strips
            .iter()
            .filter_map(|st| strip_interval(st, o, n))
            .collect();
        let containing: Vec<&(f64, f64)> = intervals
            .iter()
            .filter(|(r, l)| *r <= TOL && *l >= -TOL)
            .collect();
        let mut v = if containing.is_empty() {
            // the path strays from the lanelets: take the nearest within NEAR
            intervals
                .iter()
                .map(|&(r, l)| ((r, l), r.max(0.0) - l.min(0.0)))
                .filter(|(_, gap)| *gap <= NEAR)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|x| x.0)
        } else {
            Some(
                containing
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |acc, (r, l)| {
                        (acc.0.min(*r), acc.1.max(*l))
                    }),
            )
        };
        if let Some((r, l)) = v.as_mut() {
            // route lanelets beside the ones holding the path (a lane
            // change) and, if asked, adjacent same-direction lanelets
            let mut extra: Vec<(f64, f64)> = intervals.clone();
            extra.extend(adjacent.iter().filter_map(|st| strip_interval(st, o, n)));
            for room in overtaking.iter().filter(|r| r.covers(s)) {
                extra.extend(room.strips.iter().filter_map(|st| strip_interval(st, o, n)));
            }
            let mut grown = true;
            while grown {
                grown = false;
                for &(ar, al) in &extra {
                    if ar <= *l + TOL && al >= *r - TOL && (ar < *r - 1e-9 || al > *l + 1e-9) {
                        *r = r.min(ar);
                        *l = l.max(al);
                        grown = true;
                    }
                }
            }
        }
        vals.push(v);
    }
    let valid: Vec<usize> = (0..vals.len()).filter(|&i| vals[i].is_some()).collect();
    if valid.is_empty() {
        return Err(Error::CorridorUnbuildable {
            file: file.to_owned(),
            samples: vals.len(),
        });
    }
    let (mut right, mut left) = (
        Vec::with_capacity(vals.len()),
        Vec::with_capacity(vals.len()),
    );
    let mut k = 0; // index into `valid` of the first valid sample at or after i
    for i in 0..vals.len() {
        while k < valid.len() && valid[k] < i {
            k += 1;
        }
        let (r, l) = match vals[i] {
            Some(v) => v,
            None => {
                let after = valid.get(k).copied();
                let before = k.checked_sub(1).map(|b| valid[b]);
                match (before, after) {
                    (Some(b), Some(a)) => {
                        let (vb, va) = (vals[b].unwrap_or_default(), vals[a].unwrap_or_default());
                        let w = (s_list[i] - s_list[b]) / (s_list[a] - s_list[b]);
                        (vb.0 + w * (va.0 - vb.0), vb.1 + w * (va.1 - vb.1))
                    }
                    (Some(b), None) => vals[b].unwrap_or_default(),
                    (None, Some(a)) => vals[a].unwrap_or_default(),
                    (None, None) => (0.0, 0.0),
                }
            }
        };
        right.push(r);
        left.push(l);
    }
    Corridor::new(s_list, right, left).map_err(|cause| Error::Corridor {
        file: file.to_owned(),
        cause,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Adjacent;

    /// Makes `right` and `left` same-direction neighbours.
    fn side_by_side(right: &mut Lanelet, left: &mut Lanelet) {
        right.adjacent_left = Some(Adjacent {
            id: left.id,
            same_direction: true,
        });
        left.adjacent_right = Some(Adjacent {
            id: right.id,
            same_direction: true,
        });
    }

    fn straight(id: i64, x0: f64, x1: f64, y: f64) -> Lanelet {
        let left = vec![[x0, y + 1.5], [x1, y + 1.5]];
        let right = vec![[x0, y - 1.5], [x1, y - 1.5]];
        Lanelet {
            id,
            centre: geom::centre_line(&left, &right),
            left,
            right,
            predecessors: vec![],
            successors: vec![],
            adjacent_left: None,
            adjacent_right: None,
            lanelet_types: vec![],
            speed_limit: None,
            left_marking: None,
            right_marking: None,
        }
    }

    #[test]
    fn routes_through_successors_and_builds_corridor() {
        let mut a = straight(1, 0.0, 50.0, 0.0);
        let b = straight(2, 50.0, 100.0, 0.0);
        a.successors.push(2);
        let lanelets = vec![a, b];
        let g = build(
            "t",
            &lanelets,
            [5.0, 0.0],
            0.0,
            &[1],
            &[],
            &LoadOptions::default(),
        )
        .unwrap();
        assert_eq!(g.route, vec![1, 2]);
        assert!((g.route_length - 100.0).abs() < 1e-9);
        assert!((g.reference.length() - 120.0).abs() < 1e-6);
        let (r, l) = g.corridor.bounds(60.0);
        assert!((r + 1.5).abs() < 1e-6 && (l - 1.5).abs() < 1e-6);
        // the extension past the goal keeps the width
        assert!((g.corridor.width(115.0) - 3.0).abs() < 1e-6);
    }

    #[test]
    fn falls_back_to_a_lane_change() {
        let mut a = straight(1, 0.0, 50.0, 0.0);
        let mut b = straight(2, 0.0, 50.0, 3.0);
        side_by_side(&mut a, &mut b);
        let lanelets = vec![a, b];
        let opts = LoadOptions::default();
        let g = build("t", &lanelets, [5.0, 0.0], 0.0, &[0], &[], &opts).unwrap();
        assert_eq!(g.route, vec![1]);
        let g = build("t", &lanelets, [5.0, 0.0], 0.0, &[1], &[], &opts).unwrap();
        assert_eq!(g.route, vec![1, 2]);
        // the path crosses over between 18.5 m and 36.5 m
        let p = g.reference.eval(g.reference.length() - 25.0);
        assert!((p.y - 3.0).abs() < 1e-3, "{p:?}");
        assert!((g.corridor.width(5.0) - 6.0).abs() < 1e-6);
        // both lanes of the change form the corridor
        let mid = g.reference.project(27.5, 1.5, None);
        assert!((g.corridor.width(mid.s) - 6.0).abs() < 0.2);
    }

    #[test]
    fn adjacent_flag_widens_the_corridor() {
        let mut a = straight(1, 0.0, 50.0, 0.0);
        let mut b = straight(2, 0.0, 50.0, 3.0);
        side_by_side(&mut a, &mut b);
        let lanelets = vec![a, b];
        let mut opts = LoadOptions {
            corridor_adjacent: false,
            ..LoadOptions::default()
        };
        let narrow = build("t", &lanelets, [5.0, 0.0], 0.0, &[0], &[], &opts).unwrap();
        assert!((narrow.corridor.width(20.0) - 3.0).abs() < 1e-6);
        opts.corridor_adjacent = true;
        let wide = build("t", &lanelets, [5.0, 0.0], 0.0, &[0], &[], &opts).unwrap();
        assert!((wide.corridor.width(20.0) - 6.0).abs() < 1e-6);
        assert!((wide.corridor.bounds(20.0).1 - 4.5).abs() < 1e-6);
    }

    #[test]
    fn adjacent_lanes_join_only_beside_the_route() {
        // three lanes: the route (1), its left neighbour (2) and that one's
        // left neighbour (3): only 2 joins the corridor
        let mut a = straight(1, 0.0, 50.0, 0.0);
        let mut b = straight(2, 0.0, 50.0, 3.0);
        let mut c = straight(3, 0.0, 50.0, 6.0);
        side_by_side(&mut a, &mut b);
        side_by_side(&mut b, &mut c);
        let lanelets = vec![a, b, c];
        let g = build(
            "t",
            &lanelets,
            [5.0, 0.0],
            0.0,
            &[0],
            &[],
            &LoadOptions::default(),
        )
        .unwrap();
        let (r, l) = g.corridor.bounds(20.0);
        assert!((r + 1.5).abs() < 1e-6 && (l - 4.5).abs() < 1e-6, "{r} {l}");
    }

    #[test]
    fn following_stops_at_a_loop() {
        // 1 -> 2 -> 1: the chain holds each lanelet once
        let mut a = straight(1, 0.0, 50.0, 0.0);
        let mut b = straight(2, 50.0, 100.0, 0.0);
        a.successors.push(2);
        b.successors.push(1);
        let lanelets = vec![a, b];
        let g = build_following(
            "t",
            &lanelets,
            [5.0, 0.0],
            0.0,
            1e6,
            &[],
            &LoadOptions::default(),
        )
        .unwrap();
        assert_eq!(g.route, vec![1, 2]);
        assert!((g.route_end_s - 100.0).abs() < 0.05, "{}", g.route_end_s);
    }

    #[test]
    fn nearest_lanelet_gives_distance_and_half_width() {
        let lanelets = vec![straight(1, 0.0, 50.0, 0.0), straight(2, 0.0, 50.0, 20.0)];
        let (i, d, hw) = nearest_lanelet(&lanelets, [10.0, 5.0]).unwrap();
        assert_eq!(i, 0);
        assert!(
            (d - 3.5).abs() < 1e-9 && (hw - 1.5).abs() < 1e-9,
            "{d} {hw}"
        );
        let (_, d, _) = nearest_lanelet(&lanelets, [10.0, 0.5]).unwrap();
        assert!(d.abs() < 1e-12);
    }

    #[test]
    fn no_route_is_an_error() {
        let lanelets = vec![straight(1, 0.0, 50.0, 0.0), straight(2, 60.0, 100.0, 0.0)];
        let e = build(
            "t",
            &lanelets,
            [5.0, 0.0],
            0.0,
            &[1],
            &[],
            &LoadOptions::default(),
        );
        assert!(matches!(e, Err(Error::NoRoute { .. })));
    }
}

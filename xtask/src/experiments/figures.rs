//! The report's SVG figures (plotters): profiles along s (the paper's
//! Fig. 2), jerk boxplots (Fig. 3), the trajectory cluster at one cycle
//! (Fig. 4), endpoint nearest-neighbour histograms (Fig. 5), feasibility
//! bars (Fig. 6a, b) and top views of the executed paths over the map.
//!
//! Plotters does not clip to the plot area, so everything drawn over a map
//! is clipped here first ([`clip_polyline`], [`clip_polygon`]).

use std::collections::HashMap;
use std::path::Path;

use amble::Method;
use amble_eval::metrics::quantile_sorted;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::report::{Figures, REASONS, short};
use super::{ClusterSnapshot, Entry, Peer, RunData};

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

const FONT: &str = "sans-serif";
const CAPTION: u32 = 20;
const DESC: u32 = 16;
const TICK: u32 = 14;
const PEER_COLOUR: RGBColor = RGBColor(110, 110, 110);

/// Colour of a method (colour-blind-safe pairs for B and P).
fn colour(m: Method) -> RGBColor {
    match m {
        Method::Baseline => RGBColor(0, 114, 178),
        Method::Proposed => RGBColor(213, 94, 0),
        Method::RegulationOnly => RGBColor(0, 158, 115),
        Method::MomentumOnly => RGBColor(204, 121, 167),
    }
}

fn legend_line(c: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3))
}

fn legend_box(c: RGBColor) -> impl Fn((i32, i32)) -> Rectangle<(i32, i32)> {
    move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], c.filled())
}

fn legend_dot(c: RGBAColor) -> impl Fn((i32, i32)) -> Circle<(i32, i32), i32> {
    move |(x, y)| Circle::new((x + 8, y), 4, c.filled())
}

fn range_of(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        return (lo - 0.5, hi + 0.5);
    }
    (lo, hi)
}

fn pad((lo, hi): (f64, f64), share: f64) -> (f64, f64) {
    let p = (hi - lo) * share;
    (lo - p, hi + p)
}

/// Draws every figure into `dir`; returns their paths relative to the report.
pub(crate) fn draw_all(
    dir: &Path,
    entries: &[Entry],
    methods: &[Method],
    runs: &HashMap<(usize, Method), RunData>,
    snapshots: &HashMap<(usize, Method), ClusterSnapshot>,
    peer: Option<&Peer>,
) -> Result<Figures> {
    let mut figs = Figures::default();
    let rel = |name: &str| format!("figures/{name}");
    for (si, e) in entries.iter().enumerate() {
        let name = format!("fig2_profiles_{}.svg", e.label);
        profiles(&dir.join(&name), e, si, methods, runs, Axis::ArcLength)?;
        figs.profiles.push((si, rel(&name)));
        let name = format!("person_view_{}.svg", e.label);
        profiles(&dir.join(&name), e, si, methods, runs, Axis::Time)?;
        figs.person.push((si, rel(&name)));
    }
    let name = "fig3_jerk_boxplots.svg";
    boxplots(&dir.join(name), entries, methods, runs)?;
    figs.boxplot = Some(rel(name));
    for (si, e) in entries.iter().enumerate() {
        let name = format!("fig4_cluster_{}.svg", e.label);
        if cluster(&dir.join(&name), e, si, methods, snapshots)? {
            figs.clusters.push((si, rel(&name)));
        }
    }
    let name = "fig5_endpoint_nn_hist.svg";
    nn_histograms(&dir.join(name), entries, methods, runs)?;
    figs.nn_hist = Some(rel(name));
    let name = "fig6a_feasible_ratio.svg";
    feasible_bars(&dir.join(name), entries, methods, runs, peer)?;
    figs.feasible = Some(rel(name));
    let name = "fig6b_infeasibility_reasons.svg";
    reason_bars(&dir.join(name), entries, methods, runs, peer)?;
    figs.reasons = Some(rel(name));
    for (si, e) in entries.iter().enumerate() {
        let name = format!("top_view_{}.svg", e.label);
        top_view(&dir.join(&name), e, si, methods, runs)?;
        figs.top_views.push((si, rel(&name)));
    }
    Ok(figs)
}

/// The abscissa of [`profiles`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    /// Arc length s (Fig. 2).
    ArcLength,
    /// Time t: what the person holding the device feels, when (issue 12).
    Time,
}

/// Fig. 2: v, a, s⃛, d⃛ along s, one panel each; with [`Axis::Time`] the
/// same over time, the person's view.
fn profiles(
    path: &Path,
    e: &Entry,
    si: usize,
    methods: &[Method],
    runs: &HashMap<(usize, Method), RunData>,
    axis: Axis,
) -> Result<()> {
    let root = SVGBackend::new(path, (1000, 1100)).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, x_desc, x_of): (&str, &str, fn(&super::TrajRow) -> f64) = match axis {
        Axis::ArcLength => ("executed profiles along s", "arc length s (m)", |r| r.s),
        Axis::Time => (
            "the person's view: speed, acceleration and jerk over time",
            "time t (s)",
            |r| r.t,
        ),
    };
    let root = root.titled(
        &format!("{} {}: {title}", e.label, e.scenario.name),
        (FONT, CAPTION + 2),
    )?;
    let panels = root.split_evenly((4, 1));
    type Get = fn(&super::TrajRow) -> f64;
    let quantities: [(&str, Get); 4] = [
        ("speed v (m/s)", |r| r.v),
        ("acceleration a (m/s²)", |r| r.a),
        ("long. jerk s⃛ (m/s³)", |r| r.s_ddd),
        ("lat. jerk d⃛ (m/s³)", |r| r.d_ddd),
    ];
    let data: Vec<(Method, &RunData)> = methods
        .iter()
        .filter_map(|&m| runs.get(&(si, m)).map(|d| (m, d)))
        .collect();
    let xr = range_of(data.iter().flat_map(|(_, d)| d.traj.iter().map(x_of)));
    for (k, (desc, get)) in quantities.iter().enumerate() {
        let yr = pad(
            range_of(data.iter().flat_map(|(_, d)| d.traj.iter().map(get))),
            0.08,
        );
        let mut chart = ChartBuilder::on(&panels[k])
            .margin(10)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(*desc)
            .y_label_formatter(&tick)
            .axis_desc_style((FONT, DESC))
            .label_style((FONT, TICK))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        for (m, d) in &data {
            let c = colour(*m);
            chart
                .draw_series(LineSeries::new(
                    d.traj.iter().map(|r| (x_of(r), get(r))),
                    c.stroke_width(2),
                ))?
                .label(format!("{} ({})", m.name(), short(m.name())))
                .legend(legend_line(c));
        }
        if k == 0 {
            // speed starts low and rises: the lower right is the freest corner
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, TICK))
                .draw()?;
        }
    }
    root.present()?;
    Ok(())
}

/// Tick label without a negative zero.
fn tick(v: &f64) -> String {
    let t = format!("{v:.2}");
    let t = t.trim_end_matches('0').trim_end_matches('.').to_string();
    if t == "-0" { "0".to_string() } else { t }
}

/// Whisker and box values: p5, p25, median, p75, p95 of |x|.
fn five(values: &[f64]) -> [f64; 5] {
    let mut a: Vec<f64> = values
        .iter()
        .map(|v| v.abs())
        .filter(|v| v.is_finite())
        .collect();
    a.sort_by(f64::total_cmp);
    [0.05, 0.25, 0.5, 0.75, 0.95].map(|q| quantile_sorted(&a, q))
}

/// Category axis: integer positions labelled with `labels`.
fn category_label(labels: &[String]) -> impl Fn(&f64) -> String + '_ {
    move |v: &f64| {
        let i = v.round();
        if (v - i).abs() < 1e-6 && i >= 0.0 {
            labels.get(i as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    }
}

/// Fig. 3: boxplots of |s⃛| and |d⃛| per scenario and method, one
/// column per device (a car's jerk and a walker's differ by an order of
/// magnitude, so each gets its own scale).
fn boxplots(
    path: &Path,
    entries: &[Entry],
    methods: &[Method],
    runs: &HashMap<(usize, Method), RunData>,
) -> Result<()> {
    let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
    for (si, e) in entries.iter().enumerate() {
        match groups.iter_mut().find(|g| g.0 == e.device) {
            Some(g) => g.1.push(si),
            None => groups.push((e.device.clone(), vec![si])),
        }
    }
    let g = groups.len().max(1);
    let width = groups
        .iter()
        .map(|(_, v)| (200 + 150 * v.len()).max(480))
        .sum::<usize>() as u32;
    let root = SVGBackend::new(path, (width.max(700), 900)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        "Executed jerk per scenario (box p25–p75, black line median, whiskers p5–p95)",
        (FONT, CAPTION),
    )?;
    let panels = root.split_evenly((2, g));
    type Get = fn(&super::TrajRow) -> f64;
    let axes: [(&str, Get); 2] = [
        ("|s⃛| longitudinal (m/s³)", |r| r.s_ddd),
        ("|d⃛| lateral (m/s³)", |r| r.d_ddd),
    ];
    let k = methods.len() as f64;
    let w = 0.7 / k;
    for (p, (desc, get)) in axes.iter().enumerate() {
        for (gi, (device, members)) in groups.iter().enumerate() {
            let n = members.len();
            let labels: Vec<String> = members
                .iter()
                .map(|&si| entries[si].label.clone())
                .collect();
            let mut stats = Vec::new();
            for (pos, &si) in members.iter().enumerate() {
                for (j, &m) in methods.iter().enumerate() {
                    if let Some(d) = runs.get(&(si, m)) {
                        let v: Vec<f64> = d.traj.iter().map(get).collect();
                        stats.push((pos, j, m, five(&v)));
                    }
                }
            }
            let top = stats.iter().map(|s| s.3[4]).fold(0.0, f64::max).max(1e-3) * 1.3;
            let mut chart = ChartBuilder::on(&panels[p * g + gi])
                .caption(format!("device: {device}"), (FONT, DESC))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(75)
                .build_cartesian_2d(-0.5..(n as f64 - 0.5), 0.0..top)?;
            let fmt = category_label(&labels);
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(n + 1)
                .x_label_formatter(&fmt)
                .x_desc("scenario")
                .y_desc(*desc)
                .axis_desc_style((FONT, DESC))
                .label_style((FONT, TICK))
                .light_line_style(RGBColor(240, 240, 240))
                .draw()?;
            for &(pos, j, m, q) in &stats {
                let c = colour(m);
                let x = pos as f64 - 0.35 + w * (j as f64 + 0.5);
                let (l, r) = (x - 0.4 * w, x + 0.4 * w);
                chart.draw_series([
                    Rectangle::new([(l, q[1]), (r, q[3])], c.mix(0.25).filled()),
                    Rectangle::new([(l, q[1]), (r, q[3])], c.stroke_width(2)),
                ])?;
                chart.draw_series([
                    PathElement::new(vec![(l, q[2]), (r, q[2])], BLACK.stroke_width(3)),
                    PathElement::new(vec![(x, q[0]), (x, q[1])], c.stroke_width(2)),
                    PathElement::new(vec![(x, q[3]), (x, q[4])], c.stroke_width(2)),
                    PathElement::new(
                        vec![(x - 0.2 * w, q[0]), (x + 0.2 * w, q[0])],
                        c.stroke_width(2),
                    ),
                    PathElement::new(
                        vec![(x - 0.2 * w, q[4]), (x + 0.2 * w, q[4])],
                        c.stroke_width(2),
                    ),
                ])?;
            }
            for &m in methods {
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
                    .label(format!("{} ({})", m.name(), short(m.name())))
                    .legend(legend_box(colour(m)));
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, TICK))
                .draw()?;
        }
    }
    root.present()?;
    Ok(())
}

/// Fig. 4: the candidates' endpoints in the Frenet frame over the corridor
/// at one representative cycle, one panel per method. Returns false if no
/// method has a kept cycle.
fn cluster(
    path: &Path,
    e: &Entry,
    si: usize,
    methods: &[Method],
    snapshots: &HashMap<(usize, Method), ClusterSnapshot>,
) -> Result<bool> {
    let snaps: Vec<(Method, &ClusterSnapshot)> = methods
        .iter()
        .filter_map(|&m| snapshots.get(&(si, m)).map(|s| (m, s)))
        .collect();
    if snaps.is_empty() {
        return Ok(false);
    }
    let world = &e.scenario.world;
    // common window: every endpoint (sampled and refined) and the selected path
    let sx = range_of(snaps.iter().flat_map(|(_, s)| {
        s.candidates
            .iter()
            .flat_map(|c| [c.s_end, c.s_end_refined])
            .chain(s.selected.iter().map(|p| p.0))
    }));
    let dy = range_of(snaps.iter().flat_map(|(_, s)| {
        s.candidates
            .iter()
            .flat_map(|c| [c.d_end, c.d_end_refined])
            .chain(s.selected.iter().map(|p| p.1))
    }));
    let (x0, x1) = pad(sx, 0.05);
    // show the corridor bounds over the window if they are near
    let mut bounds_d = Vec::new();
    let steps = 200;
    for k in 0..=steps {
        let s = x0 + (x1 - x0) * k as f64 / steps as f64;
        let (r, l) = world.corridor.bounds(s);
        bounds_d.push((s, r, l));
    }
    let (mut y0, mut y1) = pad(dy, 0.1);
    let near = 0.6 * (dy.1 - dy.0).max(1.0);
    for &(_, r, l) in &bounds_d {
        if r > dy.0 - near {
            y0 = y0.min(r - 0.2);
        }
        if l < dy.1 + near {
            y1 = y1.max(l + 0.2);
        }
    }
    let cols = snaps.len().min(2);
    let rows = snaps.len().div_ceil(cols);
    let root =
        SVGBackend::new(path, (700 * cols as u32, 620 * rows as u32 + 40)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        &format!(
            "{} {}: candidate endpoints (s, d) at one cycle, over the corridor",
            e.label, e.scenario.name
        ),
        (FONT, CAPTION),
    )?;
    let panels = root.split_evenly((rows, cols));
    let rect = (x0, x1, y0, y1);
    for (k, (m, s)) in snaps.iter().enumerate() {
        let feasible = s.candidates.iter().filter(|c| c.feasible).count();
        let mut chart = ChartBuilder::on(&panels[k])
            .caption(
                format!(
                    "({}) {}, t = {:.1} s: {} candidates, {} feasible",
                    (b'a' + k as u8) as char,
                    m.name(),
                    s.t,
                    s.candidates.len(),
                    feasible
                ),
                (FONT, DESC + 1),
            )
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc("arc length s (m)")
            .y_desc("lateral offset d (m)")
            .axis_desc_style((FONT, DESC))
            .label_style((FONT, TICK))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()?;
        // corridor bounds
        for side in [1usize, 2] {
            let line: Vec<(f64, f64)> = bounds_d
                .iter()
                .map(|b| (b.0, if side == 1 { b.1 } else { b.2 }))
                .collect();
            for part in clip_polyline(&line, rect) {
                chart.draw_series(LineSeries::new(part, BLACK.stroke_width(2)))?;
            }
        }
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label("corridor bound")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK.stroke_width(2)));
        // obstacles at the cycle's time, projected on the frame
        let mut any_obstacle = false;
        for o in &world.obstacles {
            let Some(st) = o.state_at(s.t) else { continue };
            for sh in &o.shapes {
                let poly: Vec<(f64, f64)> = sh
                    .vertices()
                    .into_iter()
                    .map(|v| {
                        let p = st.pose.apply(v);
                        let pr = world.reference.project(p[0], p[1], None);
                        (pr.s, pr.d)
                    })
                    .collect();
                let clipped = clip_polygon(&poly, rect);
                if clipped.len() >= 3 {
                    any_obstacle = true;
                    chart.draw_series([Polygon::new(
                        clipped,
                        RGBColor(200, 30, 30).mix(0.35).filled(),
                    )])?;
                }
            }
        }
        if any_obstacle {
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
                .label("obstacle at t")
                .legend(|(x, y)| {
                    Rectangle::new(
                        [(x, y - 6), (x + 16, y + 6)],
                        RGBColor(200, 30, 30).mix(0.35).filled(),
                    )
                });
        }
        let refined = s.candidates.iter().any(|c| {
            (c.s_end_refined - c.s_end).abs() > 1e-6 || (c.d_end_refined - c.d_end).abs() > 1e-6
        });
        let c = colour(*m);
        if refined {
            chart
                .draw_series(s.candidates.iter().map(|q| {
                    Circle::new(
                        (q.s_end, q.d_end),
                        3,
                        RGBColor(60, 60, 60).mix(0.5).stroke_width(1),
                    )
                }))?
                .label("sampled endpoint")
                .legend(|(x, y)| Circle::new((x + 8, y), 4, RGBColor(60, 60, 60).stroke_width(1)));
        }
        let infeasible = RGBColor(170, 170, 170).mix(0.7);
        chart
            .draw_series(
                s.candidates.iter().filter(|q| !q.feasible).map(|q| {
                    Circle::new((q.s_end_refined, q.d_end_refined), 2, infeasible.filled())
                }),
            )?
            .label(if refined {
                "refined endpoint, infeasible"
            } else {
                "endpoint, infeasible"
            })
            .legend(legend_dot(infeasible));
        chart
            .draw_series(s.candidates.iter().filter(|q| q.feasible).map(|q| {
                Circle::new(
                    (q.s_end_refined, q.d_end_refined),
                    if refined { 2 } else { 3 },
                    c.filled(),
                )
            }))?
            .label(if refined {
                "refined endpoint, feasible"
            } else {
                "endpoint, feasible"
            })
            .legend(legend_dot(c.mix(1.0)));
        for part in clip_polyline(&s.selected, rect) {
            chart.draw_series(LineSeries::new(part, BLACK.stroke_width(3)))?;
        }
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label("selected trajectory")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK.stroke_width(3)));
        if let Some(&p) = s.selected.first() {
            chart.draw_series([Circle::new(p, 6, BLACK.filled())])?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, TICK - 1))
            .draw()?;
    }
    root.present()?;
    Ok(true)
}

/// Fig. 5: histograms of the pooled endpoint NN distances, one panel per
/// scenario.
fn nn_histograms(
    path: &Path,
    entries: &[Entry],
    methods: &[Method],
    runs: &HashMap<(usize, Method), RunData>,
) -> Result<()> {
    let n = entries.len().max(1);
    let cols = n.min(3);
    let rows = n.div_ceil(cols);
    let root =
        SVGBackend::new(path, (520 * cols as u32, 420 * rows as u32 + 40)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        "Nearest-neighbour distance of the sampled endpoints (all cycles pooled)",
        (FONT, CAPTION),
    )?;
    let panels = root.split_evenly((rows, cols));
    const BINS: usize = 40;
    for (si, e) in entries.iter().enumerate() {
        let mut all: Vec<f64> = methods
            .iter()
            .filter_map(|&m| runs.get(&(si, m)))
            .flat_map(|d| d.nn.iter().copied())
            .filter(|v| v.is_finite())
            .collect();
        all.sort_by(f64::total_cmp);
        let hi = quantile_sorted(&all, 0.995).max(1e-6);
        let clipped = all.last().is_some_and(|&m| m > hi);
        let bw = hi / BINS as f64;
        let mut hists = Vec::new();
        for &m in methods {
            let Some(d) = runs.get(&(si, m)) else {
                continue;
            };
            let mut h = vec![0.0; BINS];
            for &v in &d.nn {
                let b = ((v / bw) as usize).min(BINS - 1);
                h[b] += 1.0;
            }
            let total = d.nn.len().max(1) as f64;
            for x in &mut h {
                *x *= 100.0 / total;
            }
            hists.push((m, h));
        }
        let top = hists
            .iter()
            .flat_map(|(_, h)| h.iter().copied())
            .fold(0.0, f64::max)
            .max(1e-3)
            * 1.15;
        let mut chart = ChartBuilder::on(&panels[si])
            .caption(format!("{} {}", e.label, e.scenario.name), (FONT, DESC))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..hi, 0.0..top)?;
        chart
            .configure_mesh()
            .x_desc(if clipped {
                "NN distance (m); last bin includes the tail"
            } else {
                "NN distance (m)"
            })
            .y_desc("share of endpoints (%)")
            .axis_desc_style((FONT, DESC - 1))
            .label_style((FONT, TICK - 1))
            .x_labels(6)
            .light_line_style(RGBColor(238, 238, 238))
            .draw()?;
        for (m, h) in &hists {
            let c = colour(*m);
            chart.draw_series(h.iter().enumerate().map(|(b, &v)| {
                Rectangle::new(
                    [(b as f64 * bw, 0.0), ((b + 1) as f64 * bw, v)],
                    c.mix(0.25).filled(),
                )
            }))?;
            let mut step = vec![(0.0, 0.0)];
            for (b, &v) in h.iter().enumerate() {
                step.push((b as f64 * bw, v));
                step.push(((b + 1) as f64 * bw, v));
            }
            step.push((hi, 0.0));
            chart
                .draw_series(LineSeries::new(step, c.stroke_width(2)))?
                .label(short(m.name()))
                .legend(legend_line(c));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, TICK))
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// The bar series of a figure: peer first (if it has values), then methods.
fn bar_series(
    entries: &[Entry],
    methods: &[Method],
    runs: &HashMap<(usize, Method), RunData>,
    peer: Option<&Peer>,
    pointer: &str,
) -> Vec<(String, RGBColor, Vec<Option<f64>>)> {
    let mut out = Vec::new();
    if let Some(p) = peer {
        let v: Vec<Option<f64>> = entries
            .iter()
            .map(|e| {
                p.by_scenario
                    .get(&e.scenario.name)
                    .and_then(|m| m.pointer(pointer))
                    .and_then(serde_json::Value::as_f64)
            })
            .collect();
        if v.iter().any(Option::is_some) {
            out.push(("Frenetix (F)".to_string(), PEER_COLOUR, v));
        }
    }
    for &m in methods {
        let v = (0..entries.len())
            .map(|si| {
                runs.get(&(si, m))
                    .and_then(|d| d.metrics.pointer(pointer))
                    .and_then(serde_json::Value::as_f64)
            })
            .collect();
        out.push((format!("{} ({})", m.name(), short(m.name())), colour(m), v));
    }
    out
}

fn grouped_bars(
    area: &Area<'_>,
    caption: &str,
    y_desc: &str,
    labels: &[String],
    series: &[(String, RGBColor, Vec<Option<f64>>)],
    fixed_top: Option<f64>,
) -> Result<()> {
    let n = labels.len();
    let top = fixed_top.unwrap_or_else(|| {
        series
            .iter()
            .flat_map(|s| s.2.iter().flatten().copied())
            .fold(0.0, f64::max)
            .max(1e-4)
            * 1.4
    });
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, DESC + 1))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), 0.0..top)?;
    let fmt = category_label(labels);
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n + 1)
        .x_label_formatter(&fmt)
        .x_desc("scenario")
        .y_desc(y_desc)
        .axis_desc_style((FONT, DESC))
        .label_style((FONT, TICK))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let k = series.len().max(1) as f64;
    let w = 0.8 / k;
    for (j, (label, c, vals)) in series.iter().enumerate() {
        chart
            .draw_series(vals.iter().enumerate().filter_map(|(i, v)| {
                let v = (*v)?;
                let x = i as f64 - 0.4 + w * j as f64;
                Some(Rectangle::new(
                    [(x + 0.05 * w, 0.0), (x + 0.95 * w, v)],
                    c.filled(),
                ))
            }))?
            .label(label.clone())
            .legend(legend_box(*c));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, TICK))
        .draw()?;
    Ok(())
}

/// Fig. 6a: the feasible ratio per scenario.
fn feasible_bars(
    path: &Path,
    entries: &[Entry],
    methods: &[Method],
    runs: &HashMap<(usize, Method), RunData>,
    peer: Option<&Peer>,
) -> Result<()> {
    let n = entries.len();
    let root = SVGBackend::new(path, ((260 + 130 * n).max(700) as u32, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let labels: Vec<String> = entries.iter().map(|e| e.label.clone()).collect();
    let series = bar_series(entries, methods, runs, peer, "/feasibility/feasible_ratio");
    grouped_bars(
        &root,
        "(a) Feasible share of all candidates",
        "feasible ratio",
        &labels,
        &series,
        Some(1.3),
    )?;
    root.present()?;
    Ok(())
}

/// Fig. 6b: infeasibility rate per reason (curvature, yaw rate, curvature
/// rate first, as in the paper, then every other reason that occurs).
fn reason_bars(
    path: &Path,
    entries: &[Entry],
    methods: &[Method],
    runs: &HashMap<(usize, Method), RunData>,
    peer: Option<&Peer>,
) -> Result<()> {
    let mut order: Vec<(&str, &str)> = ["curvature", "yaw_rate", "curvature_rate"]
        .iter()
        .filter_map(|k| REASONS.iter().find(|r| r.0 == *k).copied())
        .collect();
    for r in REASONS {
        let any = bar_series(
            entries,
            methods,
            runs,
            peer,
            &format!("/feasibility/infeasible_rate/{}", r.0),
        )
        .iter()
        .any(|s| s.2.iter().flatten().any(|&v| v > 0.0));
        if any && !order.contains(&r) {
            order.push(r);
        }
    }
    let n = entries.len();
    let cols = order.len().min(2);
    let rows = order.len().div_ceil(cols);
    let w = ((260 + 110 * n).max(620)) as u32;
    let root = SVGBackend::new(path, (w * cols as u32, 420 * rows as u32 + 40)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        "(b) Infeasibility rate per reason (share of all candidates failing the check)",
        (FONT, CAPTION),
    )?;
    let panels = root.split_evenly((rows, cols));
    let labels: Vec<String> = entries.iter().map(|e| e.label.clone()).collect();
    for (k, (key, label)) in order.iter().enumerate() {
        let series = bar_series(
            entries,
            methods,
            runs,
            peer,
            &format!("/feasibility/infeasible_rate/{key}"),
        );
        grouped_bars(
            &panels[k],
            label,
            "infeasibility rate",
            &labels,
            &series,
            None,
        )?;
    }
    root.present()?;
    Ok(())
}

/// Top view: lanelets (CommonRoad), corridor bounds, obstacles at their
/// initial pose (dynamic ones with their recorded path), goal, and the
/// executed paths, equal axis scales.
fn top_view(
    path: &Path,
    e: &Entry,
    si: usize,
    methods: &[Method],
    runs: &HashMap<(usize, Method), RunData>,
) -> Result<()> {
    let sc = &e.scenario;
    let world = &sc.world;
    let len = world.reference.length();
    let steps = ((len / 0.25).ceil() as usize).clamp(50, 4000);
    let mut left = Vec::new();
    let mut right = Vec::new();
    let mut centre = Vec::new();
    for k in 0..=steps {
        let s = len * k as f64 / steps as f64;
        let (r, l) = world.corridor.bounds(s);
        let p = world.reference.point(s, r);
        right.push((p[0], p[1]));
        let p = world.reference.point(s, l);
        left.push((p[0], p[1]));
        let p = world.reference.point(s, 0.0);
        centre.push((p[0], p[1]));
    }
    let paths: Vec<(Method, Vec<(f64, f64)>)> = methods
        .iter()
        .filter_map(|&m| {
            runs.get(&(si, m))
                .map(|d| (m, d.traj.iter().map(|r| (r.x, r.y)).collect()))
        })
        .collect();
    // window: the executed paths with a margin (the map and the extended
    // reference path can be far larger than the part driven)
    let xs = range_of(paths.iter().flat_map(|p| p.1.iter()).map(|p| p.0));
    let ys = range_of(paths.iter().flat_map(|p| p.1.iter()).map(|p| p.1));
    let margin = (0.15 * (xs.1 - xs.0).max(ys.1 - ys.0)).max(4.0);
    let (mut x0, mut x1, mut y0, mut y1) =
        (xs.0 - margin, xs.1 + margin, ys.0 - margin, ys.1 + margin);
    // equal scales: pixel size from the data's aspect, then widen the shorter side
    let (lab_x, lab_y, cap, marg, legend_w) = (50.0, 70.0, 40.0, 12.0, 300.0);
    let w_px = 1200.0;
    let plot_w = w_px - lab_y - 2.0 * marg - legend_w;
    let mut plot_h = plot_w * (y1 - y0) / (x1 - x0);
    plot_h = plot_h.clamp(420.0, 1000.0);
    let h_px = plot_h + lab_x + cap + 2.0 * marg;
    let scale = ((x1 - x0) / plot_w).max((y1 - y0) / plot_h);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    x0 = cx - 0.5 * plot_w * scale;
    x1 = cx + 0.5 * plot_w * scale;
    y0 = cy - 0.5 * plot_h * scale;
    y1 = cy + 0.5 * plot_h * scale;
    let rect = (x0, x1, y0, y1);

    let root = SVGBackend::new(path, (w_px as u32, h_px as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{} {}: executed paths over the map", e.label, sc.name),
            (FONT, CAPTION),
        )
        .margin(marg as u32)
        .margin_right((marg + legend_w) as u32)
        .x_label_area_size(lab_x as u32)
        .y_label_area_size(lab_y as u32)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .axis_desc_style((FONT, DESC))
        .label_style((FONT, TICK))
        .light_line_style(RGBColor(242, 242, 242))
        .draw()?;
    let lane = RGBColor(175, 175, 175);
    let grey = RGBColor(120, 120, 120);
    let goal = RGBColor(0, 150, 60);
    let red = RGBColor(200, 30, 30);
    let mut items: Vec<(String, Sym)> = Vec::new();
    let mut any = false;
    for l in &sc.lanelets {
        for b in [&l.left, &l.right] {
            let line: Vec<(f64, f64)> = b.iter().map(|p| (p[0], p[1])).collect();
            for part in clip_polyline(&line, rect) {
                any = true;
                chart.draw_series(LineSeries::new(part, lane.stroke_width(1)))?;
            }
        }
    }
    if any {
        items.push(("lanelet bounds".into(), Sym::Line(lane.mix(1.0), 1)));
    }
    for part in clip_polyline(&centre, rect) {
        chart.draw_series(DashedLineSeries::new(part, 6, 5, grey.stroke_width(1)))?;
    }
    items.push(("reference path".into(), Sym::Dash(grey.mix(1.0))));
    for b in [&left, &right] {
        for part in clip_polyline(b, rect) {
            chart.draw_series(LineSeries::new(part, BLACK.stroke_width(2)))?;
        }
    }
    items.push(("corridor bounds".into(), Sym::Line(BLACK.mix(1.0), 2)));
    any = false;
    for g in &sc.task.goal.shapes {
        let poly: Vec<(f64, f64)> = g.vertices().iter().map(|p| (p[0], p[1])).collect();
        let c = clip_polygon(&poly, rect);
        if c.len() >= 3 {
            any = true;
            chart.draw_series([Polygon::new(c, goal.mix(0.18).filled())])?;
        }
    }
    if any {
        items.push(("goal region".into(), Sym::Box(goal.mix(0.3))));
    }
    let (mut any_obstacle, mut any_path) = (false, false);
    for o in &world.obstacles {
        if let amble::world::Motion::Trajectory(samples) = &o.motion {
            let line: Vec<(f64, f64)> = samples.iter().map(|p| (p.pose.x, p.pose.y)).collect();
            for part in clip_polyline(&line, rect) {
                any_path = true;
                chart.draw_series(DashedLineSeries::new(
                    part,
                    4,
                    4,
                    red.mix(0.6).stroke_width(1),
                ))?;
            }
        }
        let pose = match &o.motion {
            amble::world::Motion::Static(p) => Some(*p),
            amble::world::Motion::Trajectory(s) => s.first().map(|p| p.pose),
        };
        let Some(pose) = pose else { continue };
        for sh in &o.shapes {
            let poly: Vec<(f64, f64)> = sh
                .vertices()
                .into_iter()
                .map(|v| {
                    let p = pose.apply(v);
                    (p[0], p[1])
                })
                .collect();
            let c = clip_polygon(&poly, rect);
            if c.len() >= 3 {
                any_obstacle = true;
                let mut ring = c.clone();
                ring.push(c[0]);
                chart.draw_series([Polygon::new(c, red.mix(0.45).filled())])?;
                chart.draw_series(LineSeries::new(ring, red.stroke_width(1)))?;
            }
        }
    }
    if any_obstacle {
        items.push(("obstacle at its first pose".into(), Sym::Box(red.mix(0.45))));
    }
    if any_path {
        items.push(("obstacle's recorded path".into(), Sym::Dash(red.mix(0.6))));
    }
    // later methods drawn thinner on top, so overlapping paths stay visible
    for (k, (m, p)) in paths.iter().enumerate() {
        let c = colour(*m);
        let width = if k == 0 { 5 } else { 2 };
        for part in clip_polyline(p, rect) {
            chart.draw_series(LineSeries::new(part, c.stroke_width(width)))?;
        }
        items.push((
            format!("executed, {} ({})", m.name(), short(m.name())),
            Sym::Line(c.mix(1.0), width),
        ));
    }
    if let Some(&p) = paths.first().and_then(|p| p.1.first()) {
        chart.draw_series([Circle::new(p, 6, BLACK.filled())])?;
        items.push(("start".into(), Sym::Dot(BLACK.mix(1.0))));
    }
    // the legend sits right of the plot, in the margin kept for it
    side_legend(
        &root,
        (w_px - legend_w + 10.0) as i32,
        (cap + marg) as i32,
        (legend_w - 20.0) as i32,
        &items,
    )?;
    root.present()?;
    Ok(())
}

/// A legend symbol.
#[derive(Clone, Copy)]
enum Sym {
    Line(RGBAColor, u32),
    Dash(RGBAColor),
    Box(RGBAColor),
    Dot(RGBAColor),
}

/// A legend drawn in pixel coordinates (outside the plot area).
fn side_legend(root: &Area<'_>, x: i32, y: i32, w: i32, items: &[(String, Sym)]) -> Result<()> {
    let row = 24;
    let h = row * items.len() as i32 + 12;
    root.draw(&Rectangle::new([(x, y), (x + w, y + h)], WHITE.filled()))?;
    root.draw(&Rectangle::new(
        [(x, y), (x + w, y + h)],
        BLACK.stroke_width(1),
    ))?;
    for (k, (label, sym)) in items.iter().enumerate() {
        let cy = y + 18 + row * k as i32;
        let (sx, ex) = (x + 10, x + 36);
        match *sym {
            Sym::Line(c, width) => {
                root.draw(&PathElement::new(
                    vec![(sx, cy), (ex, cy)],
                    c.stroke_width(width),
                ))?;
            }
            Sym::Dash(c) => {
                for d in 0..3 {
                    let a = sx + 10 * d;
                    root.draw(&PathElement::new(
                        vec![(a, cy), (a + 6, cy)],
                        c.stroke_width(1),
                    ))?;
                }
            }
            Sym::Box(c) => {
                root.draw(&Rectangle::new(
                    [(sx + 4, cy - 7), (ex - 4, cy + 7)],
                    c.filled(),
                ))?;
            }
            Sym::Dot(c) => {
                root.draw(&Circle::new((sx + 13, cy), 5, c.filled()))?;
            }
        }
        root.draw(&Text::new(
            label.clone(),
            (ex + 10, cy - 8),
            (FONT, TICK).into_font(),
        ))?;
    }
    Ok(())
}

/// Clips a polyline to the rectangle `(x0, x1, y0, y1)` (Liang–Barsky per
/// segment); returns the visible pieces.
pub(crate) fn clip_polyline(
    line: &[(f64, f64)],
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut visible = true;
        for (p, q) in [
            (-dx, a.0 - x0),
            (dx, x1 - a.0),
            (-dy, a.1 - y0),
            (dy, y1 - a.1),
        ] {
            if p.abs() < 1e-15 {
                if q < 0.0 {
                    visible = false;
                    break;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !visible || t0 > t1 {
            if cur.len() >= 2 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            continue;
        }
        let pa = (a.0 + t0 * dx, a.1 + t0 * dy);
        let pb = (a.0 + t1 * dx, a.1 + t1 * dy);
        if cur.is_empty() || t0 > 0.0 {
            if cur.len() >= 2 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            cur.push(pa);
        }
        cur.push(pb);
        if t1 < 1.0 {
            out.push(std::mem::take(&mut cur));
        }
    }
    if cur.len() >= 2 {
        out.push(cur);
    }
    out
}

/// Clips a polygon to the rectangle (Sutherland–Hodgman).
pub(crate) fn clip_polygon(
    poly: &[(f64, f64)],
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> Vec<(f64, f64)> {
    type Inside = fn((f64, f64), f64) -> bool;
    type Cut = fn((f64, f64), (f64, f64), f64) -> (f64, f64);
    let cut_x: Cut = |a, b, x| (x, a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0));
    let cut_y: Cut = |a, b, y| (a.0 + (b.0 - a.0) * (y - a.1) / (b.1 - a.1), y);
    let edges: [(Inside, Cut, f64); 4] = [
        (|p, v| p.0 >= v, cut_x, x0),
        (|p, v| p.0 <= v, cut_x, x1),
        (|p, v| p.1 >= v, cut_y, y0),
        (|p, v| p.1 <= v, cut_y, y1),
    ];
    let mut out = poly.to_vec();
    for (inside, cut, v) in edges {
        if out.is_empty() {
            break;
        }
        let input = std::mem::take(&mut out);
        for i in 0..input.len() {
            let cur = input[i];
            let prev = input[(i + input.len() - 1) % input.len()];
            match (inside(cur, v), inside(prev, v)) {
                (true, true) => out.push(cur),
                (true, false) => {
                    out.push(cut(prev, cur, v));
                    out.push(cur);
                }
                (false, true) => out.push(cut(prev, cur, v)),
                (false, false) => {}
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_the_inside() {
        let r = (0.0, 1.0, 0.0, 1.0);
        let parts = clip_polyline(&[(-1.0, 0.5), (0.5, 0.5), (2.0, 0.5)], r);
        assert_eq!(parts, vec![vec![(0.0, 0.5), (0.5, 0.5), (1.0, 0.5)]]);
        assert!(clip_polyline(&[(2.0, 2.0), (3.0, 3.0)], r).is_empty());
        let sq = clip_polygon(&[(-1.0, -1.0), (0.5, -1.0), (0.5, 0.5), (-1.0, 0.5)], r);
        assert_eq!(sq.len(), 4);
        assert!(
            sq.iter()
                .all(|p| (0.0..=1.0).contains(&p.0) && (0.0..=1.0).contains(&p.1))
        );
    }
}

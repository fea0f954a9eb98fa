//! The per-file outcome table: for each file and method, goal reached,
//! survived, collision, time-out, run failure or load failure, and in
//! words why the goal was not reached (the load error, the collision, the
//! emergency cycles, the goal region never entered, the time window
//! missed). Printed in `report.md` and, with `--table FILE`, as a page of
//! its own (`docs/CORPUS.md`).

use std::collections::BTreeMap;
use std::fmt::Write;

use amble::world::{GoalKind, GoalRegion};
use serde_json::Value;

use super::TrajRow;
use super::summary::Summary;

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Row {
    /// The file as given.
    pub file: String,
    /// `region` / `survival`, if known.
    pub goal_kind: Option<String>,
    /// Method name.
    pub method: String,
    /// Outcome label.
    pub outcome: &'static str,
    /// Why the goal was not reached (empty when it was).
    pub reason: String,
}

impl Row {
    /// Whether the row counts as a success: the goal reached (or the window
    /// survived) with no collision.
    pub fn success(&self) -> bool {
        self.outcome == GOAL || self.outcome == SURVIVED
    }
}

const GOAL: &str = "goal reached";
const SURVIVED: &str = "survived";
const COLLISION: &str = "collision";
/// A collision with the device below 0.05 m/s (`outcome.collision_at_rest`):
/// something ran into it. Counted apart from collisions in motion.
const COLLISION_AT_REST: &str = "collision at rest";
const TIME_OUT: &str = "time-out";

/// What a finished run gives the table.
pub(crate) struct RunView<'a> {
    /// Its `metrics.json`.
    pub metrics: &'a Value,
    /// Its `trajectory.csv`.
    pub traj: &'a [TrajRow],
}

/// The outcome label and reason of one finished run. `goal_kind` is the
/// scenario's, used where `metrics.json` has no `outcome.goal_kind`.
pub(crate) fn classify(
    run: &RunView<'_>,
    goal: &GoalRegion,
    goal_kind: Option<&str>,
    max_steps: Option<usize>,
) -> (&'static str, String) {
    let m = run.metrics;
    let flag = |p: &str| m.pointer(p).and_then(Value::as_bool).unwrap_or(false);
    let number = |p: &str| m.pointer(p).and_then(Value::as_f64).unwrap_or(f64::NAN);
    let kind = m
        .pointer("/outcome/goal_kind")
        .and_then(Value::as_str)
        .or(goal_kind)
        .unwrap_or(GoalKind::Region.name());
    let emergency = m
        .pointer("/outcome/emergency_cycles")
        .and_then(Value::as_u64)
        .unwrap_or(0);
    let emergencies = match emergency {
        0 => String::new(),
        1 => "; 1 emergency cycle".to_string(),
        n => format!("; {n} emergency cycles"),
    };
    let time = number("/outcome/time_s");
    if flag("/outcome/collision") {
        let with = m
            .pointer("/outcome/collision_obstacle")
            .and_then(Value::as_i64)
            .map_or(String::new(), |id| format!(" with obstacle {id}"));
        if flag("/outcome/collision_at_rest") {
            return (
                COLLISION_AT_REST,
                format!("collision at rest{with} after {time:.1} s{emergencies}"),
            );
        }
        return (
            COLLISION,
            format!("collision{with} after {time:.1} s{emergencies}"),
        );
    }
    if flag("/outcome/goal_reached") {
        let label = if kind == GoalKind::Survival.name() {
            SURVIVED
        } else {
            GOAL
        };
        return (label, String::new());
    }
    let steps = m.pointer("/outcome/steps").and_then(Value::as_u64);
    let t_end = run.traj.last().map_or(f64::NAN, |r| r.t);
    let why = match max_steps {
        Some(cap) if steps.is_some_and(|s| s >= cap as u64) => {
            format!("step cap of {cap} reached at t = {t_end:.1} s")
        }
        _ if kind == GoalKind::Survival.name() => match goal.time {
            Some(w) => format!(
                "the run ended at t = {t_end:.1} s, before the end of the window at {:.1} s",
                w.end
            ),
            None => "a survival goal without a time window".to_string(),
        },
        _ => missed_goal(goal, run.traj),
    };
    (TIME_OUT, format!("{why}{emergencies}"))
}

/// Why a run that ended on time did not reach a region goal, from its
/// executed states.
fn missed_goal(goal: &GoalRegion, traj: &[TrajRow]) -> String {
    let in_region = |r: &TrajRow| {
        if goal.shapes.is_empty() {
            r.s >= goal.s_goal
        } else {
            goal.shapes.iter().any(|sh| sh.contains([r.x, r.y]))
        }
    };
    let inside: Vec<&TrajRow> = traj.iter().filter(|r| in_region(r)).collect();
    let s_max = traj.iter().map(|r| r.s).fold(f64::NEG_INFINITY, f64::max);
    let (Some(first), Some(last)) = (inside.first(), inside.last()) else {
        return if goal.shapes.is_empty() {
            format!(
                "never reached the goal at s = {:.1} m (got to s = {s_max:.1} m)",
                goal.s_goal
            )
        } else {
            format!(
                "never in the goal region (got to s = {s_max:.1} m of the reference path; the goal's centre is at s = {:.1} m)",
                goal.s_goal
            )
        };
    };
    let in_time: Vec<&&TrajRow> = inside
        .iter()
        .filter(|r| goal.time.is_none_or(|w| w.contains(r.t)))
        .collect();
    if in_time.is_empty() {
        let w = goal.time.unwrap_or(amble::world::Interval {
            start: f64::NAN,
            end: f64::NAN,
        });
        return format!(
            "missed the time window [{:.1}, {:.1}] s: in the goal region only at t = {:.1}–{:.1} s",
            w.start, w.end, first.t, last.t
        );
    }
    if let Some(v) = goal.velocity
        && in_time.iter().all(|r| !v.contains(r.v))
    {
        let lo = in_time.iter().map(|r| r.v).fold(f64::INFINITY, f64::min);
        let hi = in_time
            .iter()
            .map(|r| r.v)
            .fold(f64::NEG_INFINITY, f64::max);
        return format!(
            "in the goal region within its time window at {lo:.2}–{hi:.2} m/s, outside its speed window [{:.2}, {:.2}] m/s",
            v.start, v.end
        );
    }
    if let Some(o) = goal.orientation {
        return format!(
            "in the goal region within its time window, but not at a speed and heading inside [{:.2}, {:.2}] rad together",
            o.start, o.end
        );
    }
    "in the goal region within its time window, but never with every condition of the goal at once"
        .to_string()
}

/// A load error without the file name it starts with (the table has a
/// file column): `FILE:12: goal: …` becomes `line 12: goal: …`.
pub(crate) fn short_reason(file: &str, reason: &str) -> String {
    let Some(rest) = reason.strip_prefix(file).and_then(|r| r.strip_prefix(':')) else {
        return reason.to_string();
    };
    let digits = rest.chars().take_while(char::is_ascii_digit).count();
    if digits > 0 && rest[digits..].starts_with(':') {
        format!("line {}:{}", &rest[..digits], &rest[digits + 1..])
    } else {
        rest.trim_start().to_string()
    }
}

/// Every row of the table, in list order then method order: one row per
/// file and method, failures included.
pub(crate) fn rows<'a>(
    summary: &Summary,
    runs: &BTreeMap<(usize, String), RunView<'a>>,
    goals: &BTreeMap<usize, GoalRegion>,
) -> Vec<Row> {
    let mut out = Vec::new();
    for e in &summary.files {
        for m in &summary.methods {
            let failure = summary
                .failures
                .iter()
                .find(|f| f.index == e.index && f.method.as_deref().is_none_or(|fm| fm == m));
            let (outcome, reason) = if let Some(f) = failure {
                (f.stage.outcome(), short_reason(&f.file, &f.reason))
            } else if let (Some(run), Some(goal)) =
                (runs.get(&(e.index, m.clone())), goals.get(&e.index))
            {
                classify(run, goal, e.goal_kind.as_deref(), summary.max_steps)
            } else {
                ("—", "no result".to_string())
            };
            let goal_kind = runs
                .get(&(e.index, m.clone()))
                .and_then(|r| r.metrics.pointer("/outcome/goal_kind"))
                .and_then(Value::as_str)
                .map(str::to_string)
                .or_else(|| e.goal_kind.clone());
            out.push(Row {
                file: e.file.clone(),
                goal_kind,
                method: m.clone(),
                outcome,
                reason,
            });
        }
    }
    out
}

fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace(['\n', '\r'], " ")
}

/// The file name of a path as given (the table's file column).
fn file_name(file: &str) -> &str {
    std::path::Path::new(file)
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or(file)
}

/// Per method, how many files reached the goal (or survived) without a
/// collision, and how the others ended; one list item per method.
pub(crate) fn counts(rows: &[Row], methods: &[String]) -> String {
    let mut s = String::new();
    for m in methods {
        let mine: Vec<&Row> = rows.iter().filter(|r| &r.method == m).collect();
        let ok = mine.iter().filter(|r| r.success()).count();
        let mut by: BTreeMap<&str, usize> = BTreeMap::new();
        for r in mine.iter().filter(|r| !r.success()) {
            *by.entry(r.outcome).or_default() += 1;
        }
        let rest: Vec<String> = by.iter().map(|(k, n)| format!("{k} {n}")).collect();
        let _ = writeln!(
            s,
            "- {m}: goal reached or window survived with no collision on {ok} of {} files{}",
            mine.len(),
            if rest.is_empty() {
                String::new()
            } else {
                format!(" ({})", rest.join(", "))
            }
        );
    }
    s
}

/// The table: file, goal kind, method, outcome, reason.
pub(crate) fn table(rows: &[Row]) -> String {
    let mut t = String::from(
        "| File | Goal kind | Method | Outcome | Reason |\n|:---|:---|:---|:---|:---|\n",
    );
    for r in rows {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} |",
            cell(file_name(&r.file)),
            r.goal_kind.as_deref().unwrap_or("—"),
            r.method,
            r.outcome,
            if r.reason.is_empty() {
                "—".to_string()
            } else {
                cell(&r.reason)
            }
        );
    }
    t
}

/// The page written by `--table FILE`.
pub(crate) fn page(command: &str, rows: &[Row], methods: &[String]) -> String {
    let mut s = String::from("# Outcome per scenario file\n\n");
    let _ = writeln!(
        s,
        "Written by `{command}` (regenerate it with the same command; the outcomes change as the \
         planner and the loader do). One row per file and method: goal reached (a region goal), \
         survived (a goal with only a time window: its end reached with no collision), collision, \
         time-out (the run's time limit reached without the goal), run failure (the planner or the \
         simulation stopped with an error) or load failure (the file was refused); the reason says \
         why the goal was not reached.\n"
    );
    s.push_str(&counts(rows, methods));
    s.push('\n');
    s.push_str(&table(rows));
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use amble::world::{Interval, Shape};

    fn goal() -> GoalRegion {
        GoalRegion {
            kind: GoalKind::Region,
            shapes: vec![Shape::Rectangle {
                length: 4.0,
                width: 4.0,
                center: [20.0, 0.0],
                orientation: 0.0,
            }],
            time: Some(Interval {
                start: 3.0,
                end: 5.0,
            }),
            velocity: Some(Interval {
                start: 0.0,
                end: 0.05,
            }),
            orientation: None,
            s_goal: 20.0,
        }
    }

    /// Constant speed `v` along x from 0, one row per 0.5 s up to `t_end`.
    fn traj(v: f64, t_end: f64) -> Vec<TrajRow> {
        (0..=((t_end / 0.5) as usize))
            .map(|k| {
                let t = 0.5 * k as f64;
                TrajRow {
                    t,
                    x: v * t,
                    s: v * t,
                    v,
                    ..TrajRow::default()
                }
            })
            .collect()
    }

    fn metrics(goal: bool, collision: bool, emergency: u64, steps: u64) -> Value {
        serde_json::json!({"outcome": {"goal_reached": goal, "collision": collision,
            "time_s": 4.3, "steps": steps, "emergency_cycles": emergency}})
    }

    fn classify_of(m: &Value, t: &[TrajRow], kind: Option<&str>) -> (&'static str, String) {
        classify(
            &RunView {
                metrics: m,
                traj: t,
            },
            &goal(),
            kind,
            Some(100),
        )
    }

    #[test]
    fn outcomes_follow_the_metrics() {
        let t = traj(1.0, 6.0);
        assert_eq!(
            classify_of(&metrics(true, false, 0, 40), &t, None),
            (GOAL, String::new())
        );
        assert_eq!(
            classify_of(&metrics(true, false, 0, 40), &t, Some("survival")).0,
            SURVIVED
        );
        // metrics.json's own goal kind wins over the scenario's
        let mut m = metrics(true, false, 0, 40);
        m["outcome"]["goal_kind"] = "survival".into();
        assert_eq!(classify_of(&m, &t, Some("region")).0, SURVIVED);
        assert_eq!(
            classify_of(&metrics(false, true, 23, 40), &t, None),
            (
                COLLISION,
                "collision after 4.3 s; 23 emergency cycles".into()
            )
        );
        // the two kinds apart, each naming the obstacle
        let mut m = metrics(false, true, 0, 40);
        m["outcome"]["collision_obstacle"] = 7.into();
        m["outcome"]["collision_at_rest"] = false.into();
        assert_eq!(
            classify_of(&m, &t, None),
            (COLLISION, "collision with obstacle 7 after 4.3 s".into())
        );
        m["outcome"]["collision_at_rest"] = true.into();
        assert_eq!(
            classify_of(&m, &t, None),
            (
                COLLISION_AT_REST,
                "collision at rest with obstacle 7 after 4.3 s".into()
            )
        );
        let (o, r) = classify_of(&metrics(false, false, 1, 100), &t, None);
        assert_eq!(o, TIME_OUT);
        assert_eq!(r, "step cap of 100 reached at t = 6.0 s; 1 emergency cycle");
    }

    #[test]
    fn time_out_reasons_say_which_goal_condition_failed() {
        let m = metrics(false, false, 0, 40);
        // 1 m/s for 6 s: x ≤ 6, never near the region at x ∈ [18, 22]
        let (_, r) = classify_of(&m, &traj(1.0, 6.0), None);
        assert!(
            r.starts_with("never in the goal region (got to s = 6.0 m"),
            "{r}"
        );
        // 10 m/s: in the region only at t = 2.0 s, before the window [3, 5]
        let (_, r) = classify_of(&m, &traj(10.0, 6.0), None);
        assert_eq!(
            r,
            "missed the time window [3.0, 5.0] s: in the goal region only at t = 2.0–2.0 s"
        );
        // 5 m/s: in the region at t = 4.0 s, inside the window, too fast
        let (_, r) = classify_of(&m, &traj(5.0, 6.0), None);
        assert_eq!(
            r,
            "in the goal region within its time window at 5.00–5.00 m/s, outside its speed window [0.00, 0.05] m/s"
        );
    }

    #[test]
    fn load_reasons_lose_the_file_name_not_the_line() {
        assert_eq!(
            short_reason("c/x.xml", "c/x.xml:61: staticObstacle 20: <x> is NaN"),
            "line 61: staticObstacle 20: <x> is NaN"
        );
        assert_eq!(
            short_reason("c/x.toml", "c/x.toml: limits.a_max = -0.5"),
            "limits.a_max = -0.5"
        );
        assert_eq!(short_reason("c/x.xml", "other: text"), "other: text");
    }

    #[test]
    fn rows_cover_every_file_and_method_with_failures() {
        use super::super::summary::{BatchTiming, Failure, FileEntry, Stage};
        let file = |index: usize, name: Option<&str>| FileEntry {
            index,
            file: format!("dir/f{index}.xml"),
            path: format!("/dir/f{index}.xml").into(),
            scenario: name.map(str::to_string),
            format: None,
            device: None,
            goal_kind: name.map(|_| "region".to_string()),
        };
        let summary = Summary {
            shard: None,
            files_total: 2,
            methods: vec!["baseline".into(), "proposed".into()],
            replan: 1,
            max_steps: None,
            files: vec![file(0, Some("a")), file(1, None)],
            failures: vec![
                Failure {
                    index: 0,
                    file: "dir/f0.xml".into(),
                    scenario: Some("a".into()),
                    method: Some("proposed".into()),
                    stage: Stage::Run,
                    reason: "planning cycle at t = 0.10 s: boom".into(),
                },
                Failure {
                    index: 1,
                    file: "dir/f1.xml".into(),
                    scenario: None,
                    method: None,
                    stage: Stage::Load,
                    reason: "dir/f1.xml:3: goal | no route".into(),
                },
            ],
            runs: Vec::new(),
            timing: BatchTiming {
                run_seconds: 0.0,
                jobs: 1,
            },
        };
        let m = metrics(true, false, 0, 10);
        let t = traj(1.0, 1.0);
        let mut runs = BTreeMap::new();
        runs.insert(
            (0, "baseline".to_string()),
            RunView {
                metrics: &m,
                traj: &t,
            },
        );
        let goals = BTreeMap::from([(0, goal())]);
        let rows = rows(&summary, &runs, &goals);
        let got: Vec<(&str, &str, &str)> = rows
            .iter()
            .map(|r| (r.method.as_str(), r.outcome, r.reason.as_str()))
            .collect();
        assert_eq!(
            got,
            [
                ("baseline", GOAL, ""),
                (
                    "proposed",
                    "run failure",
                    "planning cycle at t = 0.10 s: boom"
                ),
                ("baseline", "load failure", "line 3: goal | no route"),
                ("proposed", "load failure", "line 3: goal | no route"),
            ]
        );
        let t = table(&rows);
        assert!(t.contains("| f1.xml | — | proposed | load failure | line 3: goal \\| no route |"));
        let c = counts(&rows, &summary.methods);
        assert!(c.contains("- baseline: goal reached or window survived with no collision on 1 of 2 files (load failure 1)"), "{c}");
        assert!(c.contains("- proposed: goal reached or window survived with no collision on 0 of 2 files (load failure 1, run failure 1)"), "{c}");
    }
}

//! `cargo xtask crowd`: writes a crowd walkway (an 8 m × 60 m plaza with N
//! pedestrians walking in varied directions), deterministically from a seed.
//!
//! Each pedestrian starts at a uniform point of the plaza's middle part
//! (`x ∈ [6, 54]` m, `|y| ≤ 3.4` m: 0.6 m from the plaza's edges for its
//! 0.3 m radius), at least 1 m from the others' starts, heads in a uniform
//! direction at a uniform speed in `[0.3, 1.3]` m/s and walks straight,
//! reflecting off the sides of that middle part, until the time limit. The
//! first and last 6 m of the plaza, where the walker starts (s = 2 m) and
//! where its goal lies (s = 58 m), stay free: no pedestrian starts in the
//! walker's start zone or stands in its goal when it arrives.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};

/// Plaza length along the path, m.
pub const LENGTH: f64 = 60.0;
/// Plaza width, m.
pub const WIDTH: f64 = 8.0;
/// Pedestrian radius, m.
pub const RADIUS: f64 = 0.3;
/// The part of the plaza pedestrians walk in: `[x_min, x_max, y_max]`, m
/// (`|y| ≤ y_max`).
pub const AREA: [f64; 3] = [6.0, 54.0, 0.5 * WIDTH - 2.0 * RADIUS];
/// Speed range, m/s.
pub const SPEEDS: [f64; 2] = [0.3, 1.3];
/// Run length, s.
pub const TIME_LIMIT: f64 = 150.0;
/// Walker start and goal arc length, m.
pub const START_S: f64 = 2.0;
/// Goal arc length, m.
pub const GOAL_S: f64 = 58.0;
/// Smallest distance between two pedestrians' starting points, m.
const MIN_SPACING: f64 = 1.0;

/// `cargo xtask crowd` arguments.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Number of pedestrians (1 to 200).
    #[arg(long)]
    pub agents: usize,
    /// Seed of the generator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output TOML file.
    #[arg(long)]
    pub out: std::path::PathBuf,
}

/// SplitMix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number
/// generators", OOPSLA 2014): a few lines, the same numbers on every
/// platform, no dependency.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// One generated pedestrian.
#[derive(Debug, Clone, PartialEq)]
pub struct Walker {
    /// Waypoints, world frame (= path frame: the path is the x axis), m.
    pub waypoints: Vec<[f64; 2]>,
    /// Speed, m/s.
    pub speed: f64,
}

/// Rounds to a millimetre (the file's precision).
fn mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// The straight walk from `p` heading `theta`, reflected off the sides of
/// [`AREA`], until it is `length` long.
fn reflected_walk(mut p: [f64; 2], theta: f64, length: f64) -> Vec<[f64; 2]> {
    let [x0, x1, ym] = AREA;
    let mut dir = [theta.cos(), theta.sin()];
    let mut out = vec![[mm(p[0]), mm(p[1])]];
    let mut left = length;
    while left > 1e-9 {
        // distance to the first side hit
        let tx = if dir[0] > 1e-12 {
            (x1 - p[0]) / dir[0]
        } else if dir[0] < -1e-12 {
            (x0 - p[0]) / dir[0]
        } else {
            f64::INFINITY
        };
        let ty = if dir[1] > 1e-12 {
            (ym - p[1]) / dir[1]
        } else if dir[1] < -1e-12 {
            (-ym - p[1]) / dir[1]
        } else {
            f64::INFINITY
        };
        let step = tx.min(ty).max(0.0).min(left);
        p = [p[0] + dir[0] * step, p[1] + dir[1] * step];
        p = [p[0].clamp(x0, x1), p[1].clamp(-ym, ym)];
        left -= step;
        out.push([mm(p[0]), mm(p[1])]);
        if tx <= ty {
            dir[0] = -dir[0];
        }
        if ty <= tx {
            dir[1] = -dir[1];
        }
    }
    out.dedup();
    out
}

/// The pedestrians of a crowd of `agents` from `seed`.
///
/// # Errors
/// If `agents` is 0 or more than 200, or the starts cannot be spaced.
pub fn generate(agents: usize, seed: u64) -> Result<Vec<Walker>> {
    if agents == 0 || agents > 200 {
        bail!("--agents = {agents}: expected 1 to 200");
    }
    let mut rng = SplitMix(seed);
    let [x0, x1, ym] = AREA;
    let mut starts: Vec<[f64; 2]> = Vec::with_capacity(agents);
    let mut out = Vec::with_capacity(agents);
    for i in 0..agents {
        let mut tries = 0;
        let p = loop {
            let p = [rng.uniform(x0, x1), rng.uniform(-ym, ym)];
            if starts
                .iter()
                .all(|q| (p[0] - q[0]).hypot(p[1] - q[1]) >= MIN_SPACING)
            {
                break p;
            }
            tries += 1;
            if tries > 10_000 {
                bail!("cannot space pedestrian {} at {MIN_SPACING} m", i + 1);
            }
        };
        starts.push(p);
        let theta = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let speed = (rng.uniform(SPEEDS[0], SPEEDS[1]) * 100.0).round() / 100.0;
        // a little beyond what it can walk before the time limit
        let waypoints = reflected_walk(p, theta, speed * TIME_LIMIT + 1.0);
        out.push(Walker { waypoints, speed });
    }
    Ok(out)
}

/// The walkway TOML of a crowd (the format of `scenarios/README.md`).
#[must_use]
pub fn to_toml(agents: usize, seed: u64, walkers: &[Walker]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Written by `cargo xtask crowd --agents {agents} --seed {seed}` (xtask/src/crowd.rs);\n\
         # regenerate rather than edit. An {WIDTH} m wide, {LENGTH} m long plaza with {agents}\n\
         # pedestrians (radius {RADIUS} m) walking straight at {}-{} m/s in uniform\n\
         # directions, reflecting off the sides of x in [{}, {}] m, |y| <= {} m: the\n\
         # walker's start (s = {START_S}) and goal (s = {GOAL_S}) zones stay free. Pedestrians\n\
         # do not avoid the walker or each other.",
        SPEEDS[0], SPEEDS[1], AREA[0], AREA[1], AREA[2]
    );
    let _ = writeln!(s, "name = \"crowd_{agents}\"");
    let _ = writeln!(
        s,
        "description = \"Plaza {WIDTH} m x {LENGTH} m, {agents} pedestrians in varied directions (seed {seed})\""
    );
    let _ = writeln!(s, "dt = 0.1\ntime_limit = {TIME_LIMIT:.1}\n");
    let _ = writeln!(
        s,
        "[path]\ncentre = [[0, 0], [{LENGTH}, 0]]\nwidth = {WIDTH:.1}\n"
    );
    for w in walkers {
        let pts: Vec<String> = w
            .waypoints
            .iter()
            .map(|p| format!("[{}, {}]", p[0], p[1]))
            .collect();
        let _ = writeln!(
            s,
            "[[pedestrians]]\nwaypoints = [{}]\nspeed = {}\nradius = {RADIUS}\n",
            pts.join(", "),
            w.speed
        );
    }
    let _ = writeln!(
        s,
        "[start]\ns = {START_S:.1}\nspeed = 0.0\n\n[goal]\ns = {GOAL_S:.1}\nradius = 0.6"
    );
    s
}

/// `cargo xtask crowd`.
///
/// # Errors
/// Bad arguments, or the file cannot be written.
pub fn run(args: &Args) -> Result<()> {
    let walkers = generate(args.agents, args.seed)?;
    let text = to_toml(args.agents, args.seed, &walkers);
    write(&args.out, &text)?;
    println!(
        "wrote {} ({} pedestrians, seed {})",
        args.out.display(),
        args.agents,
        args.seed
    );
    Ok(())
}

fn write(path: &Path, text: &str) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
    }
    std::fs::write(path, text).with_context(|| format!("write {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bundled crowds: `(agents, seed)`, written to
    /// `scenarios/walkway/crowd/crowd_<agents>.toml`.
    const BUNDLED: [(usize, u64); 3] = [(10, 10), (25, 25), (50, 50)];

    #[test]
    fn the_bundled_crowds_are_what_the_generator_writes() {
        let root = crate::root();
        for (agents, seed) in BUNDLED {
            let path = root.join(format!("scenarios/walkway/crowd/crowd_{agents}.toml"));
            let committed = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let walkers = generate(agents, seed).expect("generates");
            assert_eq!(
                committed,
                to_toml(agents, seed, &walkers),
                "{}: regenerate with `cargo xtask crowd --agents {agents} --seed {seed} --out {}`",
                path.display(),
                path.display()
            );
            // and it loads, with every pedestrian as an obstacle
            let sc = amble::scenario::load(&path).expect("loads");
            assert_eq!(sc.world.obstacles.len(), agents);
        }
    }

    #[test]
    fn pedestrians_keep_to_their_area_speed_and_spacing() {
        let walkers = generate(50, 7).expect("generates");
        assert_eq!(walkers.len(), 50);
        assert_eq!(
            walkers,
            generate(50, 7).expect("generates"),
            "deterministic"
        );
        assert_ne!(walkers, generate(50, 8).expect("generates"), "seeded");
        let [x0, x1, ym] = AREA;
        let mut headings = [0usize; 4];
        for (i, w) in walkers.iter().enumerate() {
            assert!((SPEEDS[0]..=SPEEDS[1]).contains(&w.speed), "{w:?}");
            let mut length = 0.0;
            for p in &w.waypoints {
                assert!(
                    (x0..=x1).contains(&p[0]) && p[1].abs() <= ym + 1e-9,
                    "{p:?}"
                );
            }
            for s in w.waypoints.windows(2) {
                length += (s[1][0] - s[0][0]).hypot(s[1][1] - s[0][1]);
            }
            // walks until the time limit (to the file's millimetres)
            assert!(length >= w.speed * TIME_LIMIT - 0.1, "{length}");
            for v in &walkers[..i] {
                let (p, q) = (w.waypoints[0], v.waypoints[0]);
                assert!((p[0] - q[0]).hypot(p[1] - q[1]) >= MIN_SPACING - 2e-3);
            }
            let d = [
                w.waypoints[1][0] - w.waypoints[0][0],
                w.waypoints[1][1] - w.waypoints[0][1],
            ];
            let quadrant = usize::from(d[0] < 0.0) * 2 + usize::from(d[1] < 0.0);
            headings[quadrant] += 1;
        }
        // varied directions: every quadrant has walkers
        assert!(headings.iter().all(|&n| n > 0), "{headings:?}");
    }

    #[test]
    fn a_walk_reflects_off_the_sides() {
        let w = reflected_walk([10.0, 0.0], std::f64::consts::FRAC_PI_2, 10.0);
        // up 3.4 m, then down the remaining 6.6 m
        assert_eq!(w, vec![[10.0, 0.0], [10.0, 3.4], [10.0, -3.2]]);
        assert!(generate(0, 1).is_err());
        assert!(generate(201, 1).is_err());
    }
}

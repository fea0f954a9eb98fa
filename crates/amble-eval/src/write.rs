//! Writing a run: `metrics.json`, `trajectory.csv`, `cycles.jsonl`.

use std::io::Write;
use std::path::Path;

use crate::sim::{ExecutedStep, RunResult};
use crate::{Error, Result};

/// Columns of `trajectory.csv`, in order.
pub const TRAJECTORY_COLUMNS: &str =
    "step,t,x,y,theta,kappa,v,a,s,s_d,s_dd,s_ddd,d,d_d,d_dd,d_ddd,clearance";

/// Number of columns of [`TRAJECTORY_COLUMNS`].
pub const TRAJECTORY_COLUMN_COUNT: usize = 17;

/// Clearance written for a state with no obstacle in the world (∞).
const NO_OBSTACLE_CLEARANCE: f64 = 1e9;

impl ExecutedStep {
    /// The state as one row of `trajectory.csv`, in the order of
    /// [`TRAJECTORY_COLUMNS`], unrounded (the file rounds `t` to 3 and the
    /// rest to 6 decimals); an infinite clearance (no obstacle) is 10⁹.
    #[must_use]
    pub fn row(&self) -> [f64; TRAJECTORY_COLUMN_COUNT] {
        let q = &self.point;
        let clearance = if self.clearance.is_finite() {
            self.clearance
        } else {
            NO_OBSTACLE_CLEARANCE
        };
        [
            self.step as f64,
            q.t,
            q.x,
            q.y,
            q.theta,
            q.kappa,
            q.v,
            q.a,
            q.s,
            q.s_d,
            q.s_dd,
            q.s_ddd,
            q.d,
            q.d_d,
            q.d_dd,
            q.d_ddd,
            clearance,
        ]
    }
}

impl RunResult {
    /// Writes the three result files into `dir` (created if missing).
    ///
    /// # Errors
    /// [`Error::Io`] naming the file.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let io = |path: &Path| {
            let path = path.display().to_string();
            move |source| Error::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let p = dir.join("metrics.json");
        let json = serde_json::to_string_pretty(&self.metrics).unwrap_or_default();
        std::fs::write(&p, json + "\n").map_err(io(&p))?;

        let p = dir.join("trajectory.csv");
        let mut out = std::io::BufWriter::new(std::fs::File::create(&p).map_err(io(&p))?);
        writeln!(out, "{TRAJECTORY_COLUMNS}").map_err(io(&p))?;
        for e in &self.executed {
            let row = e.row();
            write!(out, "{},{:.3}", e.step, row[1]).map_err(io(&p))?;
            for v in &row[2..] {
                write!(out, ",{v:.6}").map_err(io(&p))?;
            }
            writeln!(out).map_err(io(&p))?;
        }
        out.flush().map_err(io(&p))?;

        let p = dir.join("cycles.jsonl");
        let mut out = std::io::BufWriter::new(std::fs::File::create(&p).map_err(io(&p))?);
        for c in &self.cycles {
            let line = serde_json::to_string(c).unwrap_or_default();
            writeln!(out, "{line}").map_err(io(&p))?;
        }
        out.flush().map_err(io(&p))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::{TRAJECTORY_COLUMN_COUNT, TRAJECTORY_COLUMNS};

    #[test]
    fn the_row_has_one_value_per_column() {
        assert_eq!(
            TRAJECTORY_COLUMNS.split(',').count(),
            TRAJECTORY_COLUMN_COUNT
        );
    }
}

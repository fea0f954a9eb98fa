//! Writing a run: `metrics.json`, `trajectory.csv`, `cycles.jsonl`.

use std::io::Write;
use std::path::Path;

use crate::sim::RunResult;
use crate::{Error, Result};

/// Columns of `trajectory.csv`, in order.
pub const TRAJECTORY_COLUMNS: &str =
    "step,t,x,y,theta,kappa,v,a,s,s_d,s_dd,s_ddd,d,d_d,d_dd,d_ddd,clearance";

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
            let q = &e.point;
            let clearance = if e.clearance.is_finite() {
                e.clearance
            } else {
                1e9
            };
            writeln!(
                out,
                "{},{:.3},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
                e.step, q.t, q.x, q.y, q.theta, q.kappa, q.v, q.a, q.s, q.s_d, q.s_dd, q.s_ddd,
                q.d, q.d_d, q.d_dd, q.d_ddd, clearance
            )
            .map_err(io(&p))?;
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

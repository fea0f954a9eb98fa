//! A planned trajectory's samples in both frames: written from a row of
//! the candidate batch, and read between grid steps.

use amble_path::{CartesianState, FrenetState};
use amble_sampling::CandidateBatch;

/// One sample of a planned trajectory, in both frames.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrajectoryPoint {
    /// Absolute time, s.
    pub t: f64,
    /// s, m.
    pub s: f64,
    /// ṡ, m/s.
    pub s_d: f64,
    /// s̈, m/s².
    pub s_dd: f64,
    /// s⃛, m/s³.
    pub s_ddd: f64,
    /// d, m.
    pub d: f64,
    /// ḋ, m/s.
    pub d_d: f64,
    /// d̈, m/s².
    pub d_dd: f64,
    /// d⃛, m/s³.
    pub d_ddd: f64,
    /// d′ = dd/ds.
    pub d_p: f64,
    /// d″, 1/m.
    pub d_pp: f64,
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// θ, rad.
    pub theta: f64,
    /// κ, 1/m.
    pub kappa: f64,
    /// v, m/s.
    pub v: f64,
    /// Tangential a, m/s².
    pub a: f64,
}

impl TrajectoryPoint {
    /// The Cartesian part.
    #[must_use]
    pub fn cartesian(&self) -> CartesianState {
        CartesianState {
            x: self.x,
            y: self.y,
            theta: self.theta,
            kappa: self.kappa,
            v: self.v,
            a: self.a,
        }
    }

    /// The Frenet (time-form) part.
    #[must_use]
    pub fn frenet(&self) -> FrenetState {
        FrenetState {
            s: self.s,
            s_d: self.s_d,
            s_dd: self.s_dd,
            d: self.d,
            d_d: self.d_d,
            d_dd: self.d_dd,
        }
    }
}

/// Copies row `c` of a batch into trajectory points at `t0 + k·dt`
/// (every quantity but `κ̇` and the heading offset, which a plan does not
/// carry).
pub fn write_row(batch: &CandidateBatch, c: usize, t0: f64, out: &mut Vec<TrajectoryPoint>) {
    out.clear();
    let [
        s,
        s_d,
        s_dd,
        s_ddd,
        d,
        d_d,
        d_dd,
        d_ddd,
        d_p,
        d_pp,
        x,
        y,
        theta,
        kappa,
        _kappa_dot,
        v,
        a,
        _heading_offset,
    ] = batch.per_sample();
    for (k, i) in batch.row(c).enumerate() {
        out.push(TrajectoryPoint {
            t: t0 + k as f64 * batch.dt,
            s: s[i],
            s_d: s_d[i],
            s_dd: s_dd[i],
            s_ddd: s_ddd[i],
            d: d[i],
            d_d: d_d[i],
            d_dd: d_dd[i],
            d_ddd: d_ddd[i],
            d_p: d_p[i],
            d_pp: d_pp[i],
            x: x[i],
            y: y[i],
            theta: theta[i],
            kappa: kappa[i],
            v: v[i],
            a: a[i],
        });
    }
}

/// The sample of `trajectory` (on a uniform grid) at absolute time `t`:
/// linear interpolation between the two grid samples around `t`, the
/// heading along the shorter arc; clamped to the trajectory's span.
/// `None` for an empty trajectory.
#[must_use]
pub fn sample_at(trajectory: &[TrajectoryPoint], t: f64) -> Option<TrajectoryPoint> {
    let first = trajectory.first()?;
    if trajectory.len() == 1 || t <= first.t {
        return Some(*first);
    }
    let dt = trajectory[1].t - first.t;
    let pos = (t - first.t) / dt;
    let i = pos.floor() as usize;
    if i + 1 >= trajectory.len() {
        return trajectory.last().copied();
    }
    let w = pos - i as f64;
    let (a, b) = (&trajectory[i], &trajectory[i + 1]);
    if w < 1e-9 {
        return Some(*a);
    }
    let l = |x: f64, y: f64| x + w * (y - x);
    Some(TrajectoryPoint {
        t,
        s: l(a.s, b.s),
        s_d: l(a.s_d, b.s_d),
        s_dd: l(a.s_dd, b.s_dd),
        s_ddd: l(a.s_ddd, b.s_ddd),
        d: l(a.d, b.d),
        d_d: l(a.d_d, b.d_d),
        d_dd: l(a.d_dd, b.d_dd),
        d_ddd: l(a.d_ddd, b.d_ddd),
        d_p: l(a.d_p, b.d_p),
        d_pp: l(a.d_pp, b.d_pp),
        x: l(a.x, b.x),
        y: l(a.y, b.y),
        theta: a.theta + w * amble_path::wrap_angle(b.theta - a.theta),
        kappa: l(a.kappa, b.kappa),
        v: l(a.v, b.v),
        a: l(a.a, b.a),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use amble_sampling::CandidateMeta;

    /// A batch of two candidates of three samples, every quantity of
    /// sample `i` set to `100·q + i` for the quantity's place `q`.
    fn numbered() -> CandidateBatch {
        let mut b = CandidateBatch {
            dt: 0.5,
            ..CandidateBatch::default()
        };
        b.resize(2, 3);
        let meta = CandidateMeta {
            t_end: 1.0,
            s_end: 0.0,
            s_d_end: 0.0,
            s_dd_end: 0.0,
            d_end: 0.0,
            valid_samples: 3,
            index: [0; 3],
        };
        b.meta.extend([meta, meta]);
        for (q, v) in b.per_sample_mut().into_iter().enumerate() {
            for (i, x) in v.iter_mut().enumerate() {
                *x = (100 * q + i) as f64;
            }
        }
        b
    }

    #[test]
    fn write_row_takes_each_quantity_from_its_own_vector() {
        let b = numbered();
        let mut out = Vec::new();
        write_row(&b, 1, 10.0, &mut out);
        assert_eq!(out.len(), 3);
        let p = out[2];
        let at = |q: usize| (100 * q + 5) as f64;
        // exact: the values are copied, not computed
        assert_eq!(
            [
                p.t, p.s, p.s_d, p.s_dd, p.s_ddd, p.d, p.d_d, p.d_dd, p.d_ddd
            ]
            .map(f64::to_bits),
            [11.0, at(0), at(1), at(2), at(3), at(4), at(5), at(6), at(7)].map(f64::to_bits)
        );
        assert_eq!(
            [p.d_p, p.d_pp, p.x, p.y, p.theta, p.kappa, p.v, p.a].map(f64::to_bits),
            [at(8), at(9), at(10), at(11), at(12), at(13), at(15), at(16)].map(f64::to_bits)
        );
    }

    #[test]
    fn sample_at_interpolates_and_clamps() {
        let point = |t: f64, s: f64, theta: f64| TrajectoryPoint {
            t,
            s,
            theta,
            ..TrajectoryPoint::default()
        };
        let pi = std::f64::consts::PI;
        let traj = [point(1.0, 0.0, pi - 0.1), point(1.5, 1.0, -pi + 0.1)];
        let mid = sample_at(&traj, 1.25).unwrap();
        assert!((mid.s - 0.5).abs() < 1e-12 && (mid.t - 1.25).abs() < 1e-12);
        // across ±π the heading turns the short way, through π
        assert!((mid.theta - pi).abs() < 1e-12, "{}", mid.theta);
        assert_eq!(sample_at(&traj, 0.0), Some(traj[0]));
        assert_eq!(sample_at(&traj, 9.0), Some(traj[1]));
        assert_eq!(sample_at(&[], 1.0), None);
    }
}

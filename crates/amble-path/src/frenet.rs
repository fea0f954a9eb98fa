//! Frame-typed states and the exact Cartesian ↔ Frenet conversions
//! (Werling et al., "Optimal trajectory generation for dynamic street
//! scenarios in a Frenét frame", ICRA 2010; ALGORITHM.md §1).

use crate::error::{Error, Result};
use crate::path::{PathPoint, ReferencePath};
use crate::wrap_angle;

/// Cartesian state `(x, y, θ, κ, v, a)`: position (m), heading (rad),
/// curvature of the driven path (1/m), speed (m/s) and tangential
/// acceleration (m/s²).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CartesianState {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading θ, rad.
    pub theta: f64,
    /// Curvature κ, 1/m.
    pub kappa: f64,
    /// Speed v, m/s.
    pub v: f64,
    /// Tangential acceleration a, m/s².
    pub a: f64,
}

/// Frenet state with time derivatives `[s, ṡ, s̈, d, ḋ, d̈]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct FrenetState {
    /// Arc length s, m.
    pub s: f64,
    /// ṡ, m/s.
    pub s_d: f64,
    /// s̈, m/s².
    pub s_dd: f64,
    /// Lateral offset d, m.
    pub d: f64,
    /// ḋ, m/s.
    pub d_d: f64,
    /// d̈, m/s².
    pub d_dd: f64,
}

/// Low-speed Frenet state `[s, ṡ, s̈, d, d′, d″]`, lateral derivatives with
/// respect to s (well defined at standstill).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct FrenetStateLowSpeed {
    /// Arc length s, m.
    pub s: f64,
    /// ṡ, m/s.
    pub s_d: f64,
    /// s̈, m/s².
    pub s_dd: f64,
    /// Lateral offset d, m.
    pub d: f64,
    /// d′ = dd/ds, dimensionless.
    pub d_p: f64,
    /// d″ = d²d/ds², 1/m.
    pub d_pp: f64,
}

/// Below this speed (m/s) the heading of a time-form state is taken from the
/// path, since `ṗ` carries no direction.
const V_EPS: f64 = 1e-9;

fn check(fields: &[(&'static str, f64)]) -> Result<()> {
    for &(field, value) in fields {
        if !value.is_finite() {
            return Err(Error::NonFiniteState { field, value });
        }
    }
    Ok(())
}

fn one_minus(r: &PathPoint, d: f64) -> Result<f64> {
    let om = 1.0 - r.kappa * d;
    if om <= 1e-6 {
        return Err(Error::Singular {
            s: r.s,
            one_minus_kappa_d: om,
        });
    }
    Ok(om)
}

impl CartesianState {
    fn validate(&self) -> Result<()> {
        check(&[
            ("x", self.x),
            ("y", self.y),
            ("theta", self.theta),
            ("kappa", self.kappa),
            ("v", self.v),
            ("a", self.a),
        ])
    }
}

impl FrenetState {
    /// Fields by name, for validation and error messages.
    fn validate(&self) -> Result<()> {
        check(&[
            ("s", self.s),
            ("s_d", self.s_d),
            ("s_dd", self.s_dd),
            ("d", self.d),
            ("d_d", self.d_d),
            ("d_dd", self.d_dd),
        ])
    }
}

impl FrenetStateLowSpeed {
    fn validate(&self) -> Result<()> {
        check(&[
            ("s", self.s),
            ("s_d", self.s_d),
            ("s_dd", self.s_dd),
            ("d", self.d),
            ("d_p", self.d_p),
            ("d_pp", self.d_pp),
        ])
    }

    /// The time-derivative form: `ḋ = d′ṡ`, `d̈ = d″ṡ² + d′s̈`.
    #[must_use]
    pub fn to_time_form(&self) -> FrenetState {
        FrenetState {
            s: self.s,
            s_d: self.s_d,
            s_dd: self.s_dd,
            d: self.d,
            d_d: self.d_p * self.s_d,
            d_dd: self.d_pp * self.s_d * self.s_d + self.d_p * self.s_dd,
        }
    }
}

impl ReferencePath {
    /// Cartesian → Frenet (time form). Velocity and acceleration vectors
    /// `ṗ = v·t_θ`, `p̈ = a·t_θ + v²κ·n_θ` are decomposed on the path frame:
    /// $$ \dot s = \frac{\dot p\cdot t_r}{1-\kappa_r d},\quad \dot d = \dot p\cdot n_r,\quad
    ///    \ddot d = \ddot p\cdot n_r - \kappa_r (1-\kappa_r d)\dot s^2,$$
    /// $$ \ddot s = \frac{\ddot p\cdot t_r + \kappa_r \dot s\dot d
    ///    + \dot s(\kappa_r' \dot s d + \kappa_r \dot d)}{1-\kappa_r d}. $$
    ///
    /// # Errors
    /// Non-finite fields, or `1 − κr d ≤ 0`.
    pub fn to_frenet(&self, c: &CartesianState, hint: Option<f64>) -> Result<FrenetState> {
        c.validate()?;
        let pr = self.project(c.x, c.y, hint);
        let r = self.eval(pr.s);
        let d = pr.d;
        let om = one_minus(&r, d)?;
        let (ct, st) = (r.theta.cos(), r.theta.sin());
        let (cv, sv) = (c.theta.cos(), c.theta.sin());
        let pd = [c.v * cv, c.v * sv];
        let vk2 = c.v * c.v * c.kappa;
        let pdd = [c.a * cv - vk2 * sv, c.a * sv + vk2 * cv];
        let dot_t = |p: [f64; 2]| p[0] * ct + p[1] * st;
        let dot_n = |p: [f64; 2]| -p[0] * st + p[1] * ct;
        let s_d = dot_t(pd) / om;
        let d_d = dot_n(pd);
        let a_big = s_d * om;
        let d_dd = dot_n(pdd) - a_big * s_d * r.kappa;
        let a_dot = dot_t(pdd) + d_d * s_d * r.kappa;
        let s_dd = (a_dot + s_d * (r.dkappa * s_d * d + r.kappa * d_d)) / om;
        Ok(FrenetState {
            s: pr.s,
            s_d,
            s_dd,
            d,
            d_d,
            d_dd,
        })
    }

    /// Frenet (time form) → Cartesian:
    /// $$ \dot p = \dot s (1-\kappa_r d)\, t_r + \dot d\, n_r,\qquad
    ///    \ddot p = (\dot A - \kappa_r \dot s \dot d)\, t_r + (\kappa_r A \dot s + \ddot d)\, n_r, $$
    /// with `A = ṡ(1 − κr d)`, `Ȧ = s̈(1 − κr d) − ṡ(κr′ṡd + κr ḋ)`; then
    /// `v = |ṗ|`, `θ = atan2(ṗ)`, `a = ṗ·p̈/v`, `κ = (ṗ × p̈)/v³`.
    /// At standstill (`v < 1e-9`) the heading is the path's and `κ = 0`.
    ///
    /// # Errors
    /// Non-finite fields, or `1 − κr d ≤ 0`.
    pub fn to_cartesian(&self, f: &FrenetState) -> Result<CartesianState> {
        f.validate()?;
        let r = self.eval(f.s);
        let om = one_minus(&r, f.d)?;
        let a_big = f.s_d * om;
        let a_dot = f.s_dd * om - f.s_d * (r.dkappa * f.s_d * f.d + r.kappa * f.d_d);
        let (vt, vn) = (a_big, f.d_d);
        let (at, an) = (
            a_dot - r.kappa * f.s_d * f.d_d,
            r.kappa * a_big * f.s_d + f.d_dd,
        );
        let v = vt.hypot(vn);
        let p = r.offset(f.d);
        if v < V_EPS {
            return Ok(CartesianState {
                x: p[0],
                y: p[1],
                theta: r.theta,
                kappa: 0.0,
                v,
                a: at,
            });
        }
        let theta = wrap_angle(r.theta + vn.atan2(vt));
        Ok(CartesianState {
            x: p[0],
            y: p[1],
            theta,
            kappa: (vt * an - vn * at) / (v * v * v),
            v,
            a: (vt * at + vn * an) / v,
        })
    }

    /// Cartesian → low-speed Frenet, the Werling form:
    /// $$ d' = (1-\kappa_r d)\tan\Delta\theta,\quad
    ///    d'' = -(\kappa_r' d + \kappa_r d')\tan\Delta\theta +
    ///    \frac{1-\kappa_r d}{\cos^2\Delta\theta}\Big(\frac{\kappa(1-\kappa_r d)}{\cos\Delta\theta} - \kappa_r\Big), $$
    /// $$ \dot s = \frac{v\cos\Delta\theta}{1-\kappa_r d},\quad
    ///    \ddot s = \frac{a\cos\Delta\theta - \dot s^2\big(d'(\frac{\kappa(1-\kappa_r d)}{\cos\Delta\theta}-\kappa_r) - (\kappa_r' d+\kappa_r d')\big)}{1-\kappa_r d}. $$
    ///
    /// # Errors
    /// Non-finite fields, `1 − κr d ≤ 0`, or `|Δθ| ≥ 90°`.
    pub fn to_frenet_low_speed(
        &self,
        c: &CartesianState,
        hint: Option<f64>,
    ) -> Result<FrenetStateLowSpeed> {
        c.validate()?;
        let pr = self.project(c.x, c.y, hint);
        let r = self.eval(pr.s);
        let d = pr.d;
        let om = one_minus(&r, d)?;
        let dth = wrap_angle(c.theta - r.theta);
        let cos = dth.cos();
        if cos <= 1e-6 {
            return Err(Error::HeadingOffPath {
                s: pr.s,
                delta_deg: dth.to_degrees(),
            });
        }
        let tan = dth.tan();
        let d_p = om * tan;
        let kd = r.dkappa * d + r.kappa * d_p;
        let kk = c.kappa * om / cos - r.kappa;
        let d_pp = -kd * tan + om / (cos * cos) * kk;
        let s_d = c.v * cos / om;
        let s_dd = (c.a * cos - s_d * s_d * (d_p * kk - kd)) / om;
        Ok(FrenetStateLowSpeed {
            s: pr.s,
            s_d,
            s_dd,
            d,
            d_p,
            d_pp,
        })
    }

    /// Low-speed Frenet → Cartesian (inverse of
    /// [`to_frenet_low_speed`](Self::to_frenet_low_speed)):
    /// `θ = θr + atan2(d′, 1 − κr d)`, `v = ṡ(1 − κr d)/cos Δθ`,
    /// $$ \kappa = \Big(\big(d'' + (\kappa_r' d + \kappa_r d')\tan\Delta\theta\big)
    ///    \frac{\cos^2\Delta\theta}{1-\kappa_r d} + \kappa_r\Big)\frac{\cos\Delta\theta}{1-\kappa_r d}, $$
    /// $$ a = \ddot s\frac{1-\kappa_r d}{\cos\Delta\theta} + \frac{\dot s^2}{\cos\Delta\theta}
    ///    \Big(d'\big(\frac{\kappa(1-\kappa_r d)}{\cos\Delta\theta}-\kappa_r\big) - (\kappa_r' d+\kappa_r d')\Big). $$
    ///
    /// # Errors
    /// Non-finite fields or `1 − κr d ≤ 0`.
    pub fn low_speed_to_cartesian(&self, f: &FrenetStateLowSpeed) -> Result<CartesianState> {
        f.validate()?;
        let r = self.eval(f.s);
        let om = one_minus(&r, f.d)?;
        Ok(low_speed_cartesian(&r, om, f))
    }
}

/// The low-speed conversion at a known path point (shared with the batch
/// evaluation of candidates, which looks the path up once per sample).
#[must_use]
pub(crate) fn low_speed_cartesian(
    r: &PathPoint,
    om: f64,
    f: &FrenetStateLowSpeed,
) -> CartesianState {
    let dth = f.d_p.atan2(om);
    let (cos, tan) = (dth.cos(), f.d_p / om);
    let kd = r.dkappa * f.d + r.kappa * f.d_p;
    let kappa = ((f.d_pp + kd * tan) * cos * cos / om + r.kappa) * cos / om;
    let kk = kappa * om / cos - r.kappa;
    let p = r.offset(f.d);
    CartesianState {
        x: p[0],
        y: p[1],
        theta: wrap_angle(r.theta + dth),
        kappa,
        v: f.s_d * om / cos,
        a: f.s_dd * om / cos + f.s_d * f.s_d / cos * (f.d_p * kk - kd),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn wavy() -> ReferencePath {
        let pts: Vec<[f64; 2]> = (0..50)
            .map(|i| [i as f64, 3.0 * (i as f64 * 0.15).sin()])
            .collect();
        ReferencePath::from_polyline(&pts).unwrap()
    }

    #[test]
    fn time_and_low_speed_forms_agree() {
        let path = wavy();
        let c = CartesianState {
            x: 12.0,
            y: 2.5,
            theta: 0.3,
            kappa: 0.05,
            v: 1.3,
            a: -0.2,
        };
        let f = path.to_frenet(&c, None).unwrap();
        let l = path.to_frenet_low_speed(&c, None).unwrap();
        let t = l.to_time_form();
        assert_relative_eq!(f.s_d, t.s_d, epsilon = 1e-10);
        assert_relative_eq!(f.s_dd, t.s_dd, epsilon = 1e-10);
        assert_relative_eq!(f.d_d, t.d_d, epsilon = 1e-10);
        assert_relative_eq!(f.d_dd, t.d_dd, epsilon = 1e-10);
    }

    #[test]
    fn straight_path_frenet_is_cartesian() {
        let path = ReferencePath::from_polyline(&[[0.0, 0.0], [10.0, 0.0]]).unwrap();
        let f = FrenetState {
            s: 3.0,
            s_d: 1.0,
            s_dd: 0.5,
            d: 0.5,
            d_d: 0.0,
            d_dd: 0.0,
        };
        let c = path.to_cartesian(&f).unwrap();
        assert_relative_eq!(c.x, 3.0, epsilon = 1e-12);
        assert_relative_eq!(c.y, 0.5, epsilon = 1e-12);
        assert_relative_eq!(c.v, 1.0, epsilon = 1e-12);
        assert_relative_eq!(c.a, 0.5, epsilon = 1e-12);
        assert_relative_eq!(c.kappa, 0.0, epsilon = 1e-12);
    }

    #[test]
    fn standstill_and_singular_states() {
        let path = wavy();
        let f = FrenetState {
            s: 5.0,
            ..FrenetState::default()
        };
        let c = path.to_cartesian(&f).unwrap();
        assert!(c.v.abs() < 1e-12 && c.theta.is_finite());
        let bad = FrenetState { d: f64::NAN, ..f };
        assert!(matches!(
            path.to_cartesian(&bad),
            Err(Error::NonFiniteState { field: "d", .. })
        ));
        let circle: Vec<[f64; 2]> = (0..=60)
            .map(|i| {
                let a = i as f64 * 0.05;
                [2.0 * a.sin(), 2.0 * (1.0 - a.cos())]
            })
            .collect();
        let p = ReferencePath::from_polyline(&circle).unwrap();
        let f = FrenetState {
            s: 1.5,
            d: 2.5,
            s_d: 1.0,
            ..FrenetState::default()
        };
        assert!(matches!(p.to_cartesian(&f), Err(Error::Singular { .. })));
        let c = CartesianState {
            x: 10.0,
            y: 0.0,
            theta: 3.0,
            kappa: 0.0,
            v: 1.0,
            a: 0.0,
        };
        assert!(matches!(
            wavy().to_frenet_low_speed(&c, None),
            Err(Error::HeadingOffPath { .. })
        ));
    }
}

//! The state-space model (paper eq. 7): per axis a triple integrator with
//! jerk input, discretised exactly over `dt`, and its condensed form.

use faer::Mat;

/// Exact zero-order-hold discretisation of one axis `x = [p, ṗ, p̈]`,
/// `ẋ = A_c x + B_c u` with `u = p⃛`:
///
/// $$
/// x_{k+1} = A x_k + B u_k,\quad
/// A = \begin{bmatrix}1&\Delta t&\Delta t^2/2\\0&1&\Delta t\\0&0&1\end{bmatrix},\quad
/// B = \begin{bmatrix}\Delta t^3/6\\ \Delta t^2/2\\ \Delta t\end{bmatrix}.
/// $$
///
/// Both Frenet axes (`s`, `d`) use the same pair; the six-dimensional
/// `ξ = [s, ṡ, s̈, d, ḋ, d̈]` of the paper is the two axes side by side.
///
/// # References
/// Paper eq. (7) (state-space model, `y = Cξ + Du ∈ R(t)`); ALGORITHM.md §3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// `A`, row-major.
    pub a: [[f64; 3]; 3],
    /// `B`.
    pub b: [f64; 3],
}

impl Axis {
    /// The exact discretisation for step `dt` (s).
    #[must_use]
    pub fn new(dt: f64) -> Self {
        Self {
            a: [[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]],
            b: [dt * dt * dt / 6.0, 0.5 * dt * dt, dt],
        }
    }

    /// One step `A x + B u`.
    #[must_use]
    pub fn step(&self, x: [f64; 3], u: f64) -> [f64; 3] {
        let a = &self.a;
        [
            a[0][0] * x[0] + a[0][1] * x[1] + a[0][2] * x[2] + self.b[0] * u,
            a[1][1] * x[1] + a[1][2] * x[2] + self.b[1] * u,
            a[2][2] * x[2] + self.b[2] * u,
        ]
    }
}

/// Condensed form of one axis over `N` steps: the stacked states
/// `X = [x_0; …; x_N] ∈ R^{3(N+1)}` are `X = F x_0 + G U` with
/// `U = [u_0, …, u_{N−1}]`, `F_k = A^k`, `G_{k,j} = A^{k−1−j} B` (`j < k`).
#[derive(Debug, Clone)]
pub(crate) struct Condensed {
    /// `F`, `3(N+1) × 3`.
    pub f: Mat<f64>,
    /// `G`, `3(N+1) × N`; rows of `x_0` are exactly zero.
    pub g: Mat<f64>,
}

impl Condensed {
    pub(crate) fn new(axis: &Axis, steps: usize) -> Self {
        let rows = 3 * (steps + 1);
        let mut f = Mat::zeros(rows, 3);
        let mut g = Mat::zeros(rows, steps);
        // F by columns: simulate each unit initial state with zero input.
        for col in 0..3 {
            let mut x = [0.0; 3];
            x[col] = 1.0;
            for k in 0..=steps {
                for i in 0..3 {
                    f[(3 * k + i, col)] = x[i];
                }
                x = axis.step(x, 0.0);
            }
        }
        // G column j: the response to a unit jerk at step j.
        for j in 0..steps {
            let mut x = axis.step([0.0; 3], 1.0);
            for k in j + 1..=steps {
                for i in 0..3 {
                    g[(3 * k + i, j)] = x[i];
                }
                x = axis.step(x, 0.0);
            }
        }
        Self { f, g }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn discretisation_is_exact_for_constant_jerk() {
        let dt = 0.1;
        let ax = Axis::new(dt);
        let (p0, v0, a0, j) = (1.0, 0.7, -0.3, 2.0);
        let mut x = [p0, v0, a0];
        for _ in 0..30 {
            x = ax.step(x, j);
        }
        let t: f64 = 3.0;
        assert_relative_eq!(
            x[0],
            p0 + v0 * t + a0 * t * t / 2.0 + j * t.powi(3) / 6.0,
            epsilon = 1e-12
        );
        assert_relative_eq!(x[1], v0 + a0 * t + j * t * t / 2.0, epsilon = 1e-12);
        assert_relative_eq!(x[2], a0 + j * t, epsilon = 1e-12);
    }

    #[test]
    fn condensed_matches_simulation() {
        let ax = Axis::new(0.1);
        let n = 12;
        let c = Condensed::new(&ax, n);
        let x0 = [0.3, 1.1, -0.2];
        let u: Vec<f64> = (0..n).map(|k| (k as f64 * 0.7).sin()).collect();
        let mut x = x0;
        for k in 0..=n {
            for (i, xi) in x.iter().enumerate() {
                let mut v = 0.0;
                for (col, x0c) in x0.iter().enumerate() {
                    v += c.f[(3 * k + i, col)] * x0c;
                }
                for (jj, uj) in u.iter().enumerate() {
                    v += c.g[(3 * k + i, jj)] * uj;
                }
                assert_relative_eq!(v, *xi, epsilon = 1e-12);
            }
            if k < n {
                x = ax.step(x, u[k]);
            }
        }
    }
}

//! Natural cubic splines in one parameter and Gauss–Legendre quadrature.

/// A natural cubic spline `f(u)` through `(u_i, f_i)`; segment `i` is
/// `f(u) = c0 + c1 t + c2 t² + c3 t³`, `t = u − u_i`.
#[derive(Debug, Clone)]
pub(crate) struct CubicSpline {
    pub(crate) knots: Vec<f64>,
    pub(crate) coef: Vec<[f64; 4]>,
}

impl CubicSpline {
    /// Natural spline (second derivative 0 at both ends). `knots` strictly
    /// increasing, `values.len() == knots.len() >= 2`.
    pub(crate) fn natural(knots: &[f64], values: &[f64]) -> Self {
        let n = knots.len();
        debug_assert!(n >= 2 && values.len() == n);
        let h: Vec<f64> = knots.windows(2).map(|w| w[1] - w[0]).collect();
        // second derivatives m_i, m_0 = m_{n-1} = 0; tridiagonal (Thomas).
        let mut m = vec![0.0; n];
        if n > 2 {
            let k = n - 2;
            let mut diag = vec![0.0; k];
            let mut rhs = vec![0.0; k];
            let mut upper = vec![0.0; k];
            for j in 0..k {
                let i = j + 1;
                diag[j] = 2.0 * (h[i - 1] + h[i]);
                upper[j] = h[i];
                rhs[j] = 6.0
                    * ((values[i + 1] - values[i]) / h[i] - (values[i] - values[i - 1]) / h[i - 1]);
            }
            for j in 1..k {
                let w = h[j] / diag[j - 1];
                diag[j] -= w * upper[j - 1];
                rhs[j] -= w * rhs[j - 1];
            }
            m[k] = rhs[k - 1] / diag[k - 1];
            for j in (0..k - 1).rev() {
                m[j + 1] = (rhs[j] - upper[j] * m[j + 2]) / diag[j];
            }
        }
        let coef = (0..n - 1)
            .map(|i| {
                let hi = h[i];
                let c0 = values[i];
                let c1 = (values[i + 1] - values[i]) / hi - hi * (2.0 * m[i] + m[i + 1]) / 6.0;
                let c2 = m[i] / 2.0;
                let c3 = (m[i + 1] - m[i]) / (6.0 * hi);
                [c0, c1, c2, c3]
            })
            .collect();
        Self {
            knots: knots.to_vec(),
            coef,
        }
    }

    /// Segment index containing `u` (clamped to the valid range).
    pub(crate) fn segment(&self, u: f64) -> usize {
        let last = self.coef.len() - 1;
        match self.knots.binary_search_by(|k| k.total_cmp(&u)) {
            Ok(i) => i.min(last),
            Err(i) => i.saturating_sub(1).min(last),
        }
    }

    /// `[f, f', f'', f''']` at `u` in segment `seg`.
    #[inline]
    pub(crate) fn eval(&self, seg: usize, u: f64) -> [f64; 4] {
        let [c0, c1, c2, c3] = self.coef[seg];
        let t = u - self.knots[seg];
        [
            c0 + t * (c1 + t * (c2 + t * c3)),
            c1 + t * (2.0 * c2 + 3.0 * t * c3),
            2.0 * c2 + 6.0 * t * c3,
            6.0 * c3,
        ]
    }
}

/// 8-point Gauss–Legendre nodes on `[-1, 1]`.
const GL_X: [f64; 8] = [
    -0.960_289_856_497_536_3,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_8,
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
/// 8-point Gauss–Legendre weights.
const GL_W: [f64; 8] = [
    0.101_228_536_290_376_26,
    0.222_381_034_453_374_47,
    0.313_706_645_877_887_3,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_47,
    0.101_228_536_290_376_26,
];

/// `∫_a^b f(u) du` by 8-point Gauss–Legendre.
pub(crate) fn gauss_legendre(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    GL_X.iter()
        .zip(GL_W.iter())
        .map(|(x, w)| w * f(mid + half * x))
        .sum::<f64>()
        * half
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_interpolates_and_is_natural() {
        let u = [0.0, 1.0, 2.5, 3.0, 5.0];
        let f = [1.0, -2.0, 0.5, 3.0, 2.0];
        let sp = CubicSpline::natural(&u, &f);
        for i in 0..u.len() - 1 {
            assert!((sp.eval(i, u[i])[0] - f[i]).abs() < 1e-12);
            assert!((sp.eval(i, u[i + 1])[0] - f[i + 1]).abs() < 1e-12);
        }
        for (i, &ui) in u.iter().enumerate().take(u.len() - 1).skip(1) {
            let l = sp.eval(i - 1, ui);
            let r = sp.eval(i, ui);
            assert!((l[1] - r[1]).abs() < 1e-10, "C1 at knot {i}");
            assert!((l[2] - r[2]).abs() < 1e-10, "C2 at knot {i}");
        }
        assert!(sp.eval(0, 0.0)[2].abs() < 1e-12);
        assert!(sp.eval(3, 5.0)[2].abs() < 1e-12);
    }

    #[test]
    fn gauss_legendre_exact_for_degree_15() {
        let v = gauss_legendre(-1.0, 2.0, |x| x.powi(15) + 3.0 * x.powi(4));
        let exact = (2f64.powi(16) - 1.0) / 16.0 + 3.0 * (32.0 + 1.0) / 5.0;
        assert!((v - exact).abs() < 1e-9 * exact.abs());
    }
}

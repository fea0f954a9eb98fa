//! One candidate's row as a whole: the per-sample quantities read in the
//! fixed order of [`CandidateBatch::per_sample_mut`], and a row copied into
//! a batch of its own (the polish checks its winner alone).

use crate::CandidateBatch;

impl CandidateBatch {
    /// Every per-sample quantity, in the order of
    /// [`per_sample_mut`](Self::per_sample_mut): s, ṡ, s̈, s⃛, d, ḋ, d̈, d⃛,
    /// d′, d″, x, y, θ, κ, κ̇, v, a and the heading offset.
    #[must_use]
    pub fn per_sample(&self) -> [&[f64]; 18] {
        [
            &self.s,
            &self.s_d,
            &self.s_dd,
            &self.s_ddd,
            &self.d,
            &self.d_d,
            &self.d_dd,
            &self.d_ddd,
            &self.d_p,
            &self.d_pp,
            &self.x,
            &self.y,
            &self.theta,
            &self.kappa,
            &self.kappa_dot,
            &self.v,
            &self.a,
            &self.heading_offset,
        ]
    }

    /// Makes this batch hold candidate `c` of `from` alone: its grid step,
    /// lateral mode, meta, conversion flag and every per-sample quantity
    /// (the buffers are reused).
    pub fn copy_row_from(&mut self, from: &CandidateBatch, c: usize) {
        self.clear();
        self.dt = from.dt;
        self.mode = from.mode;
        self.resize(1, from.samples);
        self.meta.push(from.meta[c]);
        self.converted[0] = from.converted[c];
        let r = from.row(c);
        for (dst, src) in self.per_sample_mut().into_iter().zip(from.per_sample()) {
            dst.copy_from_slice(&src[r.clone()]);
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{CandidateBatch, CandidateMeta, LateralMode};

    #[test]
    fn per_sample_reads_in_the_order_per_sample_mut_writes() {
        let mut b = CandidateBatch::default();
        b.resize(2, 3);
        for (q, v) in b.per_sample_mut().into_iter().enumerate() {
            v.fill(q as f64);
        }
        for (q, v) in b.per_sample().into_iter().enumerate() {
            assert_eq!(v, [q as f64; 6].as_slice(), "{q}");
        }
    }

    #[test]
    fn copy_row_from_copies_one_candidate_whole() {
        let mut from = CandidateBatch {
            dt: 0.25,
            mode: Some(LateralMode::LowSpeed),
            ..CandidateBatch::default()
        };
        from.resize(3, 4);
        for c in 0..3 {
            from.meta.push(CandidateMeta {
                t_end: 1.0 + c as f64,
                s_end: 0.0,
                s_d_end: 0.0,
                s_dd_end: 0.0,
                d_end: 0.0,
                valid_samples: 4,
                index: [c as u16; 3],
            });
        }
        from.converted[1] = true;
        for (q, v) in from.per_sample_mut().into_iter().enumerate() {
            for (i, x) in v.iter_mut().enumerate() {
                *x = (100 * q + i) as f64;
            }
        }
        let mut to = CandidateBatch::default();
        to.resize(5, 9); // stale contents, replaced
        to.copy_row_from(&from, 1);
        assert_eq!((to.len(), to.samples, to.mode), (1, 4, from.mode));
        assert!((to.dt - 0.25).abs() < 1e-15 && to.converted == [true]);
        assert_eq!(to.meta, [from.meta[1]]);
        for (q, v) in to.per_sample().into_iter().enumerate() {
            let want: Vec<f64> = (4..8).map(|i| (100 * q + i) as f64).collect();
            assert_eq!(v, want.as_slice(), "quantity {q}");
        }
    }
}

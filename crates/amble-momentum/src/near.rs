//! The interaction's agents culled per grid step to those that can act on
//! one relinearisation pass's iterates: within a pass every position at
//! which `F_int` is asked is known before the pass, so an agent whose
//! cut-off disc ([`FrenetAgent::cutoff2`]) misses the box of those
//! positions at a step would be skipped by [`ForceLaw::force`] at every one
//! of them. Leaving it out gives the same sums, bit for bit.

use crate::env::Environment;
use crate::interaction::{ForceLaw, FrenetAgent};

/// Per step `k`: the agents of [`Environment::agents`] that can reach the
/// box of the current iterates at `k`, in the environment's order.
#[derive(Debug, Clone, Default)]
pub(crate) struct NearAgents {
    /// The environment's force law (`None`: it gives no agents, so `F_int`
    /// is [`Environment::interaction`]).
    law: Option<ForceLaw>,
    /// Per step: `Some(range into agents)`, or `None` where the environment
    /// gives no list (its [`Environment::interaction`] is asked there).
    steps: Vec<Option<(u32, u32)>>,
    agents: Vec<FrenetAgent>,
    /// Per step: the box `(lo, hi)` of the positions, and whether all were
    /// finite.
    bounds: Vec<([f64; 2], [f64; 2], bool)>,
}

impl NearAgents {
    /// Room for `agents` agents over all steps, so that a later cull of at
    /// most that many allocates nothing.
    pub(crate) fn reserve(&mut self, agents: usize, samples: usize) {
        self.agents.reserve(agents);
        self.steps.reserve(samples);
        self.bounds.reserve(samples);
    }

    /// Culls `env`'s agents of every step `k = 1..samples` to the box of the
    /// positions `(xs[3k], xd[3k])` of the stacked columns `columns` (one
    /// `3·samples` column each). A step with a non-finite position, or an
    /// agent with a non-finite centre, is not culled (the force law then
    /// sees it as before).
    pub(crate) fn cull<'c, E: Environment + ?Sized>(
        &mut self,
        env: &E,
        samples: usize,
        columns: impl Iterator<Item = (&'c [f64], &'c [f64])>,
    ) {
        self.steps.clear();
        self.agents.clear();
        self.law = env.force_law();
        if self.law.is_none() {
            return;
        }
        // the box of the positions per step, the columns in the outer loop
        // (each is contiguous)
        self.bounds.clear();
        self.bounds
            .resize(samples, ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2], true));
        for (xs, xd) in columns {
            for (k, b) in self.bounds.iter_mut().enumerate().skip(1) {
                let p = [xs[3 * k], xd[3 * k]];
                b.2 &= p[0].is_finite() && p[1].is_finite();
                for a in 0..2 {
                    b.0[a] = b.0[a].min(p[a]);
                    b.1[a] = b.1[a].max(p[a]);
                }
            }
        }
        self.steps.push(None);
        for (k, &(lo, hi, finite)) in self.bounds.iter().enumerate().skip(1) {
            let Some(list) = env.agents(k) else {
                self.steps.push(None);
                continue;
            };
            let start = self.agents.len();
            for o in list {
                if !(finite && o.s.is_finite() && o.d.is_finite()) || reaches(o, lo, hi) {
                    self.agents.push(*o);
                }
            }
            let end = self.agents.len();
            self.steps.push(Some((
                u32::try_from(start).unwrap_or(u32::MAX),
                u32::try_from(end).unwrap_or(u32::MAX),
            )));
        }
    }

    /// Agents kept by the last cull, over all steps.
    #[cfg(test)]
    pub(crate) fn kept(&self) -> usize {
        self.agents.len()
    }

    /// `F_int` at step `k` from the agents kept there, or `None` where the
    /// environment's own [`Environment::interaction`] is to be asked.
    #[inline]
    pub(crate) fn force(&self, k: usize, p: [f64; 2], v: [f64; 2]) -> Option<[f64; 2]> {
        let law = self.law.as_ref()?;
        let (a, b) = (*self.steps.get(k)?)?;
        Some(law.force(&self.agents[a as usize..b as usize], p, v))
    }
}

/// Whether any point of the box `[lo, hi]` (finite) can be within `o`'s
/// cut-off: `false` only if [`ForceLaw::force`] skips `o` at every point of
/// the box. The gap to the box per axis is rounded as the force law rounds
/// `p − o` (rounding is monotone), so `gs² + gd²` is at most the force
/// law's `dist2` at every point of the box, squared and summed in the same
/// order.
fn reaches(o: &FrenetAgent, lo: [f64; 2], hi: [f64; 2]) -> bool {
    let gs = (lo[0] - o.s).max(o.s - hi[0]).max(0.0);
    let gd = (lo[1] - o.d).max(o.d - hi[1]).max(0.0);
    !(gs * gs + gd * gd > o.cutoff2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interaction::InteractionConfig;

    /// The box test never culls an agent the force law would act on at a
    /// point of the box: corners, edges and the inside, agents all around
    /// and at the cut-off's edge.
    #[test]
    fn a_culled_agent_is_skipped_at_every_point_of_the_box() {
        let ic = InteractionConfig::default();
        let law = ic.force_law();
        let (lo, hi) = ([3.0, -1.3], [7.1, 0.9]);
        let mut culled = 0;
        for i in 0..60 {
            for j in 0..60 {
                let at = (-5.0 + 0.3 * f64::from(i), -9.0 + 0.3 * f64::from(j));
                let o = FrenetAgent::new(at, 0.0, [0.3, -0.2], 0.3, 0.4, &ic);
                if reaches(&o, lo, hi) {
                    continue;
                }
                culled += 1;
                for a in 0..=20 {
                    for b in 0..=20 {
                        let p = [
                            lo[0] + (hi[0] - lo[0]) * f64::from(a) / 20.0,
                            lo[1] + (hi[1] - lo[1]) * f64::from(b) / 20.0,
                        ];
                        let f = law.force(std::slice::from_ref(&o), p, [1.0, 0.1]);
                        assert!(f == [0.0, 0.0], "{at:?} acts at {p:?}: {f:?}");
                    }
                }
            }
        }
        assert!(culled > 1000, "{culled}");
    }
}

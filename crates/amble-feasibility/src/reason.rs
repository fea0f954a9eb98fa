//! Why a candidate is infeasible: the eight [`Reason`]s and a bit set of them.

use serde::{Deserialize, Serialize};

/// One feasibility check (ALGORITHM.md §4). The discriminant is the index
/// into [`FeasibilityReport::counts`](crate::FeasibilityReport::counts) and
/// the bit of [`ReasonSet`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// Speed out of `[0, v_max]` or `ṡ < 0`.
    Velocity = 0,
    /// Tangential acceleration beyond its limit.
    Acceleration = 1,
    /// Longitudinal or lateral jerk beyond its limit.
    Jerk = 2,
    /// `|κ| > κ_max`, or the Frenet → Cartesian conversion failed.
    Curvature = 3,
    /// Yaw rate beyond its limit.
    YawRate = 4,
    /// Curvature rate beyond `κ̇_max`.
    CurvatureRate = 5,
    /// `|v²κ| > a_lat_max`.
    LateralAcceleration = 6,
    /// Footprint (inflated by the safety margin) meets an obstacle or leaves
    /// the corridor.
    Collision = 7,
}

impl Reason {
    /// Number of reasons.
    pub const COUNT: usize = 8;

    /// Every reason, in discriminant order (the order checks run in, except
    /// that a failed conversion is found first).
    pub const ALL: [Reason; Reason::COUNT] = [
        Reason::Velocity,
        Reason::Acceleration,
        Reason::Jerk,
        Reason::Curvature,
        Reason::YawRate,
        Reason::CurvatureRate,
        Reason::LateralAcceleration,
        Reason::Collision,
    ];

    /// The key in `METRICS.md` (`velocity`, `acceleration`, `jerk`,
    /// `curvature`, `yaw_rate`, `curvature_rate`, `lateral_acceleration`,
    /// `collision`).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Reason::Velocity => "velocity",
            Reason::Acceleration => "acceleration",
            Reason::Jerk => "jerk",
            Reason::Curvature => "curvature",
            Reason::YawRate => "yaw_rate",
            Reason::CurvatureRate => "curvature_rate",
            Reason::LateralAcceleration => "lateral_acceleration",
            Reason::Collision => "collision",
        }
    }

    /// Index `0..8`.
    #[must_use]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The reason's bit in a [`ReasonSet`].
    #[must_use]
    pub const fn bit(self) -> u8 {
        1 << (self as u8)
    }
}

impl std::fmt::Display for Reason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A set of [`Reason`]s as a bit mask (bit `i` = reason with index `i`).
/// Serialises as a list of reason names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(from = "Vec<Reason>", into = "Vec<Reason>")]
pub struct ReasonSet(u8);

impl ReasonSet {
    /// No reason: a feasible candidate.
    pub const EMPTY: ReasonSet = ReasonSet(0);
    /// Every reason.
    pub const ALL: ReasonSet = ReasonSet(u8::MAX);

    /// The set with exactly the bits of `bits`.
    #[must_use]
    pub const fn from_bits(bits: u8) -> Self {
        ReasonSet(bits)
    }

    /// The bit mask.
    #[must_use]
    pub const fn bits(self) -> u8 {
        self.0
    }

    /// The set holding only `r`.
    #[must_use]
    pub const fn only(r: Reason) -> Self {
        ReasonSet(r.bit())
    }

    /// Whether `r` is in the set.
    #[must_use]
    pub const fn contains(self, r: Reason) -> bool {
        self.0 & r.bit() != 0
    }

    /// Adds `r`.
    pub fn insert(&mut self, r: Reason) {
        self.0 |= r.bit();
    }

    /// Removes `r`.
    pub fn remove(&mut self, r: Reason) {
        self.0 &= !r.bit();
    }

    /// Whether the set is empty (the candidate is feasible).
    #[must_use]
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Number of reasons in the set.
    #[must_use]
    pub const fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// Reasons in both sets.
    #[must_use]
    pub const fn intersection(self, other: ReasonSet) -> ReasonSet {
        ReasonSet(self.0 & other.0)
    }

    /// Reasons in either set.
    #[must_use]
    pub const fn union(self, other: ReasonSet) -> ReasonSet {
        ReasonSet(self.0 | other.0)
    }

    /// The reasons in the set, in index order.
    pub fn iter(self) -> impl Iterator<Item = Reason> {
        Reason::ALL.into_iter().filter(move |r| self.contains(*r))
    }
}

impl FromIterator<Reason> for ReasonSet {
    fn from_iter<I: IntoIterator<Item = Reason>>(iter: I) -> Self {
        let mut s = ReasonSet::EMPTY;
        for r in iter {
            s.insert(r);
        }
        s
    }
}

impl From<Vec<Reason>> for ReasonSet {
    fn from(v: Vec<Reason>) -> Self {
        v.into_iter().collect()
    }
}

impl From<ReasonSet> for Vec<Reason> {
    fn from(s: ReasonSet) -> Self {
        s.iter().collect()
    }
}

impl std::ops::BitOr for ReasonSet {
    type Output = ReasonSet;
    fn bitor(self, rhs: ReasonSet) -> ReasonSet {
        self.union(rhs)
    }
}

impl std::ops::BitOr<Reason> for ReasonSet {
    type Output = ReasonSet;
    fn bitor(self, rhs: Reason) -> ReasonSet {
        self.union(ReasonSet::only(rhs))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_metrics_keys_and_bits_distinct() {
        let names: Vec<_> = Reason::ALL.iter().map(|r| r.name()).collect();
        assert_eq!(
            names,
            [
                "velocity",
                "acceleration",
                "jerk",
                "curvature",
                "yaw_rate",
                "curvature_rate",
                "lateral_acceleration",
                "collision"
            ]
        );
        let all: ReasonSet = Reason::ALL.into_iter().collect();
        assert_eq!(all, ReasonSet::ALL);
        for (i, r) in Reason::ALL.iter().enumerate() {
            assert_eq!(r.index(), i);
            assert_eq!(
                serde_json::to_string(r).unwrap(),
                format!("\"{}\"", r.name())
            );
        }
    }

    #[test]
    fn set_operations_and_serde() {
        let mut s = ReasonSet::EMPTY;
        assert!(s.is_empty());
        s.insert(Reason::Jerk);
        s.insert(Reason::Collision);
        assert_eq!(s.len(), 2);
        assert!(s.contains(Reason::Jerk) && !s.contains(Reason::Velocity));
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(json, r#"["jerk","collision"]"#);
        let back: ReasonSet = serde_json::from_str(&json).unwrap();
        assert_eq!(back, s);
        s.remove(Reason::Jerk);
        assert_eq!(s, ReasonSet::only(Reason::Collision));
        assert_eq!(
            (ReasonSet::EMPTY | Reason::Curvature).bits(),
            Reason::Curvature.bit()
        );
    }
}

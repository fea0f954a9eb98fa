//! `--shard I/N`: the I-th of N disjoint slices of the scenario list, so
//! that a job array (one task per shard) covers a large collection once.
//!
//! The split is by position in the list (folders expanded in sorted order,
//! files in the order given): file k (counting from 0) belongs to shard
//! `k mod N + 1`. Striding rather than cutting the list into blocks keeps
//! files of one family (names sort together, and often run equally long)
//! spread over the shards.

use std::fmt;
use std::str::FromStr;

/// One shard of a batch: `index` of `count`, counting from 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which slice, 1 ..= `count`.
    pub index: usize,
    /// Number of slices, ≥ 1.
    pub count: usize,
}

impl Shard {
    /// Whether the file at `position` (from 0) of the whole list is in this shard.
    pub fn holds(self, position: usize) -> bool {
        position % self.count == self.index - 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let shape = || format!("`{s}` is not I/N (two whole numbers, e.g. 3/8)");
        let (i, n) = s.trim().split_once('/').ok_or_else(shape)?;
        let index: usize = i.trim().parse().map_err(|_| shape())?;
        let count: usize = n.trim().parse().map_err(|_| shape())?;
        if count == 0 {
            return Err(format!("`{s}`: N must be at least 1"));
        }
        if index == 0 || index > count {
            return Err(format!("`{s}`: I counts from 1 to N = {count}"));
        }
        Ok(Self { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_valid_shards() {
        assert_eq!("3/8".parse::<Shard>(), Ok(Shard { index: 3, count: 8 }));
        assert_eq!(" 1 / 1 ".parse::<Shard>(), Ok(Shard { index: 1, count: 1 }));
        assert_eq!(
            "2/5".parse::<Shard>().map(|s| s.to_string()),
            Ok("2/5".into())
        );
    }

    #[test]
    fn refuses_invalid_shards_saying_why() {
        for (text, says) in [
            ("0/4", "I counts from 1 to N = 4"),
            ("5/4", "I counts from 1 to N = 4"),
            ("1/0", "N must be at least 1"),
            ("3", "is not I/N"),
            ("a/4", "is not I/N"),
            ("1/-2", "is not I/N"),
            ("1.5/4", "is not I/N"),
        ] {
            let e = text.parse::<Shard>().expect_err(text);
            assert!(e.contains(says), "{text}: {e}");
            assert!(e.contains(text.trim()), "{text}: {e}");
        }
    }

    #[test]
    fn shards_are_disjoint_and_cover_the_list() {
        for count in 1..=7 {
            for len in 0..=23 {
                let mut owner = vec![0usize; len];
                for index in 1..=count {
                    let shard = Shard { index, count };
                    for (k, o) in owner.iter_mut().enumerate() {
                        if shard.holds(k) {
                            *o += 1;
                        }
                    }
                }
                assert!(owner.iter().all(|&o| o == 1), "{count} shards of {len}");
                // balanced: shard sizes differ by at most one
                let sizes: Vec<usize> = (1..=count)
                    .map(|index| {
                        (0..len)
                            .filter(|&k| Shard { index, count }.holds(k))
                            .count()
                    })
                    .collect();
                let (lo, hi) = (sizes.iter().min(), sizes.iter().max());
                assert!(hi.zip(lo).is_some_and(|(h, l)| h - l <= 1), "{sizes:?}");
            }
        }
    }
}

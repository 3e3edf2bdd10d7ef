//! Shards of a sweep: which cells shard `i` of `N` computes and what its files are called, so
//! that a cluster job array (one shard per task) and a resumed run agree on both.

use crate::error::{Error, Result};

/// Shard `index` of `count` (0-based): the cells whose row-major number `j · nx + i` is
/// `index` modulo `count` (interleaved, so that every shard gets cells from the whole map).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which shard (0-based).
    pub index: usize,
    /// How many shards the map is split into.
    pub count: usize,
}

impl Shard {
    /// The whole map as one shard.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`; errors unless `0 ≤ index < count`.
    pub fn new(index: usize, count: usize) -> Result<Self> {
        if count == 0 || index >= count {
            return Err(Error::input(
                "--shard",
                format!("needs i/N with 0 ≤ i < N (got {index}/{count})"),
            ));
        }
        Ok(Shard { index, count })
    }

    /// Parses `i/N` (as `--shard` takes it; `flag` names it in errors).
    pub fn parse(s: &str, flag: &str) -> Result<Self> {
        let bad = || Error::input(flag, format!("expected i/N with 0 ≤ i < N, got '{s}'"));
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (i, n) = (
            i.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        Shard::new(i, n).map_err(|_| bad())
    }

    /// Whether cell `(i, j)` of a map `nx` cells wide belongs to this shard.
    pub fn contains(&self, i: usize, j: usize, nx: usize) -> bool {
        (j * nx + i) % self.count == self.index
    }

    /// The name of the shard's CSV file: `sweep.csv` for the whole map,
    /// `sweep_shard_I_of_N.csv` otherwise (its metadata beside it, `.json`).
    pub fn csv_name(&self) -> String {
        if self.count == 1 {
            "sweep.csv".into()
        } else {
            format!("sweep_shard_{}_of_{}.csv", self.index, self.count)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_partition_the_grid() {
        assert_eq!(
            Shard::parse("2/4", "--shard").unwrap(),
            Shard::new(2, 4).unwrap()
        );
        for bad in ["4/4", "1/0", "1", "a/2", "1/2/3", "-1/2"] {
            let e = Shard::parse(bad, "--shard").unwrap_err().to_string();
            assert!(e.starts_with("--shard: expected i/N"), "{bad}: {e}");
        }
        let (nx, ny) = (5, 3);
        for i in 0..nx {
            for j in 0..ny {
                let owners = (0..4)
                    .filter(|&s| Shard::new(s, 4).unwrap().contains(i, j, nx))
                    .count();
                assert_eq!(owners, 1);
            }
        }
        assert_eq!(Shard::WHOLE.csv_name(), "sweep.csv");
        assert_eq!(
            Shard::new(1, 4).unwrap().csv_name(),
            "sweep_shard_1_of_4.csv"
        );
    }
}

//! What a D* Lite search did, and what it may do: vertices expanded and
//! edge costs read. A repair's time follows its reads, not its expansions:
//! an underconsistent vertex recomputes `rhs` from eight successors for
//! each predecessor that depended on it, so one repair expansion reads 0
//! to 72 edge costs (9 to 28 on average, measured) where one expansion of
//! a fresh search reads about 4. The planner budgets a repair in reads
//! against the last fresh search's reads
//! ([`REPAIR_READ_FRACTION`](crate::plan::replan::REPAIR_READ_FRACTION)).

/// Work done by one call of a search.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SearchWork {
    /// Vertices expanded.
    pub expansions: usize,
    /// Edge costs read (one record priced each).
    pub reads: u64,
}

/// Limits on one call of a search; 0 is no limit.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SearchLimit {
    pub expansions: u64,
    pub reads: u64,
}

impl SearchLimit {
    /// At most `expansions` expansions (0: none), reads unlimited.
    pub const fn expansions(expansions: u64) -> Self {
        Self { expansions, reads: 0 }
    }

    /// Whether `work` has reached either limit: the search stops before
    /// its next expansion.
    #[inline]
    pub fn reached(&self, work: &SearchWork) -> bool {
        (self.expansions > 0 && work.expansions as u64 >= self.expansions)
            || (self.reads > 0 && work.reads >= self.reads)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn either_limit_stops_and_zero_is_none() {
        let work = SearchWork {
            expansions: 10,
            reads: 100,
        };
        assert!(!SearchLimit::default().reached(&work));
        assert!(!SearchLimit::expansions(11).reached(&work));
        assert!(SearchLimit::expansions(10).reached(&work));
        let reads = |reads| SearchLimit { expansions: 0, reads };
        assert!(!reads(101).reached(&work));
        assert!(reads(100).reached(&work));
        assert!(
            SearchLimit {
                expansions: 1_000,
                reads: 50
            }
            .reached(&work)
        );
    }
}

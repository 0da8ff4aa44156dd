//! The goal in force: the goal the planner plans to (where, its publisher
//! and its sequence number) and the goal publishers' last sequence numbers.
//! The planner keeps it in its checkpoint before the first plan that names
//! it, and a restarted planner resumes it, so a mission manager's goal
//! outlives a planner's crash as the revealed terrain does.

use super::seq::{SEQ_TABLE_WORDS, SeqTable};
use serde::{Deserialize, Serialize};

/// The goal a planner plans to, as its checkpoint keeps it.
///
/// ```
/// use slipnav::system::planner::GoalInForce;
///
/// let goal = GoalInForce::default();
/// // The planner's own goal (`--goal`) has no publisher and no sequence number.
/// assert_eq!((goal.publisher, goal.seq), (0, 0));
/// let words = goal.to_words();
/// assert_eq!(GoalInForce::from_words(&words), Some(goal));
/// // A goal that is not finite is no goal to resume.
/// let mut bad = words;
/// bad[0] = f64::NAN.to_bits();
/// assert_eq!(GoalInForce::from_words(&bad), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct GoalInForce {
    /// Where, map metres.
    pub goal_m: [f64; 2],
    /// The iceoryx2 id of its publisher (`UniquePublisherId`); 0 for the
    /// planner's own goal (`--goal`).
    pub publisher: u128,
    /// Its sequence number (0 for the planner's own goal).
    pub seq: u64,
    /// The last sequence number accepted from each goal publisher, so that
    /// a goal older than the goal in force stays refused after a restart.
    pub(super) seqs: SeqTable,
}

/// Words of a [`GoalInForce`] in a checkpoint slot.
pub const GOAL_IN_FORCE_WORDS: usize = 5 + SEQ_TABLE_WORDS;

impl GoalInForce {
    /// The goal at `goal_m` from `publisher` with sequence number `seq`,
    /// with no publisher's sequence number noted yet.
    pub fn new(goal_m: [f64; 2], publisher: u128, seq: u64) -> Self {
        Self {
            goal_m,
            publisher,
            seq,
            seqs: SeqTable::default(),
        }
    }

    /// The goal as checkpoint words: x and y (their bits), the publisher's
    /// high and low halves, the sequence number, then the publishers' table.
    pub fn to_words(&self) -> [u64; GOAL_IN_FORCE_WORDS] {
        let mut words = [0u64; GOAL_IN_FORCE_WORDS];
        words[..5].copy_from_slice(&[
            self.goal_m[0].to_bits(),
            self.goal_m[1].to_bits(),
            (self.publisher >> 64) as u64,
            self.publisher as u64,
            self.seq,
        ]);
        words[5..].copy_from_slice(&self.seqs.to_words());
        words
    }

    /// The goal of [`Self::to_words`]; `None` unless its position is finite.
    pub fn from_words(words: &[u64; GOAL_IN_FORCE_WORDS]) -> Option<Self> {
        let goal_m = [f64::from_bits(words[0]), f64::from_bits(words[1])];
        let mut seqs = [0u64; SEQ_TABLE_WORDS];
        seqs.copy_from_slice(&words[5..]);
        (goal_m[0].is_finite() && goal_m[1].is_finite()).then(|| Self {
            goal_m,
            publisher: u128::from(words[2]) << 64 | u128::from(words[3]),
            seq: words[4],
            seqs: SeqTable::from_words(&seqs),
        })
    }
}

//! The planner's checkpoint (restart recovery): the goal in force in a
//! [`SlotFile`], written before the first plan that names the goal, so that
//! a restarted planner resumes a mission manager's goal and not its own
//! `--goal`.

use super::goal_in_force::{GOAL_IN_FORCE_WORDS, GoalInForce};
use crate::system::slot_file::{SLOT_FILE_HEADER_BYTES, SlotFile};

const CHECKPOINT_MAGIC: &[u8; 8] = b"SLIPPG01";

/// The planner's checkpoint: the goal in force, in two slots written in
/// turn; its header names the planner's own mission (start and goal), so a
/// checkpoint of another mission is not resumed.
///
/// ```
/// use slipnav::system::planner::{GoalInForce, PlannerCheckpoint};
///
/// let path = std::env::temp_dir().join(format!("slipnav-goal-doc-{}", std::process::id()));
/// let mission = ([1.0, 1.0], [18.0, 18.0]);
/// let (mut checkpoint, held) = PlannerCheckpoint::open(&path, mission)?;
/// assert_eq!(held, None);
/// let goal = GoalInForce::new([5.0, 2.0], 42, 3);
/// checkpoint.write(&goal)?;
/// drop(checkpoint);
/// assert_eq!(PlannerCheckpoint::open(&path, mission)?.1, Some(goal));
/// // A planner of another mission starts afresh.
/// assert_eq!(PlannerCheckpoint::open(&path, ([1.0, 1.0], [9.0, 9.0]))?.1, None);
/// std::fs::remove_file(&path)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct PlannerCheckpoint {
    file: SlotFile,
}

impl PlannerCheckpoint {
    /// Opens (or starts) the checkpoint of a planner whose own mission is
    /// `(start_m, goal_m)`; the goal in force it holds, if whole and of
    /// this mission.
    pub fn open(
        path: &std::path::Path,
        (start_m, goal_m): ([f64; 2], [f64; 2]),
    ) -> Result<(Self, Option<GoalInForce>), String> {
        let key = [start_m[0], start_m[1], goal_m[0], goal_m[1]]
            .iter()
            .fold(0xcbf2_9ce4_8422_2325u64, |hash, v| {
                (hash ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3)
            });
        let mut header = [0u8; SLOT_FILE_HEADER_BYTES];
        header[..8].copy_from_slice(CHECKPOINT_MAGIC);
        header[8..].copy_from_slice(&key.to_le_bytes());
        let (file, goal) = SlotFile::open(path, header, GOAL_IN_FORCE_WORDS, |words| {
            let mut goal = [0u64; GOAL_IN_FORCE_WORDS];
            goal.copy_from_slice(words);
            GoalInForce::from_words(&goal)
        })?;
        Ok((Self { file }, goal))
    }

    /// Keeps `goal` as the goal in force (into the older slot).
    pub fn write(&mut self, goal: &GoalInForce) -> std::io::Result<()> {
        self.file.write(&goal.to_words())
    }
}

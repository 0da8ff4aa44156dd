//! The simulated rover's checkpoint (restart recovery): what the rover had
//! done after every step, in two slots written in turn, so that a
//! restarted sim-rover resumes where the rover stood.

use super::slot_file::{SLOT_FILE_HEADER_BYTES, SlotFile};
use crate::sim::{DriveStats, TrueState};
use crate::terrain::Dem;

/// What the rover had done when the checkpoint was written: a restarted
/// sim-rover resumes from it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RoverCarry {
    /// Sim time, seconds.
    pub time_s: f64,
    /// Position, map metres.
    pub position_m: [f64; 2],
    /// Heading, radians.
    pub heading_rad: f64,
    /// Distance driven, metres.
    pub odometer_m: f64,
    /// The drive's statistics over every driving step so far.
    pub stats: DriveStats,
}

/// Words of a [`RoverCarry`] in a checkpoint slot.
const CARRY_WORDS: usize = 5 + DriveStats::WORDS;

impl RoverCarry {
    /// The state after a step of a sim that started from `self`.
    pub fn then(&self, truth: &TrueState) -> Self {
        Self {
            time_s: self.time_s + truth.time_s,
            position_m: truth.position_m,
            heading_rad: truth.heading_rad,
            odometer_m: self.odometer_m + truth.odometer_m,
            stats: self.stats.merged(&truth.stats),
        }
    }

    /// `truth` as the whole drive sees it: sim time, odometer and
    /// statistics counted from the first start.
    pub fn apply(&self, truth: &TrueState) -> TrueState {
        let after = self.then(truth);
        TrueState {
            time_s: after.time_s,
            odometer_m: after.odometer_m,
            slip_mean: after.stats.slip_mean(),
            slip_max: after.stats.slip_max(),
            slip_rate_mean_abs_per_s: after.stats.rate_mean_abs_per_s(),
            stats: after.stats,
            ..*truth
        }
    }

    fn words(&self) -> [u64; CARRY_WORDS] {
        let mut w = [0u64; CARRY_WORDS];
        w[..5].copy_from_slice(&[
            self.time_s.to_bits(),
            self.position_m[0].to_bits(),
            self.position_m[1].to_bits(),
            self.heading_rad.to_bits(),
            self.odometer_m.to_bits(),
        ]);
        w[5..].copy_from_slice(&self.stats.to_words());
        w
    }

    fn from_words(w: &[u64; CARRY_WORDS]) -> Option<Self> {
        let f = f64::from_bits;
        let mut stats = [0u64; DriveStats::WORDS];
        stats.copy_from_slice(&w[5..]);
        let carry = Self {
            time_s: f(w[0]),
            position_m: [f(w[1]), f(w[2])],
            heading_rad: f(w[3]),
            odometer_m: f(w[4]),
            stats: DriveStats::from_words(&stats)?,
        };
        let finite = [
            carry.time_s,
            carry.position_m[0],
            carry.position_m[1],
            carry.heading_rad,
            carry.odometer_m,
        ]
        .iter()
        .all(|v| v.is_finite());
        (finite && carry.time_s >= 0.0 && carry.odometer_m >= 0.0).then_some(carry)
    }
}

const CHECKPOINT_MAGIC: &[u8; 8] = b"SLIPSR03";

/// The rover's checkpoint: a [`SlotFile`] whose header names the terrain,
/// so that a kill in the middle of a write leaves the other slot whole.
#[derive(Debug)]
pub struct RoverCheckpoint {
    file: SlotFile,
}

/// The checksum of a terrain (its size and every elevation).
fn terrain_checksum(terrain: &Dem) -> u64 {
    let (rows, cols) = (terrain.rows() as u32, terrain.cols() as u32);
    let header = slipnav_interfaces::MapHeader {
        map_rows: rows,
        map_cols: cols,
        rows,
        cols,
        ..slipnav_interfaces::MapHeader::default()
    };
    slipnav_interfaces::map_checksum(&header, terrain.elevations_m().iter().copied())
}

impl RoverCheckpoint {
    /// Opens (or starts) the checkpoint of a rover on `terrain`; the state
    /// it holds, if it is of this terrain and whole.
    pub fn open(path: &std::path::Path, terrain: &Dem) -> Result<(Self, Option<RoverCarry>), String> {
        let mut header = [0u8; SLOT_FILE_HEADER_BYTES];
        header[..8].copy_from_slice(CHECKPOINT_MAGIC);
        header[8..].copy_from_slice(&terrain_checksum(terrain).to_le_bytes());
        let (file, carried) = SlotFile::open(path, header, CARRY_WORDS, |words| {
            let mut carry = [0u64; CARRY_WORDS];
            carry.copy_from_slice(words);
            RoverCarry::from_words(&carry)
        })?;
        Ok((Self { file }, carried))
    }

    /// Writes `state` into the older slot.
    pub fn write(&mut self, state: &RoverCarry) -> std::io::Result<()> {
        self.file.write(&state.words())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn carry(time_s: f64, slips: &[f64]) -> RoverCarry {
        let mut stats = DriveStats::default();
        for &s in slips {
            stats.push(s, s * 0.1, 0.05);
        }
        RoverCarry {
            time_s,
            position_m: [1.0 + time_s, 2.0],
            heading_rad: 0.5,
            odometer_m: time_s * 0.04,
            stats,
        }
    }

    #[test]
    fn a_checkpoint_gives_back_its_newest_whole_slot_of_its_own_terrain_only() {
        let path = std::env::temp_dir().join(format!("slipnav-ckpt-test-{}", std::process::id()));
        let _ = std::fs::remove_file(&path);
        let terrain = Dem::flat(8, 8, 0.1, 0.0).unwrap();
        let (mut ck, none) = RoverCheckpoint::open(&path, &terrain).unwrap();
        assert_eq!(none, None, "a new checkpoint holds nothing");
        let (older, newer) = (carry(3.0, &[0.1, 0.2]), carry(4.0, &[0.1, 0.2, 0.3]));
        ck.write(&older).unwrap();
        ck.write(&newer).unwrap();
        drop(ck);
        let (mut ck, got) = RoverCheckpoint::open(&path, &terrain).unwrap();
        assert_eq!(got, Some(newer), "the newest slot");
        // A write goes on counting from the newest, into the older slot.
        let newest = carry(5.0, &[0.4]);
        ck.write(&newest).unwrap();
        drop(ck);
        assert_eq!(RoverCheckpoint::open(&path, &terrain).unwrap().1, Some(newest));
        // A torn write (a byte of the newest slot changed) leaves the other.
        let mut bytes = std::fs::read(&path).unwrap();
        // The third write went into slot 1 (3 % 2).
        let newest_slot = SLOT_FILE_HEADER_BYTES + 8 * (CARRY_WORDS + 2);
        bytes[newest_slot + 20] ^= 0x40;
        std::fs::write(&path, &bytes).unwrap();
        assert_eq!(RoverCheckpoint::open(&path, &terrain).unwrap().1, Some(newer));
        // Another terrain's checkpoint is not resumed.
        let other = Dem::flat(8, 8, 0.1, 1.0).unwrap();
        assert_eq!(RoverCheckpoint::open(&path, &other).unwrap().1, None);
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn statistics_carried_across_a_restart_equal_one_drive() {
        let slips = [0.05, 0.3, 0.12, 0.2, 0.01];
        let whole = carry(0.0, &slips).stats;
        let merged = carry(0.0, &slips[..2])
            .stats
            .merged(&carry(0.0, &slips[2..]).stats);
        assert_eq!(merged.steps(), whole.steps());
        assert!((merged.slip_std() - whole.slip_std()).abs() < 1e-12);
        assert!((merged.rate_std_abs_per_s() - whole.rate_std_abs_per_s()).abs() < 1e-12);
        assert_eq!(merged.slip_max(), 0.3);
        assert!((merged.slip_time_s() - whole.slip_time_s()).abs() < 1e-12);
        assert_eq!(DriveStats::from_words(&merged.to_words()), Some(merged));
        let mut bad = merged.to_words();
        bad[1] = f64::NAN.to_bits();
        assert_eq!(DriveStats::from_words(&bad), None);
    }
}

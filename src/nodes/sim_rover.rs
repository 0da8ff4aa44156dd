//! Role `sim-rover`: the simulated vehicle (`crate::sim`). It follows the
//! newest plan (`planner/plan`) and publishes rover state (`rover/state`)
//! and wheel telemetry (`rover/wheels`) every sim step (10 Hz sim time).
//!
//! Sim time runs `speed_up` times faster than wall time: at the paper's
//! 10 deg/s the rover drives under 2 cm/s, so the 20 m demo mission would
//! take 40 minutes in real time. Steps are paced against the wall clock
//! (a late wake-up runs the missed steps, at most [`MAX_CATCH_UP_STEPS`] at
//! once), so sim time stays proportional to wall time under load. The sim
//! clock starts with the first plan.
//!
//! Restart recovery: the sim-rover stands in for the vehicle, and a vehicle
//! does not go back to its start when a process dies. With a checkpoint
//! (`--checkpoint FILE`; `slipnav run` gives each run one) the role writes
//! the rover's state after every step, before it publishes it: sim time,
//! position, heading, odometer and the drive's slip statistics. A
//! restarted sim-rover resumes there (its sim time, odometer and
//! statistics go on from the checkpoint; the slip settles anew, as after
//! a stop, and the telemetry noise takes a seed of its own). A checkpoint
//! of another terrain is ignored.

use super::health::HealthReporter;
use super::ipc::{Endpoint, PLAN_QOS, STATE_QOS, Sender, SliceReceiver, WHEELS_QOS, monotonic_ns};
use super::recorder::{Frame, record_or_stop};
use super::{RoleError, RoleRun, attach, attach_tick, wait_once, waitset};
use crate::model::{CurveSet, RoverParams};
use crate::sim::{DriveStats, RoverStatus, SimConfig, SimRover, TrueState, WheelReading};
use crate::terrain::Dem;
use slipnav_interfaces::{
    MAX_REJECT_REASONS, MAX_WHEELS, PLAN_HOLD, PLAN_NO_PATH, PLAN_TRUNCATED, PLAN_VALID, PlanHeader,
    REJECT_MAP_NON_FINITE, REJECT_SEQ_REGRESSION, REJECT_WIRE_VERSION, ROLE_SIM_ROVER, ROVER_ARRIVED,
    ROVER_DRIVING, ROVER_HOLDING, ROVER_STUCK, ROVER_WAITING, RoverState, Stamp, WIRE_VERSION, Waypoint,
    WheelTelemetry, service,
};
use std::borrow::Cow;
use std::time::Duration;

/// Steps run at most per wake-up when the role fell behind the wall clock.
pub const MAX_CATCH_UP_STEPS: u64 = 200;

/// How the simulated rover runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SimRoverOptions {
    /// Where the role's services live.
    pub endpoint: Endpoint,
    /// The simulated vehicle's geometry and drive.
    pub rover: RoverParams,
    /// The true curve set (the sand as it is, which may differ from the planner's belief).
    pub true_curves: CurveSet,
    /// Time step, control and stop rules of the simulation.
    pub config: SimConfig,
    /// Where the rover starts, map metres.
    pub start_m: [f64; 2],
    /// Initial heading, radians (towards the goal by default).
    pub heading_rad: f64,
    /// Sim seconds per wall second.
    pub speed_up: f64,
    /// Where the rover's state is kept across a restart; `None` keeps none.
    pub checkpoint: Option<std::path::PathBuf>,
}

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

const CHECKPOINT_MAGIC: &[u8; 8] = b"SLIPSR02";
/// Words of a slot: a counter, the words of a [`RoverCarry`], their hash.
const SLOT_WORDS: usize = CARRY_WORDS + 2;
const SLOT_BYTES: usize = 8 * SLOT_WORDS;
/// Magic and the terrain's checksum.
const CHECKPOINT_HEADER_BYTES: usize = 16;

/// The rover's checkpoint: a header naming the terrain and two slots
/// written in turn, each with a counter and a hash, so that a kill in the
/// middle of a write leaves the other slot whole.
#[derive(Debug)]
pub struct RoverCheckpoint {
    file: std::fs::File,
    counter: u64,
}

fn fnv(words: &[u64]) -> u64 {
    words.iter().fold(0xcbf2_9ce4_8422_2325u64, |hash, w| {
        w.to_le_bytes()
            .iter()
            .fold(hash, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
    })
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
        use std::io::Read as _;
        use std::os::unix::fs::FileExt as _;
        let name = path.display();
        let mut header = [0u8; CHECKPOINT_HEADER_BYTES];
        header[..8].copy_from_slice(CHECKPOINT_MAGIC);
        header[8..].copy_from_slice(&terrain_checksum(terrain).to_le_bytes());
        let mut bytes = Vec::new();
        if let Ok(mut file) = std::fs::File::open(path) {
            file.read_to_end(&mut bytes)
                .map_err(|e| format!("checkpoint {name}: {e}"))?;
        }
        let mut best: Option<(u64, RoverCarry)> = None;
        if bytes.len() >= CHECKPOINT_HEADER_BYTES && bytes[..CHECKPOINT_HEADER_BYTES] == header {
            for slot in bytes[CHECKPOINT_HEADER_BYTES..].chunks_exact(SLOT_BYTES).take(2) {
                let mut words = [0u64; SLOT_WORDS];
                for (word, chunk) in words.iter_mut().zip(slot.chunks_exact(8)) {
                    let mut b = [0u8; 8];
                    b.copy_from_slice(chunk);
                    *word = u64::from_le_bytes(b);
                }
                if fnv(&words[..SLOT_WORDS - 1]) != words[SLOT_WORDS - 1] {
                    continue;
                }
                let mut carry = [0u64; CARRY_WORDS];
                carry.copy_from_slice(&words[1..SLOT_WORDS - 1]);
                if let Some(state) = RoverCarry::from_words(&carry)
                    && best.is_none_or(|(counter, _)| words[0] > counter)
                {
                    best = Some((words[0], state));
                }
            }
        }
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(path)
            .map_err(|e| format!("checkpoint {name}: {e}"))?;
        if best.is_none() {
            file.set_len(0).map_err(|e| format!("checkpoint {name}: {e}"))?;
            file.write_all_at(&header, 0)
                .map_err(|e| format!("checkpoint {name}: {e}"))?;
        }
        let counter = best.map_or(0, |(counter, _)| counter);
        Ok((Self { file, counter }, best.map(|(_, state)| state)))
    }

    /// Writes `state` into the older slot.
    pub fn write(&mut self, state: &RoverCarry) -> std::io::Result<()> {
        use std::os::unix::fs::FileExt as _;
        self.counter += 1;
        let mut words = [0u64; SLOT_WORDS];
        words[0] = self.counter;
        words[1..SLOT_WORDS - 1].copy_from_slice(&state.words());
        words[SLOT_WORDS - 1] = fnv(&words[..SLOT_WORDS - 1]);
        let mut bytes = [0u8; SLOT_BYTES];
        for (chunk, word) in bytes.chunks_exact_mut(8).zip(words) {
            chunk.copy_from_slice(&word.to_le_bytes());
        }
        let slot = (self.counter % 2) as usize;
        self.file
            .write_all_at(&bytes, (CHECKPOINT_HEADER_BYTES + slot * SLOT_BYTES) as u64)
    }
}

/// The state message of a step.
pub fn state_message(truth: &TrueState, stamp: Stamp, plan_seq: u64) -> RoverState {
    RoverState {
        stamp,
        x_m: truth.position_m[0],
        y_m: truth.position_m[1],
        heading_rad: truth.heading_rad,
        forward_velocity_m_s: truth.forward_velocity_m_s,
        pitch_rad: truth.pitch_rad,
        roll_rad: truth.roll_rad,
        odometer_m: truth.odometer_m,
        true_slip: truth.slip,
        true_slip_rate_per_s: truth.slip_rate_per_s,
        true_slip_mean: truth.slip_mean,
        true_slip_max: truth.slip_max,
        true_slip_rate_mean_abs_per_s: truth.slip_rate_mean_abs_per_s,
        true_slip_std: truth.stats.slip_std(),
        true_slip_rate_std_per_s: truth.stats.rate_std_abs_per_s(),
        plan_seq,
        status: status_code(truth.status),
        reserved: 0,
    }
}

/// The `ROVER_*` code of a status.
pub fn status_code(status: RoverStatus) -> u32 {
    match status {
        RoverStatus::Waiting => ROVER_WAITING,
        RoverStatus::Driving => ROVER_DRIVING,
        RoverStatus::Holding => ROVER_HOLDING,
        RoverStatus::Arrived => ROVER_ARRIVED,
        RoverStatus::Stuck => ROVER_STUCK,
    }
}

/// The telemetry message of a step.
pub fn wheels_message(reading: &WheelReading, stamp: Stamp) -> WheelTelemetry {
    let count = reading.wheel_count.min(MAX_WHEELS);
    let mut wheels = [0.0; MAX_WHEELS];
    wheels[..count].copy_from_slice(&reading.wheel_angular_velocity_rad_s[..count]);
    WheelTelemetry {
        stamp,
        body_forward_velocity_m_s: reading.body_forward_velocity_m_s,
        pitch_rad: reading.pitch_rad,
        wheel_count: count as u32,
        reserved: 0,
        wheel_angular_velocity_rad_s: wheels,
    }
}

/// How the simulated rover takes plans: the role and the lockstep loop
/// (`super::lockstep`) share it, so that both obey a plan alike.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PlanFollower {
    /// The path being followed was cut at the edge of the observed terrain.
    partial: bool,
}

impl PlanFollower {
    /// Takes a plan whose (finite, checked) waypoints are `waypoints`: a
    /// valid one is followed, `NO_PATH` and `HOLD` stop the rover, any
    /// other status (stale, waiting) changes nothing.
    pub fn take(&mut self, sim: &mut SimRover, header: &PlanHeader, waypoints: &[Waypoint]) {
        if header.status & PLAN_VALID != 0 && !waypoints.is_empty() {
            sim.set_path(waypoints.iter().map(|w| [f64::from(w.x_m), f64::from(w.y_m)]));
            // A path cut at the edge of the observed terrain ends short of
            // the goal: its end is a place to hold.
            self.partial = header.status & PLAN_TRUNCATED != 0;
        } else if header.status & (PLAN_NO_PATH | PLAN_HOLD) != 0 {
            sim.set_path(std::iter::empty());
            self.partial = false;
        }
    }

    /// After a sim step: at the end of a truncated path the rover has not
    /// arrived but holds there (the state message says so).
    pub fn after_step(&mut self, sim: &mut SimRover, message: &mut RoverState) {
        if self.partial && message.status == ROVER_ARRIVED {
            sim.set_path(std::iter::empty());
            message.status = ROVER_HOLDING;
        }
    }
}

/// Runs the simulated rover on the true `terrain` until SIGINT or SIGTERM.
pub fn run(options: &SimRoverOptions, terrain: Dem, run: &RoleRun<'_>) -> Result<(), RoleError> {
    let until = &run.until;
    if !(options.speed_up.is_finite() && options.speed_up > 0.0) {
        return Err(RoleError::Setup(format!(
            "speed-up must be positive, got {}",
            options.speed_up
        )));
    }
    let (mut checkpoint, carried) = match &options.checkpoint {
        Some(path) => {
            let (checkpoint, carried) = RoverCheckpoint::open(path, &terrain).map_err(RoleError::Setup)?;
            (Some(checkpoint), carried)
        }
        None => (None, None),
    };
    let base = carried.unwrap_or_default();
    let (start_m, heading_rad, config) = match carried {
        // A resumed rover: where it stood, with noise of its own.
        Some(c) => (
            c.position_m,
            c.heading_rad,
            SimConfig {
                seed: options.config.seed ^ c.time_s.to_bits(),
                ..options.config
            },
        ),
        None => (options.start_m, options.heading_rad, options.config),
    };
    let mut sim = SimRover::new(
        terrain,
        options.rover,
        options.true_curves.clone(),
        config,
        start_m,
        heading_rad,
    )
    .map_err(|e| match carried {
        Some(c) => RoleError::Setup(format!(
            "the checkpoint's rover at ({:.3}, {:.3}) m cannot resume: {e}",
            c.position_m[0], c.position_m[1]
        )),
        None => RoleError::Setup(e.to_string()),
    })?;
    let endpoint = &options.endpoint;
    let node = endpoint.node("slipnav-sim-rover")?;
    let plans: SliceReceiver<Waypoint, PlanHeader> =
        SliceReceiver::open(&node, endpoint, service::PLANNER_PLAN, PLAN_QOS)?;
    let states: Sender<RoverState> = Sender::open(&node, endpoint, service::ROVER_STATE, STATE_QOS)?;
    let wheels: Sender<WheelTelemetry> = Sender::open(&node, endpoint, service::ROVER_WHEELS, WHEELS_QOS)?;
    let mut health = HealthReporter::open(&node, endpoint, ROLE_SIM_ROVER, 5_000_000)?;
    let mut recorder = run.begin("sim-rover", "", 1 << 20)?;
    let mut rejected = [0u64; MAX_REJECT_REASONS];
    let step_ns = options.config.dt_s / options.speed_up * 1e9;
    let tick = Duration::from_nanos(step_ns.clamp(100_000.0, 100_000_000.0) as u64);
    let waitset = waitset()?;
    let _tick_guard = attach_tick(&waitset, tick)?;
    let _plan_guard = attach(&waitset, plans.listener())?;
    let started_ns = monotonic_ns();
    let mut clock_started_ns: Option<u64> = None;
    let mut steps_done: u64 = 0;
    let mut plan_seq = 0u64;
    let mut plan_origin = 0u128;
    let mut last_idle_state_ns = 0u64;
    let mut follower = PlanFollower::default();
    loop {
        if !wait_once(&waitset, tick)? || until.expired(started_ns) {
            break;
        }
        let _ = plans.events();
        for _ in 0..4 * PLAN_QOS.buffer {
            let taken = plans.receive_with_origin(|origin, header, waypoints| {
                health.messages_in += 1;
                let frame = Frame::PlanIn {
                    header: *header,
                    waypoints: Cow::Borrowed(waypoints),
                };
                record_or_stop(&mut recorder, "sim-rover", &frame);
                if header.stamp.version != WIRE_VERSION {
                    rejected[REJECT_WIRE_VERSION] += 1;
                    return;
                }
                // A restarted planner is a new publisher and counts from 1 again.
                if origin == plan_origin && header.stamp.seq <= plan_seq {
                    rejected[REJECT_SEQ_REGRESSION] += 1;
                    return;
                }
                plan_origin = origin;
                plan_seq = header.stamp.seq;
                let count = (header.waypoint_count as usize).min(waypoints.len());
                let waypoints = &waypoints[..count];
                // A plan with a non-finite waypoint is refused whole (counted
                // with the other non-finite inputs); the rover keeps its plan.
                if waypoints
                    .iter()
                    .any(|w| !(w.x_m.is_finite() && w.y_m.is_finite()))
                {
                    rejected[REJECT_MAP_NON_FINITE] += 1;
                    return;
                }
                follower.take(&mut sim, header, waypoints);
            })?;
            if !taken {
                break;
            }
        }
        let now = monotonic_ns();
        health.beat_if_due(now, status_code(sim.status()), &rejected)?;
        if sim.status() == RoverStatus::Waiting {
            // Tell the planner where the rover is, ten times a second.
            if now.saturating_sub(last_idle_state_ns) >= 100_000_000 {
                let (truth, _) = sim.step();
                let truth = base.apply(&truth);
                let stamp = states.stamps.next(truth.time_s);
                let message = state_message(&truth, stamp, plan_seq);
                states.send(message)?;
                record_or_stop(&mut recorder, "sim-rover", &Frame::StateOut(message));
                last_idle_state_ns = now;
            }
            continue;
        }
        let clock_start = *clock_started_ns.get_or_insert(now);
        let due = ((now.saturating_sub(clock_start)) as f64 / step_ns) as u64;
        let behind = due.saturating_sub(steps_done);
        let steps = behind.min(MAX_CATCH_UP_STEPS);
        for _ in 0..steps {
            let (truth, reading) = sim.step();
            if let Some(c) = checkpoint.as_mut()
                && let Err(e) = c.write(&base.then(&truth))
            {
                // Without it a restart would start the rover afresh: say so
                // once, and go on.
                eprintln!("slipnav sim-rover: checkpoint stopped: {e}");
                checkpoint = None;
            }
            let truth = base.apply(&truth);
            let reading = WheelReading {
                time_s: truth.time_s,
                ..reading
            };
            let stamp = states.stamps.next(truth.time_s);
            let mut message = state_message(&truth, stamp, plan_seq);
            follower.after_step(&mut sim, &mut message);
            states.send(message)?;
            record_or_stop(&mut recorder, "sim-rover", &Frame::StateOut(message));
            health.messages_out += 1;
            if truth.forward_velocity_m_s > 0.0 {
                let stamp = wheels.stamps.next(reading.time_s);
                let message = wheels_message(&reading, stamp);
                wheels.send(message)?;
                record_or_stop(&mut recorder, "sim-rover", &Frame::WheelsOut(message));
                health.messages_out += 1;
            }
        }
        if behind > MAX_CATCH_UP_STEPS {
            health.missed_deadline();
        }
        health.cycle(monotonic_ns().saturating_sub(now));
        // Steps that could not be caught up are dropped from the schedule
        // (sim time then runs slower than speed-up times the wall clock).
        steps_done = if behind > steps { due } else { steps_done + steps };
    }
    Ok(())
}

#[cfg(test)]
mod checkpoint_tests {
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
        let newest_slot = CHECKPOINT_HEADER_BYTES + SLOT_BYTES;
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

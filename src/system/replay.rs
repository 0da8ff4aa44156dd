//! `slipnav replay`: a recorded planner run fed back through
//! [`PlannerCore`], checking that every plan comes out identical.
//!
//! The recording holds the planner's start frame (profile and options), every
//! input in the order the core took it, and every plan as published. The
//! core has no clock and no IPC, so the same inputs give the same plans.
//! Each plan is compared bit for bit (its postcard encoding, NaN included)
//! with the recorded one, except for the two fields the loop takes from the
//! clock at publication (the stamp's monotonic time and the cycle time),
//! which are copied from the recording. The stamp's sequence number and sim
//! time are recomputed like the loop does.

use super::planner::{PlannerCore, PlannerInput, PlannerOptions, parse_options_text};
use crate::config::Profile;
use crate::system::recording::{Frame, RecorderError, decode_frames, read_file, ring_files};
use slipnav_interfaces::NO_SIM_TIME;
use std::path::Path;
use thiserror::Error;

/// What a replay found.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ReplayReport {
    /// Planner inputs fed to the core.
    pub inputs: usize,
    /// Plans in the recording.
    pub plans: usize,
    /// Recorded plans the core reproduced bit for bit.
    pub identical: usize,
    /// The first differing plan: (index, what differs).
    pub first_difference: Option<(usize, String)>,
}

/// A replay could not run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The recording could not be read or decoded.
    #[error(transparent)]
    Recorder(#[from] RecorderError),
    /// The recording decodes but cannot be replayed (the message says why).
    #[error("{0}")]
    Recording(String),
}

/// Loads a recording: a `.rec` file, or a directory with a planner ring.
pub fn load(path: &Path) -> Result<Vec<Vec<u8>>, ReplayError> {
    let files = if path.is_dir() {
        ring_files(path, "planner")?
    } else {
        vec![path.to_path_buf()]
    };
    if files.is_empty() {
        return Err(ReplayError::Recording(format!(
            "no planner recording (planner-*.rec) in {}",
            path.display()
        )));
    }
    files
        .iter()
        .map(|f| read_file(f).map_err(ReplayError::from))
        .collect()
}

/// Replays the frames of one planner recording, oldest file first.
pub fn replay(files: &[Vec<u8>]) -> Result<ReplayReport, ReplayError> {
    let mut frames = Vec::new();
    for (i, bytes) in files.iter().enumerate() {
        frames.extend(decode_frames(bytes, &format!("file {i}"))?);
    }
    let Some(Frame::Start {
        role,
        profile_toml,
        options,
    }) = frames.first()
    else {
        return Err(ReplayError::Recording(
            "the recording does not begin with the planner's start frame: the ring overwrote it \
             (record with a larger --record-max-mib)"
                .to_string(),
        ));
    };
    if role != "planner" {
        return Err(ReplayError::Recording(format!(
            "this is a {role} recording; replay takes the planner's"
        )));
    }
    let profile = Profile::from_toml_str(profile_toml, "recorded profile")
        .map_err(|e| ReplayError::Recording(e.to_string()))?;
    let (cost_model, goal_m, start_m, rules) = parse_options_text(options).map_err(ReplayError::Recording)?;
    let mut core = PlannerCore::new(&PlannerOptions {
        traversability: profile.traversability.clone(),
        cost_model,
        config: profile.planner,
        goal_m,
        start_m,
        rules,
    });
    let mut report = ReplayReport::default();
    let mut sim_time_s = NO_SIM_TIME;
    let mut published = 0u64;
    let mut pending = None;
    for frame in &frames[1..] {
        match frame {
            Frame::Planner(input) => {
                report.inputs += 1;
                if let PlannerInput::State { state, .. } = input {
                    sim_time_s = state.stamp.sim_time_s;
                }
                if let Ok(Some(plan)) = core.step(input) {
                    published += 1;
                    pending = Some(plan);
                }
            }
            Frame::PlanOut { header, waypoints } => {
                report.plans += 1;
                let Some(mut plan) = pending.take() else {
                    report
                        .first_difference
                        .get_or_insert((report.plans, "recorded a plan the core did not make".into()));
                    continue;
                };
                plan.header.stamp.seq = published;
                plan.header.stamp.sim_time_s = sim_time_s;
                plan.header.stamp.monotonic_ns = header.stamp.monotonic_ns;
                plan.header.cycle_ns = header.cycle_ns;
                let replayed: Vec<_> = (0..plan.header.waypoint_count as usize)
                    .map(|i| core.waypoint(i))
                    .collect();
                let same_header =
                    postcard::to_allocvec(&plan.header).ok() == postcard::to_allocvec(header).ok();
                let same_path = replayed.as_slice() == waypoints.as_ref();
                if same_header && same_path {
                    report.identical += 1;
                } else {
                    let what = if same_header { "waypoints" } else { "header" };
                    report
                        .first_difference
                        .get_or_insert((report.plans, format!("{what} differ: replayed {:?}", plan.header)));
                }
            }
            _ => {}
        }
    }
    if pending.is_some() {
        report.first_difference.get_or_insert((
            report.plans + 1,
            "the core made a plan the recording lacks".into(),
        ));
    }
    Ok(report)
}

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::CostModel;
    use crate::system::planner::{FaultRules, options_text};
    use crate::system::recording::Recorder;
    use slipnav_interfaces::{
        MAP_KIND_FULL, MAP_KIND_PATCH, MapHeader, ROLE_MAP_PRODUCER, RoverState, Stamp,
    };
    use std::borrow::Cow;

    const MS: u64 = 1_000_000;

    fn map_header(kind: u32, seq: u64, at_ns: u64, rect: (u32, u32, u32, u32), data: &[f32]) -> MapHeader {
        let mut h = MapHeader {
            stamp: Stamp::new(seq, at_ns, NO_SIM_TIME),
            kind,
            origin_row: rect.0,
            origin_col: rect.1,
            rows: rect.2,
            cols: rect.3,
            map_rows: 20,
            map_cols: 24,
            reserved: 0,
            resolution_m: 0.1,
            checksum: 0,
        };
        h.checksum = slipnav_interfaces::map_checksum(&h, data.iter().copied());
        h
    }

    /// A planner run recorded the way the planner role records it replays
    /// with every plan identical.
    #[test]
    fn a_recorded_core_run_replays_bit_for_bit() {
        let dir = std::env::temp_dir().join(format!("slipnav-replay-core-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let profile = Profile::builtin().unwrap();
        let options = PlannerOptions {
            traversability: profile.traversability.clone(),
            cost_model: CostModel::Proposed,
            config: profile.planner,
            goal_m: [2.05, 1.55],
            start_m: [0.15, 0.25],
            rules: FaultRules {
                mismatch_residual: 0.1 + 0.2,
                ..FaultRules::DEFAULT
            },
        };
        let mut recorder = Recorder::create(&dir, "planner", 1 << 22, 2, 1 << 20).unwrap();
        let profile_toml = profile.to_toml().unwrap();
        let options_toml = options_text(&options);
        recorder
            .record(&Frame::Start {
                role: "planner".into(),
                profile_toml: Cow::Borrowed(&profile_toml),
                options: Cow::Borrowed(&options_toml),
            })
            .unwrap();
        let t0 = 10_000 * MS;
        let flat: Vec<f32> = (0..20 * 24).map(|i| 0.01 * (i % 7) as f32).collect();
        let bump = vec![0.3f32; 16];
        let mut inputs = vec![
            PlannerInput::PeerAlive {
                role: ROLE_MAP_PRODUCER,
                received_ns: t0,
            },
            PlannerInput::Map {
                origin: 7,
                header: map_header(MAP_KIND_FULL, 1, t0, (0, 0, 20, 24), &flat),
                data: Cow::Borrowed(&flat),
                received_ns: t0,
                queued_ns: 0,
            },
            PlannerInput::Decide { now_ns: t0 + MS },
        ];
        for k in 1..6u64 {
            inputs.push(PlannerInput::State {
                state: RoverState {
                    stamp: Stamp::new(k, t0 + k * 10 * MS, 0.1 * k as f64),
                    x_m: 0.15 + 0.1 * k as f64,
                    y_m: 0.25,
                    ..RoverState::default()
                },
                received_ns: t0 + k * 10 * MS,
            });
            inputs.push(PlannerInput::Map {
                origin: 7,
                header: map_header(
                    MAP_KIND_PATCH,
                    k + 1,
                    t0 + k * 10 * MS,
                    (4, 4 + k as u32, 4, 4),
                    &bump,
                ),
                data: Cow::Borrowed(&bump),
                received_ns: t0 + k * 10 * MS,
                queued_ns: 0,
            });
            inputs.push(PlannerInput::Decide {
                now_ns: t0 + k * 10 * MS + MS,
            });
        }
        let mut core = PlannerCore::new(&options);
        let (mut published, mut sim_time_s) = (0u64, NO_SIM_TIME);
        for input in &inputs {
            recorder.record(&Frame::Planner(input.clone())).unwrap();
            if let PlannerInput::State { state, .. } = input {
                sim_time_s = state.stamp.sim_time_s;
            }
            if let Ok(Some(mut plan)) = core.step(input) {
                published += 1;
                plan.header.stamp = Stamp::new(published, t0 + published * 3, sim_time_s);
                plan.header.cycle_ns = 42;
                let waypoints: Vec<_> = (0..plan.header.waypoint_count as usize)
                    .map(|i| core.waypoint(i))
                    .collect();
                recorder
                    .record(&Frame::PlanOut {
                        header: plan.header,
                        waypoints: Cow::Owned(waypoints),
                    })
                    .unwrap();
            }
        }
        recorder.flush().unwrap();
        assert!(published >= 2, "the run published {published} plans");
        let report = replay(&load(&dir).unwrap()).unwrap();
        assert_eq!(report.first_difference, None);
        assert_eq!(report.inputs, inputs.len());
        assert_eq!(
            (report.plans, report.identical),
            (published as usize, published as usize)
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

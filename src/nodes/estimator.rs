//! Role `estimator`: wheel telemetry in (`rover/wheels`, 10 Hz sim time),
//! the online slip estimate out (`slip/estimate`), one per sample
//! (ARCHITECTURE.md, "Roles"; the estimator itself is `crate::estimate`).
//!
//! A sample the estimator refuses is counted by reason and changes nothing:
//! NaN or infinite values, wheels not turning, values outside the physical
//! range (`TELEMETRY_INVALID`), sim time not increasing (`TIME_BACKWARDS`),
//! the same values five times in a row (`FROZEN`), and a stamp of another
//! wire version (`WIRE_VERSION`). The simulated rover sends no telemetry
//! while it stands, so zero wheel speed from a peer is a fault.

use super::health::HealthReporter;
use super::ipc::{ESTIMATE_QOS, Endpoint, Receiver, Sender, WHEELS_QOS, drain, monotonic_ns};
use super::{RoleError, RoleRun, attach, attach_tick, wait_once, waitset};
use crate::estimate::{EstimatorConfig, SlipEstimator};
use crate::model::{CurveSet, RoverParams};
use crate::system::recording::{Frame, record_or_stop};
use crate::system::telemetry::{message_of, reject_reason, sample_of};
use slipnav_interfaces::{
    ESTIMATE_NONE_TOO_SHORT, MAX_REJECT_REASONS, REJECT_TELEMETRY_INVALID, REJECT_WIRE_VERSION,
    ROLE_ESTIMATOR, SlipEstimate, WIRE_VERSION, WheelTelemetry, service,
};
use std::time::Duration;

/// What the estimator estimates with.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimatorOptions {
    /// Where the role's services live.
    pub endpoint: Endpoint,
    /// The rover whose wheels report, for the slip ratio.
    pub rover: RoverParams,
    /// The curves the estimate selects among (the planner's belief).
    pub curves: CurveSet,
    /// Smoothing, fit and confidence settings of the estimator.
    pub config: EstimatorConfig,
}

/// Runs the estimator role until SIGINT or SIGTERM.
pub fn run(options: &EstimatorOptions, run: &RoleRun<'_>) -> Result<(), RoleError> {
    let until = &run.until;
    let mut estimator = SlipEstimator::new(options.rover, options.curves.clone(), options.config)
        .map_err(|e| RoleError::Setup(e.to_string()))?;
    let endpoint = &options.endpoint;
    let node = endpoint.node("slipnav-estimator")?;
    let wheels: Receiver<WheelTelemetry> =
        Receiver::open(&node, endpoint, service::ROVER_WHEELS, WHEELS_QOS)?;
    let estimates: Sender<SlipEstimate> =
        Sender::open(&node, endpoint, service::SLIP_ESTIMATE, ESTIMATE_QOS)?;
    let mut health = HealthReporter::open(&node, endpoint, ROLE_ESTIMATOR, 5_000_000)?;
    let mut recorder = run.begin("estimator", "", 4096)?;
    let waitset = waitset()?;
    let _guard = attach(&waitset, wheels.listener())?;
    let _tick = attach_tick(&waitset, Duration::from_millis(100))?;
    let mut rejected = [0u64; MAX_REJECT_REASONS];
    let started_ns = monotonic_ns();
    let mut mode = ESTIMATE_NONE_TOO_SHORT;
    loop {
        if !wait_once(&waitset, Duration::from_millis(200))? || until.expired(started_ns) {
            break;
        }
        let woke_ns = monotonic_ns();
        let _ = wheels.events();
        drain(&wheels, 4 * WHEELS_QOS.buffer, |(_, message)| {
            health.messages_in += 1;
            record_or_stop(&mut recorder, "estimator", &Frame::WheelsIn(message));
            if message.stamp.version != WIRE_VERSION {
                rejected[REJECT_WIRE_VERSION] += 1;
                return Ok(());
            }
            let Some(sample) = sample_of(&message) else {
                rejected[REJECT_TELEMETRY_INVALID] += 1;
                return Ok(());
            };
            match estimator.update(&sample) {
                Ok(estimate) => {
                    let stamp = estimates.stamps.next(message.stamp.sim_time_s);
                    let out = message_of(&estimate, &options.curves, message.stamp.seq, stamp);
                    mode = out.status;
                    estimates.send(out)?;
                    health.messages_out += 1;
                    record_or_stop(&mut recorder, "estimator", &Frame::EstimateOut(out));
                }
                Err(reason) => rejected[reject_reason(reason)] += 1,
            }
            Ok(())
        })?;
        let now = monotonic_ns();
        health.cycle(now.saturating_sub(woke_ns));
        health.beat_if_due(now, mode, &rejected)?;
    }
    Ok(())
}

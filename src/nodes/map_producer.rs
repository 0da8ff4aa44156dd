//! Role `map-producer`: publishes the prior map on `terrain/map` once, then
//! patches of true terrain "seen" ahead of the rover as it drives
//! (ARCHITECTURE.md, "Roles"). What is revealed and when is
//! [`MapProducerCore`]'s (pure); this file adapts it to the services. A
//! subscriber that asks for a resync (a planner that started late or lost a
//! message) gets the whole current knowledge as a full map.

use super::health::HealthReporter;
use super::ipc::{Endpoint, IpcError, MAP_QOS, Receiver, STATE_QOS, SliceSender, monotonic_ns};
use super::producer_core::{MapProducerCore, MapRect, RevealRule};
use super::recorder::{Frame, Recorder, record_or_stop};
use super::{RoleError, RoleRun, attach, attach_tick, wait_once, waitset};
use crate::terrain::Dem;
use slipnav_interfaces::{
    MAP_KIND_FULL, MAP_KIND_PATCH, MAX_REJECT_REASONS, MapHeader, NO_SIM_TIME, REJECT_WIRE_VERSION,
    ROLE_MAP_PRODUCER, RoverState, WIRE_VERSION, service,
};
use std::borrow::Cow;
use std::time::Duration;

/// What the producer sees and sends.
#[derive(Debug, Clone, PartialEq)]
pub struct MapProducerOptions {
    /// Where the role's services live.
    pub endpoint: Endpoint,
    /// What is revealed and when.
    pub reveal: RevealRule,
}

impl MapProducerOptions {
    /// The default [`RevealRule`] on `endpoint`.
    pub fn new(endpoint: Endpoint) -> Self {
        Self {
            endpoint,
            reveal: RevealRule::DEFAULT,
        }
    }
}

/// Publishes the known map or a rectangle of it (and records it).
fn publish(
    sender: &SliceSender<f32, MapHeader>,
    world: &MapProducerCore,
    kind: u32,
    rect: MapRect,
    sim_time_s: f64,
    recorder: &mut Option<Recorder>,
) -> Result<(), IpcError> {
    let (_, _, rows, cols) = rect;
    let at = |i: usize| world.elevation_in(rect, i);
    let mut h = world.header(kind, rect);
    h.stamp = sender.stamps.next(sim_time_s);
    sender.send_with(h, rows * cols, at)?;
    if recorder.is_some() {
        // Recording is opt-in; the copy of the rectangle is its price.
        let elevations: Vec<f32> = (0..rows * cols).map(at).collect();
        let frame = Frame::MapOut {
            header: h,
            elevations_m: Cow::Owned(elevations),
        };
        record_or_stop(recorder, "map-producer", &frame);
    }
    Ok(())
}

/// Runs the producer on `truth` until SIGINT or SIGTERM.
pub fn run(options: &MapProducerOptions, truth: Dem, run: &RoleRun<'_>) -> Result<(), RoleError> {
    let until = &run.until;
    let mut world = MapProducerCore::new(options.reveal, truth).map_err(RoleError::Setup)?;
    let node = options.endpoint.node("slipnav-map-producer")?;
    let cells = world.known().cell_count();
    let maps: SliceSender<f32, MapHeader> =
        SliceSender::open(&node, &options.endpoint, service::TERRAIN_MAP, MAP_QOS, cells)?;
    let states: Receiver<RoverState> =
        Receiver::open(&node, &options.endpoint, service::ROVER_STATE, STATE_QOS)?;
    let mut health = HealthReporter::open(&node, &options.endpoint, ROLE_MAP_PRODUCER, 50_000_000)?;
    let mut recorder = run.begin("map-producer", "", cells * 4 + 4096)?;
    let waitset = waitset()?;
    let _tick = attach_tick(&waitset, Duration::from_millis(100))?;
    let _state_guard = attach(&waitset, states.listener())?;
    let _map_guard = attach(&waitset, maps.listener())?;
    let full = world.full_rect();
    publish(&maps, &world, MAP_KIND_FULL, full, NO_SIM_TIME, &mut recorder)?;
    let mut rejected = [0u64; MAX_REJECT_REASONS];
    let started_ns = monotonic_ns();
    loop {
        if !wait_once(&waitset, Duration::from_millis(200))? || until.expired(started_ns) {
            break;
        }
        let woke_ns = monotonic_ns();
        if maps.events().resync_requested {
            publish(&maps, &world, MAP_KIND_FULL, full, NO_SIM_TIME, &mut recorder)?;
            health.messages_out += 1;
        }
        let _ = states.events();
        let mut newest: Option<RoverState> = None;
        for _ in 0..4 * STATE_QOS.buffer {
            let Some(state) = states.receive()? else { break };
            health.messages_in += 1;
            record_or_stop(&mut recorder, "map-producer", &Frame::StateIn(state));
            if state.stamp.version != WIRE_VERSION {
                rejected[REJECT_WIRE_VERSION] += 1;
                continue;
            }
            newest = Some(state);
        }
        if let Some(state) = newest
            && let Some(rect) = world.on_rover([state.x_m, state.y_m], state.heading_rad)
        {
            publish(
                &maps,
                &world,
                MAP_KIND_PATCH,
                rect,
                state.stamp.sim_time_s,
                &mut recorder,
            )?;
            health.messages_out += 1;
        }
        let now = monotonic_ns();
        health.cycle(now.saturating_sub(woke_ns));
        health.beat_if_due(now, 0, &rejected)?;
    }
    Ok(())
}

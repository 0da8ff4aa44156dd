//! Role `map-producer`: publishes the prior map on `terrain/map` once, then
//! patches of true terrain "seen" ahead of the rover as it drives
//! (ARCHITECTURE.md, "Roles").
//!
//! The prior is the true DEM box-smoothed (what orbital imagery would give:
//! the large slopes without the rover-scale roughness). Whenever the rover
//! has moved `patch_step_m` since the last patch, a square of
//! `patch_size_m` centred `lookahead_m` ahead of it, clipped to the map, is
//! copied from the true DEM into the producer's knowledge and published. A
//! subscriber that asks for a resync (a planner that started late or lost a
//! message) gets the whole current knowledge as a full map.

use super::health::HealthReporter;
use super::ipc::{Endpoint, IpcError, MAP_QOS, Receiver, STATE_QOS, SliceSender, monotonic_ns};
use super::recorder::{Frame, Recorder, record_or_stop};
use super::{RoleError, RoleRun, attach, attach_tick, wait_once, waitset};
use crate::terrain::Dem;
use slipnav_interfaces::{
    MAP_KIND_FULL, MAP_KIND_PATCH, MAX_REJECT_REASONS, MapHeader, NO_SIM_TIME, REJECT_WIRE_VERSION,
    ROLE_MAP_PRODUCER, RoverState, WIRE_VERSION, map_checksum, service,
};
use std::borrow::Cow;
use std::time::Duration;

/// What the producer sees and sends.
#[derive(Debug, Clone, PartialEq)]
pub struct MapProducerOptions {
    /// Where the role's services live.
    pub endpoint: Endpoint,
    /// Side of the square patch, metres.
    pub patch_size_m: f64,
    /// Distance of the patch centre ahead of the rover, metres.
    pub lookahead_m: f64,
    /// Rover travel between patches, metres.
    pub patch_step_m: f64,
    /// Radius of the box filter that makes the prior map, cells.
    pub prior_smoothing_cells: usize,
}

impl MapProducerOptions {
    /// 3.2 m patches (32 cells at 0.1 m) centred 2 m ahead, every 0.5 m;
    /// a prior smoothed over 11 x 11 cells.
    pub fn new(endpoint: Endpoint) -> Self {
        Self {
            endpoint,
            patch_size_m: 3.2,
            lookahead_m: 2.0,
            patch_step_m: 0.5,
            prior_smoothing_cells: 5,
        }
    }
}

/// The producer's view of the world: the true terrain and what it has published.
#[derive(Debug)]
struct Knowledge {
    truth: Dem,
    known: Dem,
}

impl Knowledge {
    /// The patch rectangle `(row0, col0, rows, cols)` around `centre_m`.
    fn patch_around(&self, centre_m: [f64; 2], size_m: f64) -> Option<(usize, usize, usize, usize)> {
        let res = self.truth.resolution_m();
        let half = (size_m / res / 2.0).round().max(1.0);
        let (cx, cy) = (centre_m[0] / res, centre_m[1] / res);
        let max_col = (self.truth.cols() - 1) as f64;
        let max_row = (self.truth.rows() - 1) as f64;
        let c0 = (cx - half).round().clamp(0.0, max_col);
        let c1 = (cx + half - 1.0).round().clamp(0.0, max_col);
        let r0 = (cy - half).round().clamp(0.0, max_row);
        let r1 = (cy + half - 1.0).round().clamp(0.0, max_row);
        if !(c1 >= c0 && r1 >= r0 && centre_m.iter().all(|v| v.is_finite())) {
            return None;
        }
        // Whole numbers within the grid after the clamps.
        let (r0, c0) = (r0 as usize, c0 as usize);
        Some((r0, c0, r1 as usize - r0 + 1, c1 as usize - c0 + 1))
    }

    /// Copies the true elevations of the rectangle into the knowledge.
    fn reveal(&mut self, (row0, col0, rows, cols): (usize, usize, usize, usize)) {
        let map_cols = self.truth.cols();
        for r in row0..row0 + rows {
            let span = r * map_cols + col0..r * map_cols + col0 + cols;
            let (truth, known) = (self.truth.elevations_m(), self.known.elevations_m_mut());
            known[span.clone()].copy_from_slice(&truth[span]);
        }
    }
}

fn header(kind: u32, rect: (usize, usize, usize, usize), dem: &Dem) -> MapHeader {
    let (row0, col0, rows, cols) = rect;
    // Map sizes are bounded by terrain::MAX_CELLS (< u32::MAX).
    MapHeader {
        stamp: slipnav_interfaces::Stamp::new(0, 0, NO_SIM_TIME),
        kind,
        origin_row: row0 as u32,
        origin_col: col0 as u32,
        rows: rows as u32,
        cols: cols as u32,
        map_rows: dem.rows() as u32,
        map_cols: dem.cols() as u32,
        reserved: 0,
        resolution_m: dem.resolution_m(),
        checksum: 0,
    }
}

/// Publishes the known map or a rectangle of it (and records it).
fn publish(
    sender: &SliceSender<f32, MapHeader>,
    known: &Dem,
    kind: u32,
    rect: (usize, usize, usize, usize),
    sim_time_s: f64,
    recorder: &mut Option<Recorder>,
) -> Result<(), IpcError> {
    let (row0, col0, rows, cols) = rect;
    let map_cols = known.cols();
    let z = known.elevations_m();
    let at = |i: usize| z[(row0 + i / cols) * map_cols + col0 + i % cols];
    let mut h = header(kind, rect, known);
    h.checksum = map_checksum(&h, (0..rows * cols).map(at));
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
    let prior = crate::terrain::box_smoothed(&truth, options.prior_smoothing_cells)
        .map_err(|e| RoleError::Setup(format!("prior map: {e}")))?;
    let mut world = Knowledge { known: prior, truth };
    let node = options.endpoint.node("slipnav-map-producer")?;
    let cells = world.known.cell_count();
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
    let full = (0, 0, world.known.rows(), world.known.cols());
    publish(
        &maps,
        &world.known,
        MAP_KIND_FULL,
        full,
        NO_SIM_TIME,
        &mut recorder,
    )?;
    let mut last_patch_at: Option<[f64; 2]> = None;
    let mut rejected = [0u64; MAX_REJECT_REASONS];
    let started_ns = monotonic_ns();
    loop {
        if !wait_once(&waitset, Duration::from_millis(200))? || until.expired(started_ns) {
            break;
        }
        let woke_ns = monotonic_ns();
        if maps.events().resync_requested {
            publish(
                &maps,
                &world.known,
                MAP_KIND_FULL,
                full,
                NO_SIM_TIME,
                &mut recorder,
            )?;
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
        if let Some(state) = newest {
            let here = [state.x_m, state.y_m];
            let moved = last_patch_at
                .is_none_or(|at| (here[0] - at[0]).hypot(here[1] - at[1]) >= options.patch_step_m);
            let (sin, cos) = state.heading_rad.sin_cos();
            let centre = [
                here[0] + cos * options.lookahead_m,
                here[1] + sin * options.lookahead_m,
            ];
            if moved && let Some(rect) = world.patch_around(centre, options.patch_size_m) {
                world.reveal(rect);
                publish(
                    &maps,
                    &world.known,
                    MAP_KIND_PATCH,
                    rect,
                    state.stamp.sim_time_s,
                    &mut recorder,
                )?;
                health.messages_out += 1;
                last_patch_at = Some(here);
            }
        }
        let now = monotonic_ns();
        health.cycle(now.saturating_sub(woke_ns));
        health.beat_if_due(now, 0, &rejected)?;
    }
    Ok(())
}

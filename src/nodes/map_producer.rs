//! Role `map-producer`: publishes the prior map on `terrain/map` once, then
//! patches of true terrain "seen" ahead of the rover as it drives
//! (ARCHITECTURE.md, "Roles"). What is revealed and when is
//! [`MapProducerCore`]'s (pure); this file adapts it to the services. A
//! subscriber that asks for a resync (a planner that started late or lost a
//! message) gets the whole current knowledge as a full map.
//!
//! Restart recovery: the knowledge is the prior with the true terrain of
//! every revealed rectangle, and truth does not change, so the list of
//! rectangles is the whole state. With a checkpoint journal
//! (`--checkpoint FILE`; `slipnav run` gives each run one) every revealed
//! rectangle is appended (16 bytes) before its patch is published, and a
//! restarted producer replays the journal: its first full map is the
//! knowledge it had, not the prior. The journal names the terrain (its
//! size and checksum); one of another terrain is started afresh.

use super::health::HealthReporter;
use super::ipc::{Endpoint, IpcError, MAP_QOS, Receiver, STATE_QOS, SliceSender, drain, monotonic_ns};
use super::{RoleError, RoleRun, attach, attach_tick, wait_once, waitset};
use crate::system::producer::{MapProducerCore, MapRect, RevealRule};
use crate::system::recording::{Frame, Recorder, record_or_stop};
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
    /// The journal of revealed rectangles (restart recovery); `None` keeps none.
    pub checkpoint: Option<std::path::PathBuf>,
}

impl MapProducerOptions {
    /// The default [`RevealRule`] on `endpoint`.
    pub fn new(endpoint: Endpoint) -> Self {
        Self {
            endpoint,
            reveal: RevealRule::DEFAULT,
            checkpoint: None,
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

const JOURNAL_MAGIC: &[u8; 8] = b"SLIPNJ01";

/// The journal of revealed rectangles: a header (magic, rows, cols, truth
/// checksum) and one record of four little-endian u32 per rectangle.
#[derive(Debug)]
struct Journal {
    file: std::fs::File,
}

impl Journal {
    /// Opens (or starts) the journal of `world`'s terrain and replays it;
    /// returns the journal and the rectangles replayed.
    fn open(path: &std::path::Path, world: &mut MapProducerCore) -> Result<(Self, usize), String> {
        use std::io::{Read as _, Write as _};
        let known = world.known();
        let mut header = Vec::with_capacity(24);
        header.extend_from_slice(JOURNAL_MAGIC);
        header.extend_from_slice(&(known.rows() as u32).to_le_bytes());
        header.extend_from_slice(&(known.cols() as u32).to_le_bytes());
        header.extend_from_slice(&world.truth_checksum().to_le_bytes());
        let name = path.display();
        let mut bytes = Vec::new();
        if let Ok(mut file) = std::fs::File::open(path) {
            file.read_to_end(&mut bytes)
                .map_err(|e| format!("checkpoint {name}: {e}"))?;
        }
        let mut replayed = 0;
        let ours = bytes.len() >= header.len() && bytes[..header.len()] == header[..];
        if ours {
            // A record cut short by a kill mid-write is dropped.
            for record in bytes[header.len()..].chunks_exact(16) {
                let word = |i: usize| {
                    let mut b = [0u8; 4];
                    b.copy_from_slice(&record[4 * i..4 * i + 4]);
                    u32::from_le_bytes(b) as usize
                };
                replayed += usize::from(world.reveal_again((word(0), word(1), word(2), word(3))));
            }
        }
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| format!("checkpoint {name}: {e}"))?;
        if !ours {
            file.set_len(0).map_err(|e| format!("checkpoint {name}: {e}"))?;
            file.write_all(&header)
                .map_err(|e| format!("checkpoint {name}: {e}"))?;
        } else if (bytes.len() - header.len()) % 16 != 0 {
            let whole = bytes.len() - (bytes.len() - header.len()) % 16;
            file.set_len(whole as u64)
                .map_err(|e| format!("checkpoint {name}: {e}"))?;
        }
        Ok((Self { file }, replayed))
    }

    /// Appends a revealed rectangle (written before its patch is sent).
    fn append(&mut self, (row0, col0, rows, cols): MapRect) -> std::io::Result<()> {
        use std::io::Write as _;
        let mut record = [0u8; 16];
        for (i, v) in [row0, col0, rows, cols].into_iter().enumerate() {
            record[4 * i..4 * i + 4].copy_from_slice(&(v as u32).to_le_bytes());
        }
        self.file.write_all(&record)
    }
}

/// The rectangles of a journal, in order, whatever terrain it names (none
/// if it is not a journal): what a producer had revealed, for a check
/// after a run.
pub fn journal_rects(path: &std::path::Path) -> Vec<MapRect> {
    let Ok(bytes) = std::fs::read(path) else {
        return Vec::new();
    };
    // Magic, rows, cols and the truth checksum.
    const HEADER: usize = 24;
    if bytes.len() < HEADER || &bytes[..8] != JOURNAL_MAGIC {
        return Vec::new();
    }
    bytes[HEADER..]
        .chunks_exact(16)
        .map(|record| {
            let word = |i: usize| {
                let mut b = [0u8; 4];
                b.copy_from_slice(&record[4 * i..4 * i + 4]);
                u32::from_le_bytes(b) as usize
            };
            (word(0), word(1), word(2), word(3))
        })
        .collect()
}

/// Runs the producer on `truth` until SIGINT or SIGTERM.
pub fn run(options: &MapProducerOptions, truth: Dem, run: &RoleRun<'_>) -> Result<(), RoleError> {
    let until = &run.until;
    let mut world = MapProducerCore::new(options.reveal, truth).map_err(RoleError::Setup)?;
    let mut journal = match &options.checkpoint {
        Some(path) => Some(Journal::open(path, &mut world).map_err(RoleError::Setup)?.0),
        None => None,
    };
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
        drain(&states, 4 * STATE_QOS.buffer, |(_, state)| {
            health.messages_in += 1;
            record_or_stop(&mut recorder, "map-producer", &Frame::StateIn(state));
            if state.stamp.version != WIRE_VERSION {
                rejected[REJECT_WIRE_VERSION] += 1;
                return Ok(());
            }
            newest = Some(state);
            Ok(())
        })?;
        if let Some(state) = newest
            && let Some(rect) = world.on_rover([state.x_m, state.y_m], state.heading_rad)
        {
            if let Some(j) = journal.as_mut()
                && let Err(e) = j.append(rect)
            {
                // Without its journal a restart would lose this rectangle
                // (the planner keeps it): say so once, and go on.
                eprintln!("slipnav map-producer: checkpoint stopped: {e}");
                journal = None;
            }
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

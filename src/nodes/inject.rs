//! `slipnav inject`: a misbehaving peer for fault-injection harnesses. It
//! joins a running system's services (same prefix and domain) as a second
//! publisher and sends what a broken peer would: corrupt maps of every kind
//! the planner checks, valid patches at a flood rate, bad telemetry, bad
//! estimates; or it silences (SIGSTOP, then SIGCONT) or kills a role, found
//! by the pid in its heartbeat.

use super::health::{HEARTBEAT_PERIOD_NS, open_health_receiver};
use super::ipc::{
    ESTIMATE_QOS, Endpoint, IpcError, MAP_QOS, Receiver, Sender, SliceReceiver, SliceSender, WHEELS_QOS,
    drain, init_logging, monotonic_ns,
};
use super::{RoleError, wait_once, waitset};
use crate::rng::SplitMix64;
use slipnav_interfaces::{
    ESTIMATE_CONFIDENT, Heartbeat, MAP_KIND_FULL, MAP_KIND_PATCH, MAX_WHEELS, MapHeader, NO_SIM_TIME,
    SlipEstimate, Stamp, WIRE_VERSION, WheelTelemetry, map_checksum, service,
};
use std::time::Duration;

/// Ways to corrupt a map message (each trips one planner check).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapCorruption {
    /// The header's row count disagrees with the slice length.
    SliceMismatch,
    /// The patch reaches past the map's last row.
    Outside,
    /// The map's column count differs from the planner's grid.
    Dimensions,
    /// The resolution differs from the planner's grid (doubled).
    Resolution,
    /// One elevation is infinite.
    NonFinite,
    /// An elevation changed after the checksum was taken.
    Checksum,
    /// A sequence number older than this publisher's last.
    SeqRegression,
    /// A sequence number 1000 ahead (a gap: applied, counted, resync asked).
    SeqGap,
    /// A stamp 60 s old, past the map deadline.
    Stale,
    /// A stamp 60 s ahead of the planner's clock.
    Future,
    /// A stamp of the next wire version.
    Version,
}

impl MapCorruption {
    /// Every corruption with its command-line name.
    pub const ALL: [(Self, &'static str); 11] = [
        (Self::SliceMismatch, "slice-mismatch"),
        (Self::Outside, "outside"),
        (Self::Dimensions, "dimensions"),
        (Self::Resolution, "resolution"),
        (Self::NonFinite, "non-finite"),
        (Self::Checksum, "checksum"),
        (Self::SeqRegression, "seq-regression"),
        (Self::SeqGap, "seq-gap"),
        (Self::Stale, "stale"),
        (Self::Future, "future"),
        (Self::Version, "version"),
    ];
}

/// Ways to corrupt telemetry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TelemetryCorruption {
    /// A NaN body velocity.
    Nan,
    /// Wheels not turning (the sim sends no telemetry while it stands).
    ZeroWheels,
    /// Wheels turning backwards.
    NegativeWheels,
    /// Wheel speeds a thousand times the nominal `wheel_rad_s`.
    OutOfRange,
    /// Sim time negative and decreasing.
    Backwards,
    /// The same values in every sample.
    Frozen,
}

impl TelemetryCorruption {
    /// Every corruption with its command-line name.
    pub const ALL: [(Self, &'static str); 6] = [
        (Self::Nan, "nan"),
        (Self::ZeroWheels, "zero-wheels"),
        (Self::NegativeWheels, "negative-wheels"),
        (Self::OutOfRange, "out-of-range"),
        (Self::Backwards, "backwards"),
        (Self::Frozen, "frozen"),
    ];
}

/// Ways to corrupt an estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EstimateCorruption {
    /// A NaN confidence.
    Nan,
    /// A curve index no curve set has.
    BadCurve,
    /// A status that is no `ESTIMATE_*` code.
    BadStatus,
}

impl EstimateCorruption {
    /// Every corruption with its command-line name.
    pub const ALL: [(Self, &'static str); 3] = [
        (Self::Nan, "nan"),
        (Self::BadCurve, "bad-curve"),
        (Self::BadStatus, "bad-status"),
    ];
}

/// How long the injector keeps its publishers after the last send, so that
/// slow subscribers still read what it sent before it goes away.
const LINGER: Duration = Duration::from_millis(500);

/// Waits up to `timeout` for a full map on the map stream (asking for one).
fn current_map(
    node: &iceoryx2::prelude::Node<super::ipc::Ipc>,
    endpoint: &Endpoint,
    timeout: Duration,
) -> Result<(MapHeader, Vec<f32>), RoleError> {
    let maps: SliceReceiver<f32, MapHeader> =
        SliceReceiver::open(node, endpoint, service::TERRAIN_MAP, MAP_QOS)?;
    let waitset = waitset()?;
    let _guard = waitset
        .attach_notification(maps.listener())
        .map_err(|e| IpcError::new("attach", e))?;
    let deadline = monotonic_ns() + timeout.as_nanos() as u64;
    let mut asked_ns = 0;
    while monotonic_ns() < deadline {
        if monotonic_ns().saturating_sub(asked_ns) > 500_000_000 {
            maps.request_resync();
            asked_ns = monotonic_ns();
        }
        if !wait_once(&waitset, Duration::from_millis(100))? {
            break;
        }
        let _ = maps.events();
        let mut full = None;
        drain(&maps, 4 * MAP_QOS.buffer, |(_, h, data)| {
            if h.kind == MAP_KIND_FULL {
                full = Some((*h, data.to_vec()));
            }
            Ok(())
        })?;
        if let Some(map) = full {
            return Ok(map);
        }
    }
    Err(RoleError::Setup(
        "no full map on the map stream: is a system running with this prefix and domain?".into(),
    ))
}

/// A valid patch of `side` cells at a random place, elevations nudged by
/// up to 1 mm so that the planner has edges to recompute.
fn valid_patch(
    map: &(MapHeader, Vec<f32>),
    side: u32,
    rng: &mut SplitMix64,
    seq: u64,
) -> (MapHeader, Vec<f32>) {
    let (full, z) = map;
    let side = side.min(full.map_rows).min(full.map_cols).max(1);
    let row0 = (rng.next_u64() % u64::from(full.map_rows - side + 1)) as u32;
    let col0 = (rng.next_u64() % u64::from(full.map_cols - side + 1)) as u32;
    let cols = full.map_cols as usize;
    let mut data = Vec::with_capacity((side * side) as usize);
    for r in 0..side as usize {
        for c in 0..side as usize {
            let nudge = (rng.next_f64() - 0.5) * 0.002;
            data.push(z[(row0 as usize + r) * cols + col0 as usize + c] + nudge as f32);
        }
    }
    let mut header = MapHeader {
        stamp: Stamp::new(seq, monotonic_ns(), NO_SIM_TIME),
        kind: MAP_KIND_PATCH,
        origin_row: row0,
        origin_col: col0,
        rows: side,
        cols: side,
        ..*full
    };
    header.checksum = map_checksum(&header, data.iter().copied());
    (header, data)
}

/// Sends `count` corrupt map messages of kind `corruption`, `interval` apart.
pub fn corrupt_maps(
    endpoint: &Endpoint,
    corruption: MapCorruption,
    count: u32,
    interval: Duration,
) -> Result<u32, RoleError> {
    init_logging();
    let node = endpoint.node("slipnav-inject")?;
    let map = current_map(&node, endpoint, Duration::from_secs(10))?;
    let sender: SliceSender<f32, MapHeader> = SliceSender::open(
        &node,
        endpoint,
        service::TERRAIN_MAP,
        MAP_QOS,
        (map.0.rows * map.0.cols) as usize,
    )?;
    let mut rng = SplitMix64::new(u64::from(count));
    // A first good patch establishes this publisher's sequence.
    let (h, d) = valid_patch(&map, 8, &mut rng, 10);
    sender.send(h, &d)?;
    for i in 0..count {
        std::thread::sleep(interval);
        let seq = 11 + u64::from(i) * 2;
        let (mut h, mut d) = valid_patch(&map, 8, &mut rng, seq);
        match corruption {
            MapCorruption::SliceMismatch => h.rows += 1,
            MapCorruption::Outside => h.origin_row = h.map_rows - 2,
            MapCorruption::Dimensions => h.map_cols += 1,
            MapCorruption::Resolution => h.resolution_m *= 2.0,
            MapCorruption::NonFinite => d[3] = f32::INFINITY,
            MapCorruption::Checksum => d[5] += 0.5,
            MapCorruption::SeqRegression => h.stamp.seq = 1,
            MapCorruption::SeqGap => h.stamp.seq += 1000,
            MapCorruption::Stale => {
                h.stamp.monotonic_ns = h.stamp.monotonic_ns.saturating_sub(60_000_000_000)
            }
            MapCorruption::Future => h.stamp.monotonic_ns += 60_000_000_000,
            MapCorruption::Version => h.stamp.version = WIRE_VERSION + 1,
        }
        // The checksum covers the geometry and the data: keep it right
        // unless it is the corruption (so each kind trips its own check).
        if !matches!(corruption, MapCorruption::Checksum) {
            h.checksum = map_checksum(&h, d.iter().copied());
        }
        sender.send(h, &d)?;
    }
    std::thread::sleep(LINGER);
    Ok(count)
}

/// Sends valid patches at `rate_hz` for `duration`; returns how many.
pub fn flood_maps(
    endpoint: &Endpoint,
    rate_hz: f64,
    duration: Duration,
    side: u32,
) -> Result<u64, RoleError> {
    init_logging();
    let node = endpoint.node("slipnav-inject")?;
    let map = current_map(&node, endpoint, Duration::from_secs(10))?;
    let sender: SliceSender<f32, MapHeader> = SliceSender::open(
        &node,
        endpoint,
        service::TERRAIN_MAP,
        MAP_QOS,
        (map.0.rows * map.0.cols) as usize,
    )?;
    let mut rng = SplitMix64::new(7);
    let period_ns = (1e9 / rate_hz.clamp(0.1, 100_000.0)) as u64;
    let start = monotonic_ns();
    let end = start + duration.as_nanos() as u64;
    let mut sent = 0u64;
    while monotonic_ns() < end {
        let (h, d) = valid_patch(&map, side, &mut rng, sent + 1);
        sender.send(h, &d)?;
        sent += 1;
        let next = start + sent * period_ns;
        let now = monotonic_ns();
        if next > now {
            std::thread::sleep(Duration::from_nanos(next - now));
        }
    }
    std::thread::sleep(LINGER);
    Ok(sent)
}

/// Sends `count` bad telemetry samples, `interval` apart.
pub fn corrupt_telemetry(
    endpoint: &Endpoint,
    corruption: TelemetryCorruption,
    count: u32,
    interval: Duration,
    wheel_rad_s: f64,
    rim_m_s: f64,
) -> Result<u32, RoleError> {
    init_logging();
    let node = endpoint.node("slipnav-inject")?;
    let sender: Sender<WheelTelemetry> = Sender::open(&node, endpoint, service::ROVER_WHEELS, WHEELS_QOS)?;
    let mut rng = SplitMix64::new(3);
    for i in 0..count {
        let sim_time = 1.0e6 + f64::from(i) * 0.1;
        let mut m = WheelTelemetry {
            stamp: sender.stamps.next(sim_time),
            body_forward_velocity_m_s: rim_m_s * (0.9 + 0.01 * rng.next_f64()),
            pitch_rad: 0.0,
            wheel_count: 4,
            reserved: 0,
            wheel_angular_velocity_rad_s: [wheel_rad_s * (1.0 + 0.001 * rng.next_f64()); MAX_WHEELS],
        };
        match corruption {
            TelemetryCorruption::Nan => m.body_forward_velocity_m_s = f64::NAN,
            TelemetryCorruption::ZeroWheels => m.wheel_angular_velocity_rad_s = [0.0; MAX_WHEELS],
            TelemetryCorruption::NegativeWheels => {
                m.wheel_angular_velocity_rad_s = [-wheel_rad_s; MAX_WHEELS]
            }
            TelemetryCorruption::OutOfRange => {
                m.wheel_angular_velocity_rad_s = [wheel_rad_s * 1e3; MAX_WHEELS]
            }
            TelemetryCorruption::Backwards => m.stamp.sim_time_s = -1.0 - f64::from(i),
            TelemetryCorruption::Frozen => {
                m.body_forward_velocity_m_s = rim_m_s * 0.9;
                m.wheel_angular_velocity_rad_s = [wheel_rad_s; MAX_WHEELS];
            }
        }
        sender.send(m)?;
        std::thread::sleep(interval);
    }
    std::thread::sleep(LINGER);
    Ok(count)
}

/// Sends `count` bad estimates, `interval` apart.
pub fn corrupt_estimates(
    endpoint: &Endpoint,
    corruption: EstimateCorruption,
    count: u32,
    interval: Duration,
) -> Result<u32, RoleError> {
    init_logging();
    let node = endpoint.node("slipnav-inject")?;
    let sender: Sender<SlipEstimate> = Sender::open(&node, endpoint, service::SLIP_ESTIMATE, ESTIMATE_QOS)?;
    for _ in 0..count {
        let mut e = SlipEstimate {
            stamp: sender.stamps.next(NO_SIM_TIME),
            selected_curve: 0,
            status: ESTIMATE_CONFIDENT,
            confidence: 1.0,
            slip_ratio: 0.1,
            slip_rate_per_s: 1.0,
            ..SlipEstimate::default()
        };
        match corruption {
            EstimateCorruption::Nan => e.confidence = f64::NAN,
            EstimateCorruption::BadCurve => e.selected_curve = 10_000,
            EstimateCorruption::BadStatus => e.status = 99,
        }
        sender.send(e)?;
        std::thread::sleep(interval);
    }
    std::thread::sleep(LINGER);
    Ok(count)
}

/// The pid of `role` from its heartbeat (waits up to two heartbeat periods).
pub fn role_pid(endpoint: &Endpoint, role: &str) -> Result<u32, RoleError> {
    init_logging();
    let node = endpoint.node("slipnav-inject")?;
    let beats: Receiver<Heartbeat> = open_health_receiver(&node, endpoint, role)?;
    let deadline = monotonic_ns() + 4 * HEARTBEAT_PERIOD_NS;
    let mut pid = None;
    while monotonic_ns() < deadline {
        while let Some(beat) = beats.receive()? {
            pid = Some(beat.pid);
        }
        if pid.is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    pid.ok_or_else(|| {
        RoleError::Setup(format!(
            "no heartbeat from role {role}: is it running with this prefix and domain?"
        ))
    })
}

/// Sends `signal` to `role`'s process.
pub fn signal_role(
    endpoint: &Endpoint,
    role: &str,
    signal: rustix::process::Signal,
) -> Result<u32, RoleError> {
    let pid = role_pid(endpoint, role)?;
    let target = i32::try_from(pid)
        .ok()
        .and_then(rustix::process::Pid::from_raw)
        .ok_or_else(|| RoleError::Setup(format!("role {role} reported pid {pid}")))?;
    rustix::process::kill_process(target, signal)
        .map_err(|e| RoleError::Setup(format!("cannot signal {role} (pid {pid}): {e}")))?;
    Ok(pid)
}

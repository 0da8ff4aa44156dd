//! The flight recorder: every input and output message of a role, framed
//! with postcard into a bounded ring of files, so that an anomaly found on
//! the bench replays exactly (`slipnav replay`).
//!
//! A file is a sequence of frames, each a little-endian `u32` length and
//! that many bytes of a postcard-encoded [`Frame`]. Every message keeps its
//! own stamp (sequence number, monotonic time, sim time). The ring holds
//! `files` files of at most `max_bytes / files` bytes each. When the
//! newest is full the next is started and the oldest beyond `files` is
//! deleted, so the recorder never fills the disk. The first frame of a run
//! is a [`Frame::Start`]; a replay needs the ring to still hold it.
//!
//! Encoding goes into a buffer reserved at start (sized for a full map), and
//! files are written through a `BufWriter`, so recording does not allocate
//! per message.

use super::planner::PlannerInput;
use serde::{Deserialize, Serialize};
use slipnav_interfaces::{MapHeader, PlanHeader, RoverState, SlipEstimate, Waypoint, WheelTelemetry};
use std::borrow::Cow;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Largest frame a reader accepts (a 8192 x 8192 map and its header).
pub const MAX_FRAME_BYTES: usize = 8192 * 8192 * 4 + 4096;

/// One recorded event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Frame<'a> {
    /// The start of a role's run: what it needs to be run again.
    Start {
        /// The role that recorded (`planner`, `sim-rover`, ...).
        role: Cow<'a, str>,
        /// The resolved profile as TOML.
        profile_toml: Cow<'a, str>,
        /// Role options as TOML (the planner's `RecordedOptions`: cost
        /// model, mission, rules; empty for the other roles).
        options: Cow<'a, str>,
    },
    /// An input to the planner core, in the order the core took it.
    Planner(PlannerInput<'a>),
    /// A plan as published.
    PlanOut {
        /// The plan's header, stamp included.
        header: PlanHeader,
        /// The waypoints as sent.
        waypoints: Cow<'a, [Waypoint]>,
    },
    /// A plan as received (the sim).
    PlanIn {
        /// The plan's header, stamp included.
        header: PlanHeader,
        /// The waypoints as received.
        waypoints: Cow<'a, [Waypoint]>,
    },
    /// A map message as published (the producer).
    MapOut {
        /// The map header (full map or patch), stamp included.
        header: MapHeader,
        /// The rectangle's elevations, row-major.
        elevations_m: Cow<'a, [f32]>,
    },
    /// A rover state as received (the map producer).
    StateIn(RoverState),
    /// A rover state as published (the sim).
    StateOut(RoverState),
    /// Wheel telemetry as received (the estimator).
    WheelsIn(WheelTelemetry),
    /// Wheel telemetry as published (the sim).
    WheelsOut(WheelTelemetry),
    /// A slip estimate as published (the estimator).
    EstimateOut(SlipEstimate),
}

/// Recording or reading failed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RecorderError {
    /// A file or directory of the ring could not be read or written.
    #[error("recorder {path}: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// What the system said.
        source: std::io::Error,
    },
    /// A frame did not fit the buffer reserved at start.
    #[error("recorder: a frame exceeds the {limit}-byte buffer")]
    FrameTooLarge {
        /// The buffer's size, bytes.
        limit: usize,
    },
    /// Recorded bytes that do not decode as frames.
    #[error("recording {path}: frame {index} is corrupt ({reason})")]
    Corrupt {
        /// Where the bytes came from.
        path: String,
        /// Frames decoded before the corrupt one.
        index: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// The size budget leaves less than 64 KiB per file.
    #[error(
        "recorder budget must allow at least one file of 64 KiB, got {max_bytes} bytes over {files} files"
    )]
    Budget {
        /// The whole ring's budget, bytes.
        max_bytes: u64,
        /// Files in the ring.
        files: usize,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RecorderError + '_ {
    move |source| RecorderError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// A bounded ring of recording files for one role.
#[derive(Debug)]
pub struct Recorder {
    dir: PathBuf,
    role: String,
    file_limit: u64,
    files: usize,
    index: u64,
    written: u64,
    out: BufWriter<File>,
    buffer: Vec<u8>,
}

impl Recorder {
    /// A recorder writing `<dir>/<role>-<n>.rec`, at most `max_bytes` in
    /// `files` files, with frames of up to `frame_capacity` bytes.
    pub fn create(
        dir: &Path,
        role: &str,
        max_bytes: u64,
        files: usize,
        frame_capacity: usize,
    ) -> Result<Self, RecorderError> {
        let files = files.max(2);
        let file_limit = max_bytes / files as u64;
        if file_limit < 64 * 1024 {
            return Err(RecorderError::Budget { max_bytes, files });
        }
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        // A new run replaces an old ring of the same role.
        for old in ring_files(dir, role)? {
            std::fs::remove_file(&old).map_err(io(&old))?;
        }
        let path = file_path(dir, role, 0);
        let out = BufWriter::new(File::create(&path).map_err(io(&path))?);
        Ok(Self {
            dir: dir.to_path_buf(),
            role: role.to_string(),
            file_limit,
            files,
            index: 0,
            written: 0,
            out,
            buffer: vec![0; frame_capacity.min(MAX_FRAME_BYTES)],
        })
    }

    /// Appends a frame, starting the next file of the ring when this one is full.
    pub fn record(&mut self, frame: &Frame<'_>) -> Result<(), RecorderError> {
        let limit = self.buffer.len();
        let encoded = postcard::to_slice(frame, &mut self.buffer)
            .map_err(|_| RecorderError::FrameTooLarge { limit })?;
        let len = encoded.len();
        if self.written > 0 && self.written + len as u64 + 4 > self.file_limit {
            self.rotate()?;
        }
        let path = file_path(&self.dir, &self.role, self.index);
        // len <= buffer length <= MAX_FRAME_BYTES < u32::MAX.
        self.out
            .write_all(&(len as u32).to_le_bytes())
            .map_err(io(&path))?;
        self.out.write_all(&self.buffer[..len]).map_err(io(&path))?;
        self.written += len as u64 + 4;
        Ok(())
    }

    fn rotate(&mut self) -> Result<(), RecorderError> {
        let path = file_path(&self.dir, &self.role, self.index);
        self.out.flush().map_err(io(&path))?;
        self.index += 1;
        self.written = 0;
        let next = file_path(&self.dir, &self.role, self.index);
        self.out = BufWriter::new(
            OpenOptions::new()
                .create(true)
                .write(true)
                .truncate(true)
                .open(&next)
                .map_err(io(&next))?,
        );
        if let Some(oldest) = self.index.checked_sub(self.files as u64) {
            let old = file_path(&self.dir, &self.role, oldest);
            let _ = std::fs::remove_file(old);
        }
        Ok(())
    }

    /// Writes what is buffered.
    pub fn flush(&mut self) -> Result<(), RecorderError> {
        let path = file_path(&self.dir, &self.role, self.index);
        self.out.flush().map_err(io(&path))
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        let _ = self.out.flush();
    }
}

/// Where a role records, if it does.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordOptions {
    /// Directory of the ring files (`<role>-<n>.rec`).
    pub dir: PathBuf,
    /// Most bytes the ring keeps on disk, over all its files.
    pub max_bytes: u64,
    /// Files in the ring (at least 2), so that rotating drops only the oldest part.
    pub files: usize,
}

/// Opens `role`'s recorder and writes its start frame, if recording is asked for.
pub fn start_recording(
    record: Option<&RecordOptions>,
    role: &str,
    profile_toml: &str,
    options: &str,
    frame_capacity: usize,
) -> Result<Option<Recorder>, RecorderError> {
    let Some(r) = record else { return Ok(None) };
    let mut recorder = Recorder::create(&r.dir, role, r.max_bytes, r.files, frame_capacity)?;
    recorder.record(&Frame::Start {
        role: Cow::Borrowed(role),
        profile_toml: Cow::Borrowed(profile_toml),
        options: Cow::Borrowed(options),
    })?;
    Ok(Some(recorder))
}

/// Records `frame` if recording; a failing recorder reports once and stops.
pub fn record_or_stop(recorder: &mut Option<Recorder>, role: &str, frame: &Frame<'_>) {
    if let Some(rec) = recorder.as_mut()
        && let Err(e) = rec.record(frame)
    {
        eprintln!("slipnav {role}: the flight recorder stopped: {e}");
        *recorder = None;
    }
}

fn file_path(dir: &Path, role: &str, index: u64) -> PathBuf {
    dir.join(format!("{role}-{index:06}.rec"))
}

/// The ring files of `role` in `dir`, oldest first.
pub fn ring_files(dir: &Path, role: &str) -> Result<Vec<PathBuf>, RecorderError> {
    let prefix = format!("{role}-");
    let mut found: Vec<(u64, PathBuf)> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io(dir))?.flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        let Some(number) = name.strip_prefix(&prefix).and_then(|n| n.strip_suffix(".rec")) else {
            continue;
        };
        if let Ok(n) = number.parse::<u64>() {
            found.push((n, entry.path()));
        }
    }
    found.sort();
    Ok(found.into_iter().map(|(_, p)| p).collect())
}

/// Splits recorded bytes into frames; any defect is an error, never a panic.
///
/// ```
/// use slipnav::system::recording::{Frame, Recorder, decode_frames, read_file, ring_files};
///
/// let dir = std::env::temp_dir().join(format!("slipnav-doc-decode-{}", std::process::id()));
/// let mut recorder = Recorder::create(&dir, "planner", 1 << 20, 2, 4096).unwrap();
/// let start = Frame::Start { role: "planner".into(), profile_toml: "".into(), options: "".into() };
/// recorder.record(&start).unwrap();
/// recorder.flush().unwrap();
/// let bytes = read_file(&ring_files(&dir, "planner").unwrap()[0]).unwrap();
/// assert_eq!(decode_frames(&bytes, "doc").unwrap(), [start]);
/// // A cut frame is an error that says where.
/// let cut = decode_frames(&bytes[..bytes.len() - 1], "doc").unwrap_err();
/// assert!(cut.to_string().contains("truncated"), "{cut}");
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn decode_frames<'a>(bytes: &'a [u8], origin: &str) -> Result<Vec<Frame<'a>>, RecorderError> {
    let mut frames = Vec::new();
    let mut at = 0usize;
    while at < bytes.len() {
        let corrupt = |reason: String| RecorderError::Corrupt {
            path: origin.to_string(),
            index: frames.len(),
            reason,
        };
        let Some(head) = bytes.get(at..at + 4) else {
            return Err(corrupt("truncated length".to_string()));
        };
        let len = u32::from_le_bytes([head[0], head[1], head[2], head[3]]) as usize;
        if len > MAX_FRAME_BYTES {
            return Err(corrupt(format!(
                "length {len} over the {MAX_FRAME_BYTES}-byte limit"
            )));
        }
        let Some(body) = bytes.get(at + 4..at + 4 + len) else {
            return Err(corrupt(format!("{len}-byte frame truncated")));
        };
        let frame: Frame<'a> = postcard::from_bytes(body).map_err(|e| corrupt(e.to_string()))?;
        frames.push(frame);
        at += 4 + len;
    }
    Ok(frames)
}

/// Reads one recording file into memory.
pub fn read_file(path: &Path) -> Result<Vec<u8>, RecorderError> {
    let mut bytes = Vec::new();
    File::open(path)
        .map_err(io(path))?
        .read_to_end(&mut bytes)
        .map_err(io(path))?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use slipnav_interfaces::Stamp;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("slipnav-rec-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    fn state(seq: u64) -> RoverState {
        RoverState {
            stamp: Stamp::new(seq, seq * 10, seq as f64),
            x_m: seq as f64,
            ..RoverState::default()
        }
    }

    #[test]
    fn frames_come_back_as_recorded() {
        let dir = temp_dir("roundtrip");
        let elevations = [1.0f32, 2.5, f32::NAN];
        {
            let mut rec = Recorder::create(&dir, "planner", 1 << 20, 2, 1 << 16).unwrap();
            rec.record(&Frame::StateOut(state(1))).unwrap();
            rec.record(&Frame::MapOut {
                header: MapHeader::default(),
                elevations_m: Cow::Borrowed(&elevations),
            })
            .unwrap();
        }
        let files = ring_files(&dir, "planner").unwrap();
        let bytes = read_file(&files[0]).unwrap();
        let frames = decode_frames(&bytes, "test").unwrap();
        assert_eq!(frames.len(), 2);
        assert_eq!(frames[0], Frame::StateOut(state(1)));
        let Frame::MapOut { elevations_m, .. } = &frames[1] else {
            panic!("{:?}", frames[1])
        };
        assert_eq!(elevations_m[1], 2.5);
        assert!(elevations_m[2].is_nan());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_ring_never_holds_more_than_its_budget() {
        let dir = temp_dir("ring");
        let max_bytes = 4 * 64 * 1024;
        {
            let mut rec = Recorder::create(&dir, "sim-rover", max_bytes, 4, 1 << 16).unwrap();
            for seq in 0..40_000 {
                rec.record(&Frame::StateOut(state(seq))).unwrap();
            }
        }
        let files = ring_files(&dir, "sim-rover").unwrap();
        assert_eq!(files.len(), 4, "{files:?}");
        let total: u64 = files.iter().map(|f| std::fs::metadata(f).unwrap().len()).sum();
        assert!(total <= max_bytes, "{total} bytes on disk");
        // The newest frames survive, the oldest are gone.
        let newest = read_file(files.last().unwrap()).unwrap();
        let last = decode_frames(&newest, "t").unwrap();
        assert_eq!(last.last(), Some(&Frame::StateOut(state(39_999))));
        let oldest = read_file(&files[0]).unwrap();
        let first = decode_frames(&oldest, "t").unwrap();
        assert_ne!(first.first(), Some(&Frame::StateOut(state(0))));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    proptest! {
        #[test]
        fn arbitrary_bytes_never_panic_the_decoder(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
            let _ = decode_frames(&bytes, "fuzz");
        }

        #[test]
        fn a_truncated_recording_is_an_error_not_a_panic(cut in 0usize..200) {
            let frame = Frame::StateOut(state(3));
            let mut bytes = Vec::new();
            let body = postcard::to_allocvec(&frame).unwrap();
            bytes.extend((body.len() as u32).to_le_bytes());
            bytes.extend(&body);
            let cut = cut.min(bytes.len());
            let result = decode_frames(&bytes[..cut], "cut");
            if cut == bytes.len() {
                prop_assert!(result.is_ok());
            } else if cut > 0 {
                prop_assert!(result.is_err());
            }
        }
    }
}

//! The second core (issue 8): a worker thread, started in
//! `IncrementalPlanner::new` when `worker-threads = 2`, that computes the
//! records (MODEL.md section 2 poses, quantized) of part of a patch's
//! edges while the planner's thread computes the rest. Std only (a mutex
//! and a condition variable), no `unsafe`, no allocation per job: every
//! buffer is reserved when the worker starts. The worker reads a copy of
//! the DEM window its edges need ([`HeightRegion`], with the whole map's
//! coordinates, so its poses are bit-identical), and hands back the records
//! in the order of [`touched_edges`]; the planner's thread applies them to
//! D* Lite, which stays single-threaded.

use super::edges::EdgeEvaluator;
use super::grid::{DIRECTIONS, neighbour};
use super::pose_rows::PoseRows;
use super::record::EdgeRecord;
use crate::model::{HeightRegion, Heights};
use crate::terrain::Dem;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;

/// Side of the DEM window a job may copy, cells.
pub const REGION_SIDE: usize = 128;
/// Cells of DEM a job may copy (128 x 128).
pub const REGION_CELLS: usize = REGION_SIDE * REGION_SIDE;
/// Records a job may return.
pub const OUT_RECORDS: usize = 1 << 15;

/// One source row of a patch repair: columns `lo..=hi`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowTask {
    pub row: u32,
    pub lo: u32,
    pub hi: u32,
}

/// Touched column spans per row, rows from `row0` on.
#[derive(Debug, Clone, Copy)]
pub struct Spans<'a> {
    pub lo: &'a [u32],
    pub hi: &'a [u32],
    pub row0: usize,
}

impl Spans<'_> {
    #[inline]
    pub fn touched(&self, row: usize, col: usize) -> bool {
        let Some(r) = row.checked_sub(self.row0) else {
            return false;
        };
        self.lo.get(r).is_some_and(|&lo| lo as usize <= col)
            && self.hi.get(r).is_some_and(|&hi| col <= hi as usize)
    }
}

/// Every edge a patch repair recomputes for `tasks`, heading by heading
/// (so that one heading's poses fill the cache at a time): `f(source,
/// dir, destination)` for each edge whose source or destination is touched.
pub fn touched_edges(
    (rows, cols): (usize, usize),
    tasks: &[RowTask],
    spans: Spans<'_>,
    mut f: impl FnMut((usize, usize), usize, (usize, usize)),
) {
    // 8 headings x the tasks' columns.
    for dir in 0..DIRECTIONS {
        for task in tasks {
            let row = task.row as usize;
            for col in task.lo as usize..=task.hi as usize {
                let Some(to) = neighbour(rows, cols, row, col, dir) else {
                    continue;
                };
                if spans.touched(row, col) || spans.touched(to.0, to.1) {
                    f((row, col), dir, to);
                }
            }
        }
    }
}

/// [`touched_edges`] with each edge's record: for each task, the poses of
/// its source row and of its destination row under the heading are
/// estimated once into `pose_rows` (`EdgeEvaluator::record_with_estimates`);
/// `f(source, dir, destination, record)` in the order of `touched_edges`.
pub fn touched_records(
    evaluator: &EdgeEvaluator,
    dem: &impl Heights,
    (rows, cols): (usize, usize),
    tasks: &[RowTask],
    spans: Spans<'_>,
    pose_rows: &mut PoseRows,
    mut f: impl FnMut((usize, usize), usize, (usize, usize), EdgeRecord),
) {
    // 8 headings x the tasks' columns.
    for dir in 0..DIRECTIONS {
        for task in tasks {
            let row = task.row as usize;
            let (lo, hi) = (task.lo as usize, task.hi as usize);
            pose_rows.hold_for_edges(evaluator, dem, (rows, cols), row, dir, (lo, hi));
            for col in lo..=hi {
                let Some(to) = neighbour(rows, cols, row, col, dir) else {
                    continue;
                };
                if spans.touched(row, col) || spans.touched(to.0, to.1) {
                    let record = evaluator.record_with_estimates(dem, (row, col), dir, |r, c, d| {
                        pose_rows.get(evaluator, dem, r, c, d)
                    });
                    f((row, col), dir, to, record);
                }
            }
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Idle,
    Posted,
    Done,
    Quit,
}

/// What the two threads share: the job and its result.
#[derive(Debug)]
struct Job {
    state: State,
    evaluator: EdgeEvaluator,
    region: HeightRegion,
    tasks: Vec<RowTask>,
    span_lo: Vec<u32>,
    span_hi: Vec<u32>,
    span_row0: usize,
    out: Vec<EdgeRecord>,
    /// The output did not fit: the planner's thread redoes the job.
    overflow: bool,
    pose_rows: PoseRows,
}

#[derive(Debug)]
struct Shared {
    job: Mutex<Job>,
    wake: Condvar,
}

/// Locks the job; a poisoned lock (a panic on the other thread) still
/// holds a usable job, and the worker's result is then checked anyway.
fn lock(shared: &Shared) -> MutexGuard<'_, Job> {
    shared
        .job
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// The worker thread and its job slot.
#[derive(Debug)]
pub struct RecordWorker {
    shared: Arc<Shared>,
    handle: Option<JoinHandle<()>>,
}

impl RecordWorker {
    /// Bytes a worker reserves for a map of `rows` rows.
    pub fn bytes_for(rows: usize) -> u64 {
        (REGION_CELLS * size_of::<f32>()
            + OUT_RECORDS * size_of::<EdgeRecord>()
            + rows * (size_of::<RowTask>() + 2 * size_of::<u32>())
            + PoseRows::bytes_for(REGION_SIDE) as usize) as u64
    }

    /// Starts the worker; `None` if the thread cannot be started (the
    /// planner then does everything on its own thread).
    pub fn start(dem: &Dem, evaluator: EdgeEvaluator) -> Option<Self> {
        let shared = Self::shared_for(dem, evaluator);
        let theirs = Arc::clone(&shared);
        let handle = std::thread::Builder::new()
            .name("slipnav-records".into())
            .spawn(move || serve(&theirs))
            .ok()?;
        Some(Self {
            shared,
            handle: Some(handle),
        })
    }

    /// A worker whose thread never gets a core: every job posted to it
    /// waits (tests of [`collect`](Self::collect)'s taking back).
    #[cfg(test)]
    pub(super) fn never_scheduled(dem: &Dem, evaluator: EdgeEvaluator) -> Self {
        Self {
            shared: Self::shared_for(dem, evaluator),
            handle: None,
        }
    }

    /// The job slot, every buffer reserved.
    fn shared_for(dem: &Dem, evaluator: EdgeEvaluator) -> Arc<Shared> {
        let job = Job {
            state: State::Idle,
            evaluator,
            region: HeightRegion::with_capacity(dem.rows(), dem.cols(), dem.resolution_m(), REGION_CELLS),
            tasks: Vec::with_capacity(dem.rows()),
            span_lo: Vec::with_capacity(dem.rows()),
            span_hi: Vec::with_capacity(dem.rows()),
            span_row0: 0,
            out: Vec::with_capacity(OUT_RECORDS),
            overflow: false,
            pose_rows: PoseRows::new(REGION_SIDE),
        };
        Arc::new(Shared {
            job: Mutex::new(job),
            wake: Condvar::new(),
        })
    }

    pub fn reserved_bytes(&self) -> usize {
        let job = lock(&self.shared);
        job.region.reserved_bytes()
            + job.out.capacity() * size_of::<EdgeRecord>()
            + job.tasks.capacity() * size_of::<RowTask>()
            + (job.span_lo.capacity() + job.span_hi.capacity()) * size_of::<u32>()
            + job.pose_rows.reserved_bytes()
    }

    /// New cost parameters for the worker's records (a profile change).
    pub fn set_evaluator(&self, evaluator: &EdgeEvaluator) {
        lock(&self.shared).evaluator.clone_from(evaluator);
    }

    /// Hands the worker the edges of `tasks` (rows of `dem`, touched
    /// spans `spans`, DEM reads within `reach` cells); false when the job
    /// does not fit the worker's buffers (then nothing is posted).
    pub fn post(&self, dem: &Dem, tasks: &[RowTask], spans: Spans<'_>, reach: usize) -> bool {
        let (Some(first), Some(last)) = (tasks.first(), tasks.last()) else {
            return false;
        };
        let (lo, hi) = tasks
            .iter()
            .fold((u32::MAX, 0), |(lo, hi), t| (lo.min(t.lo), hi.max(t.hi)));
        let margin = reach + 2;
        let rows = (
            (first.row as usize).saturating_sub(margin),
            (last.row as usize + margin).min(dem.rows() - 1),
        );
        let cols = (
            (lo as usize).saturating_sub(margin),
            (hi as usize + margin).min(dem.cols() - 1),
        );
        let span_rows = (
            (first.row as usize).saturating_sub(1),
            (last.row as usize + 1).min(dem.rows() - 1),
        );
        let mut job = lock(&self.shared);
        if job.state != State::Idle
            || tasks.len() > job.tasks.capacity()
            || span_rows.1 + 1 - span_rows.0 > job.span_lo.capacity()
            || !job.region.copy_from(dem, rows, cols)
        {
            return false;
        }
        job.tasks.clear();
        job.tasks.extend_from_slice(tasks);
        job.span_lo.clear();
        job.span_hi.clear();
        // One row of spans per row the worker's edges can touch.
        for r in span_rows.0..=span_rows.1 {
            let at = r.checked_sub(spans.row0);
            job.span_lo
                .push(at.and_then(|i| spans.lo.get(i)).copied().unwrap_or(u32::MAX));
            job.span_hi
                .push(at.and_then(|i| spans.hi.get(i)).copied().unwrap_or(0));
        }
        job.span_row0 = span_rows.0;
        job.state = State::Posted;
        drop(job);
        self.shared.wake.notify_all();
        true
    }

    /// Hands the posted job's records to `apply`, in the order of
    /// [`touched_edges`], once the worker is done with it. A job the worker
    /// has not started is taken back instead of waited for: the worker holds
    /// the job's lock while it works, so a job still posted when this thread
    /// gets the lock is one whose thread is waiting for a core (for 0.5 to
    /// 5.5 ms in the running system, for about 0.3 ms of work). Computing it
    /// on the caller's thread bounds that case by one thread's time; a
    /// worker descheduled in the middle of its share is still waited for
    /// (on the lock). A worker that died holding the lock is taken back too,
    /// where the wait would never have ended.
    pub fn collect(&self, apply: impl FnOnce(&[EdgeRecord])) -> Collected {
        // Blocks only while the worker computes the job (it holds the lock).
        let mut job = lock(&self.shared);
        match job.state {
            State::Posted => {
                job.state = State::Idle;
                Collected::TakenBack
            }
            State::Done => {
                job.state = State::Idle;
                if job.overflow {
                    Collected::Failed
                } else {
                    apply(&job.out);
                    Collected::Done
                }
            }
            State::Idle | State::Quit => Collected::Failed,
        }
    }
}

/// What became of a posted job ([`RecordWorker::collect`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Collected {
    /// The worker's records were handed over.
    Done,
    /// The worker had not started it: the caller computes the records.
    TakenBack,
    /// The worker could not do it (its output did not fit, or it stopped):
    /// the caller computes the records.
    Failed,
}

impl Drop for RecordWorker {
    fn drop(&mut self) {
        lock(&self.shared).state = State::Quit;
        self.shared.wake.notify_all();
        if let Some(handle) = self.handle.take() {
            // A worker that panicked has nothing left to clean up.
            let _ = handle.join();
        }
    }
}

/// The worker's loop: wait for a job, compute its records, report.
fn serve(shared: &Shared) {
    let mut job = lock(shared);
    // One iteration per job until the planner is dropped.
    loop {
        match job.state {
            State::Quit => return,
            State::Posted => {
                // No one waits on the condition variable for `Done`: the
                // planner's thread waits on the lock, released below.
                run(&mut job);
                job.state = State::Done;
            }
            State::Idle | State::Done => {}
        }
        job = shared
            .wake
            .wait(job)
            .unwrap_or_else(std::sync::PoisonError::into_inner);
    }
}

fn run(job: &mut Job) {
    let Job {
        evaluator,
        region,
        tasks,
        span_lo,
        span_hi,
        span_row0,
        out,
        overflow,
        pose_rows,
        ..
    } = job;
    let (rows, cols) = (region.rows(), region.cols());
    let spans = Spans {
        lo: span_lo,
        hi: span_hi,
        row0: *span_row0,
    };
    out.clear();
    *overflow = false;
    // The lines start at the window's first column (its width is REGION_SIDE).
    pose_rows.clear(region.grid_view().map_or(0, |v| v.col0));
    touched_records(
        evaluator,
        &*region,
        (rows, cols),
        tasks,
        spans,
        pose_rows,
        |_, _, _, record| {
            if out.len() >= out.capacity() {
                *overflow = true;
                return;
            }
            out.push(record);
        },
    );
}

#[cfg(test)]
mod tests;

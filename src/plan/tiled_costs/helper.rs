//! The helper thread of [`TiledEdgeCosts`](super::TiledEdgeCosts) and the
//! queue between them. Tiles asked for wait in the queue until the helper
//! takes one; the search takes back a tile the helper has not started
//! rather than wait behind the tiles asked for before it, and prices it
//! itself. Priced tiles come back over a channel.

use std::collections::VecDeque;
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError, mpsc};

/// The search's two ends of the helper: tiles to price out, priced tiles
/// back. Dropping it closes the queue, which ends the helper.
#[derive(Debug)]
pub(super) struct Helper {
    pub(super) jobs: Arc<JobQueue>,
    pub(super) done: mpsc::Receiver<TileJob>,
}

impl Drop for Helper {
    fn drop(&mut self) {
        self.jobs.close();
    }
}

/// The helper thread's work: prices the tiles of `jobs` with `price`,
/// first asked first, and sends each back, until the queue is closed or
/// the search has gone.
pub(super) fn serve(jobs: &JobQueue, priced: &mpsc::Sender<TileJob>, mut price: impl FnMut(&mut TileJob)) {
    while let Some(mut job) = jobs.next() {
        price(&mut job);
        // The search has ended: the tiles still queued are not wanted.
        if priced.send(job).is_err() {
            break;
        }
    }
}

/// A tile to price, and where its costs go.
#[derive(Debug)]
pub(super) struct TileJob {
    pub(super) tile: usize,
    pub(super) out: Vec<f32>,
}

/// The tiles waiting, and whether more may come.
#[derive(Debug)]
struct Waiting {
    jobs: VecDeque<TileJob>,
    open: bool,
}

/// Tiles asked of the helper and not yet taken by it.
#[derive(Debug)]
pub(super) struct JobQueue {
    waiting: Mutex<Waiting>,
    wake: Condvar,
}

impl JobQueue {
    /// An open queue with room for `capacity` tiles before it grows.
    pub(super) fn new(capacity: usize) -> Self {
        Self {
            waiting: Mutex::new(Waiting {
                jobs: VecDeque::with_capacity(capacity),
                open: true,
            }),
            wake: Condvar::new(),
        }
    }

    /// The waiting tiles. Nothing is left half done under the lock (a
    /// push, a removal), so a lock a panicking thread held is still sound.
    fn lock(&self) -> MutexGuard<'_, Waiting> {
        self.waiting.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Asks for `job`, after those asked for before it.
    pub(super) fn ask(&self, job: TileJob) {
        self.lock().jobs.push_back(job);
        self.wake.notify_one();
    }

    /// Takes back the job of `tile` if the helper has not taken it yet.
    pub(super) fn take_back(&self, tile: usize) -> Option<TileJob> {
        let mut waiting = self.lock();
        let at = waiting.jobs.iter().position(|job| job.tile == tile)?;
        waiting.jobs.remove(at)
    }

    /// The helper's next tile: the first asked for, once there is one;
    /// `None` once the queue is closed.
    pub(super) fn next(&self) -> Option<TileJob> {
        let mut waiting = self.lock();
        // Each wake-up finds a job, the queue closed, or (spuriously)
        // neither; the search closes the queue when it ends.
        loop {
            if let Some(job) = waiting.jobs.pop_front() {
                return Some(job);
            }
            if !waiting.open {
                return None;
            }
            waiting = self.wake.wait(waiting).unwrap_or_else(PoisonError::into_inner);
        }
    }

    /// No more tiles: the helper's [`next`](Self::next) returns `None`,
    /// and the tiles still waiting are dropped.
    pub(super) fn close(&self) {
        let mut waiting = self.lock();
        waiting.open = false;
        waiting.jobs.clear();
        drop(waiting);
        self.wake.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(tile: usize) -> TileJob {
        TileJob {
            tile,
            out: Vec::new(),
        }
    }

    #[test]
    fn tiles_go_in_order_and_one_not_taken_can_be_taken_back() {
        let queue = JobQueue::new(4);
        for tile in [3, 5, 8] {
            queue.ask(job(tile));
        }
        assert_eq!(queue.next().map(|j| j.tile), Some(3));
        // 3 is the helper's now; 8 still waits.
        assert!(queue.take_back(3).is_none());
        assert_eq!(queue.take_back(8).map(|j| j.tile), Some(8));
        assert!(queue.take_back(8).is_none());
        assert_eq!(queue.next().map(|j| j.tile), Some(5));
        queue.ask(job(9));
        queue.close();
        assert!(queue.next().is_none());
    }

    #[test]
    fn a_helper_waiting_for_a_tile_wakes_for_it_and_ends_when_closed() {
        let queue = JobQueue::new(1);
        std::thread::scope(|scope| {
            let helper = scope.spawn(|| {
                let mut taken = Vec::new();
                while let Some(job) = queue.next() {
                    taken.push(job.tile);
                }
                taken
            });
            queue.ask(job(1));
            queue.ask(job(2));
            // Closing drops what the helper has not taken: it ends either way.
            for _ in 0..10_000_000 {
                if queue.lock().jobs.is_empty() {
                    break;
                }
                std::thread::yield_now();
            }
            queue.close();
            assert_eq!(helper.join().ok(), Some(vec![1, 2]));
        });
    }
}

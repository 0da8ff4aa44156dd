//! [`PathSlips`]: the published path's expected slip (MODEL.md section 5)
//! kept from plan to plan. A running planner publishes nearly the same
//! path again and again (the rover a cell further on, a patch's detour),
//! and a step's slip is a function of its two poses, so of the heights
//! within the rover's footprint of its cells: a step of the last path is
//! taken as it was unless a map change reached its cells. Fixed size,
//! reserved at start; the figures are the same bits as
//! [`expected_slip_of_path`](super::expected_slip_of_path) gives.

use super::evaluate::{SharedPoses, empty_sum, neighbour_steps, slips_again};
use super::footprint::footprint_cells;
use super::grid::{Cell, step_length_m};
use crate::model::{RoverParams, SlipStats, Traversability};
use crate::terrain::Dem;

/// A step of the last path and its slip.
#[derive(Debug, Clone, Copy, PartialEq)]
struct KnownStep {
    from: (u32, u32),
    dir: u8,
    /// No map change has reached its cells since its slip was computed.
    current: bool,
    /// `None`: the step has no valid pose at its destination (left out).
    slip: Option<f64>,
}

/// A slot of the index from a step's source cell to its place in `last`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Slot {
    /// The index generation the slot belongs to (0: never used).
    generation: u32,
    from: (u32, u32),
    at: u32,
}

/// The last published path's steps with their slips, and an index by
/// source cell.
///
/// ```
/// use slipnav::config::Profile;
/// use slipnav::plan::{Cell, PathSlips, expected_slip_of_path};
/// use slipnav::terrain::{TerrainKind, TerrainSpec, generate};
///
/// let spec = TerrainSpec { kind: TerrainKind::Rough, seed: 3, size_m: 6.0, resolution_m: 0.1 };
/// let dem = generate(&spec)?;
/// let t = Profile::builtin()?.traversability;
/// let mut kept = PathSlips::new(1024, t.rover(), dem.resolution_m());
/// let path: Vec<Cell> = (5..50).map(|i| Cell::new(5 + i / 3, i)).collect();
/// let first = kept.expected_slip(&dem, &t, path.iter().copied());
/// assert_eq!(first, expected_slip_of_path(&dem, &t, path.iter().copied()));
/// // The rover ten cells on: every step is known, the figures are those of the rest.
/// let rest = kept.expected_slip(&dem, &t, path[10..].iter().copied());
/// assert_eq!(rest, expected_slip_of_path(&dem, &t, path[10..].iter().copied()));
/// assert_eq!(kept.computed_last(), 0);
/// // A map change near the path: the steps it reaches are computed again.
/// kept.forget_around(20, 20, 2, 2);
/// kept.expected_slip(&dem, &t, path[10..].iter().copied());
/// assert!(kept.computed_last() > 0 && kept.computed_last() < 20);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct PathSlips {
    last: Vec<KnownStep>,
    next: Vec<KnownStep>,
    /// Open addressing, a power of two at least twice `last`'s capacity.
    slots: Vec<Slot>,
    generation: u32,
    /// Cells around a step's cells whose heights its slip reads.
    reach: usize,
    /// Steps whose slip the last call computed (the rest were known).
    computed: usize,
}

impl PathSlips {
    /// Room for paths of `steps` steps (a longer one is evaluated in full,
    /// with the same figures) of a rover on cells of `resolution_m`.
    pub fn new(steps: usize, rover: &RoverParams, resolution_m: f64) -> Self {
        let slots = (2 * steps.max(1)).next_power_of_two();
        Self {
            last: Vec::with_capacity(steps),
            next: Vec::with_capacity(steps),
            slots: vec![Slot::default(); slots],
            generation: 1,
            reach: footprint_cells(rover, resolution_m),
            computed: 0,
        }
    }

    /// Steps whose slip the last [`expected_slip`](Self::expected_slip)
    /// computed from the poses (the others it knew).
    pub fn computed_last(&self) -> usize {
        self.computed
    }

    /// Forgets every step (the whole map changed).
    pub fn forget_all(&mut self) {
        self.last.clear();
        self.bump_generation();
    }

    /// Forgets the steps whose heights a change of the rectangle of `rows x
    /// cols` cells at `(row0, col0)` may have moved (a patch): those whose
    /// source lies within the footprint plus two cells of it.
    pub fn forget_around(&mut self, row0: usize, col0: usize, rows: usize, cols: usize) {
        if rows == 0 || cols == 0 {
            return;
        }
        // A step reads the heights within `reach` of its source and of its
        // destination, the source's neighbour; one cell more for safety.
        let margin = self.reach.saturating_add(2);
        let rows_near = row0.saturating_sub(margin)..=row0.saturating_add(rows - 1).saturating_add(margin);
        let cols_near = col0.saturating_sub(margin)..=col0.saturating_add(cols - 1).saturating_add(margin);
        for step in &mut self.last {
            let (r, c) = (step.from.0 as usize, step.from.1 as usize);
            if rows_near.contains(&r) && cols_near.contains(&c) {
                step.current = false;
            }
        }
    }

    /// [`expected_slip_of_path`](super::expected_slip_of_path) of `cells`,
    /// each step of the last path still current taken as it was.
    pub fn expected_slip<I>(
        &mut self,
        dem: &Dem,
        traversability: &Traversability,
        cells: I,
    ) -> (SlipStats, f64)
    where
        I: Iterator + Clone,
        I::Item: Into<Cell>,
    {
        let steps = neighbour_steps(cells);
        self.next.clear();
        self.computed = 0;
        let mut fits = true;
        let mut length_m = empty_sum();
        let mut slip_of = SharedPoses::default();
        for step in steps.clone() {
            let (from, to, dir) = step;
            let key = (from.0 as u32, from.1 as u32);
            let slip = match self.known(key, dir) {
                Some(slip) => slip,
                None => {
                    self.computed += 1;
                    slip_of.step(dem, traversability, from, to, dir)
                }
            };
            if slip.is_some() {
                length_m += step_length_m(dir, dem.resolution_m());
            }
            if self.next.len() < self.next.capacity() {
                self.next.push(KnownStep {
                    from: key,
                    dir: dir as u8,
                    current: true,
                    slip,
                });
            } else {
                fits = false;
            }
        }
        let stats = if fits {
            SlipStats::of(self.next.iter().filter_map(|s| s.slip))
        } else {
            slips_again(dem, traversability, steps)
        };
        std::mem::swap(&mut self.last, &mut self.next);
        self.index_last();
        (stats, length_m)
    }

    /// The slip of the last path's step from `from` in `dir`, if current.
    #[inline]
    fn known(&self, from: (u32, u32), dir: usize) -> Option<Option<f64>> {
        let at = self.find(from)?;
        let step = self.last.get(at)?;
        (step.current && usize::from(step.dir) == dir).then_some(step.slip)
    }

    /// The place in `last` of the step from `from`, by the index.
    #[inline]
    fn find(&self, from: (u32, u32)) -> Option<usize> {
        let slot = self.slots.get(self.slot_for(from)?)?;
        (slot.generation == self.generation).then_some(slot.at as usize)
    }

    /// Indexes `last` by source cell (a cell twice: its first step).
    fn index_last(&mut self) {
        self.bump_generation();
        for (at, step) in self.last.iter().enumerate() {
            let Some(i) = self.slot_for(step.from) else {
                continue;
            };
            if let Some(slot) = self.slots.get_mut(i)
                && slot.generation != self.generation
            {
                *slot = Slot {
                    generation: self.generation,
                    from: step.from,
                    at: at as u32,
                };
            }
        }
    }

    /// The slot of `from` in this generation's index: the one holding it,
    /// or the free one (of another generation) where it would go. `None`
    /// only if every slot is taken, which the index, at most half full,
    /// never is.
    #[inline]
    fn slot_for(&self, from: (u32, u32)) -> Option<usize> {
        let mask = self.slots.len() - 1;
        let mut i = slot_of(from) & mask;
        for _ in 0..self.slots.len() {
            let slot = self.slots.get(i)?;
            if slot.generation != self.generation || slot.from == from {
                return Some(i);
            }
            i = (i + 1) & mask;
        }
        None
    }

    /// A new index generation; the slots are cleared when it wraps.
    fn bump_generation(&mut self) {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.slots.fill(Slot::default());
            self.generation = 1;
        }
    }
}

/// The index slot a cell hashes to (Fibonacci hashing of its coordinates).
#[inline]
fn slot_of((row, col): (u32, u32)) -> usize {
    let key = (u64::from(row) << 32) | u64::from(col);
    (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32) as usize
}

#[cfg(test)]
mod tests;

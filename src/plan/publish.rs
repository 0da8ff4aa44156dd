//! Path publication with hysteresis (issue 3). After each search the
//! optimal path's cost `c_new` (the search's own optimum, which is what
//! tests compare) is checked against the published path re-costed on the
//! current map from the rover's cell, `c_pub`. The new path is published
//! iff the published one is no longer valid (an edge became impassable,
//! the rover left it, the goal changed) or `c_new < c_pub * (1 -
//! hysteresis_fraction)`. The candidate path is never stored: it is walked
//! once to price it, and a second time, into the buffer, only if it
//! replaces the published one.

use super::dstar::DStar;
use super::edge_store::EdgeStore;
use super::grid::direction_between;
use super::heading::{TurnCost, path_cost};

/// The published path: `path[at..len]` runs from the rover to `goal`.
#[derive(Debug)]
pub struct Published {
    path: Vec<u32>,
    len: usize,
    at: usize,
    goal: u32,
}

impl Published {
    /// One slot per cell: a simple path visits a cell at most once.
    pub fn new(cells: usize) -> Self {
        Self {
            path: vec![0; cells],
            len: 0,
            at: 0,
            goal: u32::MAX,
        }
    }

    pub fn reserved_bytes(&self) -> usize {
        self.path.capacity() * size_of::<u32>()
    }

    /// The path from the rover on, if it leads to `goal`.
    pub fn view(&self, goal: u32) -> &[u32] {
        if self.goal == goal && self.at < self.len {
            self.path.get(self.at..self.len).unwrap_or(&[])
        } else {
            &[]
        }
    }

    pub fn clear(&mut self) {
        self.len = 0;
        self.at = 0;
    }

    /// The rover moved to `s`: follow it along the path; off it, the path is
    /// void. With `cut_corners` (`planner.cut-corners`) a rover that
    /// crossed into a cell beside the path's cell and the next one, as it
    /// does along a diagonal move from off the cells' centres, stays on the
    /// path: its cell takes the place of the one it cut.
    pub fn follow(&mut self, s: u32, cols: usize, cut_corners: bool) {
        let from = self.at.min(self.len);
        match self.path[from..self.len].iter().position(|&c| c == s) {
            Some(k) => self.at = from + k,
            None if cut_corners && self.beside_next(s, cols) => self.path[from] = s,
            None => self.at = self.len,
        }
    }

    /// Whether `s` is a grid neighbour of both the path's current cell and
    /// the next one.
    fn beside_next(&self, s: u32, cols: usize) -> bool {
        let neighbours = |a: u32, b: u32| {
            let (a, b) = (a as usize, b as usize);
            direction_between((a / cols, a % cols), (b / cols, b % cols)).is_some()
        };
        match self.path.get(self.at..self.len) {
            Some([here, next, ..]) => neighbours(s, *here) && neighbours(s, *next),
            _ => false,
        }
    }

    /// The published path's cost from the rover at `start` to `goal` on
    /// the current map ([`path_cost`]: `edge_cost(cell, direction)` pricing
    /// each step of a grid `cols` wide, and the turns with `turns`);
    /// infinite when there is none, the rover left it or an edge vanished.
    pub fn cost_now(
        &self,
        start: u32,
        goal: u32,
        cols: usize,
        turns: Option<(&TurnCost, Option<f64>)>,
        edge_cost: impl Fn(usize, usize) -> f32,
    ) -> f64 {
        let path = self.view(goal);
        if path.first() != Some(&start) {
            return f64::INFINITY;
        }
        path_cost(path, cols, turns, edge_cost)
    }

    /// Publishes the path `fill` writes (its length, or the buffer's
    /// capacity when it does not fit) as the path to `goal`.
    pub fn replace_with(
        &mut self,
        goal: u32,
        fill: impl FnOnce(&mut [u32]) -> Result<usize, usize>,
    ) -> Result<(), usize> {
        match fill(&mut self.path) {
            Ok(len) => {
                self.len = len;
                self.at = 0;
                self.goal = goal;
                Ok(())
            }
            Err(capacity) => {
                self.clear();
                Err(capacity)
            }
        }
    }

    /// Publishes the search's optimal path; its cost, or `None` without
    /// one; the path buffer's capacity when the path does not fit.
    pub fn replace(&mut self, search: &DStar, store: &EdgeStore) -> Result<Option<f64>, usize> {
        let walked = search.walk(store, Some(&mut self.path))?;
        let Some((cost, len)) = walked else {
            self.clear();
            return Ok(None);
        };
        self.len = len;
        self.at = 0;
        self.goal = search.goal;
        Ok(Some(cost))
    }
}

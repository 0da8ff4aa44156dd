//! The transient window's side of change tracking (MODEL.md section 3):
//! the window selects the slip source by the *destination* cell, so a
//! window move or curve switch re-codes the cells whose source changes and
//! re-prices their incoming edges from the records (no pose is evaluated).

use super::grid::DIRECTIONS;
use super::heap::HeapFull;
use super::incremental::IncrementalPlanner;
use super::patch::ChangeEffect;
use super::window::TransientWindow;

/// Inclusive cell rectangle.
#[derive(Debug, Clone, Copy)]
pub(super) struct Rect {
    pub(super) r0: usize,
    pub(super) r1: usize,
    pub(super) c0: usize,
    pub(super) c1: usize,
}

impl Rect {
    /// Cells in the rectangle.
    pub(super) fn area(&self) -> usize {
        (self.r1 - self.r0 + 1) * (self.c1 - self.c0 + 1)
    }

    /// The smallest rectangle holding both.
    pub(super) fn union(&self, other: &Self) -> Self {
        Self {
            r0: self.r0.min(other.r0),
            r1: self.r1.max(other.r1),
            c0: self.c0.min(other.c0),
            c1: self.c1.max(other.c1),
        }
    }
}

impl IncrementalPlanner {
    /// Whether the centre of `(row, col)` lies inside `window`.
    #[inline]
    pub(super) fn inside(&self, window: Option<&TransientWindow>, row: usize, col: usize) -> bool {
        let centre = [col as f64 * self.resolution_m, row as f64 * self.resolution_m];
        TransientWindow::curve_at(window, centre).is_some()
    }

    /// Re-codes the cells of `area` whose slip source changed with the
    /// window, then settles every source with an edge into one of them.
    pub(super) fn recode_window(&mut self, area: Rect, effect: &mut ChangeEffect) -> Result<(), HeapFull> {
        let (rows, cols) = (self.rows, self.cols);
        let window = self.window;
        let code = match window {
            Some(w) => self.store.code_for(w.curve, self.window_code),
            None => 0,
        };
        // Pass 1, bounded by the window rectangle: the new codes.
        for row in area.r0..=area.r1 {
            for col in area.c0..=area.c1 {
                let cell = row * cols + col;
                let want = if self.inside(window.as_ref(), row, col) {
                    code
                } else {
                    0
                };
                if want != self.store.code(cell) {
                    self.store.set_code(cell, want);
                    self.mark(cell);
                    effect.changed_cells += 1;
                    effect.edges_changed += (0..DIRECTIONS)
                        .filter(|d| self.store.exists(cell * DIRECTIONS + d))
                        .count();
                }
            }
        }
        // Pass 2: the sources around them, each settled once.
        let grown = Rect {
            r0: area.r0.saturating_sub(1),
            r1: (area.r1 + 1).min(rows - 1),
            c0: area.c0.saturating_sub(1),
            c1: (area.c1 + 1).min(cols - 1),
        };
        let sources =
            (grown.r0..=grown.r1).flat_map(move |r| (grown.c0..=grown.c1).map(move |c| r * cols + c));
        let outcome = self.settle(sources, |p, s| {
            (0..DIRECTIONS).any(|d| {
                p.search
                    .out_edge(s, d)
                    .is_some_and(|(t, e)| p.store.exists(e) && p.marked(t))
            })
        });
        for row in area.r0..=area.r1 {
            for col in area.c0..=area.c1 {
                self.unmark(row * cols + col);
            }
        }
        self.window_code = code;
        outcome
    }

    /// Cells whose centre can lie within the window, clipped to the map.
    pub(super) fn window_rect(&self, w: &TransientWindow) -> Rect {
        let res = self.resolution_m;
        let span = |centre_m: f64, max: usize| {
            let lo = ((centre_m - w.radius_m) / res).floor() - 1.0;
            let hi = ((centre_m + w.radius_m) / res).ceil() + 1.0;
            let top = (max - 1) as f64;
            (lo.clamp(0.0, top) as usize, hi.clamp(0.0, top) as usize)
        };
        let (c0, c1) = span(w.centre_m[0], self.cols);
        let (r0, r1) = span(w.centre_m[1], self.rows);
        Rect { r0, r1, c0, c1 }
    }
}

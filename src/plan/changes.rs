//! Map and window change tracking of the incremental planner (issues 3
//! and 8): which edge records a patch invalidates, which cells' slip
//! sources a window move or curve switch changes, and the D* Lite edge
//! updates they cause.
//!
//! Patches. In mode `signed` (MODEL.md section 3) an edge `i -> j` depends
//! on the pose at *both* ends, so an elevation patch invalidates every edge
//! whose source or destination pose has a wheel on a changed cell: a pose
//! at `c` reads the DEM within `footprint_cells` of `c`. Only cells whose
//! elevation actually changes count (re-sent terrain costs nothing); the
//! touched region is kept as one column span per map row.
//!
//! Window. The transient window selects the slip source by the
//! *destination* cell. A move or curve switch re-codes the cells whose
//! source changes, one at a time, and re-prices their 8 incoming edges
//! from the records: no pose is evaluated (`window_changes.rs`; the
//! batched D* Lite settling both use is `settle.rs`).
//!
//! Changes covering more than [`FULL_REPLAN_FRACTION`] of the map (a new
//! map, new weights, a huge patch or window) recompute every record and
//! restart the search in place (never a reallocation).

use super::grid::{DIRECTIONS, neighbour};
use super::heap::HeapFull;
use super::incremental::{FULL_REPLAN_FRACTION, IncrementalPlanner};
use super::patch::{ChangeEffect, ElevationPatch};
use super::planner_errors::PlannerError;
use super::pose_rows::records_of_rows;
use super::record::EdgeRecord;
use super::window::TransientWindow;
use super::worker::{Collected, RowTask, Spans, touched_edges, touched_records};
use crate::terrain::Dem;

/// Fewest source rows worth handing to the worker, and keeping.
const MIN_WORKER_ROWS: usize = 4;

/// Fewest source columns (about 8 edges each) worth the worker's wake-up
/// (tens of microseconds): a small repair is faster on one thread.
const MIN_WORKER_COLUMNS: usize = 512;

/// Share of a patch's source columns the planner's thread keeps, percent.
const WORKER_SPLIT_PERCENT: usize = 55;

/// Stores the new record of edge `at -> dir` (arriving at `to`); a changed
/// record marks its source in `dirty` for `settle_marked`.
#[expect(
    clippy::too_many_arguments,
    reason = "the split borrows of the planner's fields"
)]
#[inline]
fn apply_record(
    records: &mut [EdgeRecord],
    dirty: &mut [u64],
    cols: usize,
    at: (usize, usize),
    dir: usize,
    to: (usize, usize),
    record: EdgeRecord,
    effect: &mut ChangeEffect,
) {
    effect.edges_recomputed += 1;
    let edge = (to.0 * cols + to.1) * DIRECTIONS + dir;
    if let Some(slot) = records.get_mut(edge)
        && *slot != record
    {
        *slot = record;
        effect.edges_changed += 1;
        let cell = at.0 * cols + at.1;
        if let Some(w) = dirty.get_mut(cell / 64) {
            *w |= 1 << (cell % 64);
        }
    }
}

impl IncrementalPlanner {
    /// Recomputes every edge record, re-codes the window and restarts the search.
    pub(super) fn rebuild_all(&mut self, dem: &Dem) {
        self.heading_route_kept = None;
        let cols = self.cols;
        let rows = self.rows;
        // Heading-major, each pose estimated once (`records_of_rows`). The
        // edge leaving `at` in `dir` is recorded at its destination.
        let super::edge_store::EdgeStore {
            records, evaluator, ..
        } = &mut self.store;
        records.fill(EdgeRecord::NONE);
        records_of_rows(evaluator, dem, 0..rows, &mut self.pose_rows, |at, dir, record| {
            if let Some((r, c)) = neighbour(rows, cols, at.0, at.1, dir) {
                records[(r * cols + c) * DIRECTIONS + dir] = record;
            }
        });
        self.store.clear_codes();
        self.window_code = 0;
        if let Some(w) = self.window {
            let code = self.store.code_for(w.curve, 0);
            self.window_code = code;
            let area = self.window_rect(&w);
            for row in area.r0..=area.r1 {
                for col in area.c0..=area.c1 {
                    if self.inside(Some(&w), row, col) {
                        self.store.set_code(row * cols + col, code);
                    }
                }
            }
        }
        self.restart_search();
        self.full_replans += 1;
    }

    /// Writes `patch` into `dem` (the map the planner was built on) and
    /// recomputes every edge whose source or destination pose reads a cell
    /// whose elevation changed.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::CostModel;
    /// use slipnav::plan::{EdgeCosts, ElevationPatch, IncrementalPlanner, PlannerConfig};
    /// use slipnav::terrain::Dem;
    ///
    /// let mut dem = Dem::flat(60, 60, 0.1, 0.0)?;
    /// let t = Profile::builtin()?.traversability;
    /// let model = CostModel::Proposed;
    /// let mut planner = IncrementalPlanner::new(&dem, t, model, PlannerConfig::DEFAULT, (10, 10), (50, 50), None)?;
    /// planner.replan()?;
    /// // A 3 x 3 rock, 0.25 m high, seen in the middle of the map.
    /// let rock = [0.25f32; 9];
    /// let patch = ElevationPatch { row0: 29, col0: 29, rows: 3, cols: 3, elevations_m: &rock };
    /// let effect = planner.apply_patch(&mut dem, &patch)?;
    /// assert_eq!(effect.changed_cells, 9);
    /// assert!(effect.edges_recomputed > 0 && effect.edges_changed > 0 && !effect.full_replan);
    /// // The planner's costs are those of a fresh build on the patched map.
    /// let fresh = EdgeCosts::build(&dem, planner.traversability(), model, None);
    /// assert!(fresh.as_slice().iter().copied().eq(planner.edge_costs()));
    /// // The same terrain sent again changes nothing.
    /// let again = planner.apply_patch(&mut dem, &patch)?;
    /// assert_eq!((again.changed_cells, again.edges_changed), (0, 0));
    /// assert!(planner.replan()?.search_cost.is_some());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn apply_patch(
        &mut self,
        dem: &mut Dem,
        patch: &ElevationPatch<'_>,
    ) -> Result<ChangeEffect, PlannerError> {
        self.apply_changes(dem, self.window, Some(patch))
    }

    /// Moves the transient window and/or switches its curve (MODEL.md
    /// section 3): the cells whose slip source changes are re-coded and
    /// their incoming edges re-priced (no pose is evaluated). Under a cost
    /// that does not read the curve
    /// ([`cost_reads_curve`](crate::model::Traversability::cost_reads_curve)
    /// false: the default's sand prediction, the classical cost) the window
    /// is only remembered: no edge changes.
    ///
    /// ```
    /// use slipnav::config::Profile;
    /// use slipnav::model::{CostModel, SlipPrediction};
    /// use slipnav::plan::{EdgeCosts, IncrementalPlanner, PlannerConfig, TransientWindow};
    /// use slipnav::terrain::Dem;
    ///
    /// let n = 60;
    /// let dem = Dem::new(n, n, 0.1, (0..n * n).map(|i| 0.004 * (i % n) as f32).collect())?;
    /// let model = CostModel::Proposed;
    /// // The default cost does not read the curve: the window changes nothing.
    /// let default = Profile::builtin()?.traversability;
    /// let mut planner = IncrementalPlanner::new(&dem, default.clone(), model, PlannerConfig::DEFAULT, (10, 10), (50, 50), None)?;
    /// let window = TransientWindow { centre_m: [1.0, 1.0], radius_m: default.cost().transient_radius_m, curve: 0 };
    /// assert_eq!(planner.set_window(&dem, Some(window))?.changed_cells, 0);
    /// // The paper's cost reads the selected curve inside the window.
    /// let mut t = default;
    /// let mut cost = t.cost().clone();
    /// cost.slip_prediction = SlipPrediction::Curves;
    /// t.set_cost(cost)?;
    /// let mut planner = IncrementalPlanner::new(&dem, t.clone(), model, PlannerConfig::DEFAULT, (10, 10), (50, 50), None)?;
    /// planner.replan()?;
    /// // The estimator selects curve 0 around the rover at (1, 1) m.
    /// let window = TransientWindow { centre_m: [1.0, 1.0], radius_m: t.cost().transient_radius_m, curve: 0 };
    /// let effect = planner.set_window(&dem, Some(window))?;
    /// assert!(effect.changed_cells > 0);
    /// assert_eq!(effect.edges_recomputed, 0, "no pose is evaluated");
    /// assert_eq!(planner.window(), Some(&window));
    /// let fresh = EdgeCosts::build(&dem, &t, model, Some(&window));
    /// assert!(fresh.as_slice().iter().copied().eq(planner.edge_costs()));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn set_window(
        &mut self,
        dem: &Dem,
        window: Option<TransientWindow>,
    ) -> Result<ChangeEffect, PlannerError> {
        self.check_map(dem)?;
        let old_window = self.window;
        self.window = window;
        self.recompute_changes(dem, old_window, None, ChangeEffect::default())
            .map_err(PlannerError::from)
    }

    /// One batch of map changes: the new `window` and an optional `patch`.
    /// 1. the patch is written; per map row, the columns whose poses read a
    ///    changed cell (changed cells dilated by `footprint_cells`) are kept
    ///    as one span (`touched`), and every edge whose source or
    ///    destination is touched gets a new record;
    /// 2. the cells whose slip source changes with the window are re-coded.
    pub fn apply_changes(
        &mut self,
        dem: &mut Dem,
        window: Option<TransientWindow>,
        patch: Option<&ElevationPatch<'_>>,
    ) -> Result<ChangeEffect, PlannerError> {
        self.check_map(dem)?;
        if let Some(patch) = patch {
            self.check_patch(patch)?;
        }
        let old_window = self.window;
        self.window = window;
        let mut effect = ChangeEffect::default();
        let touched_rows = match patch {
            Some(patch) => self.write_patch(dem, patch, &mut effect),
            None => None,
        };
        self.recompute_changes(dem, old_window, touched_rows, effect)
            .map_err(PlannerError::from)
    }

    /// Steps 1 and 2 of [`apply_changes`](Self::apply_changes) once the
    /// patch is written and the new window set, or the full fallback.
    fn recompute_changes(
        &mut self,
        dem: &Dem,
        old_window: Option<TransientWindow>,
        touched_rows: Option<(usize, usize)>,
        mut effect: ChangeEffect,
    ) -> Result<ChangeEffect, HeapFull> {
        self.heading_route_kept = None;
        let window = self.window;
        // A cost that does not read the window's curve changes no edge
        // when the window moves or switches: nothing to re-code.
        let reads_curve = {
            let evaluator = &self.store.evaluator;
            evaluator.traversability().cost_reads_curve(evaluator.model())
        };
        let changed = old_window != window && reads_curve;
        let window_area = match (
            old_window.filter(|_| changed).map(|w| self.window_rect(&w)),
            window.filter(|_| changed).map(|w| self.window_rect(&w)),
        ) {
            (Some(a), Some(b)) => Some(a.union(&b)),
            (Some(a), None) | (None, Some(a)) => Some(a),
            (None, None) => None,
        };
        let touched_cells: usize =
            touched_rows.map_or(0, |(r0, r1)| (r0..=r1).map(|r| self.span_width(r)).sum());
        let window_cells = window_area.map_or(0, |a| a.area());
        if (touched_cells + window_cells) as f64 > FULL_REPLAN_FRACTION * (self.rows * self.cols) as f64 {
            self.clear_spans(touched_rows);
            self.rebuild_all(dem);
            effect.full_replan = true;
            effect.edges_recomputed = self.store.records.len();
            return Ok(effect);
        }
        let outcome = match touched_rows {
            Some((r0, r1)) => self.recompute_touched(dem, r0, r1, &mut effect),
            None => Ok(()),
        };
        self.clear_spans(touched_rows);
        outcome?;
        if let Some(area) = window_area {
            self.recode_window(area, &mut effect)?;
        }
        Ok(effect)
    }

    fn check_patch(&self, patch: &ElevationPatch<'_>) -> Result<(), PlannerError> {
        let fits = patch.rows > 0
            && patch.cols > 0
            && patch.row0.checked_add(patch.rows).is_some_and(|r| r <= self.rows)
            && patch.col0.checked_add(patch.cols).is_some_and(|c| c <= self.cols);
        if !fits {
            return Err(PlannerError::PatchOutside {
                row0: patch.row0,
                col0: patch.col0,
                rows: patch.rows,
                cols: patch.cols,
                map_rows: self.rows,
                map_cols: self.cols,
            });
        }
        if patch.elevations_m.len() != patch.rows * patch.cols {
            return Err(PlannerError::PatchLength {
                rows: patch.rows,
                cols: patch.cols,
                found: patch.elevations_m.len(),
            });
        }
        Ok(())
    }

    /// Writes the patch and fills the touched spans; returns the touched
    /// row range, `None` when no elevation changed.
    fn write_patch(
        &mut self,
        dem: &mut Dem,
        patch: &ElevationPatch<'_>,
        effect: &mut ChangeEffect,
    ) -> Option<(usize, usize)> {
        let cols = self.cols;
        let reach = self.footprint_cells;
        let z = dem.elevations_m_mut();
        let mut rows_touched: Option<(usize, usize)> = None;
        // patch.rows x patch.cols cells, then 2 * reach + 1 span updates per row.
        for pr in 0..patch.rows {
            let row = patch.row0 + pr;
            let mut changed: Option<(usize, usize)> = None;
            for pc in 0..patch.cols {
                let col = patch.col0 + pc;
                let value = patch.elevations_m[pr * patch.cols + pc];
                let slot = &mut z[row * cols + col];
                if slot.to_bits() != value.to_bits() {
                    *slot = value;
                    effect.changed_cells += 1;
                    changed = Some(changed.map_or((col, col), |(lo, _)| (lo, col)));
                }
            }
            let Some((lo, hi)) = changed else {
                continue;
            };
            let (lo, hi) = (lo.saturating_sub(reach), (hi + reach).min(cols - 1));
            let (r0, r1) = (row.saturating_sub(reach), (row + reach).min(self.rows - 1));
            for r in r0..=r1 {
                self.span_lo[r] = self.span_lo[r].min(lo as u32);
                self.span_hi[r] = self.span_hi[r].max(hi as u32);
            }
            rows_touched = Some(rows_touched.map_or((r0, r1), |(a, b)| (a.min(r0), b.max(r1))));
        }
        rows_touched
    }

    /// Columns in the touched span of `row` (0 when empty).
    #[inline]
    fn span_width(&self, row: usize) -> usize {
        let (lo, hi) = (self.span_lo[row], self.span_hi[row]);
        if lo <= hi { (hi - lo + 1) as usize } else { 0 }
    }

    fn clear_spans(&mut self, rows: Option<(usize, usize)>) {
        if let Some((r0, r1)) = rows {
            // One reset per touched row.
            for r in r0..=r1 {
                self.span_lo[r] = u32::MAX;
                self.span_hi[r] = 0;
            }
        }
    }

    /// New records for every edge whose source or destination is touched,
    /// each change handed to D* Lite with its old and new cost. With a
    /// worker, it computes the records of the later half of the rows while
    /// this thread does the first half; this thread applies both.
    fn recompute_touched(
        &mut self,
        dem: &Dem,
        r0: usize,
        r1: usize,
        effect: &mut ChangeEffect,
    ) -> Result<(), HeapFull> {
        let (rows, cols) = (self.rows, self.cols);
        let first = r0.saturating_sub(1);
        let last = (r1 + 1).min(rows - 1);
        let mut tasks = std::mem::take(&mut self.row_tasks);
        tasks.clear();
        // Source rows of touched cells' edges: the touched rows +- 1; source
        // columns: touched spans of rows row-1..=row+1, +- 1.
        for row in first..=last {
            let mut lo = usize::MAX;
            let mut hi = 0usize;
            for r in row.saturating_sub(1)..=(row + 1).min(rows - 1) {
                if self.span_width(r) > 0 {
                    lo = lo.min((self.span_lo[r] as usize).saturating_sub(1));
                    hi = hi.max((self.span_hi[r] as usize + 1).min(cols - 1));
                }
            }
            if lo <= hi {
                // One task per map row: within the capacity reserved in `new`.
                tasks.push(RowTask {
                    row: row as u32,
                    lo: lo as u32,
                    hi: hi as u32,
                });
            }
        }
        let (span_lo, span_hi) = (
            std::mem::take(&mut self.span_lo),
            std::mem::take(&mut self.span_hi),
        );
        let spans = Spans {
            lo: &span_lo,
            hi: &span_hi,
            row0: 0,
        };
        // Split where the columns (about the edges) halve; the worker's
        // share is a little smaller for its wake-up and the copy.
        let total: usize = tasks.iter().map(|t| (t.hi - t.lo + 1) as usize).sum();
        let mut half = tasks.len();
        let mut seen = 0;
        for (i, t) in tasks.iter().enumerate() {
            seen += (t.hi - t.lo + 1) as usize;
            if seen * 100 >= total * WORKER_SPLIT_PERCENT {
                half = i + 1;
                break;
            }
        }
        let posted = total >= MIN_WORKER_COLUMNS
            && half >= MIN_WORKER_ROWS
            && tasks.len() - half >= MIN_WORKER_ROWS
            && self
                .worker
                .as_ref()
                .is_some_and(|w| w.post(dem, &tasks[half..], spans, self.footprint_cells));
        let mine = if posted { &tasks[..half] } else { &tasks[..] };
        // The DEM is final for this repair.
        self.pose_rows.clear(0);
        {
            let super::edge_store::EdgeStore {
                records, evaluator, ..
            } = &mut self.store;
            let dirty = &mut self.dirty;
            touched_records(
                evaluator,
                dem,
                (rows, cols),
                mine,
                spans,
                &mut self.pose_rows,
                |at, dir, to, record| {
                    apply_record(records, dirty, cols, at, dir, to, record, effect);
                },
            );
        }
        if posted {
            let theirs = &tasks[half..];
            let worker = self.worker.take();
            let super::edge_store::EdgeStore {
                records, evaluator, ..
            } = &mut self.store;
            let dirty = &mut self.dirty;
            let collected = worker.as_ref().map_or(Collected::Failed, |w| {
                w.collect(|out| {
                    let mut next = out.iter();
                    touched_edges((rows, cols), theirs, spans, |at, dir, to| {
                        if let Some(&record) = next.next() {
                            apply_record(records, dirty, cols, at, dir, to, record, effect);
                        }
                    });
                })
            });
            self.worker = worker;
            self.worker_jobs += usize::from(collected == Collected::Done);
            self.worker_taken_back += usize::from(collected == Collected::TakenBack);
            if collected != Collected::Done {
                // The worker did not start its share, or could not do it: do it here.
                touched_records(
                    evaluator,
                    dem,
                    (rows, cols),
                    theirs,
                    spans,
                    &mut self.pose_rows,
                    |at, dir, to, record| {
                        apply_record(records, dirty, cols, at, dir, to, record, effect);
                    },
                );
            }
        }
        self.span_lo = span_lo;
        self.span_hi = span_hi;
        let outcome = self.settle_marked(&tasks);
        self.row_tasks = tasks;
        outcome
    }

    /// Settles and unmarks the marked sources of `tasks`.
    fn settle_marked(&mut self, tasks: &[RowTask]) -> Result<(), HeapFull> {
        let cols = self.cols;
        let cells = tasks
            .iter()
            .flat_map(move |t| (t.lo as usize..=t.hi as usize).map(move |c| t.row as usize * cols + c));
        let outcome = self.settle(cells.clone(), |p, s| p.marked(s));
        for cell in cells {
            self.unmark(cell);
        }
        outcome
    }
}

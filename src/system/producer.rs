//! The map producer's logic without iceoryx2 and without a clock: the
//! prior map, which patch of true terrain a rover state reveals, and the
//! map messages that carry them. `nodes::map_producer` runs it over the
//! services; the lockstep closed loop (`super::lockstep`) steps it in one
//! process.
//!
//! The prior is the true DEM box-smoothed (what orbital imagery would give:
//! the large slopes without the rover-scale roughness). Whenever the rover
//! has moved `patch_step_m` since the last patch, a square of
//! `patch_size_m` centred `lookahead_m` ahead of it, clipped to the map, is
//! copied from the true DEM into the producer's knowledge.

use crate::terrain::Dem;
use slipnav_interfaces::{MapHeader, NO_SIM_TIME, Stamp, map_checksum};

/// A rectangle of the map: `(row0, col0, rows, cols)`.
pub type MapRect = (usize, usize, usize, usize);

/// What the producer reveals and when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RevealRule {
    /// Side of the square patch, metres.
    pub patch_size_m: f64,
    /// Distance of the patch centre ahead of the rover, metres.
    pub lookahead_m: f64,
    /// Rover travel between patches, metres.
    pub patch_step_m: f64,
    /// Radius of the box filter that makes the prior map, cells (0: the
    /// prior is the true terrain).
    pub prior_smoothing_cells: usize,
}

impl RevealRule {
    /// 3.2 m patches (32 cells at 0.1 m) centred 2 m ahead, every 0.5 m;
    /// a prior smoothed over 11 x 11 cells.
    pub const DEFAULT: Self = Self {
        patch_size_m: 3.2,
        lookahead_m: 2.0,
        patch_step_m: 0.5,
        prior_smoothing_cells: 5,
    };
}

/// The producer's view of the world: the true terrain, what it has
/// revealed of it over the prior, and where it last revealed.
///
/// ```
/// use slipnav::system::producer::{MapProducerCore, RevealRule};
/// use slipnav::terrain::Dem;
/// use slipnav_interfaces::{MAP_KIND_PATCH, map_checksum};
///
/// let truth = Dem::flat(40, 40, 0.1, 0.2).unwrap();
/// let mut producer = MapProducerCore::new(RevealRule::DEFAULT, truth).unwrap();
/// // The first rover state reveals a patch ahead of it (east, here).
/// let rect = producer.on_rover([0.5, 2.0], 0.0).expect("a first patch");
/// let (row0, col0, rows, cols) = rect;
/// assert!(rows > 0 && cols > 0 && row0 + rows <= 40 && col0 + cols <= 40);
/// // Standing still reveals nothing new.
/// assert_eq!(producer.on_rover([0.5, 2.0], 0.0), None);
/// let header = producer.header(MAP_KIND_PATCH, rect);
/// let data: Vec<f32> = (0..rows * cols).map(|i| producer.elevation_in(rect, i)).collect();
/// assert_eq!(header.checksum, map_checksum(&header, data.iter().copied()));
/// assert!(data.iter().all(|&z| z == 0.2));
/// ```
#[derive(Debug)]
pub struct MapProducerCore {
    rule: RevealRule,
    truth: Dem,
    known: Dem,
    last_patch_at: Option<[f64; 2]>,
}

impl MapProducerCore {
    /// A producer on `truth` whose knowledge starts as the prior.
    pub fn new(rule: RevealRule, truth: Dem) -> Result<Self, String> {
        let known = crate::terrain::box_smoothed(&truth, rule.prior_smoothing_cells)
            .map_err(|e| format!("prior map: {e}"))?;
        Ok(Self {
            rule,
            truth,
            known,
            last_patch_at: None,
        })
    }

    /// What the producer knows now: the prior with every revealed patch.
    pub fn known(&self) -> &Dem {
        &self.known
    }

    /// The whole map as a rectangle.
    pub fn full_rect(&self) -> MapRect {
        (0, 0, self.known.rows(), self.known.cols())
    }

    /// The patch rectangle around `centre_m`, clipped to the map.
    fn patch_around(&self, centre_m: [f64; 2]) -> Option<MapRect> {
        let res = self.truth.resolution_m();
        let half = (self.rule.patch_size_m / res / 2.0).round().max(1.0);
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

    /// Reveals a rectangle again (a restarted producer replaying its
    /// journal); `false`, and nothing changed, when it is not inside the map.
    pub fn reveal_again(&mut self, rect: MapRect) -> bool {
        let (row0, col0, rows, cols) = rect;
        let inside = rows > 0
            && cols > 0
            && row0.checked_add(rows).is_some_and(|end| end <= self.truth.rows())
            && col0.checked_add(cols).is_some_and(|end| end <= self.truth.cols());
        if inside {
            self.reveal(rect);
        }
        inside
    }

    /// The checksum of the true terrain (its geometry and every elevation):
    /// a journal of revealed rectangles belongs to this terrain only.
    pub fn truth_checksum(&self) -> u64 {
        let (rows, cols) = (self.truth.rows() as u32, self.truth.cols() as u32);
        let header = MapHeader {
            map_rows: rows,
            map_cols: cols,
            rows,
            cols,
            ..MapHeader::default()
        };
        map_checksum(&header, self.truth.elevations_m().iter().copied())
    }

    /// Copies the true elevations of the rectangle into the knowledge.
    fn reveal(&mut self, (row0, col0, rows, cols): MapRect) {
        let map_cols = self.truth.cols();
        for r in row0..row0 + rows {
            let span = r * map_cols + col0..r * map_cols + col0 + cols;
            let (truth, known) = (self.truth.elevations_m(), self.known.elevations_m_mut());
            known[span.clone()].copy_from_slice(&truth[span]);
        }
    }

    /// The rover is at `position_m` heading `heading_rad`: reveals the
    /// patch ahead when it has moved far enough since the last one, and
    /// returns its rectangle.
    pub fn on_rover(&mut self, position_m: [f64; 2], heading_rad: f64) -> Option<MapRect> {
        let moved = self
            .last_patch_at
            .is_none_or(|at| (position_m[0] - at[0]).hypot(position_m[1] - at[1]) >= self.rule.patch_step_m);
        if !moved {
            return None;
        }
        let (sin, cos) = heading_rad.sin_cos();
        let centre = [
            position_m[0] + cos * self.rule.lookahead_m,
            position_m[1] + sin * self.rule.lookahead_m,
        ];
        let rect = self.patch_around(centre)?;
        self.reveal(rect);
        self.last_patch_at = Some(position_m);
        Some(rect)
    }

    /// The known elevation at index `i` of a rectangle, row-major.
    pub fn elevation_in(&self, (row0, col0, _, cols): MapRect, i: usize) -> f32 {
        self.known.elevations_m()[(row0 + i / cols) * self.known.cols() + col0 + i % cols]
    }

    /// The header of a message carrying `rect` of the knowledge, checksum
    /// filled in; the stamp is the caller's.
    pub fn header(&self, kind: u32, rect: MapRect) -> MapHeader {
        let (row0, col0, rows, cols) = rect;
        let dem = &self.known;
        // Map sizes are bounded by terrain::MAX_CELLS (< u32::MAX).
        let mut header = MapHeader {
            stamp: Stamp::new(0, 0, NO_SIM_TIME),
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
        };
        header.checksum = map_checksum(&header, (0..rows * cols).map(|i| self.elevation_in(rect, i)));
        header
    }
}

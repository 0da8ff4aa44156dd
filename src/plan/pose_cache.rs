//! A fixed-size, direct-mapped cache of rover poses (MODEL.md section 2)
//! for one batch of edge recomputations. In mode `signed` every edge needs
//! the pose at both ends, and neighbouring edges of one heading share them,
//! so a repair that recomputes a patch's edges computes most poses once
//! instead of twice. The cache holds no state between batches: a batch is
//! only valid while the DEM is unchanged, and a new batch forgets
//! everything in O(1) by bumping a stamp.

use crate::model::Pose;

/// Most slots: enough for one heading's poses of a 64 x 64 patch repair
/// (repairs go heading by heading).
pub const POSE_CACHE_SLOTS: usize = 1 << 13;
/// Fewest slots.
const MIN_SLOTS: usize = 1 << 8;

#[derive(Debug, Clone, Copy)]
struct Slot {
    /// `cell * 8 + dir` of the cached pose.
    key: u64,
    /// Batch the slot was filled in; other batches' slots are empty.
    batch: u32,
    valid: bool,
    roll_rad: f64,
    pitch_rad: f64,
}

/// Poses of the current batch, keyed by `cell * 8 + dir`.
#[derive(Debug)]
pub struct PoseCache {
    slots: Vec<Slot>,
    /// `64 - log2(slots)`: the hash's top bits index the table.
    shift: u32,
    batch: u32,
}

impl PoseCache {
    /// Slots for a grid of `cells`: a power of two near `cells / 16`
    /// (2 B per cell), between 256 and [`POSE_CACHE_SLOTS`] (256 KiB).
    pub fn slots_for(cells: usize) -> usize {
        let target = (cells / 16).clamp(MIN_SLOTS, POSE_CACHE_SLOTS);
        // Largest power of two not above the target.
        1 << (usize::BITS - 1 - target.leading_zeros())
    }

    /// Bytes the cache reserves for a grid of `cells`.
    pub fn bytes_for(cells: usize) -> u64 {
        (Self::slots_for(cells) * size_of::<Slot>()) as u64
    }

    /// Bytes a cache of `slots` slots reserves.
    pub fn bytes_for_slots(slots: usize) -> u64 {
        (slots.next_power_of_two() * size_of::<Slot>()) as u64
    }

    /// Reserves every slot for a grid of `cells`.
    pub fn new(cells: usize) -> Self {
        Self::with_slots(Self::slots_for(cells))
    }

    /// A cache of `slots` slots (rounded up to a power of two).
    pub fn with_slots(slots: usize) -> Self {
        let empty = Slot {
            key: 0,
            batch: 0,
            valid: false,
            roll_rad: 0.0,
            pitch_rad: 0.0,
        };
        let slots = slots.next_power_of_two().max(2);
        Self {
            slots: vec![empty; slots],
            shift: 64 - slots.trailing_zeros(),
            batch: 1,
        }
    }

    /// Bytes actually held (equals [`bytes_for`](Self::bytes_for)).
    pub fn reserved_bytes(&self) -> usize {
        self.slots.capacity() * size_of::<Slot>()
    }

    /// Starts a batch: every cached pose is forgotten.
    pub fn begin_batch(&mut self) {
        self.batch = self.batch.wrapping_add(1);
        if self.batch == 0 {
            // Wrapped: an old stamp could look current, so clear once.
            for slot in &mut self.slots {
                slot.batch = 0;
            }
            self.batch = 1;
        }
    }

    /// The pose under `key` in this batch, computing and keeping it on a miss.
    #[inline]
    pub fn get_or(&mut self, key: u64, compute: impl FnOnce() -> Option<Pose>) -> Option<Pose> {
        // Fibonacci hashing spreads consecutive keys over the table.
        let index = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> self.shift) as usize;
        let Some(slot) = self.slots.get_mut(index) else {
            return compute();
        };
        if slot.batch == self.batch && slot.key == key {
            return slot.valid.then_some(Pose {
                roll_rad: slot.roll_rad,
                pitch_rad: slot.pitch_rad,
            });
        }
        let pose = compute();
        *slot = Slot {
            key,
            batch: self.batch,
            valid: pose.is_some(),
            roll_rad: pose.map_or(0.0, |p| p.roll_rad),
            pitch_rad: pose.map_or(0.0, |p| p.pitch_rad),
        };
        pose
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_scales_with_the_grid_at_two_bytes_per_cell() {
        assert_eq!(PoseCache::slots_for(512 * 512), POSE_CACHE_SLOTS);
        assert_eq!(PoseCache::slots_for(256 * 256), 4096);
        assert_eq!(PoseCache::slots_for(1024 * 1024), POSE_CACHE_SLOTS);
        assert_eq!(PoseCache::bytes_for_slots(4096), 4096 * 32);
        assert_eq!(PoseCache::slots_for(10), 256);
        assert_eq!(PoseCache::slots_for(100_000), 4096);
        assert_eq!(size_of::<Slot>(), 32);
        assert_eq!(PoseCache::bytes_for(256 * 256), 2 * 256 * 256);
    }

    #[test]
    fn every_key_lands_inside_the_table() {
        for cells in [10, 256 * 256, 512 * 512] {
            let cache = PoseCache::new(cells);
            for key in (0..1u64 << 20).step_by(97) {
                let index = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> cache.shift) as usize;
                assert!(index < cache.slots.len(), "{cells} cells, key {key}");
            }
        }
    }

    #[test]
    fn a_hit_returns_the_cached_pose_and_a_new_batch_forgets_it() {
        let mut cache = PoseCache::new(1 << 20);
        let pose = Pose {
            roll_rad: 0.1,
            pitch_rad: -0.2,
        };
        assert_eq!(cache.get_or(42, || Some(pose)), Some(pose));
        // A hit does not call compute.
        assert_eq!(cache.get_or(42, || None), Some(pose));
        assert_eq!(cache.get_or(43, || None), None);
        assert_eq!(
            cache.get_or(43, || Some(pose)),
            None,
            "invalid poses are cached too"
        );
        cache.begin_batch();
        assert_eq!(cache.get_or(42, || None), None);
    }

    #[test]
    fn colliding_keys_evict_instead_of_mixing_up() {
        let mut cache = PoseCache::new(64);
        let a = Pose {
            roll_rad: 1.0,
            pitch_rad: 1.0,
        };
        let b = Pose {
            roll_rad: 2.0,
            pitch_rad: 2.0,
        };
        // Many keys in a small table: whatever collides, each lookup gets
        // its own pose.
        for key in 0..(4 * POSE_CACHE_SLOTS as u64) {
            let want = if key % 2 == 0 { a } else { b };
            assert_eq!(cache.get_or(key, || Some(want)), Some(want));
        }
        for key in (0..(4 * POSE_CACHE_SLOTS as u64)).rev() {
            let want = if key % 2 == 0 { a } else { b };
            assert_eq!(cache.get_or(key, || Some(want)), Some(want));
        }
    }
}

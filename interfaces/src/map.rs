//! `terrain/map`: the map message's header, and the checksum and digest
//! that tell a reader its elevations arrived whole.

use crate::Stamp;
use iceoryx2_bb_derive_macros::ZeroCopySend;
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

/// `MapHeader::kind` values (`MAP_KIND_*`).
/// The whole map: `rows == map_rows`, `cols == map_cols`, origin 0.
pub const MAP_KIND_FULL: u32 = 0;
/// A rectangle of new elevations inside the map.
pub const MAP_KIND_PATCH: u32 = 1;

/// User header of `terrain/map`: the payload is `rows * cols` elevations in
/// metres, row-major, row 0 southernmost (MODEL.md section 1), NaN = no data.
// The example stays out of the C header, which gets every `///` line.
#[cfg_attr(
    any(doc, doctest),
    doc = r#"
```rust
use slipnav_interfaces::{MAP_KIND_FULL, MapHeader, SIZE_MAP_HEADER, Stamp, map_checksum};

assert_eq!(core::mem::size_of::<MapHeader>(), SIZE_MAP_HEADER);
// A full 2 x 3 map of 0.1 m cells, its checksum over geometry and elevations.
let elevations = [0.0f32, 0.1, 0.2, 1.0, 1.1, 1.2];
let mut header = MapHeader {
    stamp: Stamp::new(1, 0, f64::NAN),
    kind: MAP_KIND_FULL,
    rows: 2,
    cols: 3,
    map_rows: 2,
    map_cols: 3,
    resolution_m: 0.1,
    ..MapHeader::default()
};
header.checksum = map_checksum(&header, elevations);
// The reader recomputes it over what arrived: a lost cell shows.
let arrived = elevations[..5].iter().copied();
assert_ne!(map_checksum(&header, arrived), header.checksum);
```"#
)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
#[type_name("slipnav.MapHeader.v5")]
pub struct MapHeader {
    pub stamp: Stamp,
    /// [`MAP_KIND_FULL`] or [`MAP_KIND_PATCH`].
    pub kind: u32,
    /// Map row of the payload's row 0.
    pub origin_row: u32,
    /// Map column of the payload's column 0.
    pub origin_col: u32,
    /// Rows in the payload.
    pub rows: u32,
    /// Columns in the payload.
    pub cols: u32,
    /// Rows of the whole map.
    pub map_rows: u32,
    /// Columns of the whole map.
    pub map_cols: u32,
    /// Zero.
    pub reserved: u32,
    /// Cell size, metres.
    pub resolution_m: f64,
    /// [`map_checksum`] of this header's geometry and the payload, which a
    /// reader recomputes: FNV-1a (64 bit) over 32-bit words, each word
    /// XORed in whole (not byte by byte). Start with
    /// `h = MAP_CHECKSUM_OFFSET`; for each word `w`,
    /// `h = (h ^ w) * MAP_CHECKSUM_PRIME` (mod 2^64). The words in order:
    /// `kind`, `origin_row`, `origin_col`, `rows`, `cols`, `map_rows`,
    /// `map_cols`, then the IEEE 754 bit pattern of every elevation of the
    /// payload, row-major (a NaN as its own bits). The stamp, `reserved`,
    /// `resolution_m` and `checksum` itself are not covered.
    pub checksum: u64,
}

/// The start of [`map_checksum`] (FNV-1a's 64-bit offset basis).
pub const MAP_CHECKSUM_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
/// The multiplier of [`map_checksum`] (FNV-1a's 64-bit prime).
pub const MAP_CHECKSUM_PRIME: u64 = 0x0000_0100_0000_01b3;
/// The index multiplier of [`cell_digest`] (splitmix64's increment).
pub const CELL_DIGEST_MULTIPLIER: u64 = 0x9e37_79b9_7f4a_7c15;
/// The first mixing multiplier of [`cell_digest`] (splitmix64's finaliser).
pub const CELL_DIGEST_MIX_1: u64 = 0xbf58_476d_1ce4_e5b9;
/// The second mixing multiplier of [`cell_digest`].
pub const CELL_DIGEST_MIX_2: u64 = 0x94d0_49bb_1331_11eb;

#[inline]
fn fnv_word(hash: u64, word: u32) -> u64 {
    (hash ^ u64::from(word)).wrapping_mul(MAP_CHECKSUM_PRIME)
}

/// Checksum of a map message: FNV-1a (64 bit) taken over 32-bit words, the
/// geometry (`kind`, origin, rows, cols, map rows, map cols) and then every
/// elevation's bit pattern. It detects corruption, not forgery.
///
/// ```rust
/// use slipnav_interfaces::{MAP_KIND_PATCH, MapHeader, map_checksum};
///
/// let header = MapHeader { kind: MAP_KIND_PATCH, rows: 1, cols: 2, map_rows: 4, map_cols: 4, ..MapHeader::default() };
/// let sent = map_checksum(&header, [1.0f32, 2.0]);
/// // One flipped bit of one elevation changes it, and so does another origin.
/// let flipped = f32::from_bits(2.0f32.to_bits() ^ 1);
/// assert_ne!(map_checksum(&header, [1.0, flipped]), sent);
/// assert_ne!(map_checksum(&MapHeader { origin_col: 1, ..header }, [1.0, 2.0]), sent);
/// // The stamp is not covered: a republished map keeps its checksum.
/// let mut restamped = header;
/// restamped.stamp.seq = 9;
/// assert_eq!(map_checksum(&restamped, [1.0, 2.0]), sent);
/// ```
pub fn map_checksum(header: &MapHeader, elevations_m: impl IntoIterator<Item = f32>) -> u64 {
    let geometry = [
        header.kind,
        header.origin_row,
        header.origin_col,
        header.rows,
        header.cols,
        header.map_rows,
        header.map_cols,
    ];
    let mut hash = MAP_CHECKSUM_OFFSET;
    for word in geometry {
        hash = fnv_word(hash, word);
    }
    for z in elevations_m {
        hash = fnv_word(hash, z.to_bits());
    }
    hash
}

/// The digest of one cell of a map: cell `index` (row-major) holding
/// elevation `z`. A map's digest ([`map_digest`]) is the wrapping sum over
/// its cells, so it can be updated patch by patch.
///
/// ```rust
/// use slipnav_interfaces::{cell_digest, map_digest};
///
/// let before = [0.0f32, 1.0, 2.0, 3.0];
/// let mut after = before;
/// after[2] = 5.0;
/// // Updating cell 2 alone: take its old digest out, put the new one in.
/// let updated = map_digest(before)
///     .wrapping_sub(cell_digest(2, 2.0))
///     .wrapping_add(cell_digest(2, 5.0));
/// assert_eq!(updated, map_digest(after));
/// ```
pub fn cell_digest(index: u64, z: f32) -> u64 {
    // splitmix64's finaliser of the index and the elevation's bits.
    let mut x = index.wrapping_mul(CELL_DIGEST_MULTIPLIER) ^ u64::from(z.to_bits());
    x = (x ^ (x >> 30)).wrapping_mul(CELL_DIGEST_MIX_1);
    x = (x ^ (x >> 27)).wrapping_mul(CELL_DIGEST_MIX_2);
    x ^ (x >> 31)
}

/// The digest of a whole map, row-major elevations ([`cell_digest`] summed).
///
/// ```rust
/// use slipnav_interfaces::map_digest;
///
/// let map = [0.0f32, 1.0, 2.0, 3.0];
/// assert_eq!(map_digest(map), map_digest(map.to_vec()));
/// // The digest depends on where each elevation lies, not only on the set.
/// assert_ne!(map_digest([1.0f32, 0.0, 2.0, 3.0]), map_digest(map));
/// assert_eq!(map_digest(core::iter::empty()), 0);
/// ```
pub fn map_digest(elevations_m: impl IntoIterator<Item = f32>) -> u64 {
    elevations_m
        .into_iter()
        .enumerate()
        .fold(0u64, |sum, (i, z)| sum.wrapping_add(cell_digest(i as u64, z)))
}

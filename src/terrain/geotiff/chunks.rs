//! The pixel data of one TIFF image directory, decoded strip by strip or
//! tile by tile and row by row, so that memory grows only with data that
//! really decodes (TIFF 6.0 sections 13-15, 22; libtiff's predictor 3).
//!
//! Every chunk is read from its raw bytes here, for every compression, so
//! that a chunk is decoded only as far as the rows the image needs: that
//! is what libtiff does, and it sidesteps the `tiff` 0.11 LZW reader, which
//! fails on some valid partial edge tiles (image-rs/image-tiff#395).

mod codec;

pub use codec::Codec;

use super::DemError;
use codec::codec_reader;
use std::io::{BufReader, Read, Seek, SeekFrom};
use tiff::decoder::ifd::Value;
use tiff::decoder::{Decoder, IfdDecoder};
use tiff::tags::Tag;

/// The type of one sample (BitsPerSample x SampleFormat).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleKind {
    /// One-bit samples (masks only).
    Bit,
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    I64,
    F16,
    F32,
    F64,
}

impl SampleKind {
    fn from_tags(bits: u64, format: u64) -> Result<Self, String> {
        use SampleKind::*;
        let kind = match (format, bits) {
            (1 | 4, 1) => Bit,
            (1 | 4, 8) => U8,
            (2, 8) => I8,
            (1 | 4, 16) => U16,
            (2, 16) => I16,
            (1 | 4, 32) => U32,
            (2, 32) => I32,
            (1 | 4, 64) => U64,
            (2, 64) => I64,
            (3, 16) => F16,
            (3, 32) => F32,
            (3, 64) => F64,
            (5 | 6, _) => return Err(format!("complex samples ({bits} bits) are not elevations")),
            (1..=4, _) => {
                return Err(format!(
                    "{bits}-bit samples are not supported (want 8, 16, 32 or 64-bit integers or 16, 32 or 64-bit floats)"
                ));
            }
            _ => return Err(format!("unknown SampleFormat {format}")),
        };
        Ok(kind)
    }

    pub fn bits(self) -> usize {
        use SampleKind::*;
        match self {
            Bit => 1,
            U8 | I8 => 8,
            U16 | I16 | F16 => 16,
            U32 | I32 | F32 => 32,
            U64 | I64 | F64 => 64,
        }
    }

    pub fn is_float(self) -> bool {
        matches!(self, Self::F16 | Self::F32 | Self::F64)
    }

    /// The sample a word (its bit pattern, zero-extended) holds, exactly.
    #[inline]
    pub fn value(self, word: u64) -> f64 {
        use SampleKind::*;
        // The casts reinterpret the low bits of the word as the sample type.
        match self {
            Bit | U8 | U16 | U32 => word as f64,
            U64 => word as f64,
            I8 => f64::from(word as u8 as i8),
            I16 => f64::from(word as u16 as i16),
            I32 => f64::from(word as u32 as i32),
            I64 => word as i64 as f64,
            F16 => half::f16::from_bits(word as u16).to_f64(),
            F32 => f64::from(f32::from_bits(word as u32)),
            F64 => f64::from_bits(word),
        }
    }

    /// The word holding integer `n`, `None` if the type cannot hold it.
    pub fn integer_word(self, n: i128) -> Option<u64> {
        use SampleKind::*;
        let (lo, hi): (i128, i128) = match self {
            Bit => (0, 1),
            U8 => (0, u8::MAX.into()),
            I8 => (i8::MIN.into(), i8::MAX.into()),
            U16 => (0, u16::MAX.into()),
            I16 => (i16::MIN.into(), i16::MAX.into()),
            U32 => (0, u32::MAX.into()),
            I32 => (i32::MIN.into(), i32::MAX.into()),
            U64 => (0, u64::MAX.into()),
            I64 => (i64::MIN.into(), i64::MAX.into()),
            F16 | F32 | F64 => return None,
        };
        // Two's complement truncated to the sample width.
        (lo..=hi)
            .contains(&n)
            .then(|| (n as u64) & word_mask(self.bits()))
    }

    pub fn name(self) -> &'static str {
        use SampleKind::*;
        match self {
            Bit => "1-bit",
            U8 => "uint8",
            I8 => "int8",
            U16 => "uint16",
            I16 => "int16",
            U32 => "uint32",
            I32 => "int32",
            U64 => "uint64",
            I64 => "int64",
            F16 => "float16",
            F32 => "float32",
            F64 => "float64",
        }
    }
}

fn word_mask(bits: usize) -> u64 {
    if bits >= 64 { u64::MAX } else { (1u64 << bits) - 1 }
}

/// How the samples of one image directory are stored.
#[derive(Debug, Clone)]
pub struct Layout {
    pub width: usize,
    pub height: usize,
    pub samples_per_pixel: usize,
    /// PlanarConfiguration 2: each band in its own chunks.
    pub planar: bool,
    pub kind: SampleKind,
    pub codec: Codec,
    pub predictor: u16,
    pub chunk_width: usize,
    pub chunk_height: usize,
    pub offsets: Vec<u64>,
    pub byte_counts: Vec<u64>,
    pub big_endian: bool,
}

/// Most bands a file may declare (GDAL's own limit is 65535; a DEM has one).
const MAX_BANDS: usize = 4096;

fn tag_u64(ifd: &mut IfdDecoder<'_>, tag: Tag) -> Result<Option<u64>, String> {
    match ifd.find_tag(tag).map_err(|e| format!("tag {tag:?}: {e}"))? {
        None => Ok(None),
        Some(Value::List(values)) => values
            .into_iter()
            .next()
            .map(Value::into_u64)
            .transpose()
            .map_err(|e| format!("tag {tag:?}: {e}")),
        Some(v) => v.into_u64().map(Some).map_err(|e| format!("tag {tag:?}: {e}")),
    }
}

fn tag_u64_vec(ifd: &mut IfdDecoder<'_>, tag: Tag) -> Result<Option<Vec<u64>>, String> {
    ifd.find_tag(tag)
        .map_err(|e| format!("tag {tag:?}: {e}"))?
        .map(Value::into_u64_vec)
        .transpose()
        .map_err(|e| format!("tag {tag:?}: {e}"))
}

/// Width and height of a directory.
pub fn dimensions(ifd: &mut IfdDecoder<'_>) -> Result<(u64, u64), String> {
    let width = tag_u64(ifd, Tag::ImageWidth)?.ok_or("no ImageWidth tag")?;
    let height = tag_u64(ifd, Tag::ImageLength)?.ok_or("no ImageLength tag")?;
    Ok((width, height))
}

/// NewSubfileType (0 = full-resolution image; bit 0 overview, bit 2 mask).
pub fn subfile_type(ifd: &mut IfdDecoder<'_>) -> Result<u64, String> {
    Ok(tag_u64(ifd, Tag::NewSubfileType)?.unwrap_or(0))
}

impl Layout {
    /// Reads the storage tags of a directory; the caller has checked its size.
    pub fn read<R: Read + Seek>(decoder: &mut Decoder<R>, dir: &tiff::Directory) -> Result<Self, String> {
        let big_endian = matches!(decoder.byte_order(), tiff::tags::ByteOrder::BigEndian);
        let mut ifd = decoder.read_directory_tags(dir);
        let (width, height) = dimensions(&mut ifd)?;
        let samples = tag_u64(&mut ifd, Tag::SamplesPerPixel)?.unwrap_or(1);
        if samples == 0 || samples > MAX_BANDS as u64 {
            return Err(format!("SamplesPerPixel {samples} is not 1..{MAX_BANDS}"));
        }
        let bits = tag_u64_vec(&mut ifd, Tag::BitsPerSample)?.unwrap_or_else(|| vec![1]);
        let formats = tag_u64_vec(&mut ifd, Tag::SampleFormat)?.unwrap_or_else(|| vec![1]);
        let (Some(&b), Some(&f)) = (bits.first(), formats.first()) else {
            return Err("empty BitsPerSample or SampleFormat".into());
        };
        if bits.iter().any(|&x| x != b) || formats.iter().any(|&x| x != f) {
            return Err("bands of different sample types are not supported".into());
        }
        let kind = SampleKind::from_tags(b, f)?;
        let codec = Codec::from_tag(tag_u64(&mut ifd, Tag::Compression)?.unwrap_or(1))?;
        let predictor = tag_u64(&mut ifd, Tag::Predictor)?.unwrap_or(1);
        let predictor = match predictor {
            1 => 1,
            2 if kind != SampleKind::Bit => 2,
            3 if kind.is_float() => 3,
            p => return Err(format!("predictor {p} does not apply to {} samples", kind.name())),
        };
        let planar = match tag_u64(&mut ifd, Tag::PlanarConfiguration)?.unwrap_or(1) {
            1 => false,
            2 => true,
            p => return Err(format!("unknown PlanarConfiguration {p}")),
        };
        let tiled = dir.contains(Tag::TileOffsets);
        let (chunk_width, chunk_height, offsets, byte_counts) = if tiled {
            let tw = tag_u64(&mut ifd, Tag::TileWidth)?.ok_or("tiled image without TileWidth")?;
            let th = tag_u64(&mut ifd, Tag::TileLength)?.ok_or("tiled image without TileLength")?;
            let offsets = tag_u64_vec(&mut ifd, Tag::TileOffsets)?.unwrap_or_default();
            let counts = tag_u64_vec(&mut ifd, Tag::TileByteCounts)?.ok_or("no TileByteCounts tag")?;
            (tw, th, offsets, counts)
        } else {
            let rows = tag_u64(&mut ifd, Tag::RowsPerStrip)?
                .unwrap_or(height)
                .min(height);
            let offsets = tag_u64_vec(&mut ifd, Tag::StripOffsets)?.ok_or("no StripOffsets tag")?;
            let counts = tag_u64_vec(&mut ifd, Tag::StripByteCounts)?.ok_or("no StripByteCounts tag")?;
            (width, rows, offsets, counts)
        };
        if chunk_width == 0 || chunk_height == 0 {
            return Err(format!("chunks of {chunk_width} x {chunk_height} pixels"));
        }
        let size = |n: u64| usize::try_from(n).map_err(|_| format!("{n} does not fit this machine"));
        Ok(Self {
            width: size(width)?,
            height: size(height)?,
            samples_per_pixel: size(samples)?,
            planar,
            kind,
            codec,
            predictor,
            chunk_width: size(chunk_width)?,
            chunk_height: size(chunk_height)?,
            offsets,
            byte_counts,
            big_endian,
        })
    }

    fn samples_per_chunk_pixel(&self) -> usize {
        if self.planar { 1 } else { self.samples_per_pixel }
    }

    /// Bytes of one decoded chunk row (1-bit rows pad to a whole byte).
    fn row_bytes(&self) -> Option<usize> {
        let samples = self.chunk_width.checked_mul(self.samples_per_chunk_pixel())?;
        samples
            .checked_mul(self.kind.bits())?
            .checked_add(7)
            .map(|b| b / 8)
    }

    fn chunks_across(&self) -> usize {
        self.width.div_ceil(self.chunk_width)
    }

    fn chunks_down(&self) -> usize {
        self.height.div_ceil(self.chunk_height)
    }
}

/// Where decoded rows of one band go.
pub trait BandSink {
    /// The image rows `0..rows` (file order) are about to receive data.
    fn grow_to_rows(&mut self, rows: usize) -> Result<(), DemError>;
    /// Words of file row `row`, columns `col..col + words.len()`.
    fn put(&mut self, row: usize, col: usize, words: &[u64]);
}

fn corrupt(message: impl std::fmt::Display) -> DemError {
    DemError::Format(format!("GeoTIFF: {message}"))
}

/// Decodes band `band` (0-based) of the image in `layout` into `sink`.
/// A sparse chunk (offset and byte count 0, as GDAL's SPARSE_OK writes)
/// reads as `sparse_word`.
pub fn decode_band<R: Read + Seek>(
    reader: &mut R,
    file_len: u64,
    layout: &Layout,
    band: usize,
    sparse_word: u64,
    sink: &mut impl BandSink,
) -> Result<(), DemError> {
    let across = layout.chunks_across();
    let down = layout.chunks_down();
    let per_plane = across
        .checked_mul(down)
        .ok_or_else(|| corrupt("too many chunks"))?;
    let plane = if layout.planar { band } else { 0 };
    let first = plane * per_plane;
    let needed = first + per_plane;
    if layout.offsets.len() < needed || layout.byte_counts.len() < needed {
        return Err(corrupt(format!(
            "{} chunk offsets and {} byte counts for {needed} chunks",
            layout.offsets.len(),
            layout.byte_counts.len()
        )));
    }
    let row_bytes = layout
        .row_bytes()
        .ok_or_else(|| corrupt("chunk rows too large"))?;

    // Plausibility before any allocation for pixels: every chunk inside the
    // file, and the data able to hold what the header promises.
    let mut promised: u128 = 0;
    let mut stored: u128 = 0;
    for index in first..needed {
        let (offset, count) = (layout.offsets[index], layout.byte_counts[index]);
        if offset == 0 && count == 0 {
            continue;
        }
        if offset.checked_add(count).is_none_or(|end| end > file_len) {
            return Err(corrupt(format!(
                "chunk {index} ({count} bytes at offset {offset}) lies beyond the end of the {file_len}-byte file; the file is truncated or corrupt"
            )));
        }
        let rows = chunk_rows(layout, (index - first) / across);
        promised += (rows as u128) * (row_bytes as u128);
        stored += u128::from(count);
    }
    let holds = stored * u128::from(layout.codec.max_ratio());
    if promised > holds {
        return Err(corrupt(format!(
            "the header promises {} x {} pixels ({promised} bytes of samples) but the file's {stored} bytes of {} data can hold at most {holds}; the file is truncated or corrupt",
            layout.width,
            layout.height,
            layout.codec.name()
        )));
    }

    let spp = layout.samples_per_chunk_pixel();
    let pick = if layout.planar { 0 } else { band };
    let mut raw: Vec<u8> = Vec::new();
    let mut words: Vec<u64> = Vec::new();
    let mut picked: Vec<u64> = Vec::new();
    for cy in 0..down {
        let rows = chunk_rows(layout, cy);
        let row0 = cy * layout.chunk_height;
        sink.grow_to_rows(row0 + rows)?;
        for cx in 0..across {
            let index = first + cy * across + cx;
            let col0 = cx * layout.chunk_width;
            let cols = layout.chunk_width.min(layout.width - col0);
            let (offset, count) = (layout.offsets[index], layout.byte_counts[index]);
            if offset == 0 && count == 0 {
                picked.clear();
                picked.resize(cols, sparse_word);
                for r in 0..rows {
                    sink.put(row0 + r, col0, &picked);
                }
                continue;
            }
            reader
                .seek(SeekFrom::Start(offset))
                .map_err(|e| corrupt(format!("chunk {index}: {e}")))?;
            let source = BufReader::with_capacity(
                usize::try_from(count).unwrap_or(usize::MAX).clamp(1, 64 * 1024),
                (&mut *reader).take(count),
            );
            let mut stream =
                codec_reader(layout.codec, source).map_err(|e| corrupt(format!("chunk {index}: {e}")))?;
            for r in 0..rows {
                raw.clear();
                let got = (&mut stream)
                    .take(row_bytes as u64)
                    .read_to_end(&mut raw)
                    .map_err(|e| corrupt(format!("{} chunk {index} row {r}: {e}", layout.codec.name())))?;
                if got < row_bytes {
                    return Err(corrupt(format!(
                        "{} chunk {index} ends after {} of its {} rows; the file is truncated or corrupt",
                        layout.codec.name(),
                        r,
                        rows
                    )));
                }
                row_words(layout, spp, &mut raw, &mut words);
                let band_words: &[u64] = if spp == 1 {
                    &words[..cols]
                } else {
                    picked.clear();
                    picked.extend((0..cols).map(|c| words[c * spp + pick]));
                    &picked
                };
                sink.put(row0 + r, col0, band_words);
            }
        }
    }
    Ok(())
}

/// Rows of the chunks in chunk row `cy` that lie inside the image.
fn chunk_rows(layout: &Layout, cy: usize) -> usize {
    layout
        .chunk_height
        .min(layout.height.saturating_sub(cy * layout.chunk_height))
}

/// One decoded chunk row of bytes to sample words: byte order, 1-bit
/// unpacking and the predictor undone.
fn row_words(layout: &Layout, spp: usize, raw: &mut [u8], words: &mut Vec<u64>) {
    let n = layout.chunk_width * spp;
    let bits = layout.kind.bits();
    words.clear();
    if bits == 1 {
        words.extend((0..n).map(|k| u64::from((raw[k / 8] >> (7 - k % 8)) & 1)));
        return;
    }
    let bytes = bits / 8;
    if layout.predictor == 3 {
        // Floating-point predictor (libtiff fpAcc): bytes differenced with a
        // stride of one pixel, then stored as byte planes, most significant
        // byte first, whatever the file's byte order.
        for i in spp..raw.len() {
            raw[i] = raw[i].wrapping_add(raw[i - spp]);
        }
        words.extend((0..n).map(|k| (0..bytes).fold(0u64, |w, b| (w << 8) | u64::from(raw[b * n + k]))));
        return;
    }
    words.extend(raw.chunks_exact(bytes).take(n).map(|s| {
        if layout.big_endian {
            s.iter().fold(0u64, |w, &b| (w << 8) | u64::from(b))
        } else {
            s.iter().rev().fold(0u64, |w, &b| (w << 8) | u64::from(b))
        }
    }));
    if layout.predictor == 2 {
        // Horizontal differencing, per band, wrapping at the sample width.
        let mask = word_mask(bits);
        for i in spp..words.len() {
            words[i] = words[i].wrapping_add(words[i - spp]) & mask;
        }
    }
}

#[cfg(test)]
mod tests;

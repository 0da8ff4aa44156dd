//! GeoTIFF DEM read (MODEL.md section 1), for files as GDAL writes them.
//!
//! - Samples: 8 to 64-bit integers and 16, 32 and 64-bit floats, in strips
//!   or tiles, chunky or planar, either byte order, classic or BigTIFF;
//!   uncompressed, LZW, DEFLATE, PackBits or ZSTD, with predictor 1, 2 or 3.
//! - Elevation `z = (raw * scale + offset) * unit`, with GDAL's per-band
//!   scale and offset; raw samples equal to GDAL_NODATA (compared in the
//!   sample's own type) and cells under a zero of GDAL's internal mask are
//!   no data (NaN).
//! - The grid comes from ModelPixelScale + ModelTiepoint or from
//!   ModelTransformation, north-up or south-up (see [`georef`]); the cell
//!   size and origin are converted from the CRS's unit to metres.
//! - Vertical unit, first that applies: the band's GDAL unit type, the
//!   VerticalUnitsGeoKey, the projected CRS's linear unit (the convention of
//!   `gdaldem`, which takes z in the unit of x and y), else metres.

mod chunks;
mod gdal;
mod georef;

use super::{Dem, DemError, MAX_CELLS, SpatialReference};
use chunks::{BandSink, Layout, SampleKind};
use georef::{Crs, GeoKeys, GeoTags, Unit};
use std::io::{Read, Seek, SeekFrom};
use tiff::decoder::Decoder;
use tiff::decoder::ifd::Value;
use tiff::tags::{IfdPointer, Tag};

/// What the caller can add to a GeoTIFF.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GeoTiffOptions {
    /// Cell size of a file without georeferencing; must agree with a file
    /// that has one.
    pub resolution_m: Option<f64>,
    /// 1-based band of a multi-band file (GDAL numbering).
    pub band: Option<usize>,
}

const GDAL_METADATA: u16 = 42112;
/// Directories walked looking for the mask (a COG has a few per level).
const MAX_DIRECTORIES: usize = 1024;

fn format_err(e: impl std::fmt::Display) -> DemError {
    DemError::Format(format!("GeoTIFF: {e}"))
}

fn tiff_err(e: tiff::TiffError) -> DemError {
    match e {
        tiff::TiffError::LimitsExceeded => {
            format_err("a tag holds more than 1 MiB of values (too many strips or tiles?)")
        }
        e => format_err(e),
    }
}

/// Reads band 1 of a single-band GeoTIFF as a DEM (see the module doc).
///
/// ```rust
/// use slipnav::terrain::read_geotiff;
/// use std::io::{BufReader, Cursor};
///
/// // A 40 x 40 crater at 0.1 m written by GDAL in UTM zone 33N.
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/gdal/f32_utm.tif");
/// let dem = read_geotiff(BufReader::new(std::fs::File::open(path)?), None)?;
/// assert_eq!((dem.rows(), dem.cols()), (40, 40));
/// assert!((dem.resolution_m() - 0.1).abs() < 1e-12);
/// assert!(dem.spatial_reference().is_some_and(|r| r.crs.contains("32633")));
/// // Bytes that are not a TIFF are refused.
/// assert!(read_geotiff(Cursor::new(b"not a tiff".to_vec()), None).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_geotiff<R: Read + Seek>(reader: R, resolution_m: Option<f64>) -> Result<Dem, DemError> {
    read_geotiff_with(
        reader,
        &GeoTiffOptions {
            resolution_m,
            band: None,
        },
    )
}

/// Reads one band of a GeoTIFF as a DEM (see the module doc).
///
/// ```rust
/// use slipnav::terrain::{GeoTiffOptions, read_geotiff_with};
/// use std::fs::File;
///
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/gdal/two_band_planar.tif");
/// let band = |band| read_geotiff_with(File::open(path)?, &GeoTiffOptions { band, ..Default::default() })
///     .map_err(Box::<dyn std::error::Error>::from);
/// let second = band(Some(2))?;
/// assert_eq!((second.rows(), second.cols()), (40, 40));
/// // Without a band, a file of two is refused, and so is a band it does not have.
/// assert!(band(None).is_err());
/// assert!(band(Some(3)).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_geotiff_with<R: Read + Seek>(mut reader: R, options: &GeoTiffOptions) -> Result<Dem, DemError> {
    let file_len = reader.seek(SeekFrom::End(0)).map_err(format_err)?;
    reader.seek(SeekFrom::Start(0)).map_err(format_err)?;
    let mut decoder = Decoder::new(reader).map_err(tiff_err)?;
    let directories = directories(&mut decoder)?;
    let main = directories.first().ok_or_else(|| format_err("no image"))?;

    let (width, height) = chunks::dimensions(&mut decoder.read_directory_tags(main)).map_err(format_err)?;
    let cells = width.saturating_mul(height);
    let (cols, rows) = (
        usize::try_from(width).unwrap_or(usize::MAX),
        usize::try_from(height).unwrap_or(usize::MAX),
    );
    if rows < 2 || cols < 2 {
        return Err(DemError::TooSmall { rows, cols });
    }
    if cells > MAX_CELLS as u64 {
        return Err(DemError::TooLarge {
            rows,
            cols,
            limit: MAX_CELLS,
        });
    }
    let layout = Layout::read(&mut decoder, main).map_err(format_err)?;
    let band = choose_band(&layout, options.band)?;

    let tags = read_tags(&mut decoder, main)?;
    let crs = georef::crs(&tags.keys).map_err(format_err)?;
    let placement = georef::placement(
        &tags.geo,
        &tags.keys,
        &crs.horizontal,
        (cols, rows),
        options.resolution_m,
    )
    .map_err(format_err)?;
    let meta = match &tags.gdal_metadata {
        Some(xml) => gdal::band_metadata(xml, band).map_err(format_err)?,
        None => gdal::BandMetadata::default(),
    };
    let (vertical, vertical_rule) = vertical_unit(meta.unit.as_deref(), &crs)?;
    let nodata = match &tags.nodata {
        Some(text) => nodata_in_type(layout.kind, text).map_err(format_err)?,
        None => NoData::None,
    };
    let convert = Converter {
        kind: layout.kind,
        nodata,
        scale: meta.scale.unwrap_or(1.0),
        offset: meta.offset.unwrap_or(0.0),
        metres: vertical.metres,
    };

    let mut sink = ElevationSink {
        cols,
        values: Vec::new(),
        convert: &convert,
    };
    let sparse_word = nodata.word().unwrap_or(0);
    chunks::decode_band(decoder.inner(), file_len, &layout, band, sparse_word, &mut sink)?;
    let mut values = sink.values;
    if values.len() != rows * cols {
        return Err(format_err("the image has fewer rows than it declares"));
    }

    if let Some(mask_dir) = find_mask(&mut decoder, &directories[1..], (width, height))? {
        let mask = Layout::read(&mut decoder, mask_dir).map_err(|e| format_err(format!("mask: {e}")))?;
        if !matches!(mask.kind, SampleKind::Bit | SampleKind::U8) {
            return Err(format_err(format!(
                "mask of {} samples (want 1 or 8 bits)",
                mask.kind.name()
            )));
        }
        let mut mask_sink = MaskSink {
            cols,
            rows,
            values: &mut values,
        };
        chunks::decode_band(decoder.inner(), file_len, &mask, 0, 0, &mut mask_sink)
            .map_err(|e| format_err(format!("mask: {e}")))?;
    }

    orient(&mut values, cols, placement.flip_rows, placement.flip_cols);
    let reference = SpatialReference {
        crs: crs.label.clone(),
        horizontal_unit: if crs.horizontal_assumed {
            format!("{} (assumed)", crs.horizontal.name)
        } else {
            crs.horizontal.name.clone()
        },
        vertical_unit: format!("{} ({vertical_rule})", vertical.name),
    };
    Ok(Dem::new(rows, cols, placement.resolution_m, values)?
        .with_origin(placement.origin_m)
        .with_spatial_reference(reference))
}

/// Every image directory, in file order, cycles and runaway chains cut.
fn directories<R: Read + Seek>(decoder: &mut Decoder<R>) -> Result<Vec<tiff::Directory>, DemError> {
    let mut next: Option<IfdPointer> = decoder.ifd_pointer();
    let mut seen: Vec<u64> = Vec::new();
    let mut out = Vec::new();
    while let Some(pointer) = next {
        if seen.contains(&pointer.0) || out.len() >= MAX_DIRECTORIES || pointer.0 == 0 {
            break;
        }
        seen.push(pointer.0);
        let dir = decoder
            .read_directory(pointer)
            .map_err(|e| format_err(format!("image directory {}: {e}", out.len())))?;
        next = dir.next();
        out.push(dir);
    }
    Ok(out)
}

/// GDAL's internal mask of the full-resolution image: NewSubfileType with
/// the mask bit and not the reduced-resolution bit, and the same size.
fn find_mask<'d, R: Read + Seek>(
    decoder: &mut Decoder<R>,
    rest: &'d [tiff::Directory],
    size: (u64, u64),
) -> Result<Option<&'d tiff::Directory>, DemError> {
    for dir in rest {
        let mut ifd = decoder.read_directory_tags(dir);
        let kind = chunks::subfile_type(&mut ifd).map_err(format_err)?;
        if kind & 4 != 0 && kind & 1 == 0 && chunks::dimensions(&mut ifd).map_err(format_err)? == size {
            return Ok(Some(dir));
        }
    }
    Ok(None)
}

fn choose_band(layout: &Layout, band: Option<usize>) -> Result<usize, DemError> {
    let bands = layout.samples_per_pixel;
    let arrangement = if layout.planar {
        "band-interleaved"
    } else {
        "pixel-interleaved"
    };
    match band {
        None if bands == 1 => Ok(0),
        None => Err(format_err(format!(
            "the file has {bands} bands ({arrangement}); choose one with --band N (1..{bands})"
        ))),
        Some(n) if (1..=bands).contains(&n) => Ok(n - 1),
        Some(n) => Err(format_err(format!(
            "--band {n} but the file has {bands} band{}",
            if bands == 1 { "" } else { "s" }
        ))),
    }
}

/// The image directory's georeferencing and GDAL tags.
struct Tags {
    geo: GeoTags,
    keys: GeoKeys,
    gdal_metadata: Option<String>,
    nodata: Option<String>,
}

fn read_tags<R: Read + Seek>(decoder: &mut Decoder<R>, dir: &tiff::Directory) -> Result<Tags, DemError> {
    let mut ifd = decoder.read_directory_tags(dir);
    let mut doubles = |tag: Tag| -> Result<Option<Vec<f64>>, DemError> {
        ifd.find_tag(tag)
            .map_err(tiff_err)?
            .map(Value::into_f64_vec)
            .transpose()
            .map_err(|e| format_err(format!("tag {tag:?}: {e}")))
    };
    let geo = GeoTags {
        pixel_scale: doubles(Tag::ModelPixelScaleTag)?,
        tiepoint: doubles(Tag::ModelTiepointTag)?,
        transformation: doubles(Tag::ModelTransformationTag)?,
    };
    let double_params = doubles(Tag::GeoDoubleParamsTag)?.unwrap_or_default();
    let mut text = |tag: Tag| -> Result<Option<String>, DemError> {
        match ifd.find_tag(tag).map_err(tiff_err)? {
            None => Ok(None),
            Some(Value::Ascii(s)) => Ok(Some(s)),
            Some(v) => v
                .into_string()
                .map(Some)
                .map_err(|e| format_err(format!("tag {tag:?}: {e}"))),
        }
    };
    let ascii_params = text(Tag::GeoAsciiParamsTag)?.unwrap_or_default();
    let gdal_metadata = text(Tag::Unknown(GDAL_METADATA))?;
    let nodata = text(Tag::GdalNodata)?;
    let directory = ifd
        .find_tag(Tag::GeoKeyDirectoryTag)
        .map_err(tiff_err)?
        .map(Value::into_u64_vec)
        .transpose()
        .map_err(|e| format_err(format!("GeoKey directory: {e}")))?
        .unwrap_or_default();
    let keys = GeoKeys::parse(&directory, &double_params, &ascii_params).map_err(format_err)?;
    Ok(Tags {
        geo,
        keys,
        gdal_metadata,
        nodata,
    })
}

/// The unit of the elevations and the rule that chose it (module doc).
fn vertical_unit(band_unit: Option<&str>, crs: &Crs) -> Result<(Unit, String), DemError> {
    if let Some(name) = band_unit {
        let unit = georef::unit_from_name(name).ok_or_else(|| {
            format_err(format!(
                "band unit '{name}' is not a length slipnav knows (want m, cm, mm, ft or US survey foot)"
            ))
        })?;
        return Ok((unit, "GDAL band unit".into()));
    }
    if let Some(vertical) = &crs.vertical {
        return Ok(vertical.clone());
    }
    if crs.projected && !crs.horizontal_assumed {
        return Ok((crs.horizontal.clone(), "unit of the projected CRS".into()));
    }
    Ok((Unit::metre(), "assumed".into()))
}

/// GDAL_NODATA in the sample's own type.
#[derive(Debug, Clone, Copy, PartialEq)]
enum NoData {
    None,
    /// An integer sample's exact bit pattern.
    Word(u64),
    /// A float sample's value (rounded to the sample type).
    Float {
        value: f64,
        word: u64,
    },
}

impl NoData {
    fn word(self) -> Option<u64> {
        match self {
            Self::None => None,
            Self::Word(w) | Self::Float { word: w, .. } => Some(w),
        }
    }
}

fn nodata_in_type(kind: SampleKind, text: &str) -> Result<NoData, String> {
    let trimmed = text.trim().trim_end_matches('\0').trim();
    if kind.is_float() {
        let nd = gdal::parse_nodata(trimmed)?;
        let (value, word) = match kind {
            SampleKind::F16 => {
                let h = half::f16::from_f64(nd);
                (h.to_f64(), u64::from(h.to_bits()))
            }
            SampleKind::F32 => {
                // Rounding to the sample type is the point: 0.001 in f32.
                let f = nd as f32;
                (f64::from(f), u64::from(f.to_bits()))
            }
            _ => (nd, nd.to_bits()),
        };
        return Ok(NoData::Float { value, word });
    }
    // Integers: exact, also beyond f64's 53 bits; a value the type cannot
    // hold matches no sample (as in GDAL).
    let integer = match trimmed.parse::<i128>() {
        Ok(n) => Some(n),
        Err(_) => {
            let v = gdal::parse_nodata(trimmed)?;
            (v.fract() == 0.0 && v.abs() < 1e30).then_some(v as i128)
        }
    };
    Ok(integer
        .and_then(|n| kind.integer_word(n))
        .map_or(NoData::None, NoData::Word))
}

/// Raw sample word to metres (module doc).
struct Converter {
    kind: SampleKind,
    nodata: NoData,
    scale: f64,
    offset: f64,
    metres: f64,
}

impl Converter {
    #[inline]
    fn elevation_m(&self, word: u64) -> f32 {
        let value = self.kind.value(word);
        let missing = match self.nodata {
            NoData::None => false,
            NoData::Word(w) => word == w,
            NoData::Float { value: nd, .. } => value == nd,
        };
        let z = (value * self.scale + self.offset) * self.metres;
        if missing || !z.is_finite() {
            f32::NAN
        } else {
            // Elevations are stored as f32 (the grid's type).
            z as f32
        }
    }
}

/// Elevations in file order, grown a chunk row at a time.
struct ElevationSink<'a> {
    cols: usize,
    values: Vec<f32>,
    convert: &'a Converter,
}

impl BandSink for ElevationSink<'_> {
    fn grow_to_rows(&mut self, rows: usize) -> Result<(), DemError> {
        let cells = rows.saturating_mul(self.cols);
        if let Some(more) = cells.checked_sub(self.values.len()).filter(|&m| m > 0) {
            self.values.try_reserve_exact(more).map_err(|_| {
                format_err(format!(
                    "cannot allocate {} MiB for {rows} x {} cells",
                    cells.saturating_mul(4) >> 20,
                    self.cols
                ))
            })?;
            self.values.resize(cells, f32::NAN);
        }
        Ok(())
    }

    fn put(&mut self, row: usize, col: usize, words: &[u64]) {
        let start = row * self.cols + col;
        if let Some(cells) = self.values.get_mut(start..start + words.len()) {
            for (cell, &word) in cells.iter_mut().zip(words) {
                *cell = self.convert.elevation_m(word);
            }
        }
    }
}

/// Marks cells under a zero of the mask as no data.
struct MaskSink<'a> {
    cols: usize,
    rows: usize,
    values: &'a mut Vec<f32>,
}

impl BandSink for MaskSink<'_> {
    fn grow_to_rows(&mut self, rows: usize) -> Result<(), DemError> {
        if rows > self.rows {
            return Err(format_err("mask larger than the image"));
        }
        Ok(())
    }

    fn put(&mut self, row: usize, col: usize, words: &[u64]) {
        let start = row * self.cols + col;
        if let Some(cells) = self.values.get_mut(start..start + words.len()) {
            for (cell, &word) in cells.iter_mut().zip(words) {
                if word == 0 {
                    *cell = f32::NAN;
                }
            }
        }
    }
}

/// File order to grid order (row 0 south, col 0 west), in place.
fn orient(values: &mut [f32], cols: usize, flip_rows: bool, flip_cols: bool) {
    if flip_rows {
        let rows = values.len() / cols;
        for r in 0..rows / 2 {
            let (top, bottom) = values.split_at_mut((rows - 1 - r) * cols);
            top[r * cols..(r + 1) * cols].swap_with_slice(&mut bottom[..cols]);
        }
    }
    if flip_cols {
        for row in values.chunks_exact_mut(cols) {
            row.reverse();
        }
    }
}

#[cfg(test)]
mod tests;

//! GeoTIFF georeferencing (OGC GeoTIFF 1.1): where the raster sits
//! (ModelPixelScale + ModelTiepoint, or ModelTransformation), which way its
//! rows run, and the units of its CRS (GeoKeys).
//!
//! The raster-to-model transform is `x = a i + b j + tx`, `y = c i + d j + ty`
//! for pixel column `i`, row `j`. slipnav's grid has row 0 south and col 0
//! west (MODEL.md section 1), so `d < 0` (north-up, the usual case) flips the
//! rows, `d > 0` (south-up) keeps them, and `a < 0` flips the columns. A
//! rotation or shear (`b`, `c` not 0) has no such grid and is refused.

/// A linear unit and its length in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    pub name: String,
    pub metres: f64,
}

impl Unit {
    pub fn metre() -> Self {
        Self {
            name: "metre".into(),
            metres: 1.0,
        }
    }
}

const US_SURVEY_FOOT_M: f64 = 1200.0 / 3937.0;

/// EPSG unit-of-measure codes GeoTIFF uses for lengths.
pub fn unit_from_epsg(code: u16) -> Option<Unit> {
    let (name, metres) = match code {
        9001 => ("metre", 1.0),
        9002 => ("foot", 0.3048),
        9003 => ("US survey foot", US_SURVEY_FOOT_M),
        9036 => ("kilometre", 1000.0),
        _ => return None,
    };
    Some(Unit {
        name: name.into(),
        metres,
    })
}

/// Unit names as GDAL band unit types (`SetUnitType`) spell them.
pub fn unit_from_name(text: &str) -> Option<Unit> {
    let key = text.trim().to_ascii_lowercase().replace(['_', '-'], " ");
    let (name, metres) = match key.as_str() {
        "m" | "metre" | "meter" | "metres" | "meters" => ("metre", 1.0),
        "cm" | "centimetre" | "centimeter" | "centimetres" | "centimeters" => ("centimetre", 0.01),
        "mm" | "millimetre" | "millimeter" | "millimetres" | "millimeters" => ("millimetre", 0.001),
        "km" | "kilometre" | "kilometer" => ("kilometre", 1000.0),
        "ft" | "foot" | "feet" | "international foot" => ("foot", 0.3048),
        "us survey foot" | "us survey feet" | "ftus" | "us ft" | "foot us" | "us foot" => {
            ("US survey foot", US_SURVEY_FOOT_M)
        }
        _ => return None,
    };
    Some(Unit {
        name: name.into(),
        metres,
    })
}

/// One GeoKey value.
#[derive(Debug, Clone, PartialEq)]
enum KeyValue {
    Short(u16),
    Doubles(Vec<f64>),
    Ascii(String),
}

/// The GeoKey directory with its double and ASCII parameters resolved.
#[derive(Debug, Clone, Default)]
pub struct GeoKeys {
    keys: Vec<(u16, KeyValue)>,
}

const GT_MODEL_TYPE: u16 = 1024;
const GT_RASTER_TYPE: u16 = 1025;
const GT_CITATION: u16 = 1026;
const GEOGRAPHIC_TYPE: u16 = 2048;
const GEOG_CITATION: u16 = 2049;
const PROJECTED_CS_TYPE: u16 = 3072;
const PCS_CITATION: u16 = 3073;
const PROJ_LINEAR_UNITS: u16 = 3076;
const PROJ_LINEAR_UNIT_SIZE: u16 = 3077;
const VERTICAL_CS_TYPE: u16 = 4096;
const VERTICAL_UNITS: u16 = 4099;
const USER_DEFINED: u16 = 32767;

impl GeoKeys {
    /// Parses GeoKeyDirectoryTag (34735) with GeoDoubleParams (34736) and
    /// GeoAsciiParams (34737).
    pub fn parse(directory: &[u64], doubles: &[f64], ascii: &str) -> Result<Self, String> {
        let short = |i: usize| -> Result<u16, String> {
            let v = directory.get(i).copied().ok_or("GeoKey directory is truncated")?;
            u16::try_from(v).map_err(|_| format!("GeoKey directory value {v} is not a SHORT"))
        };
        if directory.is_empty() {
            return Ok(Self::default());
        }
        let count = usize::from(short(3)?);
        let mut keys = Vec::with_capacity(count.min(directory.len() / 4));
        for k in 0..count {
            let at = 4 + 4 * k;
            let (id, location, n, value) = (short(at)?, short(at + 1)?, short(at + 2)?, short(at + 3)?);
            let (n, value) = (usize::from(n), usize::from(value));
            let parsed = match location {
                0 => KeyValue::Short(value as u16),
                34736 => KeyValue::Doubles(
                    doubles
                        .get(value..value + n)
                        .ok_or_else(|| format!("GeoKey {id} points outside GeoDoubleParams"))?
                        .to_vec(),
                ),
                34737 => {
                    let text = ascii
                        .get(value..value + n)
                        .ok_or_else(|| format!("GeoKey {id} points outside GeoAsciiParams"))?;
                    KeyValue::Ascii(text.trim_end_matches(['|', '\0']).to_string())
                }
                // Keys stored elsewhere are not ones this reader uses.
                _ => continue,
            };
            keys.push((id, parsed));
        }
        Ok(Self { keys })
    }

    fn get(&self, id: u16) -> Option<&KeyValue> {
        self.keys.iter().find(|(k, _)| *k == id).map(|(_, v)| v)
    }

    fn short(&self, id: u16) -> Option<u16> {
        match self.get(id) {
            Some(KeyValue::Short(v)) => Some(*v),
            _ => None,
        }
    }

    fn double(&self, id: u16) -> Option<f64> {
        match self.get(id) {
            Some(KeyValue::Doubles(v)) => v.first().copied(),
            _ => None,
        }
    }

    fn ascii(&self, id: u16) -> Option<&str> {
        match self.get(id) {
            Some(KeyValue::Ascii(v)) => Some(v.as_str()),
            _ => None,
        }
    }

    /// GTRasterTypeGeoKey = PixelIsPoint: the tiepoint is a pixel centre.
    pub fn pixel_is_point(&self) -> bool {
        self.short(GT_RASTER_TYPE) == Some(2)
    }

    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }
}

/// The CRS of a file as slipnav uses it.
#[derive(Debug, Clone, PartialEq)]
pub struct Crs {
    /// `EPSG:2227`, `EPSG:2227+5703`, `user-defined (name)` or `none`.
    pub label: String,
    /// Unit of the cell size and origin.
    pub horizontal: Unit,
    /// True when no key gave the horizontal unit and metres are assumed.
    pub horizontal_assumed: bool,
    /// The elevations' unit the GeoKeys give, if any, and which key.
    pub vertical: Option<(Unit, String)>,
    /// Whether the file names a projected CRS (its unit then also applies
    /// to elevations that no other key describes).
    pub projected: bool,
}

fn code_label(code: Option<u16>, citation: Option<&str>) -> Option<String> {
    match code {
        Some(USER_DEFINED) | None => citation.map(|c| format!("user-defined ({c})")),
        Some(c) => Some(format!("EPSG:{c}")),
    }
}

/// Vertical CRSs in metres that GDAL names by code alone (NAVD88, EGM96,
/// EGM2008, MSL, ODN, DHHN92, DHHN2016, AHD, CGVD2013, Baltic 1977).
const METRIC_VERTICAL_CRS: [u16; 10] = [5703, 5773, 3855, 5714, 5701, 5783, 7837, 5711, 6647, 5705];

/// Projected CRS families in metres: WGS 84 UTM and UPS, ETRS89 UTM,
/// NAD83 UTM, Web Mercator, ETRS89 LAEA, Lambert-93, British National Grid,
/// NAD83 Conus Albers.
fn is_metric_projected(code: u16) -> bool {
    matches!(code, 32601..=32661 | 32701..=32761 | 25828..=25838 | 26901..=26923 | 3857 | 3035 | 2154 | 27700 | 5070)
}

/// EPSG names carry a unit suffix when it is not the metre: `(ftUS)`, `(ft)`.
fn unit_from_crs_name(name: &str) -> Option<Unit> {
    let open = name.trim_end().strip_suffix(')')?.rfind('(')?;
    let suffix = &name.trim_end()[open + 1..name.trim_end().len() - 1];
    unit_from_name(suffix)
}

fn unit_not_in_file(what: &str) -> String {
    format!(
        "the unit of {what} is not in the file (GeoTIFF 1.1 leaves it to the EPSG database, which slipnav does not carry); rewrite the file with GeoTIFF 1.0 keys: gdal_translate -co GEOTIFF_VERSION=1.0 in.tif out.tif"
    )
}

/// Reads the CRS and its units; refuses a geographic or geocentric CRS,
/// whose cell sizes are angles, not lengths.
pub fn crs(keys: &GeoKeys) -> Result<Crs, String> {
    let model = keys.short(GT_MODEL_TYPE);
    let projected_code = keys.short(PROJECTED_CS_TYPE);
    let geographic_code = keys.short(GEOGRAPHIC_TYPE);
    let citation = keys.ascii(PCS_CITATION).or_else(|| keys.ascii(GT_CITATION));
    let vertical_code = keys.short(VERTICAL_CS_TYPE).filter(|&v| v != USER_DEFINED);
    // A compound CRS's citation reads "horizontal name + vertical name".
    let (horizontal_name, vertical_name) = match citation {
        Some(c) => match c.split_once(" + ") {
            Some((h, v)) => (Some(h), Some(v)),
            None => (Some(c), None),
        },
        None => (None, None),
    };
    let vertical = match (keys.short(VERTICAL_UNITS), vertical_code) {
        (Some(code), _) => Some((
            unit_from_epsg(code).ok_or_else(|| {
                format!("vertical unit EPSG:{code} is not supported (want metre 9001, foot 9002 or US survey foot 9003)")
            })?,
            "VerticalUnitsGeoKey".to_string(),
        )),
        (None, Some(code)) => Some((
            vertical_name
                .and_then(unit_from_crs_name)
                .or_else(|| METRIC_VERTICAL_CRS.contains(&code).then(Unit::metre))
                .ok_or_else(|| unit_not_in_file(&format!("vertical CRS EPSG:{code}")))?,
            format!("vertical CRS EPSG:{code}"),
        )),
        (None, None) => None,
    };
    let geographic =
        model == Some(2) || (model.is_none() && projected_code.is_none() && geographic_code.is_some());
    if geographic || model == Some(3) {
        let label = code_label(geographic_code, keys.ascii(GEOG_CITATION).or(citation))
            .unwrap_or_else(|| "unnamed".into());
        let kind = if geographic { "geographic" } else { "geocentric" };
        return Err(format!(
            "the CRS is {kind} ({label}): its cell sizes are degrees, not metres; reproject to a metric CRS first, for example UTM: gdalwarp -t_srs EPSG:326NN in.tif out.tif (NN = the UTM zone)"
        ));
    }
    if model.is_none() && projected_code.is_none() {
        return Ok(Crs {
            label: match (keys.is_empty(), citation) {
                (false, Some(c)) => format!("user-defined ({c})"),
                _ => "none".into(),
            },
            horizontal: Unit::metre(),
            horizontal_assumed: true,
            vertical,
            projected: false,
        });
    }
    let mut label = code_label(projected_code, citation).unwrap_or_else(|| "user-defined".into());
    if let Some(v) = vertical_code {
        label.push_str(&format!("+{v}"));
    }
    let (horizontal, horizontal_assumed) = match keys.short(PROJ_LINEAR_UNITS) {
        Some(USER_DEFINED) => {
            let metres = keys
                .double(PROJ_LINEAR_UNIT_SIZE)
                .filter(|m| m.is_finite() && *m > 0.0)
                .ok_or("user-defined linear unit without a valid ProjLinearUnitSizeGeoKey")?;
            (
                Unit {
                    name: format!("user-defined unit of {metres} m"),
                    metres,
                },
                false,
            )
        }
        Some(code) => (
            unit_from_epsg(code).ok_or_else(|| {
                format!(
                    "linear unit EPSG:{code} of {label} is not supported (want metre, foot or US survey foot); reproject to a metric CRS first"
                )
            })?,
            false,
        ),
        None => match projected_code {
            // GeoTIFF 1.1 (GDAL's choice for compound CRSs) leaves the unit
            // to the EPSG database: use the name's unit suffix, or the
            // families known to be metric, and refuse the rest.
            Some(code) => (
                horizontal_name
                    .and_then(unit_from_crs_name)
                    .or_else(|| is_metric_projected(code).then(Unit::metre))
                    .ok_or_else(|| unit_not_in_file(&format!("EPSG:{code}")))?,
                false,
            ),
            None => (Unit::metre(), true),
        },
    };
    Ok(Crs {
        label,
        horizontal,
        horizontal_assumed,
        vertical,
        projected: true,
    })
}

/// The raster's grid in slipnav's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    pub resolution_m: f64,
    /// File row 0 is the northernmost (north-up): the rows are flipped.
    pub flip_rows: bool,
    /// File column 0 is the easternmost: the columns are flipped.
    pub flip_cols: bool,
    /// Centre of grid cell (0, 0) in the CRS, converted to metres.
    pub origin_m: [f64; 2],
}

/// The georeferencing tags of the image directory.
#[derive(Debug, Clone, Default)]
pub struct GeoTags {
    pub pixel_scale: Option<Vec<f64>>,
    pub tiepoint: Option<Vec<f64>>,
    pub transformation: Option<Vec<f64>>,
}

/// Places the raster; without georeferencing the cell size must be given.
pub fn placement(
    tags: &GeoTags,
    keys: &GeoKeys,
    unit: &Unit,
    (cols, rows): (usize, usize),
    given_resolution_m: Option<f64>,
) -> Result<Placement, String> {
    // [a, b, tx, c, d, ty]
    let affine = if let Some(m) = tags.transformation.as_deref().filter(|m| m.len() >= 8) {
        Some([m[0], m[1], m[3], m[4], m[5], m[7]])
    } else if let Some(s) = tags.pixel_scale.as_deref().filter(|s| s.len() >= 2) {
        let (a, d) = (s[0], -s[1]);
        let (tx, ty) = match tags.tiepoint.as_deref() {
            Some([i, j, _, x, y, ..]) => (x - i * a, y - j * d),
            _ => (0.0, 0.0),
        };
        Some([a, 0.0, tx, 0.0, d, ty])
    } else {
        None
    };
    let Some([a, b, tx, c, d, ty]) = affine else {
        let Some(res) = given_resolution_m else {
            return Err(
                "no pixel size (ModelPixelScaleTag or ModelTransformationTag); give the cell size with --resolution-m"
                    .into(),
            );
        };
        // A bare TIFF runs north to south like an ASCII grid.
        return Ok(Placement {
            resolution_m: res,
            flip_rows: true,
            flip_cols: false,
            origin_m: [0.0, 0.0],
        });
    };
    if ![a, b, tx, c, d, ty].iter().all(|v| v.is_finite()) || a == 0.0 || d == 0.0 {
        return Err(format!("degenerate pixel size {a} x {d}"));
    }
    let size = a.abs().max(d.abs());
    if b.abs() > 1e-9 * size || c.abs() > 1e-9 * size {
        return Err(format!(
            "the grid is rotated or sheared (transform [{a} {b}; {c} {d}]); warp it to a north-up grid first, e.g. gdalwarp in.tif out.tif"
        ));
    }
    if (a.abs() - d.abs()).abs() > 1e-9 * size {
        return Err(format!(
            "cells are not square (pixel size {} x {}); resample first, e.g. gdalwarp -tr {} {} in.tif out.tif",
            a.abs(),
            d.abs(),
            a.abs(),
            a.abs()
        ));
    }
    let resolution_m = a.abs() * unit.metres;
    if let Some(r) = given_resolution_m.filter(|r| (r - resolution_m).abs() > 1e-9 * resolution_m) {
        return Err(format!(
            "--resolution-m {r} contradicts the file's cell size {resolution_m} m; leave it out"
        ));
    }
    let half = if keys.pixel_is_point() { 0.0 } else { 0.5 };
    let i0 = if a < 0.0 { cols - 1 } else { 0 } as f64;
    let j0 = if d < 0.0 { rows - 1 } else { 0 } as f64;
    let origin = [tx + a * (i0 + half), ty + d * (j0 + half)];
    Ok(Placement {
        resolution_m,
        flip_rows: d < 0.0,
        flip_cols: a < 0.0,
        origin_m: origin.map(|v| v * unit.metres),
    })
}

#[cfg(test)]
mod tests;

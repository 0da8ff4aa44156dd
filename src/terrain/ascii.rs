//! ESRI ASCII grid (`.asc`) read and write (MODEL.md section 1).
//!
//! Files store the northernmost row first; the grid keeps row 0 south, so
//! file row 0 becomes grid row `rows-1`. `NODATA_value` cells become NaN.

use super::{Dem, DemError, SpatialReference};
use std::fmt::Write as _;

/// Value written for NaN cells.
const NODATA_WRITTEN: f32 = -9999.0;

fn parse_err(line: usize, message: impl Into<String>) -> DemError {
    DemError::Parse {
        line,
        message: message.into(),
    }
}

/// A number as ESRI and GDAL write it, with a decimal comma named as such.
fn parse_number(word: &str, what: impl Fn() -> String) -> Result<f64, String> {
    word.parse::<f64>().map_err(|_| {
        if word.contains(',') && word.replace(',', ".").parse::<f64>().is_ok() {
            format!(
                "{} '{word}' has a decimal comma; write a decimal point ({})",
                what(),
                word.replace(',', ".")
            )
        } else {
            format!("{} '{word}' is not a number", what())
        }
    })
}

/// Parses an ESRI ASCII grid from text (a UTF-8 byte-order mark allowed).
///
/// ```rust
/// use slipnav::terrain::read_ascii_grid;
///
/// // The file lists the northernmost row first; the DEM's row 0 is the southern one.
/// let text = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 0.5\n\
///             NODATA_value -9999\n1 2 3\n4 5 -9999\n";
/// let dem = read_ascii_grid(text)?;
/// assert_eq!((dem.rows(), dem.cols(), dem.resolution_m()), (2, 3, 0.5));
/// assert_eq!(dem.get(1, 0), Some(1.0));
/// assert_eq!(dem.get(0, 0), Some(4.0));
/// assert!(!dem.is_valid_cell(0, 2), "no-data reads as NaN");
/// // A grid without its size is refused.
/// assert!(read_ascii_grid("cellsize 0.5\n1 2\n3 4\n").is_err());
/// # Ok::<(), slipnav::terrain::DemError>(())
/// ```
pub fn read_ascii_grid(text: &str) -> Result<Dem, DemError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut ncols: Option<usize> = None;
    let mut nrows: Option<usize> = None;
    let mut cellsize: Option<f64> = None;
    let (mut dx, mut dy): (Option<f64>, Option<f64>) = (None, None);
    let mut xll = 0.0;
    let mut yll = 0.0;
    // Corner or centre registration, per axis (a file may mix them).
    let (mut x_centre, mut y_centre) = (false, false);
    let mut nodata: Option<f64> = None;
    let mut lines = text.lines().enumerate().peekable();

    // Header: keyword-value lines until the first line that starts with a number.
    while let Some(&(index, line)) = lines.peek() {
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else {
            lines.next();
            continue;
        };
        let numeric = key.starts_with(|c: char| c.is_ascii_digit() || matches!(c, '-' | '+' | '.'));
        if numeric || key.eq_ignore_ascii_case("nan") {
            break;
        }
        let line_no = index + 1;
        let value = words
            .next()
            .ok_or_else(|| parse_err(line_no, format!("header key '{key}' has no value")))?;
        let number =
            parse_number(value, || format!("header '{key}' value")).map_err(|m| parse_err(line_no, m))?;
        let whole = |n: f64| -> Result<usize, DemError> {
            if n.fract() == 0.0 && n >= 1.0 {
                // Beyond usize the size cap refuses it with the numbers.
                Ok(if n >= usize::MAX as f64 {
                    usize::MAX
                } else {
                    n as usize
                })
            } else {
                Err(parse_err(
                    line_no,
                    format!("header '{key}' must be a positive whole number, got {value}"),
                ))
            }
        };
        match key.to_ascii_lowercase().as_str() {
            "ncols" => ncols = Some(whole(number)?),
            "nrows" => nrows = Some(whole(number)?),
            "cellsize" => cellsize = Some(number),
            "dx" => dx = Some(number),
            "dy" => dy = Some(number),
            "xllcorner" => (xll, x_centre) = (number, false),
            "yllcorner" => (yll, y_centre) = (number, false),
            "xllcenter" | "xllcentre" => (xll, x_centre) = (number, true),
            "yllcenter" | "yllcentre" => (yll, y_centre) = (number, true),
            "nodata_value" => nodata = Some(number),
            _ => return Err(parse_err(line_no, format!("unknown header key '{key}'"))),
        }
        lines.next();
    }
    let ncols = ncols.ok_or_else(|| parse_err(1, "header has no 'ncols'"))?;
    let nrows = nrows.ok_or_else(|| parse_err(1, "header has no 'nrows'"))?;
    let cellsize = match (cellsize, dx, dy) {
        (Some(c), None, None) => c,
        (c, Some(x), Some(y)) => {
            let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
            if !same(x, y) {
                return Err(parse_err(
                    1,
                    format!("cells are not square (dx {x}, dy {y}); resample to square cells first"),
                ));
            }
            if let Some(c) = c.filter(|&c| !same(c, x)) {
                return Err(parse_err(1, format!("cellsize {c} contradicts dx {x}")));
            }
            x
        }
        (_, Some(_), None) | (_, None, Some(_)) => {
            return Err(parse_err(1, "header has only one of 'dx' and 'dy'"));
        }
        (None, None, None) => return Err(parse_err(1, "header has no 'cellsize' (or 'dx' and 'dy')")),
    };
    if !(cellsize.is_finite() && cellsize > 0.0) {
        return Err(DemError::BadResolution(cellsize));
    }
    let cells = nrows
        .checked_mul(ncols)
        .filter(|&c| c <= super::MAX_CELLS)
        .ok_or(DemError::TooLarge {
            rows: nrows,
            cols: ncols,
            limit: super::MAX_CELLS,
        })?;

    // Each value takes at least two characters (digit and separator), so a
    // header promising more cells than the text can hold is refused before
    // anything is allocated for it.
    let room = text.len() / 2 + 1;
    if cells > room {
        return Err(parse_err(
            1,
            format!("header promises nrows x ncols = {cells} values but the file can hold at most {room}"),
        ));
    }
    let mut z = vec![f32::NAN; cells];
    let mut read = 0usize;
    let mut last_line = 0usize;
    for (index, line) in lines {
        last_line = index + 1;
        for word in line.split_whitespace() {
            if read >= cells {
                return Err(parse_err(
                    last_line,
                    format!("more than nrows x ncols = {cells} values"),
                ));
            }
            let value = parse_number(word, || "value".to_string()).map_err(|m| parse_err(last_line, m))?;
            // Cells are f32: no-data is compared in f32 too.
            let is_nodata = nodata.is_some_and(|nd| value as f32 == nd as f32) || !value.is_finite();
            let file_row = read / ncols;
            let col = read % ncols;
            let row = nrows - 1 - file_row;
            z[row * ncols + col] = if is_nodata { f32::NAN } else { value as f32 };
            read += 1;
        }
    }
    if read != cells {
        return Err(parse_err(
            last_line.max(1),
            format!("expected nrows x ncols = {cells} values, found {read}"),
        ));
    }
    // Corner registration puts the lower-left corner half a cell outside
    // the first cell centre.
    let half = |centre: bool| if centre { 0.0 } else { cellsize / 2.0 };
    Ok(Dem::new(nrows, ncols, cellsize, z)?
        .with_origin([xll + half(x_centre), yll + half(y_centre)])
        .with_spatial_reference(SpatialReference {
            crs: "none".into(),
            horizontal_unit: "metre (assumed)".into(),
            vertical_unit: "metre (assumed)".into(),
        }))
}

/// Writes a DEM as an ESRI ASCII grid, northernmost row first.
///
/// ```rust
/// use slipnav::terrain::{Dem, read_ascii_grid, write_ascii_grid};
///
/// let dem = Dem::new(2, 2, 0.25, vec![0.5, 1.5, -2.0, 3.25])?;
/// let text = write_ascii_grid(&dem);
/// assert!(text.contains("ncols") && text.contains("nrows"));
/// // It reads back as the same grid.
/// let back = read_ascii_grid(&text)?;
/// assert_eq!(back.elevations_m(), dem.elevations_m());
/// assert_eq!(back.resolution_m(), 0.25);
/// # Ok::<(), slipnav::terrain::DemError>(())
/// ```
pub fn write_ascii_grid(dem: &Dem) -> String {
    let half = dem.resolution_m() / 2.0;
    let [ox, oy] = dem.origin_m();
    let mut out = String::with_capacity(dem.cell_count() * 10 + 200);
    // Writing to a String cannot fail.
    let _ = writeln!(out, "ncols {}", dem.cols());
    let _ = writeln!(out, "nrows {}", dem.rows());
    let _ = writeln!(out, "xllcorner {}", ox - half);
    let _ = writeln!(out, "yllcorner {}", oy - half);
    let _ = writeln!(out, "cellsize {}", dem.resolution_m());
    let _ = writeln!(out, "NODATA_value {NODATA_WRITTEN}");
    for row in (0..dem.rows()).rev() {
        for col in 0..dem.cols() {
            let z = dem.get(row, col).unwrap_or(f32::NAN);
            let z = if z.is_finite() { z } else { NODATA_WRITTEN };
            if col > 0 {
                out.push(' ');
            }
            let _ = write!(out, "{z}");
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = "ncols 3\nnrows 2\nxllcorner 100\nyllcorner 200\ncellsize 0.5\nNODATA_value -9999\n1 2 3\n4 -9999 6\n";

    #[test]
    fn the_northernmost_file_row_becomes_the_last_grid_row() {
        let dem = read_ascii_grid(SMALL).unwrap();
        assert_eq!((dem.rows(), dem.cols()), (2, 3));
        assert_eq!(dem.get(1, 0), Some(1.0));
        assert_eq!(dem.get(1, 2), Some(3.0));
        assert_eq!(dem.get(0, 0), Some(4.0));
        assert!(dem.get(0, 1).unwrap().is_nan());
        assert_eq!(dem.resolution_m(), 0.5);
        assert_eq!(dem.origin_m(), [100.25, 200.25]);
    }

    #[test]
    fn write_then_read_gives_the_same_grid() {
        let dem = read_ascii_grid(SMALL).unwrap();
        let again = read_ascii_grid(&write_ascii_grid(&dem)).unwrap();
        assert_eq!(again.rows(), dem.rows());
        assert_eq!(again.origin_m(), dem.origin_m());
        for (a, b) in dem.elevations_m().iter().zip(again.elevations_m()) {
            assert!(a == b || (a.is_nan() && b.is_nan()));
        }
    }

    #[test]
    fn malformed_grids_name_the_line() {
        let missing = "ncols 3\nnrows 2\ncellsize 1\n1 2 3\n4 5\n";
        assert_eq!(
            read_ascii_grid(missing),
            Err(DemError::Parse {
                line: 5,
                message: "expected nrows x ncols = 6 values, found 5".into()
            })
        );
        let bad = "ncols 2\nnrows 2\ncellsize 1\n1 2\n3 x\n";
        assert!(matches!(
            read_ascii_grid(bad),
            Err(DemError::Parse { line: 5, .. })
        ));
        let no_size = "ncols 2\nnrows 2\n1 2\n3 4\n";
        assert!(matches!(read_ascii_grid(no_size), Err(DemError::Parse { .. })));
        assert!(matches!(
            read_ascii_grid("ncols two\n"),
            Err(DemError::Parse { line: 1, .. })
        ));
        assert!(read_ascii_grid("").is_err());
    }

    #[test]
    fn a_bom_dx_dy_and_mixed_registration_read_as_gis_tools_write_them() {
        let bom = format!("\u{feff}{SMALL}");
        let (a, b) = (read_ascii_grid(&bom).unwrap(), read_ascii_grid(SMALL).unwrap());
        assert_eq!(a.origin_m(), b.origin_m());
        let bits = |d: &Dem| d.elevations_m().iter().map(|z| z.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b));
        let dxdy = "ncols 2\nnrows 2\ndx 0.5\ndy 0.5\n1 2\n3 4\n";
        assert_eq!(read_ascii_grid(dxdy).unwrap().resolution_m(), 0.5);
        let skewed = "ncols 2\nnrows 2\ndx 0.5\ndy 0.25\n1 2\n3 4\n";
        assert!(
            matches!(read_ascii_grid(skewed), Err(DemError::Parse { message, .. }) if message.contains("not square"))
        );
        let mixed = "ncols 2\nnrows 2\nxllcenter 10\nyllcorner 20\ncellsize 1\n1 2\n3 4\n";
        assert_eq!(read_ascii_grid(mixed).unwrap().origin_m(), [10.0, 20.5]);
    }

    #[test]
    fn a_decimal_comma_and_an_oversized_header_get_their_real_reason() {
        let comma = "ncols 2\nnrows 2\ncellsize 0,5\n1 2\n3 4\n";
        let e = read_ascii_grid(comma).unwrap_err().to_string();
        assert!(e.contains("decimal comma") && e.contains("(0.5)"), "{e}");
        let data_comma = "ncols 2\nnrows 2\ncellsize 0.5\n1,5 2\n3 4\n";
        let e = read_ascii_grid(data_comma).unwrap_err().to_string();
        assert!(e.contains("line 4") && e.contains("decimal comma"), "{e}");
        let huge = "ncols 40\nnrows 1000000000\ncellsize 1\n1 2\n";
        assert_eq!(
            read_ascii_grid(huge),
            Err(DemError::TooLarge {
                rows: 1_000_000_000,
                cols: 40,
                limit: crate::terrain::MAX_CELLS
            })
        );
        let e = read_ascii_grid("ncols 1e30\nnrows 2\ncellsize 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("larger than the supported"), "{e}");
    }

    #[test]
    fn nodata_matches_cells_in_f32() {
        let text = "ncols 2\nnrows 2\ncellsize 1\nNODATA_value 0.001\n0.0010000000001 2\n3 4\n";
        assert!(read_ascii_grid(text).unwrap().get(1, 0).unwrap().is_nan());
    }
}

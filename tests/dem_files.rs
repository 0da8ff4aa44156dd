//! DEM files as GIS users hold them: GeoTIFFs and ASCII grids written by
//! GDAL 3.10 (tests/data/gdal, made by tests/data/make_fixtures.py from
//! tests/data/crater40.asc). Lossless variants must plan exactly like the
//! reference, scaled integers like the reference rounded the same way, and
//! every refusal is one clear line with a non-zero exit.
#![expect(
    clippy::unwrap_used,
    clippy::panic,
    reason = "test helpers: a failed set-up aborts the test"
)]

mod common;

use common::{fails_cleanly, scratch, slipnav};
use slipnav::config::Profile;
use slipnav::model::CostModel;
use slipnav::plan::{AStar, Cell, EdgeCosts};
use slipnav::terrain::{Dem, GeoTiffOptions, read_ascii_grid, read_geotiff_with};
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::process::Output;

fn data(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    if name == "crater40.asc" {
        dir.join(name)
    } else {
        dir.join("gdal").join(name)
    }
}

fn try_read(name: &str, band: Option<usize>) -> Result<Dem, String> {
    let path = data(name);
    if name.ends_with(".asc") {
        return read_ascii_grid(&std::fs::read_to_string(&path).unwrap()).map_err(|e| e.to_string());
    }
    let file = BufReader::new(std::fs::File::open(&path).unwrap());
    read_geotiff_with(
        file,
        &GeoTiffOptions {
            resolution_m: None,
            band,
        },
    )
    .map_err(|e| e.to_string())
}

fn read(name: &str) -> Dem {
    try_read(name, None).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn reference() -> Dem {
    read("crater40.asc")
}

/// The reference grid with every elevation mapped by `f`.
fn mapped(f: impl Fn(f32) -> f32) -> Dem {
    let r = reference();
    let z = r.elevations_m().iter().map(|&z| f(z)).collect();
    Dem::new(r.rows(), r.cols(), r.resolution_m(), z).unwrap()
}

/// Cells and cost of the proposed-cost plan from (0.5, 0.5) to (3.5, 0.5) m
/// (along the crater's south side: across it, to (3.4, 3.4), no path keeps
/// the rover where it can turn in place).
fn plan(dem: &Dem) -> (Vec<Cell>, f64) {
    let profile = Profile::builtin().unwrap();
    let costs = EdgeCosts::build(dem, &profile.traversability, CostModel::Proposed, None);
    let start = dem.nearest_cell(0.5, 0.5).unwrap();
    let goal = dem.nearest_cell(3.5, 0.5).unwrap();
    let path = AStar::new(dem.cell_count()).search(&costs, start, goal).unwrap();
    (path.cells, path.cost)
}

fn bits(dem: &Dem) -> Vec<u32> {
    dem.elevations_m().iter().map(|z| z.to_bits()).collect()
}

fn assert_same_grid(name: &str, dem: &Dem, expected: &Dem) {
    assert_eq!(
        (dem.rows(), dem.cols()),
        (expected.rows(), expected.cols()),
        "{name}"
    );
    assert!(
        (dem.resolution_m() - expected.resolution_m()).abs() < 1e-12,
        "{name}: {} m",
        dem.resolution_m()
    );
    for (i, (a, b)) in dem.elevations_m().iter().zip(expected.elevations_m()).enumerate() {
        assert!(
            a == b || (a.is_nan() && b.is_nan()),
            "{name}: cell {i} is {a}, want {b}"
        );
    }
}

#[test]
fn every_lossless_variant_gives_the_identical_grid_and_plan() {
    let expected = reference();
    let expected_plan = plan(&expected);
    for name in [
        "f32_strips.tif",
        "f64_deflate.tif",
        "f32_lzw_strips.tif",
        "f32_packbits.tif",
        "f32_deflate_pred2.tif",
        "f32_deflate_pred3.tif",
        "f64_lzw_pred3_tiled16.tif",
        "f32_bigendian.tif",
        "f32_bigtiff.tif",
        "f32_zstd.tif",
        "f32_zstd_pred3_tiled32.tif",
        "f32_cog.tif",
        "f32_pixelispoint.tif",
        "f32_utm.tif",
        "f32_utm_geotiff11.tif",
        "f32_southup.tif",
        "crater_gdal.asc",
        "crater_dxdy.asc",
        "crater_bom.asc",
        "crater_mixed_registration.asc",
    ] {
        let dem = read(name);
        assert_same_grid(name, &dem, &expected);
        assert_eq!(plan(&dem), expected_plan, "{name}");
    }
}

#[test]
fn the_origin_comes_from_the_tiepoint_or_transform_whatever_the_registration() {
    // Cell centres of the reference sit at 0, 0.1, ..; its corner at -0.05.
    let utm = [500_000.05, 4_100_000.0 - 39.5 * 0.1];
    for name in [
        "f32_utm.tif",
        "f32_pixelispoint.tif",
        "f32_southup.tif",
        "f32_cog.tif",
    ] {
        let [x, y] = read(name).origin_m();
        assert!(
            (x - utm[0]).abs() < 1e-6 && (y - utm[1]).abs() < 1e-6,
            "{name}: ({x}, {y})"
        );
    }
    for name in [
        "crater_gdal.asc",
        "crater_mixed_registration.asc",
        "f32_strips.tif",
    ] {
        let [x, y] = read(name).origin_m();
        assert!(x.abs() < 1e-9 && y.abs() < 1e-9, "{name}: ({x}, {y})");
    }
}

#[test]
fn a_crs_in_us_survey_feet_is_converted_to_metres() {
    let expected = reference();
    let expected_plan = plan(&expected);
    // Horizontal feet with heights in feet (the CRS's unit) or in metres
    // (a compound CRS); the numbers round-trip through feet, so allow an ulp.
    for name in [
        "f64_ftus_2227.tif",
        "f32_ftus_2227_navd88m.tif",
        "f32_ftus_2227_navd88ftus.tif",
        "f32_units_cm.tif",
    ] {
        let dem = read(name);
        assert!(
            (dem.resolution_m() - 0.1).abs() < 1e-12,
            "{name}: {}",
            dem.resolution_m()
        );
        for (a, b) in dem.elevations_m().iter().zip(expected.elevations_m()) {
            assert!((a - b).abs() <= 1e-6, "{name}: {a} vs {b}");
        }
        let (cells, cost) = plan(&dem);
        assert_eq!(cells, expected_plan.0, "{name}");
        assert!((cost - expected_plan.1).abs() < 1e-6, "{name}: {cost}");
    }
    let r = read("f32_ftus_2227_navd88m.tif");
    let s = r.spatial_reference().unwrap();
    assert_eq!(s.crs, "EPSG:2227+5703");
    assert_eq!(s.horizontal_unit, "US survey foot");
    assert!(s.vertical_unit.starts_with("metre"), "{}", s.vertical_unit);
    let s = read("f64_ftus_2227.tif").spatial_reference().cloned().unwrap();
    assert!(
        s.vertical_unit.starts_with("US survey foot"),
        "{}",
        s.vertical_unit
    );
}

#[test]
fn scaled_integers_and_floats_read_as_the_reference_rounded_the_same_way() {
    let cases: [(&str, Dem); 4] = [
        (
            "i16_cm.tif",
            mapped(|z| ((f64::from(z) * 100.0).round() * 0.01) as f32),
        ),
        (
            "u16_mm_offset.tif",
            mapped(|z| (((f64::from(z) + 1.0) * 1000.0).round() * 0.001 - 1.0) as f32),
        ),
        (
            "f32_scale_offset.tif",
            mapped(|z| (f64::from(((f64::from(z) - 10.0) / 2.0) as f32) * 2.0 + 10.0) as f32),
        ),
        // GDAL 3.10 narrows float32 to float16 toward zero (GDAL reads the
        // same values back), not to nearest.
        (
            "f16.tif",
            mapped(|z| {
                let h = half::f16::from_f32(z);
                let h = if h.to_f32().abs() > z.abs() {
                    half::f16::from_bits(h.to_bits() - 1)
                } else {
                    h
                };
                h.to_f32()
            }),
        ),
    ];
    let unscaled = plan(&reference());
    for (name, expected) in cases {
        let dem = read(name);
        assert_same_grid(name, &dem, &expected);
        assert_eq!(plan(&dem), plan(&expected), "{name}");
        // Without the scale the map would be centimetres read as metres.
        if name == "i16_cm.tif" {
            assert!((plan(&dem).1 - unscaled.1).abs() < 0.05 * unscaled.1);
        }
    }
}

#[test]
fn nodata_and_the_internal_mask_make_the_same_holes() {
    let holes = read("holes_gdal.asc");
    assert_eq!(holes.elevations_m().iter().filter(|z| z.is_nan()).count(), 16);
    let holes_plan = plan(&holes);
    for name in ["holes_nan.tif", "holes_9999.tif", "f32_mask.tif"] {
        let dem = read(name);
        assert_same_grid(name, &dem, &holes);
        assert_eq!(plan(&dem), holes_plan, "{name}");
    }
    // 0.001 is not exact in f32: the cells written as f32(0.001) are holes.
    let inexact = read("nodata_inexact.tif");
    let nan: Vec<(usize, usize)> = (0..40)
        .flat_map(|r| (0..40).map(move |c| (r, c)))
        .filter(|&(r, c)| inexact.get(r, c).unwrap().is_nan())
        .collect();
    assert_eq!(nan, [(18, 20), (18, 21), (19, 20), (19, 21)]);
}

#[test]
fn tiled_lzw_of_every_sample_type_and_predictor_reads_like_the_uncompressed_file() {
    let mut files = 0;
    for kind in [
        "uint8", "int8", "uint16", "int16", "uint32", "int32", "uint64", "int64", "float16", "float32",
        "float64",
    ] {
        let plain = read(&format!("lzw_{kind}_plain.tif"));
        let distinct: std::collections::BTreeSet<u32> = bits(&plain).into_iter().collect();
        assert!(distinct.len() > 100, "{kind}: the samples should vary");
        let predictors: &[u32] = if kind.starts_with("float") {
            &[1, 2, 3]
        } else {
            &[1, 2]
        };
        let tiles: &[u32] = if kind == "float16" { &[16] } else { &[16, 32] };
        for predictor in predictors {
            for tile in tiles {
                let name = format!("lzw_{kind}_p{predictor}_t{tile}.tif");
                assert_same_grid(&name, &read(&name), &plain);
                files += 1;
            }
        }
    }
    assert_eq!(files, 47);
}

#[test]
fn one_band_of_a_multi_band_file_is_read_only_when_asked_for() {
    let expected = reference();
    let planar = try_read("two_band_planar.tif", None).unwrap_err();
    assert!(
        planar.contains("2 bands (band-interleaved)") && planar.contains("--band"),
        "{planar}"
    );
    assert_same_grid(
        "planar band 2",
        &try_read("two_band_planar.tif", Some(2)).unwrap(),
        &expected,
    );
    assert_same_grid(
        "pixel band 1",
        &try_read("two_band_pixel.tif", Some(1)).unwrap(),
        &expected,
    );
    let e = try_read("two_band_pixel.tif", Some(3)).unwrap_err();
    assert!(e.contains("--band 3 but the file has 2 bands"), "{e}");
}

#[test]
fn a_dem_above_the_old_256_mib_decode_limit_reads() {
    // 8200 x 8200 float32 = 269 MB of samples in a 17 kB ZSTD file.
    let dem = read("big_8200_zstd.tif");
    assert_eq!((dem.rows(), dem.cols()), (8200, 8200));
    assert!(dem.elevations_m().iter().all(|&z| z == 0.0));
}

// ---- the command line: one line and a non-zero exit for each refusal ----

fn plan_cli(name: &str, extra: &[&str]) -> Output {
    let path = data(name);
    let mut args = vec![
        "plan",
        "--dem",
        path.to_str().unwrap(),
        "--start",
        "0.5,0.5",
        "--goal",
        "3.5,0.5",
    ];
    args.extend_from_slice(extra);
    slipnav(&args)
}

#[test]
fn refused_files_give_one_line_that_says_why_and_what_to_do() {
    let cases: [(&str, &[&str], &[&str]); 9] = [
        (
            "f32_epsg4326.tif",
            &[],
            &["geographic (EPSG:4326)", "UTM", "gdalwarp"],
        ),
        ("f32_rotated.tif", &[], &["rotated", "gdalwarp"]),
        ("f32_rotated.tif", &["--resolution-m", "0.1"], &["rotated"]),
        (
            "f32_lzma.tif",
            &[],
            &["LZMA compression (34925)", "COMPRESS=DEFLATE"],
        ),
        ("f32_lerc.tif", &[], &["LERC compression (34887)"]),
        ("two_band_planar.tif", &[], &["2 bands", "--band N"]),
        (
            "f32_nad27_geotiff11.tif",
            &[],
            &["EPSG:26743", "GEOTIFF_VERSION=1.0"],
        ),
        (
            "crater_decimal_comma.asc",
            &[],
            &["line 5", "decimal comma", "(0.1)"],
        ),
        ("crater_gdal.asc", &["--band", "2"], &["one band"]),
    ];
    for (name, extra, needles) in cases {
        let e = fails_cleanly(&plan_cli(name, extra));
        assert!(e.contains(name), "{e}");
        for needle in needles {
            assert!(e.contains(needle), "{name}: missing '{needle}' in {e}");
        }
    }
    let out = plan_cli("two_band_planar.tif", &["--band", "2"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn the_map_line_names_the_crs_and_units() {
    let out = plan_cli("f64_ftus_2227.tif", &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let first = String::from_utf8_lossy(&out.stdout)
        .lines()
        .next()
        .unwrap()
        .to_string();
    assert!(
        first.contains("CRS EPSG:2227") && first.contains("horizontal unit US survey foot"),
        "{first}"
    );
    assert!(
        first.contains("elevations in US survey foot (unit of the projected CRS)"),
        "{first}"
    );
}

/// A minimal little-endian float32 TIFF: one strip of `strip_bytes` at
/// `strip_offset`, followed by `data`.
fn tiny_tiff(
    width: u32,
    height: u32,
    compression: u16,
    strip_offset: u32,
    strip_bytes: u32,
    data: &[u8],
) -> Vec<u8> {
    let entries: [(u16, u16, u32); 10] = [
        (256, 4, width),
        (257, 4, height),
        (258, 3, 32),
        (259, 3, u32::from(compression)),
        (262, 3, 1),
        (273, 4, strip_offset),
        (277, 3, 1),
        (278, 4, height),
        (279, 4, strip_bytes),
        (339, 3, 3),
    ];
    let mut b = b"II*\0".to_vec();
    b.extend_from_slice(&8u32.to_le_bytes());
    b.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    for (tag, kind, value) in entries {
        b.extend_from_slice(&tag.to_le_bytes());
        b.extend_from_slice(&kind.to_le_bytes());
        b.extend_from_slice(&1u32.to_le_bytes());
        if kind == 3 {
            b.extend_from_slice(&(value as u16).to_le_bytes());
            b.extend_from_slice(&[0, 0]);
        } else {
            b.extend_from_slice(&value.to_le_bytes());
        }
    }
    b.extend_from_slice(&0u32.to_le_bytes());
    b.extend_from_slice(data);
    b
}

#[test]
fn hostile_headers_are_refused_with_the_numbers() {
    let dir = scratch("dem-files");
    let header_len = 8 + 2 + 10 * 12 + 4;
    let cases: [(&str, Vec<u8>, &[&str]); 4] = [
        (
            "huge.tif",
            tiny_tiff(70_000, 70_000, 1, header_len, 16, &[0; 16]),
            &["70000x70000 cells is larger than the supported 4294967294 cells"],
        ),
        (
            "liar.tif",
            tiny_tiff(60_000, 60_000, 8, header_len, 16, &[0; 16]),
            &["60000 x 60000 pixels", "can hold at most 16512"],
        ),
        (
            "beyond.tif",
            tiny_tiff(4, 4, 1, 10_000, 64, &[0; 8]),
            &["beyond the end", "truncated"],
        ),
        (
            "short.tif",
            tiny_tiff(4, 4, 8, header_len, 8, &[0x78, 0x9c, 0x03, 0, 0, 0, 0, 1]),
            &["DEFLATE chunk 0"],
        ),
    ];
    for (name, bytes, needles) in cases {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let args = ["plan", "--dem", path.to_str().unwrap(), "--resolution-m", "0.1"];
        let e = fails_cleanly(&slipnav(&args));
        for needle in needles {
            assert!(e.contains(needle), "{name}: missing '{needle}' in {e}");
        }
    }
    let huge = "ncols 40\nnrows 1000000000\ncellsize 0.1\n1 2 3\n";
    let path = dir.join("huge.asc");
    std::fs::write(&path, huge).unwrap();
    let e = fails_cleanly(&slipnav(&["plan", "--dem", path.to_str().unwrap()]));
    assert!(
        e.contains("1000000000x40 cells is larger than the supported"),
        "{e}"
    );
}

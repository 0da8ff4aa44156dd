use super::*;

fn keys(entries: &[[u64; 4]], doubles: &[f64], ascii: &str) -> GeoKeys {
    let mut dir = vec![1, 1, 0, entries.len() as u64];
    for e in entries {
        dir.extend_from_slice(e);
    }
    GeoKeys::parse(&dir, doubles, ascii).unwrap()
}

#[test]
fn a_projected_crs_in_us_survey_feet_converts_to_metres() {
    let k = keys(
        &[[1024, 0, 1, 1], [3072, 0, 1, 2227], [3076, 0, 1, 9003]],
        &[],
        "",
    );
    let crs = crs(&k).unwrap();
    assert_eq!(crs.label, "EPSG:2227");
    assert_eq!(crs.horizontal.name, "US survey foot");
    let tags = GeoTags {
        pixel_scale: Some(vec![1.0, 1.0, 0.0]),
        tiepoint: Some(vec![0.0, 0.0, 0.0, 1000.0, 2000.0, 0.0]),
        transformation: None,
    };
    let p = placement(&tags, &k, &crs.horizontal, (10, 4), None).unwrap();
    assert!((p.resolution_m - 0.3048006096).abs() < 1e-9);
    assert!(p.flip_rows && !p.flip_cols);
    // Centre of the south-west cell: half a pixel in, three and a half down.
    assert!((p.origin_m[0] - 1000.5 * US_SURVEY_FOOT_M).abs() < 1e-9);
    assert!((p.origin_m[1] - 1996.5 * US_SURVEY_FOOT_M).abs() < 1e-9);
}

#[test]
fn geographic_and_rotated_grids_are_refused_in_one_line() {
    let k = keys(&[[1024, 0, 1, 2], [2048, 0, 1, 4326]], &[], "");
    let e = crs(&k).unwrap_err();
    assert!(e.contains("geographic (EPSG:4326)") && e.contains("UTM"), "{e}");
    let rotated = GeoTags {
        transformation: Some(vec![
            0.09, -0.02, 0.0, 5.0, 0.02, 0.09, 0.0, 7.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]),
        ..GeoTags::default()
    };
    let e = placement(&rotated, &GeoKeys::default(), &Unit::metre(), (4, 4), Some(0.1)).unwrap_err();
    assert!(e.contains("rotated"), "{e}");
}

#[test]
fn a_south_up_transform_keeps_the_rows_and_point_registration_moves_the_origin() {
    let south_up = GeoTags {
        transformation: Some(vec![
            0.5, 0.0, 0.0, 10.0, 0.0, 0.5, 0.0, 20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]),
        ..GeoTags::default()
    };
    let area = placement(&south_up, &GeoKeys::default(), &Unit::metre(), (4, 3), None).unwrap();
    assert_eq!(area.origin_m, [10.25, 20.25]);
    assert!(!area.flip_rows);
    let point = keys(&[[1025, 0, 1, 2]], &[], "");
    let p = placement(&south_up, &point, &Unit::metre(), (4, 3), None).unwrap();
    assert_eq!(p.origin_m, [10.0, 20.0]);
}

#[test]
fn ascii_and_double_keys_resolve_and_bad_pointers_are_errors() {
    let k = keys(&[[3073, 34737, 6, 0], [3077, 34736, 1, 0]], &[0.5], "local|");
    assert_eq!(k.ascii(3073), Some("local"));
    assert_eq!(k.double(3077), Some(0.5));
    assert!(GeoKeys::parse(&[1, 1, 0, 1, 3073, 34737, 50, 0], &[], "x").is_err());
    assert!(GeoKeys::parse(&[1, 1, 0, 3], &[], "").is_err());
}

#[test]
fn geotiff_1_1_units_come_from_the_name_or_a_metric_family_or_are_refused() {
    let citation = "NAD83 / California zone 3 (ftUS) + NAVD88 height";
    let k = keys(
        &[
            [1024, 0, 1, 1],
            [1026, 34737, citation.len() as u64 + 1, 0],
            [3072, 0, 1, 2227],
            [4096, 0, 1, 5703],
        ],
        &[],
        &format!("{citation}|"),
    );
    let c = crs(&k).unwrap();
    assert_eq!(
        (c.label.as_str(), c.horizontal.name.as_str()),
        ("EPSG:2227+5703", "US survey foot")
    );
    assert_eq!(
        c.vertical,
        Some((Unit::metre(), "vertical CRS EPSG:5703".to_string()))
    );
    let utm = keys(&[[1024, 0, 1, 1], [3072, 0, 1, 32633]], &[], "");
    assert_eq!(crs(&utm).unwrap().horizontal, Unit::metre());
    let nad27 = keys(&[[1024, 0, 1, 1], [3072, 0, 1, 26743]], &[], "");
    let e = crs(&nad27).unwrap_err();
    assert!(
        e.contains("EPSG:26743") && e.contains("GEOTIFF_VERSION=1.0"),
        "{e}"
    );
}

#[test]
fn band_unit_names_cover_gdal_spellings() {
    assert_eq!(unit_from_name("ftUS").unwrap().name, "US survey foot");
    assert_eq!(unit_from_name("US_survey_foot").unwrap().metres, US_SURVEY_FOOT_M);
    assert_eq!(unit_from_name("metre").unwrap().metres, 1.0);
    assert_eq!(unit_from_name("cm").unwrap().metres, 0.01);
    assert!(unit_from_name("furlong").is_none());
}

use super::*;
use std::io::Cursor;
use tiff::encoder::{TiffEncoder, colortype};

fn tiff_bytes(width: u32, height: u32, data: &[f32], scale: Option<f64>) -> Vec<u8> {
    let mut bytes = Cursor::new(Vec::new());
    let mut encoder = TiffEncoder::new(&mut bytes).unwrap();
    let mut image = encoder
        .new_image::<colortype::Gray32Float>(width, height)
        .unwrap();
    if let Some(s) = scale {
        image
            .encoder()
            .write_tag(Tag::ModelPixelScaleTag, &[s, s, 0.0][..])
            .unwrap();
    }
    image.write_data(data).unwrap();
    bytes.into_inner()
}

#[test]
fn reads_cell_size_from_the_pixel_scale_and_flips_rows() {
    let bytes = tiff_bytes(3, 2, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], Some(0.25));
    let dem = read_geotiff(Cursor::new(bytes), None).unwrap();
    assert_eq!((dem.rows(), dem.cols()), (2, 3));
    assert_eq!(dem.resolution_m(), 0.25);
    assert_eq!(dem.get(1, 0), Some(1.0));
    assert_eq!(dem.get(0, 2), Some(6.0));
    let reference = dem.spatial_reference().unwrap();
    assert_eq!(reference.crs, "none");
    assert_eq!(reference.vertical_unit, "metre (assumed)");
}

#[test]
fn the_pixel_scale_wins_and_a_contradicting_resolution_is_refused() {
    let bytes = tiff_bytes(2, 2, &[0.0; 4], Some(0.25));
    assert_eq!(
        read_geotiff(Cursor::new(bytes.clone()), Some(0.25))
            .unwrap()
            .resolution_m(),
        0.25
    );
    assert!(matches!(
        read_geotiff(Cursor::new(bytes), Some(0.1)),
        Err(DemError::Format(m)) if m.contains("contradicts")
    ));
}

#[test]
fn without_pixel_scale_the_given_resolution_is_required() {
    let bytes = tiff_bytes(2, 2, &[0.0; 4], None);
    assert!(matches!(
        read_geotiff(Cursor::new(bytes.clone()), None),
        Err(DemError::Format(_))
    ));
    let dem = read_geotiff(Cursor::new(bytes), Some(0.1)).unwrap();
    assert_eq!(dem.resolution_m(), 0.1);
}

#[test]
fn garbage_is_a_format_error_not_a_panic() {
    assert!(matches!(
        read_geotiff(Cursor::new(b"not a tiff".to_vec()), None),
        Err(DemError::Format(_))
    ));
}

#[test]
fn every_truncation_of_a_valid_file_is_an_error_or_a_dem_never_a_panic() {
    let data: Vec<f32> = (0..64).map(|i| i as f32).collect();
    let bytes = tiff_bytes(8, 8, &data, Some(0.5));
    for cut in 0..bytes.len() {
        let _ = read_geotiff(Cursor::new(bytes[..cut].to_vec()), None);
    }
    // The pixel data sits before the directory: cutting into it is refused.
    assert!(read_geotiff(Cursor::new(bytes[..bytes.len() - 1].to_vec()), None).is_err());
}

#[test]
fn nodata_is_compared_in_the_sample_type() {
    assert_eq!(
        nodata_in_type(SampleKind::F32, "0.001"),
        Ok(NoData::Float {
            value: f64::from(0.001f32),
            word: u64::from(0.001f32.to_bits())
        })
    );
    assert_eq!(nodata_in_type(SampleKind::I16, "-9999"), Ok(NoData::Word(0xD8F1)));
    assert_eq!(nodata_in_type(SampleKind::U16, "-9999"), Ok(NoData::None));
    assert_eq!(nodata_in_type(SampleKind::U8, "255.0"), Ok(NoData::Word(255)));
    assert_eq!(
        nodata_in_type(SampleKind::U64, "18446744073709551615"),
        Ok(NoData::Word(u64::MAX))
    );
    assert!(nodata_in_type(SampleKind::F32, "none").is_err());
}

#[test]
fn orient_flips_rows_and_columns_in_place() {
    let mut v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
    orient(&mut v, 2, true, false);
    assert_eq!(v, [5.0, 6.0, 3.0, 4.0, 1.0, 2.0]);
    orient(&mut v, 2, false, true);
    assert_eq!(v, [6.0, 5.0, 4.0, 3.0, 2.0, 1.0]);
}

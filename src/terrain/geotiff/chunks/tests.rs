use super::codec::{LzwReader, PackBitsReader};
use super::*;

#[test]
fn packbits_decodes_the_tiff_specification_example() {
    // TIFF 6.0 section 9's example.
    let packed = [
        0xFE, 0xAA, 0x02, 0x80, 0x00, 0x2A, 0xFD, 0xAA, 0x03, 0x80, 0x00, 0x2A, 0x22, 0xF7, 0xAA,
    ];
    let mut out = Vec::new();
    PackBitsReader::new(&packed[..]).read_to_end(&mut out).unwrap();
    let expected = [
        0xAA, 0xAA, 0xAA, 0x80, 0x00, 0x2A, 0xAA, 0xAA, 0xAA, 0xAA, 0x80, 0x00, 0x2A, 0x22, 0xAA, 0xAA, 0xAA,
        0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA,
    ];
    assert_eq!(out, expected);
}

#[test]
fn lzw_stops_at_the_bytes_asked_for_even_without_an_end_code() {
    let data: Vec<u8> = (0..4000u32).map(|i| (i * 7 % 251) as u8).collect();
    let mut encoded = weezl::encode::Encoder::with_tiff_size_switch(weezl::BitOrder::Msb, 8)
        .encode(&data)
        .unwrap();
    // Without its last bytes (the end code and the final code's tail),
    // the stream still holds the first 3000 bytes.
    encoded.truncate(encoded.len() - 3);
    let mut out = vec![0u8; 3000];
    LzwReader::new(&encoded[..]).read_exact(&mut out).unwrap();
    assert_eq!(out, data[..3000]);
    // A stream cut in the middle does not yield the whole data.
    let mut all = Vec::new();
    let _ = LzwReader::new(&encoded[..encoded.len() / 2]).read_to_end(&mut all);
    assert!(all.len() < data.len());
}

#[test]
fn sample_words_read_as_their_own_type() {
    assert_eq!(SampleKind::I16.value(0xFFFF), -1.0);
    assert_eq!(SampleKind::U16.value(0xFFFF), 65535.0);
    assert_eq!(SampleKind::F16.value(0x3C00), 1.0);
    assert_eq!(SampleKind::I8.integer_word(-1), Some(0xFF));
    assert_eq!(SampleKind::U16.integer_word(-9999), None);
    assert_eq!(SampleKind::I64.integer_word(i128::from(i64::MIN)), Some(1 << 63));
}

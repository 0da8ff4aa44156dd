//! GDAL's private TIFF tags: `GDAL_METADATA` (42112, an XML list of items
//! such as a band's scale, offset and unit) and `GDAL_NODATA` (42113, the
//! no-data value as text). GDAL applies `value = raw * scale + offset`; the
//! no-data value is a raw sample value.

/// Scale, offset and unit of one band (0-based `sample` in GDAL's XML).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BandMetadata {
    pub scale: Option<f64>,
    pub offset: Option<f64>,
    pub unit: Option<String>,
}

/// Reads the items of `band` (0-based) from GDAL_METADATA XML. Unknown
/// items are ignored; a scale or offset that is not a finite number is an
/// error (planning on it would be silently wrong).
pub fn band_metadata(xml: &str, band: usize) -> Result<BandMetadata, String> {
    let mut meta = BandMetadata::default();
    let mut rest = xml;
    // Each item consumes at least "<Item", so the loop is bounded by the text.
    while let Some(start) = rest.find("<Item") {
        rest = &rest[start + 5..];
        let Some(tag_end) = rest.find('>') else { break };
        let attributes = &rest[..tag_end];
        rest = &rest[tag_end + 1..];
        if attributes.ends_with('/') {
            continue;
        }
        let Some(close) = rest.find("</Item>") else { break };
        let value = unescape(rest[..close].trim());
        rest = &rest[close + 7..];
        let sample = attribute(attributes, "sample").and_then(|s| s.trim().parse::<usize>().ok());
        if sample != Some(band) {
            continue;
        }
        let role = attribute(attributes, "role")
            .or_else(|| attribute(attributes, "name"))
            .unwrap_or_default()
            .to_ascii_lowercase();
        let number = || {
            value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    format!(
                        "GDAL metadata {role} '{value}' of band {} is not a finite number",
                        band + 1
                    )
                })
        };
        match role.as_str() {
            "scale" => meta.scale = Some(number()?),
            "offset" => meta.offset = Some(number()?),
            "unittype" => meta.unit = Some(value).filter(|u| !u.is_empty()),
            _ => {}
        }
    }
    Ok(meta)
}

/// The value of `name="..."` in an XML start tag.
fn attribute<'a>(attributes: &'a str, name: &str) -> Option<&'a str> {
    let mut rest = attributes;
    while let Some(at) = rest.find(name) {
        let before_ok = at == 0 || rest.as_bytes().get(at - 1).is_some_and(u8::is_ascii_whitespace);
        let after = rest[at + name.len()..].trim_start();
        rest = &rest[at + name.len()..];
        if !before_ok {
            continue;
        }
        let Some(after_eq) = after.strip_prefix('=') else {
            continue;
        };
        let after_eq = after_eq.trim_start();
        let quote = after_eq.chars().next()?;
        if quote != '"' && quote != '\'' {
            continue;
        }
        let body = &after_eq[1..];
        return body.find(quote).map(|end| &body[..end]);
    }
    None
}

fn unescape(text: &str) -> String {
    text.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The GDAL_NODATA text as a number (`nan`, `inf` and `-inf` included).
pub fn parse_nodata(text: &str) -> Result<f64, String> {
    let t = text.trim().trim_end_matches('\0').trim();
    t.parse::<f64>()
        .map_err(|_| format!("GDAL_NODATA '{t}' is not a number"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<GDALMetadata>
  <Item name="STATISTICS_MEAN" sample="0">3</Item>
  <Item name="OFFSET" sample="1" role="offset">-1</Item>
  <Item name="SCALE" sample="1" role="scale">0.001</Item>
  <Item name="UNITTYPE" sample="1" role="unittype">m</Item>
  <Item name="SCALE" sample="0" role="scale">2.5e-2</Item>
</GDALMetadata>"#;

    #[test]
    fn each_band_gets_its_own_scale_offset_and_unit() {
        let b0 = band_metadata(XML, 0).unwrap();
        assert_eq!(b0.scale, Some(0.025));
        assert_eq!(b0.offset, None);
        let b1 = band_metadata(XML, 1).unwrap();
        assert_eq!((b1.scale, b1.offset), (Some(0.001), Some(-1.0)));
        assert_eq!(b1.unit.as_deref(), Some("m"));
        assert_eq!(band_metadata(XML, 2).unwrap(), BandMetadata::default());
    }

    #[test]
    fn a_scale_that_is_not_a_number_is_refused_and_broken_xml_is_not_a_panic() {
        let bad = r#"<Item name="SCALE" sample="0" role="scale">abc</Item>"#;
        assert!(band_metadata(bad, 0).unwrap_err().contains("'abc'"));
        for cut in 0..XML.len() {
            if XML.is_char_boundary(cut) {
                let _ = band_metadata(&XML[..cut], 0);
            }
        }
    }

    #[test]
    fn nodata_text_parses_with_nan_and_trailing_nul() {
        assert_eq!(parse_nodata("-9999\0"), Ok(-9999.0));
        assert!(parse_nodata("nan").unwrap().is_nan());
        assert!(parse_nodata("x").is_err());
    }
}

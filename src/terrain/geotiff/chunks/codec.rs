//! The compressions this reader decodes (TIFF 6.0 sections 9 and 13, and
//! the DEFLATE and ZSTD extensions), each as a stream reader over one
//! chunk's raw bytes.

use std::io::{BufRead, Read};

/// A compression this reader decodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Codec {
    None,
    Lzw,
    Deflate,
    PackBits,
    Zstd,
}

impl Codec {
    pub(super) fn from_tag(code: u64) -> Result<Self, String> {
        let refused = |name: &str, why: &str| {
            Err(format!(
                "{name} compression ({code}) is not supported{why}; rewrite the file with DEFLATE, LZW or ZSTD, e.g. gdal_translate -co COMPRESS=DEFLATE in.tif out.tif"
            ))
        };
        match code {
            1 => Ok(Self::None),
            5 => Ok(Self::Lzw),
            8 | 32946 => Ok(Self::Deflate),
            32773 => Ok(Self::PackBits),
            50000 => Ok(Self::Zstd),
            34925 => refused("LZMA", ""),
            34887 => refused("LERC", " (and LERC may round elevations to its MAX_Z_ERROR)"),
            6 | 7 => refused("JPEG", " (lossy: it alters elevations)"),
            50001 => refused("WebP", " (lossy: it alters elevations)"),
            50002 => refused("JPEG XL", ""),
            34712 => refused("JPEG 2000", ""),
            2..=4 => refused("CCITT fax", " (it is for 1-bit images)"),
            _ => refused("unknown", ""),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::None => "uncompressed",
            Self::Lzw => "LZW",
            Self::Deflate => "DEFLATE",
            Self::PackBits => "PackBits",
            Self::Zstd => "ZSTD",
        }
    }

    /// An upper bound of decoded / encoded bytes, to refuse a file whose
    /// header promises more pixels than its data can hold before any
    /// allocation for them (DEFLATE tops out near 1032:1, PackBits at 64:1,
    /// 12-bit LZW codes below 4096:1, ZSTD RLE blocks near 43690:1).
    pub(super) fn max_ratio(self) -> u64 {
        match self {
            Self::None => 1,
            Self::PackBits => 64,
            Self::Deflate => 1032,
            Self::Lzw => 4096,
            Self::Zstd => 65536,
        }
    }
}

pub(super) fn codec_reader<'a, R: BufRead + 'a>(
    codec: Codec,
    source: R,
) -> Result<Box<dyn Read + 'a>, String> {
    Ok(match codec {
        Codec::None => Box::new(source),
        Codec::Lzw => Box::new(LzwReader::new(source)),
        Codec::Deflate => Box::new(flate2::bufread::ZlibDecoder::new(source)),
        Codec::PackBits => Box::new(PackBitsReader::new(source)),
        Codec::Zstd => {
            Box::new(ruzstd::decoding::StreamingDecoder::new(source).map_err(|e| format!("ZSTD: {e}"))?)
        }
    })
}

/// TIFF LZW (MSB first, early code-size switch) that, like libtiff, stops
/// when the caller has the bytes it asked for: a stream is never read past
/// the rows the image needs, and a missing end code is not an error.
pub(super) struct LzwReader<R: BufRead> {
    source: R,
    lzw: weezl::decode::Decoder,
    ended: bool,
}

impl<R: BufRead> LzwReader<R> {
    pub(super) fn new(source: R) -> Self {
        let lzw = weezl::decode::Configuration::with_tiff_size_switch(weezl::BitOrder::Msb, 8)
            .with_yield_on_full_buffer(true)
            .build();
        Self {
            source,
            lzw,
            ended: false,
        }
    }
}

impl<R: BufRead> Read for LzwReader<R> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        // Each pass consumes input or produces output, or ends; the input
        // is finite, so this is bounded.
        while !self.ended && !out.is_empty() {
            let input = self.source.fill_buf()?;
            let exhausted = input.is_empty();
            let result = self.lzw.decode_bytes(input, out);
            self.source.consume(result.consumed_in);
            match result.status {
                Ok(weezl::LzwStatus::Done) => self.ended = true,
                Ok(weezl::LzwStatus::NoProgress) if exhausted => self.ended = true,
                Ok(_) => {}
                Err(e) if result.consumed_out == 0 => {
                    return Err(std::io::Error::new(std::io::ErrorKind::InvalidData, e));
                }
                Err(_) => self.ended = true,
            }
            if result.consumed_out > 0 {
                return Ok(result.consumed_out);
            }
            if matches!(result.status, Ok(weezl::LzwStatus::NoProgress)) && !exhausted {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    "LZW stream makes no progress",
                ));
            }
        }
        Ok(0)
    }
}

/// PackBits (TIFF 6.0 section 9): a header byte n, then n+1 literal bytes
/// (n >= 0) or one byte repeated 1-n times (n in -127..=-1); -128 is a no-op.
pub(super) struct PackBitsReader<R: Read> {
    source: R,
    literal_left: usize,
    repeat_left: usize,
    repeat_byte: u8,
}

impl<R: Read> PackBitsReader<R> {
    pub(super) fn new(source: R) -> Self {
        Self {
            source,
            literal_left: 0,
            repeat_left: 0,
            repeat_byte: 0,
        }
    }

    fn next_byte(&mut self) -> std::io::Result<Option<u8>> {
        let mut b = [0u8];
        Ok((self.source.read(&mut b)? == 1).then_some(b[0]))
    }
}

impl<R: Read> Read for PackBitsReader<R> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        // Bounded by the input: every header byte is consumed once.
        while self.literal_left == 0 && self.repeat_left == 0 {
            let Some(header) = self.next_byte()? else {
                return Ok(0);
            };
            let n = header as i8;
            if n >= 0 {
                self.literal_left = n as usize + 1;
            } else if n != -128 {
                let Some(byte) = self.next_byte()? else {
                    return Ok(0);
                };
                self.repeat_byte = byte;
                self.repeat_left = 1 + n.unsigned_abs() as usize;
            }
        }
        if self.repeat_left > 0 {
            let n = self.repeat_left.min(out.len());
            out[..n].fill(self.repeat_byte);
            self.repeat_left -= n;
            return Ok(n);
        }
        let want = self.literal_left.min(out.len());
        let n = self.source.read(&mut out[..want])?;
        self.literal_left -= n;
        Ok(n)
    }
}

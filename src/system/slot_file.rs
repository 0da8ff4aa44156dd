//! A checkpoint file of two slots written in turn, each with a counter and
//! a hash, so that a process killed in the middle of a write leaves the
//! other slot whole: the simulated rover's state and the planner's goal in
//! force survive a SIGKILL this way.

/// Bytes of the header that names what a file holds (a magic and a key).
pub const SLOT_FILE_HEADER_BYTES: usize = 16;

/// A file of a 16-byte header and two slots of `words` 64-bit words each,
/// written in turn; a slot is a counter, the words and their FNV-1a hash,
/// little-endian.
///
/// ```
/// use slipnav::system::slot_file::SlotFile;
///
/// let path = std::env::temp_dir().join(format!("slipnav-slot-doc-{}", std::process::id()));
/// let header = *b"SLIPDOC1\0\0\0\0\0\0\0\x07";
/// let whole = |w: &[u64]| Some(w.to_vec());
/// let (mut file, held) = SlotFile::open(&path, header, 2, whole)?;
/// assert_eq!(held, None, "a new file holds nothing");
/// file.write(&[1, 2])?;
/// file.write(&[3, 4])?;
/// drop(file);
/// // Reopened: the newest whole slot; another header (another key) holds nothing.
/// assert_eq!(SlotFile::open(&path, header, 2, whole)?.1, Some(vec![3, 4]));
/// let other = *b"SLIPDOC1\0\0\0\0\0\0\0\x08";
/// assert_eq!(SlotFile::open(&path, other, 2, whole)?.1, None);
/// std::fs::remove_file(&path)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct SlotFile {
    file: std::fs::File,
    counter: u64,
    words: usize,
    /// One slot's bytes, reserved at open: a write allocates nothing.
    buffer: Vec<u8>,
}

/// FNV-1a (64 bit) over the words' little-endian bytes.
fn fnv(words: impl IntoIterator<Item = u64>) -> u64 {
    words.into_iter().fold(0xcbf2_9ce4_8422_2325u64, |hash, w| {
        w.to_le_bytes()
            .iter()
            .fold(hash, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
    })
}

impl SlotFile {
    /// Opens (or starts) the file at `path` for slots of `words` words;
    /// with it, the newest whole slot that `accept` takes, if the file
    /// starts with `header`. A file of another header is started anew.
    pub fn open<T>(
        path: &std::path::Path,
        header: [u8; SLOT_FILE_HEADER_BYTES],
        words: usize,
        accept: impl Fn(&[u64]) -> Option<T>,
    ) -> Result<(Self, Option<T>), String> {
        use std::io::Read as _;
        use std::os::unix::fs::FileExt as _;
        let name = path.display();
        let slot_bytes = 8 * (words + 2);
        let mut bytes = Vec::new();
        if let Ok(mut file) = std::fs::File::open(path) {
            file.read_to_end(&mut bytes)
                .map_err(|e| format!("checkpoint {name}: {e}"))?;
        }
        let mut best: Option<(u64, T)> = None;
        let mut slot = vec![0u64; words + 2];
        if bytes.len() >= SLOT_FILE_HEADER_BYTES && bytes[..SLOT_FILE_HEADER_BYTES] == header {
            for raw in bytes[SLOT_FILE_HEADER_BYTES..].chunks_exact(slot_bytes).take(2) {
                for (word, chunk) in slot.iter_mut().zip(raw.chunks_exact(8)) {
                    let mut b = [0u8; 8];
                    b.copy_from_slice(chunk);
                    *word = u64::from_le_bytes(b);
                }
                if fnv(slot[..=words].iter().copied()) != slot[words + 1] {
                    continue;
                }
                if let Some(value) = accept(&slot[1..=words])
                    && best.as_ref().is_none_or(|(counter, _)| slot[0] > *counter)
                {
                    best = Some((slot[0], value));
                }
            }
        }
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(path)
            .map_err(|e| format!("checkpoint {name}: {e}"))?;
        if best.is_none() {
            file.set_len(0).map_err(|e| format!("checkpoint {name}: {e}"))?;
            file.write_all_at(&header, 0)
                .map_err(|e| format!("checkpoint {name}: {e}"))?;
        }
        let counter = best.as_ref().map_or(0, |(counter, _)| *counter);
        let file = Self {
            file,
            counter,
            words,
            buffer: vec![0u8; slot_bytes],
        };
        Ok((file, best.map(|(_, value)| value)))
    }

    /// Writes `words` (as many as the file's slots hold) into the older slot.
    pub fn write(&mut self, words: &[u64]) -> std::io::Result<()> {
        use std::os::unix::fs::FileExt as _;
        if words.len() != self.words {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("{} words for slots of {}", words.len(), self.words),
            ));
        }
        self.counter += 1;
        let hash = fnv(std::iter::once(self.counter).chain(words.iter().copied()));
        let all = std::iter::once(self.counter)
            .chain(words.iter().copied())
            .chain(std::iter::once(hash));
        for (chunk, word) in self.buffer.chunks_exact_mut(8).zip(all) {
            chunk.copy_from_slice(&word.to_le_bytes());
        }
        let slot = (self.counter % 2) as usize;
        let at = SLOT_FILE_HEADER_BYTES + slot * self.buffer.len();
        self.file.write_all_at(&self.buffer, at as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_torn_newest_slot_leaves_the_older_one_and_a_refused_slot_is_passed_over() {
        let path = std::env::temp_dir().join(format!("slipnav-slot-test-{}", std::process::id()));
        let _ = std::fs::remove_file(&path);
        let header = *b"SLIPTEST\0\0\0\0\0\0\0\x01";
        let whole = |w: &[u64]| Some(w.to_vec());
        let (mut file, _) = SlotFile::open(&path, header, 3, whole).unwrap();
        file.write(&[1, 1, 1]).unwrap();
        file.write(&[2, 2, 2]).unwrap();
        assert!(file.write(&[1]).is_err(), "a slot of another size");
        drop(file);
        // The second write went into slot 0 (2 % 2): tear it.
        let mut bytes = std::fs::read(&path).unwrap();
        bytes[SLOT_FILE_HEADER_BYTES + 12] ^= 0x40;
        std::fs::write(&path, &bytes).unwrap();
        assert_eq!(
            SlotFile::open(&path, header, 3, whole).unwrap().1,
            Some(vec![1, 1, 1])
        );
        // Whole but refused by `accept`: the other slot is taken.
        std::fs::write(&path, &bytes).unwrap();
        let (mut file, _) = SlotFile::open(&path, header, 3, whole).unwrap();
        file.write(&[9, 9, 9]).unwrap();
        drop(file);
        let no_nines = |w: &[u64]| (w[0] != 9).then(|| w.to_vec());
        assert_eq!(
            SlotFile::open(&path, header, 3, no_nines).unwrap().1,
            Some(vec![1, 1, 1])
        );
        let _ = std::fs::remove_file(&path);
    }
}

//! All-or-nothing output to a stream that cannot be taken back (stdout): the bytes are held
//! until the run has succeeded, then copied out in one go. A failed run writes nothing, so a
//! reader of the stream never sees a setpoint table cut short that looks complete.
//!
//! The first [`IN_MEMORY`] bytes are held in memory; past that, everything goes to an
//! anonymous temporary file (created in the temporary directory and unlinked at once, so
//! nothing is left behind even if the process is killed), keeping memory constant however
//! long the run is.

use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::PathBuf;

/// Bytes held in memory before the spool moves to a temporary file [B].
pub const IN_MEMORY: usize = 8 << 20;

/// Attempts at a fresh temporary name before giving up (names are per process and counter).
const NAME_TRIES: u32 = 64;

/// Output held back until [`Spool::release`]; dropped without it, it is discarded.
#[derive(Debug, Default)]
pub struct Spool {
    memory: Vec<u8>,
    file: Option<BufWriter<File>>,
}

impl Spool {
    /// An empty spool.
    pub fn new() -> Spool {
        Spool::default()
    }

    /// Opens the anonymous temporary file and moves what memory holds into it.
    fn spill(&mut self) -> io::Result<&mut BufWriter<File>> {
        if self.file.is_none() {
            let file = anonymous_file()?;
            let mut w = BufWriter::with_capacity(1 << 16, file);
            w.write_all(&self.memory)?;
            self.memory = Vec::new();
            self.file = Some(w);
        }
        Ok(self.file.as_mut().expect("just opened"))
    }

    /// Copies everything written so far to `out`, in order, and flushes it.
    pub fn release(self, out: &mut impl Write) -> io::Result<()> {
        match self.file {
            None => out.write_all(&self.memory)?,
            Some(w) => {
                let mut file = w.into_inner().map_err(|e| e.into_error())?;
                file.seek(SeekFrom::Start(0))?;
                io::copy(&mut file, out)?;
            }
        }
        out.flush()
    }
}

impl Write for Spool {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.file.is_none() && self.memory.len() + buf.len() <= IN_MEMORY {
            self.memory.extend_from_slice(buf);
            return Ok(buf.len());
        }
        self.spill()?.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        // Held back on purpose: nothing reaches the stream before `release`.
        Ok(())
    }
}

/// A read-write file with no name: created exclusively in the temporary directory, then
/// unlinked while open.
fn anonymous_file() -> io::Result<File> {
    let dir = std::env::temp_dir();
    let mut last = None;
    for n in 0..NAME_TRIES {
        let path: PathBuf = dir.join(format!(".pendant-spool-{}-{n}", std::process::id()));
        match OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&path)
        {
            Ok(f) => {
                std::fs::remove_file(&path)?;
                return Ok(f);
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| io::Error::other("no temporary name was free")))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic bytes of a given length.
    fn bytes(n: usize) -> Vec<u8> {
        (0..n).map(|i| (i * 31 % 251) as u8).collect()
    }

    #[test]
    fn small_output_is_released_from_memory_unchanged() {
        let data = bytes(1000);
        let mut s = Spool::new();
        s.write_all(&data[..300]).unwrap();
        s.write_all(&data[300..]).unwrap();
        assert!(s.file.is_none());
        let mut out = Vec::new();
        s.release(&mut out).unwrap();
        assert_eq!(out, data);
    }

    #[test]
    fn large_output_goes_through_a_file_unchanged() {
        let data = bytes(IN_MEMORY + 123_457);
        let mut s = Spool::new();
        for chunk in data.chunks(65_536) {
            s.write_all(chunk).unwrap();
        }
        assert!(s.file.is_some(), "past IN_MEMORY the spool is a file");
        assert!(s.memory.is_empty());
        let mut out = Vec::new();
        s.release(&mut out).unwrap();
        assert_eq!(out.len(), data.len());
        assert!(out == data);
    }

    #[test]
    fn a_dropped_spool_leaves_no_file() {
        let mut s = Spool::new();
        s.write_all(&bytes(IN_MEMORY + 1)).unwrap();
        s.flush().unwrap();
        assert!(s.file.is_some());
        drop(s);
        let left = std::fs::read_dir(std::env::temp_dir())
            .unwrap()
            .filter_map(Result::ok)
            .any(|e| {
                e.file_name()
                    .to_string_lossy()
                    .starts_with(&format!(".pendant-spool-{}-", std::process::id()))
            });
        assert!(!left);
    }
}

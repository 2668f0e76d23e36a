//! Files that appear under their name only when complete: write to a temporary sibling, then
//! rename. A run that fails (or panics) leaves no partial file under the asked name.
//!
//! The commit syncs the file to disk before the rename. For a large file that final sync
//! would have to write the whole file at the end (the kernel starts writing dirty pages on
//! its own only after about 30 s or gigabytes), so once a file has grown past
//! [`WRITEBACK_EVERY`], a helper thread syncs what has been written so far, again after every
//! further [`WRITEBACK_EVERY`]: the disk works while the run goes on, and the commit's sync has
//! only the tail left. The helper waits on the disk, not on the CPU.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, SyncSender, TrySendError};
use std::thread::{self, JoinHandle};

/// Bytes written between two background syncs [B].
pub const WRITEBACK_EVERY: u64 = 32 << 20;

/// A buffered output file that is renamed into place by [`AtomicFile::commit`]; dropped
/// without a commit, it removes its temporary file.
#[derive(Debug)]
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
    /// Bytes written since the last background sync was asked for.
    since_sync: u64,
    flusher: Option<Flusher>,
}

/// The helper thread that syncs the file while it is written (on a clone of its handle).
#[derive(Debug)]
struct Flusher {
    /// Asks for a sync; room for one request, so that requests made while a sync is running
    /// fold into one.
    ask: SyncSender<()>,
    /// Ends when the sender is dropped, with the first error a sync met.
    done: JoinHandle<io::Result<()>>,
}

impl Flusher {
    fn start(file: File) -> Flusher {
        let (ask, asked) = mpsc::sync_channel::<()>(1);
        let done = thread::spawn(move || {
            for () in asked {
                file.sync_data()?;
            }
            Ok(())
        });
        Flusher { ask, done }
    }

    /// Stops the helper after the sync it is running, if any; returns the first error a sync
    /// met (which the final sync might no longer see, since the kernel reports a write-back
    /// error once per open file).
    fn stop(self) -> io::Result<()> {
        drop(self.ask);
        self.done
            .join()
            .unwrap_or_else(|_| Err(io::Error::other("the write-back thread panicked")))
    }
}

impl AtomicFile {
    /// Creates the temporary sibling of `target` (same directory, so the rename is atomic).
    pub fn create(target: &Path) -> io::Result<AtomicFile> {
        let name = target.file_name().ok_or_else(|| {
            io::Error::new(io::ErrorKind::InvalidInput, "output path has no file name")
        })?;
        let mut temp_name = std::ffi::OsString::from(".");
        temp_name.push(name);
        temp_name.push(format!(".{}.partial", std::process::id()));
        let temp = target.with_file_name(temp_name);
        let file = File::create(&temp)?;
        Ok(AtomicFile {
            target: target.to_path_buf(),
            temp,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
            since_sync: 0,
            flusher: None,
        })
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(mut self) -> io::Result<()> {
        let writer = self.writer.take().expect("writer present until commit");
        let file = writer.into_inner().map_err(|e| e.into_error())?;
        if let Some(f) = self.flusher.take() {
            f.stop()?;
        }
        file.sync_all()?;
        drop(file);
        fs::rename(&self.temp, &self.target)
    }

    /// Counts `n` more bytes written and asks for a background sync every `WRITEBACK_EVERY`.
    fn wrote(&mut self, n: usize) -> io::Result<()> {
        self.since_sync += n as u64;
        if self.since_sync < WRITEBACK_EVERY {
            return Ok(());
        }
        self.since_sync = 0;
        if self.flusher.is_none() {
            let file = self
                .writer
                .as_ref()
                .expect("writer present until commit")
                .get_ref()
                .try_clone()?;
            self.flusher = Some(Flusher::start(file));
        }
        let f = self.flusher.as_ref().expect("started above");
        match f.ask.try_send(()) {
            // Full: a request is already waiting, which covers these bytes too.
            Ok(()) | Err(TrySendError::Full(())) => Ok(()),
            // The helper has stopped on an error: report it now.
            Err(TrySendError::Disconnected(())) => self
                .flusher
                .take()
                .map_or(Ok(()), Flusher::stop)
                .and(Err(io::Error::other(
                    "the background sync of the output stopped",
                ))),
        }
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self
            .writer
            .as_mut()
            .expect("writer present until commit")
            .write(buf)?;
        self.wrote(n)?;
        Ok(n)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer
            .as_mut()
            .expect("writer present until commit")
            .write_all(buf)?;
        self.wrote(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        self.writer
            .as_mut()
            .expect("writer present until commit")
            .flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            if let Some(f) = self.flusher.take() {
                let _ = f.stop();
            }
            let _ = fs::remove_file(&self.temp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("pendant-atomic-{}-{name}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        dir.join("out.csv")
    }

    #[test]
    fn committed_file_appears_whole() {
        let path = scratch("commit");
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"a,b\n1,2\n").unwrap();
        assert!(!path.exists(), "nothing under the name before commit");
        f.commit().unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "a,b\n1,2\n");
        fs::remove_dir_all(path.parent().unwrap()).unwrap();
    }

    /// A file past several background syncs comes out whole, and one dropped after them still
    /// leaves nothing.
    #[test]
    fn large_files_sync_in_the_background_and_commit_whole() {
        let path = scratch("large");
        let row: Vec<u8> = (0..=255u8).cycle().take(1000).collect();
        let rows = (3 * WRITEBACK_EVERY / 1000 + 7) as usize;
        let mut f = AtomicFile::create(&path).unwrap();
        for _ in 0..rows {
            f.write_all(&row).unwrap();
        }
        assert!(f.flusher.is_some(), "the helper started");
        f.commit().unwrap();
        let back = fs::read(&path).unwrap();
        assert_eq!(back.len(), rows * row.len());
        assert!(back.chunks(row.len()).all(|c| c == row.as_slice()));
        fs::remove_file(&path).unwrap();
        {
            let mut f = AtomicFile::create(&path).unwrap();
            for _ in 0..rows {
                f.write_all(&row).unwrap();
            }
        }
        let left: Vec<_> = fs::read_dir(path.parent().unwrap()).unwrap().collect();
        assert!(left.is_empty(), "temporary file removed: {left:?}");
        fs::remove_dir_all(path.parent().unwrap()).unwrap();
    }

    #[test]
    fn dropped_file_leaves_nothing() {
        let path = scratch("drop");
        {
            let mut f = AtomicFile::create(&path).unwrap();
            f.write_all(b"partial").unwrap();
        }
        let left: Vec<_> = fs::read_dir(path.parent().unwrap()).unwrap().collect();
        assert!(left.is_empty(), "temporary file removed: {left:?}");
        fs::remove_dir_all(path.parent().unwrap()).unwrap();
    }
}

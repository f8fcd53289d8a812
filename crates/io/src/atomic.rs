//! Atomic file replacement: readers of `path` see the old file or the complete new one, never a
//! partial write, and a failed write leaves nothing behind.

use std::io::Write;
use std::path::Path;

use crate::error::IoError;

/// Writes `bytes` to `path` atomically.
///
/// The bytes go to a hidden temporary file in the same directory (`.NAME.XXXXXX.tmp`), which is
/// flushed to disk (a file staged in an [`OutputSet`](crate::OutputSet) when its set is
/// committed) and then renamed over `path`. On any error the temporary file is removed and
/// `path` is untouched (an existing file there keeps its old content). The new file gets the
/// usual permissions (`0o666` less the umask on Unix), not the private ones of a temporary file.
///
/// Errors name `path`: a missing directory, a directory at `path`, no permission, a full disk.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    write_atomic_with(path, |out| out.write_all(bytes))
}

/// [`write_atomic`] of what `write` writes to the file (through a buffer), so a large file is
/// never held whole in memory.
pub(crate) fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), IoError> {
    let fail = |what: &str, e: std::io::Error| IoError::new(path, format!("{what}: {e}"));
    let file_name = path
        .file_name()
        .ok_or_else(|| IoError::new(path, "the path does not name a file"))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(IoError::new(
            path,
            format!("the directory {} does not exist", dir.display()),
        ));
    }
    let mut prefix = std::ffi::OsString::from(".");
    prefix.push(file_name);
    prefix.push(".");
    let mut tmp = temp_builder(&prefix)
        .tempfile_in(dir)
        .map_err(|e| fail("cannot create a temporary file beside it", e))?;
    let mut buffered = std::io::BufWriter::new(tmp.as_file_mut());
    write(&mut buffered)
        .and_then(|()| buffered.flush())
        .map_err(|e| fail("cannot write the temporary file", e))?;
    drop(buffered);
    // A staged output is flushed with the rest of its set when the set is committed
    // (`OutputSet::commit`, all files side by side), so its writer need not wait on the disk;
    // its writes are started now, to be done or under way by then.
    if crate::output_set::is_staged(path) {
        start_writeback(tmp.as_file());
    } else {
        tmp.as_file()
            .sync_all()
            .map_err(|e| fail("cannot flush the temporary file to disk", e))?;
    }
    // On failure `persist` hands the temporary file back inside the error; dropping it deletes it.
    tmp.persist(path)
        .map_err(|e| fail("cannot move the finished file into place", e.error))?;
    Ok(())
}

/// Starts the disk writes of `file`'s data without waiting for them (Linux). Only a head
/// start: at 160k vertices the set's flush at commit waited 0.05-0.07 s on 113 MB that the
/// disk could have been writing while the other outputs were drawn. Its outcome is not
/// checked, as the flush at commit is what makes the data durable and reports failures.
fn start_writeback(file: &std::fs::File) {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        // SAFETY: `file` is open for the call's duration; the call only schedules writes of
        // its dirty pages and touches no memory of ours.
        unsafe {
            libc::sync_file_range(file.as_raw_fd(), 0, 0, libc::SYNC_FILE_RANGE_WRITE);
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = file;
}

fn temp_builder(prefix: &std::ffi::OsStr) -> tempfile::Builder<'_, 'static> {
    let mut builder = tempfile::Builder::new();
    builder.prefix(prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder
}

//! Opening untrusted input files: once, without blocking, checked as opened, read within a
//! limit.
//!
//! A file is opened with `O_NONBLOCK` (Unix), so that a FIFO or a device is refused instead of
//! waited on; the opened handle is checked (a regular file, its size against the limit) and
//! read with the limit enforced while reading, so that a file that grows after the check
//! cannot pass it. Where it really lies is read from the opened handle (`/proc/self/fd` on
//! Linux; the canonical path elsewhere), so that a check of its directory is a check of the
//! file actually read, not of a path a swapped link could redirect.

use crate::error::{check_size, Result, Subject};
use std::io::Read;
use std::path::{Path, PathBuf};

/// An opened regular file: where it really is, and the handle to read it from.
pub(crate) struct OpenedFile {
    /// The path of the opened file.
    pub(crate) resolved: PathBuf,
    file: std::fs::File,
    len: u64,
    what: Subject,
    limit: u64,
}

/// Why [`open`] refused a path that names no regular file.
pub(crate) fn not_regular() -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file")
}

/// Opens `path` for reading without blocking and checks what was opened: a regular file of at
/// most `limit` bytes (`what` names it in [`crate::Error::TooLarge`]).
///
/// # Errors
/// [`crate::Error::Io`] (`NotFound`; `InvalidInput` for a file that is not a regular file, see
/// [`not_regular`]), [`crate::Error::TooLarge`].
pub(crate) fn open(path: &Path, what: Subject, limit: u64) -> Result<OpenedFile> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    // The path in the message (the kind kept: callers and Python map on it).
    let named = |e: std::io::Error| std::io::Error::new(e.kind(), format!("{}: {e}", path.display()));
    let file = options.open(path).map_err(named)?;
    let meta = file.metadata().map_err(named)?;
    if !meta.is_file() {
        return Err(named(not_regular()).into());
    }
    check_size(what, meta.len(), limit)?;
    let resolved = match resolved_path(&file) {
        Some(p) => p,
        None => path.canonicalize()?,
    };
    Ok(OpenedFile {
        resolved,
        file,
        len: meta.len(),
        what,
        limit,
    })
}

/// The path of an open file as the kernel has it (Linux).
fn resolved_path(file: &std::fs::File) -> Option<PathBuf> {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        std::fs::read_link(format!("/proc/self/fd/{}", file.as_raw_fd())).ok()
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = file;
        None
    }
}

impl OpenedFile {
    /// Reads the whole file, at most the limit whatever its size was when opened.
    ///
    /// # Errors
    /// [`crate::Error::TooLarge`] for a file that grew past the limit, I/O errors.
    pub(crate) fn read(self) -> Result<Vec<u8>> {
        let mut bytes = Vec::with_capacity(usize::try_from(self.len.min(self.limit)).unwrap_or(0));
        self.file
            .take(self.limit.saturating_add(1))
            .read_to_end(&mut bytes)?;
        check_size(self.what, bytes.len() as u64, self.limit)?;
        Ok(bytes)
    }
}

/// The UTF-8 text of a hand file at `path`, opened and read as [`open`] and
/// [`OpenedFile::read`] do (`what` names it in [`crate::Error::TooLarge`]).
///
/// # Errors
/// As [`open`] and [`OpenedFile::read`]; [`crate::Error::Io`] (`InvalidData`) for text that is
/// not UTF-8.
pub(crate) fn read_text(path: &Path, what: Subject, limit: u64) -> Result<String> {
    let bytes = open(path, what, limit)?.read()?;
    String::from_utf8(bytes)
        .map_err(|e| crate::Error::Io(std::io::Error::new(std::io::ErrorKind::InvalidData, e)))
}

/// The directory of a file path, `.` for a bare name (whose parent is the empty path).
pub(crate) fn dir_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> PathBuf {
        let d = std::env::temp_dir().join(format!("forceflow-files-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn regular_files_within_the_limit_are_read_once_opened() {
        let p = dir().join("ten.bin");
        std::fs::write(&p, [7u8; 10]).unwrap();
        let f = open(&p, Subject::Named("test file"), 10).unwrap();
        assert_eq!(f.resolved, p.canonicalize().unwrap());
        // Grown after the check: the read still stops at the limit.
        std::fs::write(&p, [7u8; 11]).unwrap();
        assert!(matches!(
            f.read(),
            Err(crate::Error::TooLarge {
                size: 11,
                limit: 10,
                ..
            })
        ));
        assert!(matches!(
            open(&p, Subject::Named("test file"), 10),
            Err(crate::Error::TooLarge { size: 11, .. })
        ));
        assert_eq!(
            open(&p, Subject::Named("test file"), 11).unwrap().read().unwrap(),
            vec![7u8; 11]
        );
    }

    #[test]
    fn directories_and_fifos_are_refused_without_blocking() {
        let kind = |r: Result<OpenedFile>| match r {
            Err(crate::Error::Io(e)) => e.kind(),
            Err(e) => panic!("{e}"),
            Ok(_) => panic!("opened"),
        };
        assert_eq!(
            kind(open(&dir(), Subject::Named("t"), 10)),
            std::io::ErrorKind::InvalidInput
        );
        assert_eq!(
            kind(open(&dir().join("absent"), Subject::Named("t"), 10)),
            std::io::ErrorKind::NotFound
        );
        // The message names the file.
        let e = open(&dir().join("absent"), Subject::Named("t"), 10)
            .err()
            .unwrap();
        assert!(
            e.to_string()
                .contains(&format!("{}", dir().join("absent").display())),
            "{e}"
        );
        #[cfg(unix)]
        {
            let fifo = dir().join("fifo");
            let _ = std::fs::remove_file(&fifo);
            let made = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
            assert!(made.success());
            assert_eq!(
                kind(open(&fifo, Subject::Named("t"), 10)),
                std::io::ErrorKind::InvalidInput
            );
        }
    }
}

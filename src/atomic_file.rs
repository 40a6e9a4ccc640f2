//! Safe file writes, the one implementation behind every report, export, model and scenario
//! save: the bytes go to a new temporary file in the target's directory, which is synced and
//! renamed over the target (and the directory synced, on unix), so the target always holds
//! either its old content or the complete new one: a failed, interrupted or out-of-space write
//! leaves the old file byte-identical.
//!
//! What is written where:
//! - The temporary file has an unpredictable name and is created exclusively (`O_EXCL`, by the
//!   `tempfile` crate), so a file or symbolic link planted at a guessable name is never
//!   followed or overwritten.
//! - A target that exists and is not a regular file (a directory, FIFO, device, socket) is
//!   refused with [`WriteError::NotAFile`]: renaming over it would replace, say, `/dev/null`
//!   or a named pipe with a regular file.
//! - A target that is a symbolic link is written through: the file the link points to (all
//!   links resolved) is replaced and the link is kept, as a user who links a scenario from a
//!   dotfiles repository expects. A link to nothing is refused ([`WriteError::DanglingLink`]),
//!   since it would create a file at a place the user never named; so is a link to a
//!   non-regular file.
//! - The old file's permission bits are kept (a 0600 file stays 0600); a new file gets
//!   0666 less the umask, as `File::create` gives. The owner is not kept (changing it needs
//!   privileges), and hard links to the old file go on holding the old content.

use std::fs::Permissions;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Why a write was refused or failed; the target is untouched in every case.
///
/// The messages say why, not which target: every caller names the target in its own words
/// (`--json out.json: cannot write the file: ...`, `cannot write scenario tour.toml: ...`).
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error("it is {kind}, not a regular file (refusing to replace it)")]
    NotAFile { path: PathBuf, kind: &'static str },
    #[error("it is a symbolic link to {target}, which does not exist")]
    DanglingLink { path: PathBuf, target: PathBuf },
    #[error("directory {dir} does not exist")]
    NoDirectory { path: PathBuf, dir: PathBuf },
    #[error("cannot create a temporary file in {dir}: {source}")]
    TempFile {
        path: PathBuf,
        dir: PathBuf,
        source: io::Error,
    },
    #[error("{source}")]
    Io { path: PathBuf, source: io::Error },
}

impl WriteError {
    /// The target the write was for (as the caller named it).
    pub fn path(&self) -> &Path {
        match self {
            WriteError::NotAFile { path, .. }
            | WriteError::DanglingLink { path, .. }
            | WriteError::NoDirectory { path, .. }
            | WriteError::TempFile { path, .. }
            | WriteError::Io { path, .. } => path,
        }
    }
}

/// Where a write to `path` lands: the file itself, or for a symbolic link the file it points
/// to; and that file's metadata when it exists.
struct Destination {
    file: PathBuf,
    dir: PathBuf,
    existing: Option<std::fs::Metadata>,
}

fn destination(path: &Path) -> Result<Destination, WriteError> {
    let io_err = |source| WriteError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => match std::fs::canonicalize(path) {
            Ok(resolved) => resolved,
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                return Err(WriteError::DanglingLink {
                    path: path.to_path_buf(),
                    target: std::fs::read_link(path).map_err(io_err)?,
                });
            }
            Err(e) => return Err(io_err(e)),
        },
        _ => path.to_path_buf(),
    };
    let existing = match std::fs::metadata(&file) {
        Ok(m) if m.is_file() => Some(m),
        Ok(m) => {
            return Err(WriteError::NotAFile {
                path: path.to_path_buf(),
                kind: kind_of(&m.file_type()),
            });
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => None,
        Err(e) => return Err(io_err(e)),
    };
    let dir = match file.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(WriteError::NoDirectory {
            path: path.to_path_buf(),
            dir,
        });
    }
    Ok(Destination {
        file,
        dir,
        existing,
    })
}

/// "a directory", "a FIFO", ... for the refusal message.
fn kind_of(t: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "something other than a file"
    }
}

/// Checks that `path` could be written (see the module documentation for what is refused)
/// without writing anything, so a command can refuse a bad output before its work.
pub fn check_target(path: &Path) -> Result<(), WriteError> {
    destination(path).map(|_| ())
}

/// A file being written: [`Write`] to it, then [`AtomicFile::commit`] moves it into place.
/// Dropped without a commit, it removes its temporary file and leaves the target as it was.
pub struct AtomicFile {
    path: PathBuf,
    dest: Destination,
    tmp: tempfile::NamedTempFile,
}

impl AtomicFile {
    /// Starts writing `path`: refuses a target that is not a regular file (or a link to one)
    /// and creates the temporary file beside the file that will be replaced.
    pub fn create(path: &Path) -> Result<AtomicFile, WriteError> {
        let dest = destination(path)?;
        let name = dest
            .file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut builder = tempfile::Builder::new();
        // A dot file named after the target, so a leftover (power cut) says what it was.
        let prefix = format!(".{name}.");
        builder.prefix(&prefix).suffix(".tmp");
        let permissions = creation_permissions(&dest);
        #[cfg(unix)]
        if let Some(p) = &permissions {
            builder.permissions(p.clone());
        }
        let tmp = builder
            .tempfile_in(&dest.dir)
            .map_err(|source| WriteError::TempFile {
                path: path.to_path_buf(),
                dir: dest.dir.clone(),
                source,
            })?;
        // The umask applied to the creation mode; setting the mode again gives the old
        // file's exact bits (never more than it had).
        if let (Some(p), Some(_)) = (permissions, &dest.existing) {
            tmp.as_file()
                .set_permissions(p)
                .map_err(|source| WriteError::Io {
                    path: path.to_path_buf(),
                    source,
                })?;
        }
        Ok(AtomicFile {
            path: path.to_path_buf(),
            dest,
            tmp,
        })
    }

    /// The target as the caller named it.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Syncs the file, renames it over the target and syncs the directory; on error the
    /// temporary file is removed and the target is untouched.
    pub fn commit(self) -> Result<(), WriteError> {
        let io_err = |source| WriteError::Io {
            path: self.path.clone(),
            source,
        };
        self.tmp.as_file().sync_all().map_err(io_err)?;
        self.tmp
            .persist(&self.dest.file)
            .map_err(|e| io_err(e.error))?;
        sync_dir(&self.dest.dir).map_err(io_err)
    }
}

/// Writes go to the file itself, not through `NamedTempFile`'s `Write`, whose errors name the
/// temporary file (which the user never asked for and which is removed on failure).
impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.tmp.as_file_mut().write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.tmp.as_file_mut().flush()
    }
}

/// The creation mode of the temporary file: the old file's permissions, or for a new file
/// 0666, which the umask then reduces as for `File::create` (elsewhere than unix, the
/// platform's default).
fn creation_permissions(dest: &Destination) -> Option<Permissions> {
    if let Some(m) = &dest.existing {
        return Some(m.permissions());
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        Some(Permissions::from_mode(0o666))
    }
    #[cfg(not(unix))]
    None
}

/// Makes the rename durable. File systems that cannot sync a directory (EINVAL) have nothing
/// more to do: the file itself is synced.
#[cfg(unix)]
fn sync_dir(dir: &Path) -> io::Result<()> {
    match std::fs::File::open(dir)?.sync_all() {
        Err(e) if e.kind() == io::ErrorKind::InvalidInput => Ok(()),
        r => r,
    }
}

#[cfg(not(unix))]
fn sync_dir(_dir: &Path) -> io::Result<()> {
    Ok(())
}

/// Writes `bytes` to `path` safely (see the module documentation); on error the temporary
/// file is removed and `path` is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(bytes).map_err(|source| WriteError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    file.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_the_file_and_leaves_no_temporary_behind() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        std::fs::write(&p, "old").unwrap();
        write_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let missing = dir.path().join("no").join("b.txt");
        let e = write_atomic(&missing, b"x").unwrap_err();
        assert!(matches!(e, WriteError::NoDirectory { .. }), "{e}");
        assert_eq!(e.path(), missing);
    }

    #[test]
    fn a_dropped_file_leaves_the_target_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        std::fs::write(&p, "old").unwrap();
        let mut f = AtomicFile::create(&p).unwrap();
        f.write_all(b"half").unwrap();
        drop(f);
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}

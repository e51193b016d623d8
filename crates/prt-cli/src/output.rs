//! Output files written whole or not at all: to a temporary name beside the
//! target (`.NAME.XXXXXX.partial`), renamed into place when complete (and
//! removed if the run fails, is interrupted or is dropped before). `-` is
//! standard output, and a target that is not a regular file (a pipe,
//! /dev/stdout) is written directly, since it cannot be renamed over.
//!
//! Every temporary and every file renamed into place is in the registry of
//! [`crate::stop`], which removes them when the run is stopped.
//!
//! A target the user named (`--csv`, `--json`, `--mcap`, `synth -o`) that
//! is a symbolic link is written where the link points. A file this program
//! names itself in an output folder (a trace, the trace index) is never
//! written through a link: [`AtomicFile::create_in_folder`] refuses an
//! existing symbolic link or other file that is not a regular file there
//! (an `lstat`), and the rename that puts the file into place replaces a
//! directory entry, never what a link points to.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use tempfile::NamedTempFile;

use crate::stop::{self, Written};

/// A file being written: a temporary beside the target until [`AtomicFile::commit`].
/// Dropped uncommitted (an error, an interrupt), the temporary is removed.
pub struct AtomicFile {
    target: PathBuf,
    shown: PathBuf,
    temporary: PathBuf,
    writer: Option<BufWriter<NamedTempFile>>,
}

/// Why [`AtomicFile::create_in_folder`] would not write a file: what is
/// at the path already.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NotRegular {
    SymbolicLink,
    Directory,
    Other,
}

impl std::fmt::Display for NotRegular {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            NotRegular::SymbolicLink => "a symbolic link, which is not followed",
            NotRegular::Directory => "a directory",
            NotRegular::Other => "not a regular file",
        })
    }
}

/// What is at `path` if it is there and not a regular file, not following
/// a symbolic link.
pub fn not_regular(path: &Path) -> Option<NotRegular> {
    let meta = std::fs::symlink_metadata(path).ok()?;
    let kind = meta.file_type();
    if kind.is_symlink() {
        Some(NotRegular::SymbolicLink)
    } else if kind.is_dir() {
        Some(NotRegular::Directory)
    } else if !kind.is_file() {
        Some(NotRegular::Other)
    } else {
        None
    }
}

/// Where a user-named output's temporary and rename go: an existing file
/// through its symbolic links, a new one as named.
fn resolved_target(path: &Path) -> Result<PathBuf> {
    match std::fs::metadata(path) {
        Ok(meta) if !meta.is_file() => {
            bail!("cannot write {}: not a regular file", path.display())
        }
        // an existing file: write beside what it really is (through symlinks)
        Ok(_) => Ok(std::fs::canonicalize(path).unwrap_or_else(|_| path.to_owned())),
        Err(_) => Ok(path.to_owned()),
    }
}

fn folder_of(target: &Path) -> &Path {
    match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

fn name_of(target: &Path) -> String {
    target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

impl AtomicFile {
    /// Starts writing `path` (a regular file, or a new one), which the user
    /// named: an existing symbolic link is followed.
    pub fn create(path: &Path) -> Result<AtomicFile> {
        let target = resolved_target(path)?;
        AtomicFile::start(target, path)
    }

    /// Starts writing `path`, a name this program chose in an output folder:
    /// an existing symbolic link, directory or other non-regular file there
    /// is refused (`Ok(Err(..))`), never followed.
    pub fn create_in_folder(path: &Path) -> Result<std::result::Result<AtomicFile, NotRegular>> {
        if let Some(what) = not_regular(path) {
            return Ok(Err(what));
        }
        AtomicFile::start(path.to_owned(), path).map(Ok)
    }

    fn start(target: PathBuf, shown: &Path) -> Result<AtomicFile> {
        let dir = folder_of(&target);
        let prefix = format!(".{}.", name_of(&target));
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".partial");
        // what a plain `File::create` gives (0666 less the umask, which the
        // kernel applies), not a temporary file's 0600
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        // created and registered under the registry's lock, so that a second
        // signal's cleanup sees it
        let file = stop::with_registry(|r| {
            let file = builder.tempfile_in(dir)?;
            r.add_temporary(file.path());
            Ok::<_, std::io::Error>(file)
        })
        .with_context(|| format!("cannot write {}", shown.display()))?;
        Ok(AtomicFile {
            temporary: file.path().to_owned(),
            target,
            shown: shown.to_owned(),
            writer: Some(BufWriter::new(file)),
        })
    }

    /// The writer. It is there until [`AtomicFile::commit`] takes it.
    pub fn writer(&mut self) -> Result<&mut BufWriter<NamedTempFile>> {
        let shown = &self.shown;
        self.writer
            .as_mut()
            .ok_or_else(|| anyhow::anyhow!("cannot write {}: already closed", shown.display()))
    }

    fn io_writer(&mut self) -> std::io::Result<&mut BufWriter<NamedTempFile>> {
        self.writer
            .as_mut()
            .ok_or_else(|| std::io::Error::other("the file is already closed"))
    }

    /// Flushes, syncs and renames the file into place, as `kind` in the registry.
    pub fn commit(mut self, kind: Written) -> Result<()> {
        let shown = self.shown.display().to_string();
        let Some(writer) = self.writer.take() else {
            bail!("cannot write {shown}: already closed");
        };
        let file = writer
            .into_inner()
            .map_err(|e| e.into_error())
            .with_context(|| format!("cannot write {shown}"))?;
        // a file written anew keeps the permissions of the one it replaces
        // (not through a link: the target is a regular file or none here),
        // given before the sync and the rename, so that a journal that
        // keeps the rename keeps them too
        if let Ok(meta) = std::fs::symlink_metadata(&self.target)
            && meta.is_file()
        {
            let _ = file.as_file().set_permissions(meta.permissions());
        }
        // the data and what finds it (the size, the blocks) on the disk
        // before the rename puts it in place, so that even after a power
        // cut the name holds the whole file or the old one; `fdatasync`,
        // not `fsync`, as the times it would also write need not survive
        // (on ext4, 0.2 ms of a 2.9 ms one-route run less)
        file.as_file()
            .sync_data()
            .with_context(|| format!("cannot write {shown}"))?;
        let (target, temporary) = (&self.target, &self.temporary);
        stop::with_registry(|r| {
            // a signal that came while this file was written: not into place
            // (the temporary goes as `file` drops)
            let moved =
                stop::check_io().and_then(|()| file.persist(target).map(drop).map_err(|e| e.error));
            r.forget_temporary(temporary);
            if moved.is_ok() {
                r.add_committed(target, kind);
            }
            moved
        })
        .with_context(|| format!("cannot move {shown} into place"))
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Some(writer) = self.writer.take() {
            // the temporary goes (its buffer is not written out first)
            let (file, _) = writer.into_parts();
            stop::with_registry(|r| {
                drop(file);
                r.forget_temporary(&self.temporary);
            });
        }
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.io_writer()?.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.io_writer()?.flush()
    }
}

/// An output that is either a file written atomically or a stream written directly.
pub enum Out {
    File(AtomicFile),
    Direct(Box<dyn Write>),
}

impl Out {
    /// `-` is standard output; a target that is not a regular file is written directly.
    pub fn create(path: &Path) -> Result<Out> {
        if path == Path::new("-") {
            return Ok(Out::Direct(Box::new(std::io::stdout())));
        }
        if let Ok(meta) = std::fs::metadata(path)
            && !meta.is_file()
        {
            let f = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .with_context(|| format!("cannot write {}", path.display()))?;
            return Ok(Out::Direct(Box::new(f)));
        }
        Ok(Out::File(AtomicFile::create(path)?))
    }

    /// Commits a file; flushes a stream.
    pub fn finish(self) -> Result<()> {
        match self {
            Out::File(f) => f.commit(Written::Output),
            Out::Direct(mut w) => Ok(w.flush()?),
        }
    }
}

impl Write for Out {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Out::File(f) => f.io_writer()?.write(buf),
            Out::Direct(w) => w.write(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Out::File(f) => f.io_writer()?.flush(),
            Out::Direct(w) => w.flush(),
        }
    }
}

/// Writes `path` through `fill`; on any error the partial file is removed.
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<()>,
) -> Result<()> {
    let mut out = Out::create(path)?;
    fill(&mut out).with_context(|| format!("cannot write {}", path.display()))?;
    out.finish()
}

/// The temporaries an earlier run that was killed (SIGKILL, a power cut)
/// left beside the output `path`: `.NAME.XXXXXX.partial` in the folder it is
/// written in. None for standard output or a stream.
pub fn stale_partials(path: &Path) -> Vec<PathBuf> {
    if path == Path::new("-") {
        return Vec::new();
    }
    let Ok(target) = resolved_target(path) else {
        return Vec::new();
    };
    let name = name_of(&target);
    if name.is_empty() {
        return Vec::new();
    }
    partials_in(folder_of(&target), |middle| {
        middle
            .strip_prefix(name.as_str())
            .and_then(|rest| rest.strip_prefix('.'))
            .is_some_and(is_random_part)
    })
}

/// The stale temporaries of trace files (and the index) in a trace folder:
/// `.NAME.csv.XXXXXX.partial`.
pub fn stale_trace_partials(dir: &Path) -> Vec<PathBuf> {
    partials_in(dir, |middle| {
        middle
            .rsplit_once('.')
            .is_some_and(|(name, random)| name.ends_with(".csv") && is_random_part(random))
    })
}

/// tempfile's random part: letters and digits (six of them unless asked otherwise).
fn is_random_part(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_alphanumeric())
}

/// The files `.MIDDLE.partial` in `dir` whose MIDDLE passes `matches`, sorted.
fn partials_in(dir: &Path, matches: impl Fn(&str) -> bool) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut found: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .filter(|e| {
            let name = e.file_name();
            let name = name.to_string_lossy();
            name.strip_prefix('.')
                .and_then(|n| n.strip_suffix(".partial"))
                .is_some_and(&matches)
        })
        .map(|e| e.path())
        .collect();
    found.sort();
    found
}

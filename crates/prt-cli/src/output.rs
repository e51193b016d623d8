//! Output files written whole or not at all: to a temporary name beside the
//! target, renamed into place when complete (and removed if the run fails
//! or is dropped before). `-` is standard output, and a target that is not a
//! regular file (a pipe, /dev/stdout) is written directly, since it cannot
//! be renamed over.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use tempfile::NamedTempFile;

/// A file being written: a temporary beside the target until [`AtomicFile::commit`].
/// Dropped uncommitted (an error, an interrupt), the temporary is removed.
pub struct AtomicFile {
    target: PathBuf,
    shown: PathBuf,
    writer: BufWriter<NamedTempFile>,
}

impl AtomicFile {
    /// Starts writing `path` (a regular file, or a new one).
    pub fn create(path: &Path) -> Result<AtomicFile> {
        let target = match std::fs::metadata(path) {
            Ok(meta) if !meta.is_file() => {
                bail!("cannot write {}: not a regular file", path.display())
            }
            // an existing file: write beside what it really is (through symlinks)
            Ok(_) => std::fs::canonicalize(path).unwrap_or_else(|_| path.to_owned()),
            Err(_) => path.to_owned(),
        };
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let prefix = format!(".{name}.");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".partial");
        // what a plain `File::create` gives (0666 less the umask, which the
        // kernel applies), not a temporary file's 0600
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let file = builder
            .tempfile_in(dir)
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(AtomicFile {
            target,
            shown: path.to_owned(),
            writer: BufWriter::new(file),
        })
    }

    pub fn writer(&mut self) -> &mut BufWriter<NamedTempFile> {
        &mut self.writer
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(self) -> Result<()> {
        let shown = self.shown.display().to_string();
        let file = self
            .writer
            .into_inner()
            .map_err(|e| e.into_error())
            .with_context(|| format!("cannot write {shown}"))?;
        file.as_file()
            .sync_all()
            .with_context(|| format!("cannot write {shown}"))?;
        // a file written anew keeps the permissions of the one it replaces
        if let Ok(meta) = std::fs::metadata(&self.target) {
            let _ = file.as_file().set_permissions(meta.permissions());
        }
        file.persist(&self.target)
            .map_err(|e| e.error)
            .with_context(|| format!("cannot move {shown} into place"))?;
        Ok(())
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
            Out::File(f) => f.commit(),
            Out::Direct(mut w) => Ok(w.flush()?),
        }
    }
}

impl Write for Out {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Out::File(f) => f.writer().write(buf),
            Out::Direct(w) => w.write(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Out::File(f) => f.writer().flush(),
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

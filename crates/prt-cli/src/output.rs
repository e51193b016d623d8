//! Output files written whole or not at all: to a temporary name beside the
//! target, renamed into place when complete (and removed if the run fails
//! or is dropped before). `-` is standard output, and a target that is not a
//! regular file (a pipe, /dev/stdout) is written directly, since it cannot
//! be renamed over.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// A file being written: a temporary beside the target until [`AtomicFile::commit`].
pub struct AtomicFile {
    target: PathBuf,
    shown: PathBuf,
    tmp: Option<PathBuf>,
    writer: Option<BufWriter<File>>,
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
        let tmp = temp_name(&target);
        let file =
            File::create(&tmp).with_context(|| format!("cannot write {}", path.display()))?;
        Ok(AtomicFile {
            target,
            shown: path.to_owned(),
            tmp: Some(tmp),
            writer: Some(BufWriter::new(file)),
        })
    }

    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("not committed yet")
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(mut self) -> Result<()> {
        let mut writer = self.writer.take().expect("committed once");
        let shown = self.shown.display().to_string();
        writer
            .flush()
            .with_context(|| format!("cannot write {shown}"))?;
        writer
            .get_ref()
            .sync_all()
            .with_context(|| format!("cannot write {shown}"))?;
        drop(writer);
        let tmp = self.tmp.take().expect("committed once");
        // a file written anew keeps the permissions of the one it replaces
        if let Ok(meta) = std::fs::metadata(&self.target) {
            let _ = std::fs::set_permissions(&tmp, meta.permissions());
        }
        if let Err(e) = std::fs::rename(&tmp, &self.target) {
            let _ = std::fs::remove_file(&tmp);
            return Err(e).with_context(|| format!("cannot move {shown} into place"));
        }
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Some(tmp) = self.tmp.take() {
            drop(self.writer.take());
            let _ = std::fs::remove_file(tmp);
        }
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

/// A temporary name beside `path`, unique within this process too.
fn temp_name(path: &Path) -> PathBuf {
    static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.partial-{}-{k}", std::process::id()))
}

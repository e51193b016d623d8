//! Output files written whole or not at all: to a temporary name beside the
//! target, renamed into place when complete. `-` is standard output, and a
//! target that is not a regular file (a pipe, /dev/stdout) is written
//! directly, since it cannot be renamed over.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// Writes `path` through `fill`; on any error the partial file is removed.
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<()>,
) -> Result<()> {
    if path == Path::new("-") {
        let mut out = std::io::stdout().lock();
        return fill(&mut out).and_then(|()| Ok(out.flush()?));
    }
    if let Ok(meta) = std::fs::metadata(path)
        && !meta.is_file()
    {
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        return fill(&mut file).with_context(|| format!("cannot write {}", path.display()));
    }
    write_file_atomically(path, |w| fill(w))
}

/// The same for formats that seek (MCAP): the target must be a regular file.
pub fn write_file_atomically(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> Result<()>,
) -> Result<()> {
    let target = match std::fs::metadata(path) {
        Ok(meta) if !meta.is_file() => bail!("cannot write {}: not a regular file", path.display()),
        // an existing file: write beside what it really is (through symlinks)
        Ok(_) => std::fs::canonicalize(path).unwrap_or_else(|_| path.to_owned()),
        Err(_) => path.to_owned(),
    };
    let tmp = temp_name(&target);
    let file = File::create(&tmp).with_context(|| format!("cannot write {}", path.display()))?;
    let _guard = RemoveOnDrop(&tmp);
    let mut writer = BufWriter::new(file);
    fill(&mut writer)
        .and_then(|()| {
            writer.flush()?;
            writer.get_ref().sync_all()?;
            Ok(())
        })
        .with_context(|| format!("cannot write {}", path.display()))?;
    drop(writer);
    std::fs::rename(&tmp, &target)
        .with_context(|| format!("cannot move {} into place", path.display()))?;
    Ok(())
}

/// Removes the temporary file unless it was renamed away.
struct RemoveOnDrop<'a>(&'a Path);

impl Drop for RemoveOnDrop<'_> {
    fn drop(&mut self) {
        if self.0.exists() {
            let _ = std::fs::remove_file(self.0);
        }
    }
}

fn temp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.partial-{}", std::process::id()))
}

//! Outputs checked against the inputs and against each other, by what file
//! each name is (device and inode for a file that exists, the real folder
//! and the name for one that does not), so that no spelling or link lets an
//! output replace an input or another output.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::format;
use crate::output::{stale_partials, stale_trace_partials};
use crate::say;

/// What a path is, to tell two names of one file apart from two files.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum FileKey {
    /// A file that is there: its device and inode (through symbolic links,
    /// which is where an output is written).
    Existing { dev: u64, ino: u64 },
    /// A file that is not there yet: the real path of its folder, and its name.
    New(PathBuf),
}

fn file_key(path: &Path) -> FileKey {
    use std::os::unix::fs::MetadataExt;
    match std::fs::metadata(path) {
        Ok(meta) => FileKey::Existing {
            dev: meta.dev(),
            ino: meta.ino(),
        },
        Err(_) => FileKey::New(real_location(path)),
    }
}

/// The real path of `path`'s folder (symbolic links and `..` resolved), with its name.
fn real_location(path: &Path) -> PathBuf {
    let parent = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let dir = std::fs::canonicalize(parent).unwrap_or_else(|_| parent.to_owned());
    match path.file_name() {
        Some(name) => dir.join(name),
        None => dir,
    }
}

/// The folders and names a path may stand for in a folder: as spelled (its
/// folder resolved), and, if it is there, the file it really is.
pub fn locations(path: &Path) -> Vec<PathBuf> {
    let mut out = vec![real_location(path)];
    if let Ok(real) = std::fs::canonicalize(path)
        && !out.contains(&real)
    {
        out.push(real);
    }
    out
}

/// Why an output cannot be written where it was asked.
#[derive(Debug, Clone, PartialEq)]
pub enum Clash {
    /// Two or more outputs name standard output.
    SharedStdout(Vec<&'static str>),
    /// Two outputs are one file.
    SameFile {
        a: (&'static str, PathBuf),
        b: (&'static str, PathBuf),
    },
    /// An output is an input file.
    ReplacesInput {
        flag: &'static str,
        output: PathBuf,
        what: String,
        input: PathBuf,
    },
}

impl fmt::Display for Clash {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Clash::SharedStdout(flags) => write!(
                f,
                "{} and {} both name -; give each output its own file",
                flags[0], flags[1]
            ),
            Clash::SameFile {
                a: (fa, pa),
                b: (fb, pb),
            } => {
                if pa == pb {
                    write!(f, "{fa} and {fb} both name {}", pa.display())?;
                } else {
                    write!(
                        f,
                        "{fa} and {fb} both name one file ({} and {})",
                        pa.display(),
                        pb.display()
                    )?;
                }
                write!(f, "; give each output its own file")
            }
            Clash::ReplacesInput {
                flag,
                output,
                what,
                input,
            } => write!(
                f,
                "{flag} {} is {what} {}: an output never replaces an input; give it another name",
                output.display(),
                input.display()
            ),
        }
    }
}

/// The outputs a run was asked for, by flag.
pub struct Outputs {
    /// The files (not standard output) and the folders.
    pub named: Vec<(&'static str, PathBuf)>,
    /// The flags that name standard output (`-`).
    pub stdout: Vec<&'static str>,
}

impl Outputs {
    /// `files` may name standard output with `-`; `folders` are folders,
    /// even one named `-`.
    pub fn new<'a>(
        files: impl IntoIterator<Item = (&'static str, &'a Option<PathBuf>)>,
        folders: impl IntoIterator<Item = (&'static str, &'a Option<PathBuf>)>,
    ) -> Outputs {
        let mut named = Vec::new();
        let mut stdout = Vec::new();
        for (flag, path) in files {
            match path {
                Some(p) if p.as_path() == Path::new("-") => stdout.push(flag),
                Some(p) => named.push((flag, p.clone())),
                None => {}
            }
        }
        for (flag, dir) in folders {
            if let Some(dir) = dir {
                named.push((flag, dir.clone()));
            }
        }
        Outputs { named, stdout }
    }

    /// Two outputs on one file, or both on standard output.
    pub fn check_against_each_other(&self) -> Result<(), Clash> {
        if self.stdout.len() > 1 {
            return Err(Clash::SharedStdout(self.stdout.clone()));
        }
        let keys: Vec<FileKey> = self.named.iter().map(|(_, p)| file_key(p)).collect();
        for (i, a) in self.named.iter().enumerate() {
            for (j, b) in self.named.iter().enumerate().skip(i + 1) {
                if keys[i] == keys[j] {
                    return Err(Clash::SameFile {
                        a: a.clone(),
                        b: b.clone(),
                    });
                }
            }
        }
        Ok(())
    }

    /// An output on an input file: refused, whatever the spelling or link.
    pub fn check_against_inputs(&self, inputs: &[(&str, PathBuf)]) -> Result<(), Clash> {
        for (what, input) in inputs {
            // an input that is not there cannot be lost; reading it says so
            if std::fs::metadata(input).is_err() {
                continue;
            }
            let key = file_key(input);
            for (flag, output) in &self.named {
                if file_key(output) == key {
                    return Err(Clash::ReplacesInput {
                        flag,
                        output: output.clone(),
                        what: what.to_string(),
                        input: input.clone(),
                    });
                }
            }
        }
        Ok(())
    }

    /// What the folder of `folder_flag` must leave their names to: the
    /// `inputs` and the other outputs, each with what it is (`the input`, `--csv`).
    pub fn beside(&self, folder_flag: &str, inputs: &[(&str, PathBuf)]) -> Vec<(String, PathBuf)> {
        let inputs = inputs.iter().map(|(what, p)| (what.to_string(), p.clone()));
        let others = self
            .named
            .iter()
            .filter(|(flag, _)| *flag != folder_flag)
            .map(|(flag, p)| (flag.to_string(), p.clone()));
        inputs.chain(others).collect()
    }

    /// Names on stderr the temporaries of an earlier run that was killed
    /// beside these outputs (they are not this run's to remove).
    pub fn warn_of_stale_partials(&self) {
        let mut stale = Vec::new();
        for (flag, path) in &self.named {
            if *flag == "--traces" {
                stale.extend(stale_trace_partials(path));
            } else {
                stale.extend(stale_partials(path));
            }
        }
        const SHOWN: usize = 10;
        for p in stale.iter().take(SHOWN) {
            say!(
                "warning: {} is a partial file left by an earlier run that was killed; it is not this run's, remove it",
                p.display()
            );
        }
        if stale.len() > SHOWN {
            say!(
                "warning: ... and {} more partial files like these",
                format::thousands(stale.len() - SHOWN)
            );
        }
    }
}

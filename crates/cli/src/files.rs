//! Output files, written whole or not at all, without harming what the path names.
//!
//! - A regular file (new or existing) is written to a temporary file beside it,
//!   `.NAME.siloflow-XXXXXX.partial`, which is renamed over it at the end: a failed run leaves the
//!   old file intact. The existing file's permissions are kept.
//! - A symbolic link is followed: the file it points to is replaced, the link stays.
//! - A file with other hard links is rewritten in place once the new content is complete on disk
//!   (renaming would cut the links).
//! - A device, a FIFO or a socket (`/dev/null`, `/dev/stdout`, a named pipe) is written directly.
//! - An output that is one of the command's inputs is refused (exit 2), as is a path whose folder
//!   does not exist or that names a folder.
//! - SIGINT and SIGTERM remove the temporary file before the program ends (the `ctrlc` crate);
//!   after SIGKILL its name tells what it is.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::failure::Failure;

/// Temporary files to remove if the program is interrupted.
static PARTIAL: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Install the handler that removes temporary files on SIGINT and SIGTERM (exit 130).
pub fn remove_partial_outputs_on_interrupt() {
    let _ = ctrlc::set_handler(|| {
        if let Ok(paths) = PARTIAL.lock() {
            for path in paths.iter() {
                let _ = fs::remove_file(path);
            }
        }
        std::process::exit(130);
    });
}

/// A temporary file registered for removal on interrupt, removed on drop unless persisted.
struct Partial {
    file: Option<tempfile::NamedTempFile>,
    path: PathBuf,
}

impl Partial {
    fn new(dir: &Path, name: &str) -> io::Result<Self> {
        let file = tempfile::Builder::new()
            .prefix(&format!(".{name}.siloflow-"))
            .suffix(".partial")
            .tempfile_in(dir)?;
        let path = file.path().to_owned();
        if let Ok(mut paths) = PARTIAL.lock() {
            paths.push(path.clone());
        }
        Ok(Self {
            file: Some(file),
            path,
        })
    }

    fn forget(&self) {
        if let Ok(mut paths) = PARTIAL.lock() {
            paths.retain(|p| p != &self.path);
        }
    }
}

impl Drop for Partial {
    fn drop(&mut self) {
        self.forget();
    }
}

/// The error for an output at `shown` (the path as the user gave it).
pub fn output_failure(shown: &Path, error: io::Error) -> Failure {
    match error.kind() {
        io::ErrorKind::NotFound => Failure::BadInput(format!(
            "{}: cannot write the output: its folder does not exist",
            shown.display()
        )),
        io::ErrorKind::PermissionDenied | io::ErrorKind::IsADirectory => Failure::BadInput(
            format!("{}: cannot write the output: {error}", shown.display()),
        ),
        _ => Failure::Internal(format!(
            "{}: cannot write the output: {error}",
            shown.display()
        )),
    }
}

/// Refuse an output that is one of `inputs` (the same file, by device and inode).
pub fn refuse_input_as_output(out: &Path, inputs: &[&Path]) -> Result<(), Failure> {
    for input in inputs {
        if same_file::is_same_file(out, input).unwrap_or(false) {
            return Err(Failure::BadInput(format!(
                "{}: the output is also an input ({}): choose another output file",
                out.display(),
                input.display()
            )));
        }
    }
    Ok(())
}

/// Where an output goes: the file a path names once a symbolic link is followed, and what is
/// there now.
struct Target {
    /// The file written or replaced.
    file: PathBuf,
    /// Its metadata, if it exists.
    existing: Option<fs::Metadata>,
}

impl Target {
    /// The target of the output `path` (as the user gave it), after checking that it is none of
    /// `inputs`, not a folder, and in a folder that exists.
    fn of(path: &Path, inputs: &[&Path]) -> Result<Self, Failure> {
        refuse_input_as_output(path, inputs)?;
        let fail = |e: io::Error| output_failure(path, e);
        // Follow a symbolic link to the file it names (which may not exist yet).
        let file = match fs::symlink_metadata(path) {
            Ok(meta) if meta.file_type().is_symlink() => match fs::canonicalize(path) {
                Ok(resolved) => resolved,
                Err(_) => {
                    let link = fs::read_link(path).map_err(fail)?;
                    path.parent().unwrap_or(Path::new(".")).join(link)
                }
            },
            _ => path.to_owned(),
        };
        let existing = fs::metadata(&file).ok();
        if existing.as_ref().is_some_and(fs::Metadata::is_dir) {
            return Err(Failure::BadInput(format!(
                "{}: cannot write the output: it is a folder",
                path.display()
            )));
        }
        let target = Self { file, existing };
        if !target.special() && !target.dir().is_dir() {
            return Err(fail(io::Error::from(io::ErrorKind::NotFound)));
        }
        Ok(target)
    }

    /// A device, FIFO or socket: written directly, never replaced.
    fn special(&self) -> bool {
        self.existing.as_ref().is_some_and(|m| !m.is_file())
    }

    fn dir(&self) -> PathBuf {
        match self.file.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => dir.to_owned(),
            _ => PathBuf::from("."),
        }
    }

    /// The file as one path whatever way it was named: the folder resolved, the name kept.
    fn identity(&self) -> PathBuf {
        let dir = fs::canonicalize(self.dir()).unwrap_or_else(|_| self.dir());
        self.file
            .file_name()
            .map_or_else(|| dir.clone(), |name| dir.join(name))
    }
}

/// Check, before any work, that every output of `outputs` ((flag, path)) can be written (see
/// [`write_output`]: none of `inputs`, not a folder, in a folder that exists) and that no two
/// name one file (the same path, a link to it, `./x` and `x`: one would silently overwrite the
/// other).
pub fn check_outputs(outputs: &[(&str, &Path)], inputs: &[&Path]) -> Result<(), Failure> {
    targets(outputs, inputs).map(|_| ())
}

/// The targets of `outputs`, checked as [`check_outputs`] says.
fn targets(outputs: &[(&str, &Path)], inputs: &[&Path]) -> Result<Vec<Target>, Failure> {
    let mut targets: Vec<Target> = Vec::with_capacity(outputs.len());
    for &(flag, path) in outputs {
        let target = Target::of(path, inputs)?;
        let identity = target.identity();
        if let Some(j) = targets.iter().position(|t| t.identity() == identity) {
            let (first, first_path) = outputs[j];
            return Err(Failure::BadInput(format!(
                "{flag} {} and {first} {}: both name one file: give each output its own",
                path.display(),
                first_path.display()
            )));
        }
        targets.push(target);
    }
    Ok(targets)
}

/// An output written whole to a temporary file beside its target, not yet in place.
struct Staged {
    target: Target,
    shown: PathBuf,
    partial: Partial,
    temp: tempfile::NamedTempFile,
}

impl Staged {
    /// Write `target` (the output `shown`) to a temporary file with `write`, synced.
    fn new(
        target: Target,
        shown: &Path,
        write: impl FnOnce(&mut (dyn Write + Send)) -> Result<(), Failure>,
    ) -> Result<Self, Failure> {
        let fail = |e: io::Error| output_failure(shown, e);
        let name = target
            .file
            .file_name()
            .map_or_else(|| "output".to_owned(), |n| n.to_string_lossy().into_owned());
        let mut partial = Partial::new(&target.dir(), &name).map_err(fail)?;
        {
            let file = partial.file.as_mut().map(|f| f.as_file_mut());
            let Some(file) = file else {
                return Err(Failure::Internal("the temporary output vanished".into()));
            };
            let mut out = BufWriter::new(file);
            write(&mut out)?;
            out.flush().map_err(fail)?;
        }
        let temp = partial
            .file
            .take()
            .ok_or_else(|| Failure::Internal("the temporary output vanished".into()))?;
        temp.as_file().sync_all().map_err(fail)?;
        set_permissions(&temp, target.existing.as_ref()).map_err(fail)?;
        Ok(Self {
            target,
            shown: shown.to_owned(),
            partial,
            temp,
        })
    }

    /// Put the staged file in place of its target.
    fn commit(self) -> Result<(), Failure> {
        let fail = |e: io::Error| output_failure(&self.shown, e);
        if hard_linked(self.target.existing.as_ref()) {
            // Rewrite in place, so that every link sees the new content.
            let mut source = File::open(self.temp.path()).map_err(fail)?;
            let mut destination = fs::OpenOptions::new()
                .write(true)
                .truncate(true)
                .open(&self.target.file)
                .map_err(fail)?;
            io::copy(&mut source, &mut destination).map_err(fail)?;
            destination.sync_all().map_err(fail)?;
        } else {
            self.temp
                .persist(&self.target.file)
                .map_err(|e| fail(e.error))?;
        }
        self.partial.forget();
        Ok(())
    }
}

/// Write to a device, FIFO or socket directly.
fn write_special(
    target: &Target,
    shown: &Path,
    write: impl FnOnce(&mut (dyn Write + Send)) -> Result<(), Failure>,
) -> Result<(), Failure> {
    let fail = |e: io::Error| output_failure(shown, e);
    let file = fs::OpenOptions::new()
        .write(true)
        .open(&target.file)
        .map_err(fail)?;
    let mut out = BufWriter::new(file);
    write(&mut out)?;
    out.flush().map_err(fail)
}

/// Write the output `path` (as the user gave it) with `write`, whole or not at all (see the
/// module's rules), after checking that it is none of `inputs`.
pub fn write_output(
    path: &Path,
    inputs: &[&Path],
    write: impl FnOnce(&mut (dyn Write + Send)) -> Result<(), Failure>,
) -> Result<(), Failure> {
    let target = Target::of(path, inputs)?;
    if target.special() {
        return write_special(&target, path, write);
    }
    Staged::new(target, path, write)?.commit()
}

/// Write every file of `outputs` (path, bytes), all or none: each is checked and written whole
/// beside its target before any target is replaced, and two that name one file are refused.
pub fn write_all_atomically(outputs: &[(PathBuf, &[u8])], inputs: &[&Path]) -> Result<(), Failure> {
    let named: Vec<(&str, &Path)> = outputs.iter().map(|(p, _)| ("file", p.as_path())).collect();
    let targets = targets(&named, inputs)?;
    let mut staged = Vec::new();
    let mut special = Vec::new();
    for (target, (path, bytes)) in targets.into_iter().zip(outputs) {
        if target.special() {
            special.push((target, path, *bytes));
        } else {
            staged.push(Staged::new(target, path, |out| {
                out.write_all(bytes).map_err(|e| output_failure(path, e))
            })?);
        }
    }
    for file in staged {
        file.commit()?;
    }
    for (target, path, bytes) in special {
        write_special(&target, path, |out| {
            out.write_all(bytes).map_err(|e| output_failure(path, e))
        })?;
    }
    Ok(())
}

/// Whether an existing regular file has other hard links.
fn hard_linked(existing: Option<&fs::Metadata>) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        existing.is_some_and(|m| m.nlink() > 1)
    }
    #[cfg(not(unix))]
    {
        let _ = existing;
        false
    }
}

/// The new file's permissions: the existing target's, or an ordinary file's (0644).
fn set_permissions(
    temp: &tempfile::NamedTempFile,
    existing: Option<&fs::Metadata>,
) -> io::Result<()> {
    match existing {
        Some(meta) => temp.as_file().set_permissions(meta.permissions()),
        None => {
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                temp.as_file()
                    .set_permissions(fs::Permissions::from_mode(0o644))
            }
            #[cfg(not(unix))]
            {
                Ok(())
            }
        }
    }
}

/// Write `bytes` to the output `path`, whole or not at all; `inputs` may not be the output.
pub fn write_atomically(path: &Path, inputs: &[&Path], bytes: &[u8]) -> Result<(), Failure> {
    write_output(path, inputs, |out| {
        out.write_all(bytes).map_err(|e| output_failure(path, e))
    })
}

//! Atomic outputs: a file written beside its target and renamed into place on commit, or
//! standard output; several committed together.

use super::*;
use crate::error::{Error, Location, Result};

use std::io::{BufWriter, Write};
use std::path::Path;

/// An output destination: standard output, or a file written atomically (a temporary file in
/// the same folder, renamed over the target by [`Output::commit`]; dropped without commit, it
/// leaves nothing behind).
pub struct Output {
    name: String,
    target: Target,
}

pub(super) enum Target {
    Stdout(BufWriter<std::io::Stdout>),
    /// An existing path that is not a regular file (a pipe, a device): written in place.
    Special(BufWriter<std::fs::File>),
    File {
        writer: BufWriter<tempfile::NamedTempFile>,
        path: std::path::PathBuf,
        _live: Live,
        /// The file it replaces, if any, held as an output (see [`identity`]).
        #[cfg(unix)]
        _claim: Option<identity::Claim>,
    },
}

/// Temporary output files not yet moved into place: removed if the process is interrupted.
pub(super) static LIVE: std::sync::Mutex<Vec<std::path::PathBuf>> =
    std::sync::Mutex::new(Vec::new());

pub(super) fn live() -> std::sync::MutexGuard<'static, Vec<std::path::PathBuf>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes the temporary output files not yet in place, unless another thread holds the
/// list (the process is ending: see [`crate::oom`]).
pub(crate) fn remove_live_files() {
    // Another thread holding the list lets it go within microseconds; this one, never: wait a
    // bounded while.
    let mut tries = 0;
    let list = loop {
        match LIVE.try_lock() {
            Ok(list) => break list,
            Err(std::sync::TryLockError::Poisoned(e)) => break e.into_inner(),
            Err(std::sync::TryLockError::WouldBlock) if tries < 200 => {
                tries += 1;
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
            Err(std::sync::TryLockError::WouldBlock) => return,
        }
    };
    for p in list.iter() {
        let _ = std::fs::remove_file(p);
    }
}

/// A temporary file's entry in [`LIVE`], for as long as the file may exist.
pub(super) struct Live(std::path::PathBuf);

impl Live {
    /// Creates a temporary file with `create` and registers it in one step: the list stays
    /// locked meanwhile, so an interrupt arriving just after the file appears waits for its
    /// entry and removes it.
    fn create<E>(
        create: impl FnOnce() -> std::result::Result<tempfile::NamedTempFile, E>,
    ) -> std::result::Result<(tempfile::NamedTempFile, Live), E> {
        handle_interrupts();
        let mut list = live();
        // Room for the entry first, so that running out of memory cannot come between the
        // file's creation and its entry.
        list.reserve(1);
        let tmp = create()?;
        let entry = Live(tmp.path().to_path_buf());
        list.push(entry.0.clone());
        Ok((tmp, entry))
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        live().retain(|p| *p != self.0);
    }
}

/// Which files are inputs and which existing files outputs will replace, by device and inode
/// (a hard link or a symbolic link names the same file by another path): an output may not be
/// one of the inputs, whichever of the two a command opens first.
#[cfg(unix)]
pub(super) mod identity {
    use crate::error::{Error, Location, Result};
    use std::os::unix::fs::MetadataExt;
    use std::sync::Mutex;

    type Files = Mutex<Vec<((u64, u64), String)>>;

    /// The files opened for reading, with the names they were given.
    static INPUTS: Files = Mutex::new(Vec::new());
    /// The existing files that outputs not yet moved into place will replace.
    static OUTPUTS: Files = Mutex::new(Vec::new());

    fn lock(files: &Files) -> std::sync::MutexGuard<'_, Vec<((u64, u64), String)>> {
        files.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn same(output: &str, input: &str) -> Error {
        Error::usage(
            Location::file(output),
            format!("the same file as the input '{input}': write the output to another file"),
        )
    }

    /// Records the input `name`, unless it is a file an output will replace.
    pub fn opened_input(name: &str, m: &std::fs::Metadata) -> Result<()> {
        let id = (m.dev(), m.ino());
        if let Some((_, output)) = lock(&OUTPUTS).iter().find(|(o, _)| *o == id) {
            return Err(same(output, name));
        }
        lock(&INPUTS).push((id, name.to_string()));
        Ok(())
    }

    /// An output `name` that replaces the existing file `m`, until dropped; an error if that
    /// file is one of the inputs.
    pub struct Claim((u64, u64));

    impl Claim {
        pub fn new(name: &str, m: &std::fs::Metadata) -> Result<Claim> {
            let id = (m.dev(), m.ino());
            if let Some((_, input)) = lock(&INPUTS).iter().find(|(i, _)| *i == id) {
                return Err(same(name, input));
            }
            lock(&OUTPUTS).push((id, name.to_string()));
            Ok(Claim(id))
        }
    }

    impl Drop for Claim {
        fn drop(&mut self) {
            let mut outputs = lock(&OUTPUTS);
            if let Some(i) = outputs.iter().position(|(o, _)| *o == self.0) {
                outputs.remove(i);
            }
        }
    }
}

/// The file a path names: the target of a symbolic link (followed through chains of links,
/// relative ones from the link's folder, even when the target does not exist yet), else the
/// path itself.
pub(super) fn link_target(path: &Path) -> std::path::PathBuf {
    let mut path = path.to_path_buf();
    for _ in 0..40 {
        let Ok(next) = std::fs::read_link(&path) else {
            break;
        };
        path = match path.parent() {
            Some(dir) if next.is_relative() => dir.join(next),
            _ => next,
        };
    }
    path
}

impl Output {
    /// Creates an output for `path`, `-` or `None` being standard output.
    pub fn create(path: Option<&str>) -> Result<Self> {
        let name = display_name(path, "<stdout>");
        let target = match path {
            None | Some("-") => {
                Target::Stdout(BufWriter::with_capacity(1 << 16, std::io::stdout()))
            }
            Some(p) if std::fs::metadata(p).is_ok_and(|m| !m.is_file()) => {
                if std::fs::metadata(p).is_ok_and(|m| m.is_dir()) {
                    return Err(Error::input(
                        Location::file(p),
                        "is a folder, expected a file path",
                    ));
                }
                let f = std::fs::OpenOptions::new()
                    .write(true)
                    .open(p)
                    .map_err(|e| Error::io(p, e))?;
                Target::Special(BufWriter::with_capacity(1 << 16, f))
            }
            Some(p) => {
                // through a symbolic link to its file, not replacing the link with a file
                let path = link_target(Path::new(p));
                // the file replaced: none yet, or a loop of links refused as an input is
                let existing = match std::fs::metadata(&path) {
                    Ok(m) => Some(m),
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
                    Err(e) => return Err(Error::io(p, e)),
                };
                #[cfg(unix)]
                let claim = match &existing {
                    Some(m) => Some(identity::Claim::new(p, m)?),
                    None => None,
                };
                #[cfg(unix)]
                if let Some(m) = &existing {
                    use std::os::unix::fs::PermissionsExt;
                    if m.permissions().mode() & 0o200 == 0 {
                        return Err(Error::input(
                            Location::file(p),
                            "is read-only: remove it first to write a new one there",
                        ));
                    }
                }
                let dir = match path.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                    _ => std::path::PathBuf::from("."),
                };
                let file_name = path
                    .file_name()
                    .ok_or_else(|| Error::input(Location::file(p), "not a file path"))?
                    .to_string_lossy()
                    .to_string();
                let prefix = format!(".{file_name}.");
                let mut builder = tempfile::Builder::new();
                builder.prefix(&prefix).suffix(".tmp");
                #[cfg(unix)]
                {
                    // Results are ordinary files, not the private 0600 of a temporary file.
                    use std::os::unix::fs::PermissionsExt;
                    builder.permissions(std::fs::Permissions::from_mode(0o644));
                }
                if !dir.is_dir() {
                    return Err(Error::input(
                        Location::file(p),
                        format!("the folder '{}' does not exist", dir.display()),
                    ));
                }
                let (tmp, live) = Live::create(|| builder.tempfile_in(&dir))
                    .map_err(|e| Error::io(p, std::io::Error::from(e.kind())))?;
                #[cfg(unix)]
                if let Some(m) = &existing {
                    // a file replaced keeps its mode (set after creation: no umask applies)
                    use std::os::unix::fs::PermissionsExt;
                    let mode = std::fs::Permissions::from_mode(m.permissions().mode() & 0o777);
                    tmp.as_file()
                        .set_permissions(mode)
                        .map_err(|e| Error::io(p, e))?;
                }
                Target::File {
                    writer: BufWriter::with_capacity(1 << 16, tmp),
                    path,
                    _live: live,
                    #[cfg(unix)]
                    _claim: claim,
                }
            }
        };
        Ok(Output { name, target })
    }

    /// The name used in messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Flushes and, for a file, moves it into place.
    pub fn commit(self) -> Result<()> {
        let name = self.name;
        match self.target {
            Target::Stdout(mut w) => w.flush().map_err(|e| Error::io(name, e)),
            Target::Special(mut w) => w.flush().map_err(|e| Error::io(name, e)),
            Target::File { writer, path, .. } => {
                let tmp = writer
                    .into_inner()
                    .map_err(|e| Error::io(name.clone(), e.into_error()))?;
                tmp.as_file()
                    .sync_all()
                    .map_err(|e| Error::io(name.clone(), e))?;
                tmp.persist(&path).map_err(|e| Error::io(name, e.error))?;
                Ok(())
            }
        }
    }
}

/// The output files of one run, moved into place together once every one is complete: a run
/// that fails on any of them (a bad path, a write error, bad input found late) leaves none of
/// them, and files of an earlier run at those paths stay as they were.
#[derive(Default)]
pub struct Outputs(Vec<Output>);

impl Outputs {
    /// No outputs yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a complete output, to be committed with the others.
    pub fn add(&mut self, output: Output) {
        self.0.push(output);
    }

    /// Commits every output, in the order they were added.
    pub fn commit(self) -> Result<()> {
        self.0.into_iter().try_for_each(Output::commit)
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut self.target {
            Target::Stdout(w) => w.write(buf),
            Target::Special(w) => w.write(buf),
            Target::File { writer, .. } => writer.write(buf),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        match &mut self.target {
            Target::Stdout(w) => w.write_all(buf),
            Target::Special(w) => w.write_all(buf),
            Target::File { writer, .. } => writer.write_all(buf),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.target {
            Target::Stdout(w) => w.flush(),
            Target::Special(w) => w.flush(),
            Target::File { writer, .. } => writer.flush(),
        }
    }
}

//! Opening inputs: a path or `-` for standard input, gzip refused, progress on tables.

use super::*;
use crate::error::{Error, Location, Result};

use std::io::Read;

/// The name used in messages for a path (`<stdin>`/`<stdout>` for `-`).
pub fn display_name(path: Option<&str>, stdio: &str) -> String {
    match path {
        None | Some("-") => stdio.to_string(),
        Some(p) => p.to_string(),
    }
}

/// Opens `path` for reading, `-` or `None` being standard input.
pub fn open_input(path: Option<&str>) -> Result<Box<dyn Read + Send>> {
    match path {
        None | Some("-") => {
            #[cfg(unix)]
            {
                // stdin redirected from a file (`< o.csv -o o.csv`) is that file as an input
                use std::os::fd::AsFd;
                let file = std::io::stdin()
                    .as_fd()
                    .try_clone_to_owned()
                    .map(std::fs::File::from);
                if let Ok(m) = file.and_then(|f| f.metadata()) {
                    if m.is_file() {
                        identity::opened_input("<stdin>", &m)?;
                    }
                }
            }
            refuse_gzip(
                "<stdin>",
                std::io::BufReader::with_capacity(1 << 16, std::io::stdin()),
            )
        }
        Some(p) => {
            if std::fs::metadata(p).is_ok_and(|m| m.is_dir()) {
                return Err(Error::input(
                    Location::file(p),
                    "is a folder, expected a file",
                ));
            }
            let f = std::fs::File::open(p).map_err(|e| Error::io(p, e))?;
            #[cfg(unix)]
            if let Ok(m) = f.metadata() {
                identity::opened_input(p, &m)?;
            }
            refuse_gzip(p, std::io::BufReader::with_capacity(1 << 16, f))
        }
    }
}

/// The first two bytes of a gzip stream (RFC 1952).
pub(super) const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// `input` as it was, unless it starts as a gzip stream: then an error naming `name` that says
/// to decompress it first (reading it would take a decompressor the toolkit does not carry).
pub(super) fn refuse_gzip(
    name: &str,
    mut input: impl Read + Send + 'static,
) -> Result<Box<dyn Read + Send>> {
    let mut head = [0u8; 2];
    let mut n = 0;
    while n < head.len() {
        match input.read(&mut head[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(Error::io(name, e)),
        }
    }
    if n == head.len() && head == GZIP_MAGIC {
        let file = if name == "<stdin>" { "FILE" } else { name };
        return Err(Error::input(
            Location::file(name),
            format!("gzip-compressed: decompress it first (e.g. zcat {file} | tarantula ...)"),
        ));
    }
    Ok(Box::new(
        std::io::Cursor::new(head[..n].to_vec()).chain(input),
    ))
}

/// The size from which a table that [`TableReader::open`] opens shows a progress bar, once a
/// command asked with [`progress_on_tables`] (16 MiB: some 150,000 rows of `workspace` points).
pub const TABLE_PROGRESS_BYTES: u64 = 1 << 24;

pub(super) static TABLE_PROGRESS: std::sync::OnceLock<String> = std::sync::OnceLock::new();

/// Makes every large table that [`TableReader::open`] opens show a byte progress bar labelled
/// `label` (on a terminal; nothing when `quiet`), for a command whose tables are read deep
/// inside the library (`plot`).
pub fn progress_on_tables(label: &str, quiet: bool) {
    if !quiet {
        let _ = TABLE_PROGRESS.set(label.to_string());
    }
}

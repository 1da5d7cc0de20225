//! What every subcommand shares: exit codes, usage errors, and small argument parsers.

use std::process::ExitCode;

/// A usage error (bad flags or a bad combination of them): exit status 2.
#[derive(Debug)]
pub struct Usage(pub String);

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Usage {}

/// Comma-separated finite numbers (blanks around them ignored); `Err` holds the first item
/// that is not one, as written.
pub fn number_list(text: &str) -> std::result::Result<Vec<f64>, &str> {
    text.split(',')
        .map(|x| tarantula::io::parse_number(x.trim()).ok_or(x))
        .collect()
}

/// A usage error as an `anyhow::Error`.
pub fn usage(message: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(Usage(message.into()))
}

/// Parses the command line: help and version exit 0, bad usage exits 2 (clap's message).
pub fn parse_args<T: clap::Parser>() -> Result<T, ExitCode> {
    T::try_parse().map_err(|e| {
        let code = if e.use_stderr() { 2 } else { 0 };
        let _ = e.print();
        ExitCode::from(code)
    })
}

/// Maps a subcommand's result to the process exit status: 0 ok (or a closed output pipe),
/// 1 bad input or failure, 2 bad usage. Prints the error on one line.
pub fn exit_code(result: anyhow::Result<()>) -> ExitCode {
    let Err(e) = result else {
        return ExitCode::SUCCESS;
    };
    let broken_pipe = e.chain().any(|c| {
        c.downcast_ref::<tarantula::Error>()
            .is_some_and(|e| e.is_broken_pipe())
            || c.downcast_ref::<std::io::Error>()
                .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    });
    if broken_pipe {
        return ExitCode::SUCCESS;
    }
    let message = e
        .chain()
        .map(|c| c.to_string())
        .collect::<Vec<_>>()
        .join(": ");
    eprintln!("tarantula: {message}");
    if e.downcast_ref::<Usage>().is_some() {
        ExitCode::from(2)
    } else {
        ExitCode::from(1)
    }
}

/// Parses a comma-separated list of names (`leg1,leg3`).
pub fn name_list(s: &str) -> Vec<String> {
    s.split(',')
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(str::to_string)
        .collect()
}

/// The program `name` beside this executable, else the first on the `PATH`; an error naming
/// both places and how to build or install it when neither has it.
pub fn find_sibling(name: &str) -> anyhow::Result<std::path::PathBuf> {
    let exe = std::env::current_exe()?;
    let file = format!("{name}{}", std::env::consts::EXE_SUFFIX);
    let beside = exe.with_file_name(&file);
    let on_path = || {
        std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())
            .map(|dir| dir.join(&file))
            .find(|p| is_executable(p))
    };
    Some(beside)
        .filter(|p| is_executable(p))
        .or_else(on_path)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "'{name}' (the OpenCV part that `tarantula track` runs) is neither beside '{}' nor on the PATH: build it with `cargo build --release` at the top of the repository (both programs land in target/release/), or install both with `scripts/install.sh` or `cargo install --locked --path . && cargo install --locked --path vision`",
                exe.display()
            )
        })
}

/// Runs the program `name` ([`find_sibling`]) in place of this process, so its exit status,
/// output and signals are the caller's.
pub fn run_sibling(name: &str, args: &[std::ffi::OsString]) -> anyhow::Result<()> {
    let path = find_sibling(name)?;
    let mut cmd = std::process::Command::new(&path);
    cmd.args(args);
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        let e = cmd.exec();
        Err(anyhow::Error::new(e).context(format!("running {}", path.display())))
    }
    #[cfg(not(unix))]
    {
        let status = cmd.status()?;
        std::process::exit(status.code().unwrap_or(1));
    }
}

/// Whether `path` is a file this user may execute.
fn is_executable(path: &std::path::Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        path.metadata()
            .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    }
    #[cfg(not(unix))]
    {
        path.is_file()
    }
}

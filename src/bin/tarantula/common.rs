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

/// Runs the program `name` installed beside this one with `args`, in place of this process
/// (so its exit status, output and signals are the caller's).
pub fn run_sibling(name: &str, args: &[std::ffi::OsString]) -> anyhow::Result<()> {
    let exe = std::env::current_exe()?;
    let path = exe.with_file_name(name);
    if !path.is_file() {
        anyhow::bail!(
            "'{}' is not installed beside '{}': it is built by the workspace's `vision` package (`cargo build --release` at the top)",
            name,
            exe.display()
        );
    }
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

/// `--model` and, for a URDF model, `--tool-links`: the options of every subcommand that reads
/// a robot model.
#[derive(clap::Args)]
pub struct ModelArg {
    /// Robot model: JSON (a leg document from `extract-dh` works too) or URDF.
    #[arg(long, short)]
    pub model: String,
    /// URDF only: the links that end the legs, comma-separated (default: every leaf link).
    #[arg(long, value_name = "LINKS")]
    pub tool_links: Option<String>,
}

impl ModelArg {
    /// Loads the model.
    pub fn load(&self) -> anyhow::Result<tarantula::model::Model> {
        Ok(load_model(&self.model, self.tool_links.as_deref())?.0)
    }
}

/// Loads a model (JSON or URDF, its legs ending at `tool_links`), with what the URDF reader
/// left out.
pub fn load_model(
    path: &str,
    tool_links: Option<&str>,
) -> anyhow::Result<(tarantula::model::Model, Vec<String>)> {
    let tools = tool_links.map(name_list).unwrap_or_default();
    if tool_links.is_some() && tools.is_empty() {
        return Err(usage("--tool-links needs at least one link name"));
    }
    Ok(tarantula::model::Model::load_with_notes(path, &tools)?)
}

//! `tarantula completions` and `tarantula man`: shell completions and manual pages of the
//! whole command tree, `tarantula-track`'s subcommands included.

use anyhow::{Context, Result};
use std::io::Write;
use tarantula::cli::{spec as cli_spec, usage};
use tarantula::io::Output;

/// Shell completions on stdout.
#[derive(clap::Args)]
pub struct CompletionArgs {
    /// The shell.
    shell: clap_complete::Shell,
}

/// Manual pages: `tarantula.1`, `tarantula-fk.1`, ..., `tarantula-track-poses.1`.
#[derive(clap::Args)]
pub struct ManArgs {
    /// Folder to write every page into; without it, the page of `tarantula` on stdout.
    #[arg(long, short, value_name = "DIR")]
    output: Option<String>,
}

/// `tarantula-track`'s command tree, from the program installed beside this one.
pub fn track_command() -> Result<clap::Command> {
    let exe = std::env::current_exe()?;
    let path = exe.with_file_name("tarantula-track");
    let out = std::process::Command::new(&path)
        .arg(cli_spec::FLAG)
        .output()
        .with_context(|| format!("running {}", path.display()))?;
    if !out.status.success() {
        anyhow::bail!("{} {} failed", path.display(), cli_spec::FLAG);
    }
    let tree: serde_json::Value = serde_json::from_slice(&out.stdout)
        .with_context(|| format!("reading the command tree of {}", path.display()))?;
    Ok(cli_spec::from_json(&tree))
}

/// Writes the completions of `cmd` for a shell to stdout.
pub fn completions(a: CompletionArgs, mut cmd: clap::Command) -> Result<()> {
    // into memory first: the generator panics on a write error such as a closed pipe
    let mut text = Vec::new();
    clap_complete::generate(a.shell, &mut cmd, "tarantula", &mut text);
    let mut out = Output::create(None)?;
    out.write_all(&text)
        .map_err(|e| tarantula::Error::io(out.name().to_string(), e))?;
    Ok(out.commit()?)
}

/// Writes the manual pages of `cmd` and of every subcommand.
pub fn man(a: ManArgs, mut cmd: clap::Command) -> Result<()> {
    cmd.build();
    let Some(dir) = a.output else {
        let mut out = Output::create(None)?;
        clap_mangen::Man::new(cmd).render(&mut out)?;
        return Ok(out.commit()?);
    };
    if !std::path::Path::new(&dir).is_dir() {
        return Err(usage(format!("--output {dir}: not a folder")));
    }
    let mut pages = 0;
    write_pages(&cmd, "tarantula", &dir, &mut pages)?;
    eprintln!("tarantula: {pages} manual pages written to {dir}");
    Ok(())
}

/// Writes the page of `cmd` as `<name>.1` and those of its subcommands as `<name>-<sub>.1`.
fn write_pages(cmd: &clap::Command, name: &str, dir: &str, pages: &mut usize) -> Result<()> {
    let page = cmd
        .clone()
        .name(name.to_string())
        .bin_name(name.replace('-', " "));
    let path = std::path::Path::new(dir).join(format!("{name}.1"));
    let mut out = Output::create(Some(&path.to_string_lossy()))?;
    clap_mangen::Man::new(page).render(&mut out)?;
    out.commit()?;
    *pages += 1;
    for sub in cmd.get_subcommands().filter(|s| s.get_name() != "help") {
        write_pages(sub, &format!("{name}-{}", sub.get_name()), dir, pages)?;
    }
    Ok(())
}

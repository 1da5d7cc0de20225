//! The command-line glue both programs (`tarantula`, `tarantula-track`) share: parsing with
//! clap, exit codes, usage errors, the options several subcommands take and small argument
//! parsers. Behind the `cli` feature (on by default), so that a library user who only
//! computes can leave clap out.

use std::process::ExitCode;

pub mod examples;
pub mod spec;
pub mod track_path;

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
        .map(|x| crate::io::parse_number(x.trim()).ok_or(x))
        .collect()
}

/// Comma-separated finite numbers given to `flag` ([`number_list`]): a usage error naming the
/// first item that is not one.
pub fn numbers(text: &str, flag: &str) -> anyhow::Result<Vec<f64>> {
    number_list(text).map_err(|x| usage(format!("{flag}: '{}' is not a finite number", x.trim())))
}

/// Exactly `N` comma-separated finite numbers given to `flag` (a point, a pose), which `what`
/// names (`x,y`): a usage error otherwise.
pub fn numbers_exactly<const N: usize>(
    text: &str,
    flag: &str,
    what: &str,
) -> anyhow::Result<[f64; N]> {
    let v = numbers(text, flag)?;
    let found = v.len();
    v.try_into()
        .map_err(|_| usage(format!("{flag}: expected {what}, found {found} numbers")))
}

/// A usage error unless `value`, given to `flag`, is a finite number above zero.
pub fn positive(flag: &str, value: f64) -> anyhow::Result<f64> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(usage(format!("{flag} must be positive, found {value}")))
    }
}

/// A usage error unless `value`, given to `flag`, is a finite number not below zero.
pub fn non_negative(flag: &str, value: f64) -> anyhow::Result<f64> {
    if value >= 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(usage(format!("{flag} must not be negative, found {value}")))
    }
}

/// Whether `x` is a finite number above zero.
pub fn is_positive(x: f64) -> bool {
    x > 0.0 && x.is_finite()
}

/// Whether `x` is a finite number not below zero.
pub fn is_non_negative(x: f64) -> bool {
    x >= 0.0 && x.is_finite()
}

/// `COLSxROWS` (two integers, both at least 2), given to `flag`; a usage error otherwise.
pub fn grid(spec: &str, flag: &str) -> anyhow::Result<(u32, u32)> {
    let parsed = spec
        .split_once(['x', 'X'])
        .and_then(|(a, b)| Some((a.trim().parse::<u32>().ok()?, b.trim().parse::<u32>().ok()?)))
        .filter(|&(a, b)| a >= 2 && b >= 2);
    parsed.ok_or_else(|| {
        usage(format!(
            "{flag} '{spec}': expected COLSxROWS, both at least 2"
        ))
    })
}

/// A usage error as an `anyhow::Error`.
pub fn usage(message: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(Usage(message.into()))
}

/// Whether the model's constraints apply: `--constrained` and `--unconstrained` (every
/// command that reads joints has both, and clap refuses the two together) or, with neither,
/// the command's `default`.
pub fn constraints_apply(constrained: bool, unconstrained: bool, default: bool) -> bool {
    if constrained || unconstrained {
        constrained
    } else {
        default
    }
}

/// `--constrained`, `--unconstrained` and `--psi-deg`: whether the model's constraints set the
/// coupled joints, and the pavement inclination of its ground constraint.
#[derive(clap::Args)]
pub struct ConstraintArgs {
    /// Only the independent joints are read or sampled; the model's constraints (Eq. 4, 5) set
    /// the coupled ones (the default of `maneuverability`; `fk` and `workspace` default to
    /// --unconstrained).
    #[arg(long, conflicts_with = "unconstrained")]
    pub constrained: bool,
    /// Every joint as given, the model's constraints not applied.
    #[arg(long)]
    pub unconstrained: bool,
    /// Pavement inclination psi (deg) for the ground constraint (Eq. 5; with --constrained).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub psi_deg: f64,
}

impl ConstraintArgs {
    /// Whether the constraints apply ([`constraints_apply`] with the command's `default`).
    pub fn apply(&self, default: bool) -> bool {
        constraints_apply(self.constrained, self.unconstrained, default)
    }

    /// [`apply`](Self::apply), refusing `--psi-deg` where the constraints do not apply.
    pub fn checked(&self, default: bool) -> anyhow::Result<bool> {
        let constrained = self.apply(default);
        if !constrained && self.psi_deg != 0.0 {
            return Err(usage(
                "--psi-deg applies to the ground constraint: use it with --constrained",
            ));
        }
        Ok(constrained)
    }

    /// [`apply`](Self::apply) for the planar wheel model, which refuses any pavement
    /// inclination: at psi != 0 the legs tilt the steering axes away from the trunk's vertical,
    /// and a model steering about vertical axes, its wheels rolling in the trunk plane, would
    /// give headings and cross-slope speeds off by up to a degree or so and a factor cos psi,
    /// without a word.
    pub fn planar(&self, default: bool) -> anyhow::Result<bool> {
        let constrained = self.apply(default);
        let psi_deg = self.psi_deg;
        if !constrained && psi_deg != 0.0 {
            return Err(usage(
                "--psi-deg applies to the ground constraint: drop --unconstrained",
            ));
        }
        if psi_deg != 0.0 {
            return Err(usage(format!(
                "--psi-deg {psi_deg}: the wheel model is planar (vertical steering axes), which they are only at psi 0; on sloped pavements it would misstate headings and speeds"
            )));
        }
        Ok(constrained)
    }
}

/// Parses the command line with the command `cmd` of `T` (e.g. [`command`] with examples):
/// help and version exit 0, bad usage exits 2 (clap's message). Every subcommand answers
/// `--version` and takes `-q/--quiet`, and an option's value may start with a minus sign
/// (`--icr-m -1.5,0`) without `=` (see [`join_negative_values`]).
pub fn parse_command<T: clap::FromArgMatches>(cmd: clap::Command) -> Result<T, ExitCode> {
    spec::print_if_asked(&cmd);
    parse_args(cmd, std::env::args_os().collect())
}

/// [`parse_command`] of the words `args` (the program's name first) instead of the process's.
pub fn parse_args<T: clap::FromArgMatches>(
    cmd: clap::Command,
    args: Vec<std::ffi::OsString>,
) -> Result<T, ExitCode> {
    let args = join_negative_values(args);
    let path = command_path(&cmd, &args);
    cmd.try_get_matches_from(args)
        .and_then(|m| T::from_arg_matches(&m))
        .map_err(|e| {
            if !e.use_stderr()
                || e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            {
                // help, version, or the help of a command given without its subcommand
                let _ = e.print();
                return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
            }
            eprintln!("{}", clap_message(&e, &path));
            ExitCode::from(2)
        })
}

/// The names of the command and subcommands that `args` call (`tarantula plot pose`): the
/// words that name a subcommand of the one before, options skipped.
fn command_path(cmd: &clap::Command, args: &[std::ffi::OsString]) -> String {
    let mut path = vec![cmd.get_bin_name().unwrap_or(cmd.get_name()).to_string()];
    let mut cmd = cmd;
    for word in args.iter().skip(1).filter_map(|a| a.to_str()) {
        if word.starts_with('-') {
            continue;
        }
        let Some(sub) = cmd.find_subcommand(word) else {
            break;
        };
        path.push(sub.get_name().to_string());
        cmd = sub;
    }
    path.join(" ")
}

/// A clap usage error on one line, as the toolkit's other messages: its lines joined, the
/// usage synopsis left out and the `--help` of the `command` named, every value cut as
/// [`crate::error::one_line`] cuts it.
fn clap_message(e: &clap::Error, command: &str) -> String {
    let text = e.render().to_string();
    let mut message = String::new();
    let mut usage = false;
    for line in text.lines().map(str::trim) {
        usage = line.starts_with("Usage:") || (usage && !line.is_empty());
        if usage || line.is_empty() || line.starts_with("For more information") {
            continue;
        }
        let line = line.strip_prefix("error: ").unwrap_or(line);
        if !message.is_empty() {
            message.push_str(if message.ends_with(':') { " " } else { "; " });
        }
        message.push_str(line);
    }
    let name = command.split(' ').next().unwrap_or(command);
    crate::error::one_line(&format!("{name}: {message} (see '{command} --help')"))
}

/// A finite number: clap's value parser of every option that takes one (`nan`, `inf` and
/// `1e400`, which `f64` parsing takes, are refused).
pub fn finite_number(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err("expected a finite number".into()),
        Err(_) => Err("expected a number".into()),
    }
}

/// `cmd` with [`finite_number`] as the value parser of every option of it and its
/// subcommands that takes an `f64`.
pub fn finite_numbers(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| {
        if a.get_value_parser().type_id() == std::any::TypeId::of::<f64>() {
            a.value_parser(finite_number)
        } else {
            a
        }
    })
    .mut_subcommands(finite_numbers)
}

/// The clap command of `T` as the program parses it: `--version` on every subcommand,
/// `-q/--quiet` on every subcommand that has no flag of its own by that name, and only finite
/// numbers for options that take a number ([`finite_numbers`]).
pub fn command<T: clap::CommandFactory>() -> clap::Command {
    finite_numbers(T::command()).propagate_version(true).arg(
        clap::Arg::new("quiet")
            .short('q')
            .long("quiet")
            .global(true)
            .action(clap::ArgAction::SetTrue)
            .help("No progress bar"),
    )
}

/// Joins an option and a following negative number or list of them (`--start -1,0,0`,
/// `-j x=-1`: a word that starts with `-` and a digit, or `-.` and a digit) into one
/// `--option=value` word, so that clap takes it as the option's value rather than an unknown
/// flag. No flag of the toolkit is a digit; words after a bare `--` are left alone.
pub fn join_negative_values(args: Vec<std::ffi::OsString>) -> Vec<std::ffi::OsString> {
    fn negative(w: &str) -> bool {
        let rest = w.strip_prefix('-').unwrap_or_default();
        let rest = rest.strip_prefix('.').unwrap_or(rest);
        rest.starts_with(|c: char| c.is_ascii_digit())
    }
    fn option(w: &str) -> bool {
        w.starts_with('-') && w != "-" && w != "--" && !w.contains('=') && !negative(w)
    }
    let mut out: Vec<std::ffi::OsString> = Vec::with_capacity(args.len());
    let mut literal = false;
    for a in args {
        let word = a.to_str().unwrap_or_default();
        let joins = !literal
            && negative(word)
            && out
                .last()
                .and_then(|p| p.to_str())
                .is_some_and(|p| option(p) && (p.starts_with("--") || p.len() == 2));
        literal |= word == "--";
        if joins {
            if let Some(p) = out.last_mut() {
                p.push("=");
                p.push(&a);
                continue;
            }
        }
        out.push(a);
    }
    out
}

/// Maps a subcommand's result to the process exit status: 0 ok (or a closed output pipe),
/// 1 bad input or failure, 2 bad usage. Prints the error on one line, every value in it cut
/// to about 100 characters ([`crate::error::one_line`]).
pub fn exit_code(result: anyhow::Result<()>) -> ExitCode {
    let Err(e) = result else {
        return ExitCode::SUCCESS;
    };
    let broken_pipe = e.chain().any(|c| {
        c.downcast_ref::<crate::Error>()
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
    eprintln!("tarantula: {}", crate::error::one_line(&message));
    let usage = e.downcast_ref::<Usage>().is_some()
        || e.chain().any(|c| {
            matches!(
                c.downcast_ref::<crate::Error>(),
                Some(crate::Error::Usage { .. })
            )
        });
    if usage {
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

/// `--sigma-m` and `--sigma-deg`: the measurement noise a fit's residuals are tested against.
#[derive(clap::Args)]
pub struct StatedNoiseArgs {
    /// The position noise per coordinate (1 sigma, m), to test the residuals against (default:
    /// none stated, no test).
    #[arg(long, value_name = "M")]
    pub sigma_m: Option<f64>,
    /// The orientation noise per axis (1 sigma, deg), to test the residuals against (default:
    /// none stated, no test).
    #[arg(long, value_name = "DEG")]
    pub sigma_deg: Option<f64>,
}

impl StatedNoiseArgs {
    /// The stated noise (a usage error unless each given value is positive).
    pub fn stated(&self) -> anyhow::Result<crate::fit::verdict::StatedNoise> {
        Ok(crate::fit::verdict::StatedNoise {
            position_m: self.sigma_m.map(|s| positive("--sigma-m", s)).transpose()?,
            orientation_rad: self
                .sigma_deg
                .map(|s| positive("--sigma-deg", s).map(crate::units::deg))
                .transpose()?,
        })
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
    pub fn load(&self) -> anyhow::Result<crate::model::Model> {
        Ok(load_model(&self.model, self.tool_links.as_deref())?.0)
    }
}

/// Loads a model (JSON or URDF, its legs ending at `tool_links`), with what the URDF reader
/// left out.
pub fn load_model(
    path: &str,
    tool_links: Option<&str>,
) -> anyhow::Result<(crate::model::Model, Vec<String>)> {
    let tools = tool_links.map(name_list).unwrap_or_default();
    if tool_links.is_some() && tools.is_empty() {
        return Err(usage("--tool-links needs at least one link name"));
    }
    Ok(crate::model::Model::load_with_notes(path, &tools)?)
}

/// The most rows a generator (quintic, synth, workspace) writes unless `--max-rows` allows
/// more: 10^8 rows of a four-leg robot are about 40 GB of CSV.
pub const DEFAULT_MAX_ROWS: u64 = 100_000_000;

/// `--max-rows`: an output larger than this is refused before anything is written.
#[derive(clap::Args)]
pub struct MaxRowsArg {
    /// The most rows to write; a larger output is refused before it starts.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_ROWS)]
    pub max_rows: u64,
}

impl MaxRowsArg {
    /// A usage error when `rows` (what `what` would write) is over the limit.
    pub fn check(&self, rows: u64, what: &str) -> anyhow::Result<()> {
        if rows > self.max_rows {
            let rows = if rows == u64::MAX {
                "more than 1.8e19".to_string()
            } else {
                rows.to_string()
            };
            return Err(usage(format!(
                "{what} would write {rows} rows, over the limit of {} (--max-rows raises it)",
                self.max_rows
            )));
        }
        Ok(())
    }
}

/// The frame poses are expressed in.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum FrameArg {
    Trunk,
    Leg,
}

impl From<FrameArg> for crate::fk::Frame {
    fn from(f: FrameArg) -> Self {
        match f {
            FrameArg::Trunk => crate::fk::Frame::Trunk,
            FrameArg::Leg => crate::fk::Frame::Leg,
        }
    }
}

/// The model and the legs named by `--legs`.
pub fn load_legs(
    model: &ModelArg,
    legs: Option<&str>,
) -> anyhow::Result<(crate::model::Model, Vec<usize>)> {
    let model = model.load()?;
    let legs = select_legs(&model, legs)?;
    Ok((model, legs))
}

/// The leg indices named by `--legs` (all legs when `None`); unknown names are an error.
pub fn select_legs(model: &crate::model::Model, legs: Option<&str>) -> anyhow::Result<Vec<usize>> {
    let Some(list) = legs else {
        return Ok((0..model.legs.len()).collect());
    };
    let names = name_list(list);
    if names.is_empty() {
        return Err(usage("--legs needs at least one leg name"));
    }
    names
        .iter()
        .map(|n| {
            model.leg_index(n).ok_or_else(|| {
                let all: Vec<&str> = model.legs.iter().map(|l| l.name.as_str()).collect();
                usage(format!(
                    "unknown leg '{n}' (the model's legs are: {})",
                    all.join(", ")
                ))
            })
        })
        .collect()
}

/// A `--drain-m W,w,h` value; a bad one is a usage error.
pub fn parse_drain(s: &str) -> anyhow::Result<crate::workspace::Drain> {
    match number_list(s).unwrap_or_default().as_slice() {
        [w, c, h] if *w > 0.0 && *c >= 0.0 && *h > 0.0 && c < w => Ok(crate::workspace::Drain {
            width: *w,
            channel: *c,
            depth: *h,
        }),
        _ => Err(usage(format!(
            "--drain-m '{s}': expected W,w,h in m with W > w >= 0 and h > 0"
        ))),
    }
}

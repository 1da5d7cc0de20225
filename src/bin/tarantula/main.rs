//! `tarantula`: the command-line toolkit. Each subcommand lives in its own file as thin glue
//! over the library: parse arguments, read input, call the library, write output.

mod docs;
mod extract_dh;
mod fit_joint;
mod fk;
mod home;
mod ik;
mod log;
mod maneuverability;
mod model;
mod plot;
mod quintic;
mod stance;
mod synth;
mod workspace;

use clap::{Parser, Subcommand};

/// The whole command tree, `tarantula-track`'s subcommands in place of `track`'s pass-through.
fn full_command() -> clap::Command {
    let cmd = tarantula::cli::examples::add(tarantula::cli::command::<Cli>());
    match docs::track_command() {
        Ok(track) => cmd.mut_subcommand("track", |t| {
            let about = t.get_about().cloned().unwrap_or_default();
            track.name("track").about(about)
        }),
        Err(e) => {
            eprintln!("tarantula: warning: track's subcommands left out: {e:#}");
            cmd
        }
    }
}
use std::process::ExitCode;

/// Out of memory ends with one line, exit 1 and no temporary file left.
#[global_allocator]
static ALLOC: tarantula::oom::ExitOnOom = tarantula::oom::ExitOnOom;

/// Kinematics, calibration and vision tracking of legged-wheeled robots.
///
/// Subcommands read and write CSV tables (units in column names, `-` for stdin/stdout) and
/// JSON documents, so they chain in shell pipelines.
#[derive(Parser)]
#[command(name = "tarantula", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Forward kinematics: joint table in, wheel-contact (or every frame) pose table out.
    Fk(fk::Args),
    /// Inverse kinematics: wheel-contact pose table in, joint table (that `fk` reads) out.
    Ik(ik::Args),
    /// Sample the reachable wheel-contact points within the joint limits.
    Workspace(workspace::Args),
    /// Plan the robot's stance on a drain or terrain cross-section (trunk level, wheels on the pavements).
    Stance(stance::Args),
    /// Quintic (3-4-5) joint trajectories between joint values or via points.
    Quintic(quintic::Args),
    /// Fit a joint axis (circle or line) to measured points of a one-joint sweep.
    FitJoint(fit_joint::Args),
    /// DH parameters from fitted joint axes; trunk size from proximal joint centres.
    ExtractDh(extract_dh::Args),
    /// Simulate one-joint-at-a-time measurement sweeps of a model (with noise and outliers).
    Synth(synth::Args),
    /// Wheel kinematics of the four-wheel-steer base: constraints, ranks, commands, odometry.
    Maneuverability(maneuverability::Args),
    /// Camera calibration, ArUco marker maps and per-frame camera pose tracking.
    #[command(disable_help_flag = true)]
    Track {
        /// `markers`, `calibrate`, `map`, `poses`, `path`, `render` and their arguments
        /// (`tarantula track --help` lists them).
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<std::ffi::OsString>,
    },
    /// Draw the files the other subcommands write (PNG or SVG).
    Plot(plot::Args),
    /// Robot models: check one, export it to URDF, write its DH table.
    Model(model::Args),
    /// ROS 2 bags (MCAP, SQLite .db3): what they hold, a topic as a joint or pose table.
    Log(log::Args),
    /// Shell completions for every subcommand (track's included), on stdout.
    Completions(docs::CompletionArgs),
    /// Manual pages (roff) of every subcommand (track's included).
    Man(docs::ManArgs),
}

fn main() -> ExitCode {
    // `tarantula help track [SUBCOMMAND]` is `tarantula-track`'s help
    let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    // `tarantula track path` needs no OpenCV: run here, not by `tarantula-track`
    if args.len() >= 3 && args[1] == "track" && args[2] == "path" {
        return tarantula::cli::track_path::run_track(args[1..].to_vec());
    }
    if args.len() >= 3 && args[1] == "help" && args[2] == "track" {
        let mut rest = vec![std::ffi::OsString::from("help")];
        rest.extend(args[3..].iter().cloned());
        return tarantula::cli::exit_code(tarantula::cli::run_sibling("tarantula-track", &rest));
    }
    let cli = match tarantula::cli::parse_command::<Cli>(tarantula::cli::examples::add(
        tarantula::cli::command::<Cli>(),
    )) {
        Ok(v) => v,
        Err(code) => return code,
    };
    let result = match cli.command {
        Command::Fk(a) => fk::run(a),
        Command::Ik(a) => ik::run(a),
        Command::Workspace(a) => workspace::run(a),
        Command::Stance(a) => stance::run(a),
        Command::Quintic(a) => quintic::run(a),
        Command::FitJoint(a) => fit_joint::run(a),
        Command::ExtractDh(a) => extract_dh::run(a),
        Command::Synth(a) => synth::run(a),
        Command::Maneuverability(a) => maneuverability::run(a),
        Command::Track { args } => tarantula::cli::run_sibling("tarantula-track", &args),
        Command::Plot(a) => plot::run(a),
        Command::Model(a) => model::run(a),
        Command::Log(a) => log::run(a),
        Command::Completions(a) => docs::completions(a, full_command()),
        Command::Man(a) => docs::man(a, full_command()),
    };
    tarantula::cli::exit_code(result)
}

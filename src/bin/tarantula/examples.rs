//! The examples that end each subcommand's `--help`, kept in one table.

/// Example invocations per subcommand path (as typed after `tarantula`).
const EXAMPLES: &[(&[&str], &str)] = &[
    (
        &["fk"],
        "tarantula fk -m data/tarantula.json --constrained data/stance.csv
  tarantula fk -m data/tarantula.json --constrained --frames all data/stance.csv -o pose.csv
  tarantula quintic -j leg1.theta1_deg=0:90 -j leg1.b2_m=0:0.3 --duration-s 2 | tarantula fk -m model.json --legs leg1",
    ),
    (
        &["workspace"],
        "tarantula workspace -m data/tarantula.json --legs leg1 --steps 20 --fix leg1.theta4_deg=0 -o leg1.csv
  tarantula workspace -m data/tarantula.json --constrained --psi-deg 10 --samples 200000 --drain-m 1.5,0.4,0.8 --summary s.json -o ws.csv",
    ),
    (
        &["quintic"],
        "tarantula quintic -j leg1.theta1_deg=0:90 -j leg1.b2_m=0:0.3 --duration-s 2 --rate-hz 50
  tarantula quintic -j leg1.theta1_deg=0:90:0:10:0:0 -j leg1.b2_m=0.2 --duration-s 2
  tarantula quintic --via data/via.csv --rate-hz 20",
    ),
    (
        &["fit-joint"],
        "tarantula fit-joint out/ident/leg1.theta1.csv -o out/ident/leg1.theta1.json",
    ),
    (
        &["extract-dh"],
        "tarantula extract-dh --trunk out/ident/j.csv",
    ),
    (
        &["synth"],
        "tarantula synth --model data/tarantula.json --leg leg1 --sigma-m 0.001 --out-dir out/ident",
    ),
    (
        &["maneuverability"],
        "tarantula maneuverability analyze -m data/tarantula.json --theta1-deg 30 --b2-m 0.2 --icr-m 1.5,0
  tarantula maneuverability ik -m data/tarantula.json --theta1-deg 30 --b2-m 0.2 twists.csv",
    ),
    (
        &["maneuverability", "analyze"],
        "tarantula maneuverability analyze -m data/tarantula.json --theta1-deg 30 --b2-m 0.2 --icr-m 1.5,0
  tarantula maneuverability analyze -m data/tarantula.json --heading-deg 90,90,90,60",
    ),
    (
        &["maneuverability", "ik"],
        "tarantula maneuverability ik -m data/tarantula.json --theta1-deg 30 --b2-m 0.2 twists.csv -o commands.csv
  tarantula maneuverability ik -m data/tarantula.json --max-speed-m-s 0.25 --centre-m -0.2,0 twists.csv",
    ),
    (
        &["maneuverability", "fk"],
        "tarantula maneuverability fk -m data/tarantula.json --theta1-deg 30 --b2-m 0.2 commands.csv",
    ),
    (
        &["maneuverability", "odometry"],
        "tarantula maneuverability odometry -m data/tarantula.json --theta1-deg 30 --b2-m 0.2 commands.csv
  tarantula maneuverability odometry -m data/tarantula.json --start -1,0,90 twists.csv",
    ),
    (
        &["maneuverability", "sweep"],
        "tarantula quintic -j leg1.theta1_deg=0:40 -j leg1.b2_m=0 ... --duration-s 2 | tarantula maneuverability sweep -m data/tarantula.json",
    ),
    (
        &["plot"],
        "tarantula plot workspace ws.csv --drain-m 1.4,0.4,0.8 -o workspace.png
  tarantula plot pose pose.csv --plane 3d -o pose.svg
  tarantula plot trajectory joints.csv -o - > trajectory.png",
    ),
    (
        &["completions"],
        "tarantula completions bash > ~/.local/share/bash-completion/completions/tarantula
  tarantula completions zsh > ~/.zfunc/_tarantula
  tarantula completions fish > ~/.config/fish/completions/tarantula.fish",
    ),
    (
        &["man"],
        "tarantula man -o ~/.local/share/man/man1   # then: man tarantula-fk
  tarantula man | man -l -",
    ),
];

/// `cmd` with the examples of [`EXAMPLES`] at the end of its subcommands' help.
pub fn add(mut cmd: clap::Command) -> clap::Command {
    for (path, text) in EXAMPLES {
        cmd = at(cmd, path, text);
    }
    cmd
}

fn at(cmd: clap::Command, path: &[&str], text: &str) -> clap::Command {
    match path {
        [] => cmd.after_help(format!("Examples:\n  {text}")),
        [first, rest @ ..] if cmd.find_subcommand(first).is_some() => {
            cmd.mut_subcommand(*first, |sub| at(sub, rest, text))
        }
        _ => cmd,
    }
}

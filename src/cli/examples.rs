//! The examples that end each subcommand's `--help`, kept in one table.

/// Example invocations per subcommand path (as typed after `tarantula`).
const EXAMPLES: &[(&[&str], &str)] = &[
    (
        &[],
        "tarantula fk -m data/tarantula.json --constrained data/stance.csv
  tarantula track markers --ids 0-5 --cols 3 --gap-mm 400 -o wall.svg --map wall.json
  tarantula help track poses",
    ),
    (
        &["ik"],
        "tarantula fk -m data/tarantula.json --constrained data/stance.csv | tarantula ik -m data/tarantula.json
  tarantula ik -m data/tarantula.json --legs leg1 --all-solutions targets.csv -o joints.csv",
    ),
    (
        &["stance"],
        "tarantula stance -m data/tarantula.json --drain-m 1.5,0.4,0.8 --psi-deg 10 -o stance.json --row stance-row.csv
  tarantula stance -m data/tarantula.json --profile data/profile-steps.csv --objective margin --from stance-row.csv --trajectory move.csv",
    ),
    (
        &["model"],
        "tarantula model check data/tarantula.json
  tarantula model urdf data/tarantula.json -o tarantula.urdf",
    ),
    (&["model", "check"], "tarantula model check data/tarantula.json"),
    (
        &["model", "urdf"],
        "tarantula model urdf data/tarantula.json -o tarantula.urdf
  tarantula model urdf data/tarantula.json --psi-deg 10 -o tarantula-psi10.urdf",
    ),
    (
        &["model", "dh"],
        "tarantula model dh --convention modified data/tarantula.json -o tarantula-mdh.csv
  tarantula model dh --convention standard data/puma560.json",
    ),
    (
        &["plot", "workspace"],
        "tarantula plot workspace ws.csv --drain-m 1.4,0.4,0.8 --size 720x540 -o workspace.png
  tarantula plot workspace ws.csv --plane 3d --color b2_m -o workspace-3d.svg",
    ),
    (
        &["plot", "pose"],
        "tarantula plot pose pose.csv --plane 3d -o pose.png",
    ),
    (
        &["plot", "trajectory"],
        "tarantula plot trajectory joints.csv --only leg1. -o trajectory.png",
    ),
    (
        &["plot", "comparison"],
        "tarantula plot comparison fk.csv fk-identified.csv -o comparison.png",
    ),
    (
        &["plot", "path"],
        "tarantula plot path poses.csv odometry.csv --labels tracked,odometry --segments segments.csv -o path.png",
    ),
    (
        &["plot", "wheels"],
        "tarantula plot wheels report.json --commands commands.csv --row 2 -o wheels.png",
    ),
    (
        &["plot", "map"],
        "tarantula plot map map.json --poses poses.csv -o map.png",
    ),
    (
        &["plot", "fit-report"],
        "tarantula plot fit-report leg1.theta1.csv leg1.b2.csv leg1.theta3.csv leg1.theta4.csv --sigma-m 0.001 -o report.png",
    ),
    (
        &["plot", "joint-fit"],
        "tarantula plot joint-fit --fit leg1.theta1.csv,leg1.theta1.json --fit leg1.b2.csv,leg1.b2.json --labels theta1,b2 -o fits.png",
    ),
    (
        &["plot", "stance"],
        "tarantula plot stance stance.json -m data/tarantula.json -o stance.png",
    ),
    (
        &["fk"],
        "tarantula fk -m data/tarantula.json --constrained data/stance.csv
  tarantula fk -m data/tarantula.json --constrained --frames all data/stance.csv -o pose.csv
  tarantula quintic -j leg1.theta1_deg=0:90 -j leg1.b2_m=0:0.3 --duration-s 2 | tarantula fk -m model.json --legs leg1",
    ),
    (
        &["log"],
        "tarantula log info run.mcap
  tarantula log export run.mcap --topic /joint_states -m data/tarantula.json -o joints.csv",
    ),
    (&["log", "info"], "tarantula log info rosbag2_run/"),
    (
        &["log", "export"],
        "tarantula log export run.mcap --topic /joint_states -m robot.urdf | tarantula fk -m robot.urdf
  tarantula log export run.db3 --topic /tf --parent odom --child camera --chain -o camera.csv
  tarantula log export run.mcap --topic /imu -o imu.csv",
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

/// Example invocations of `tarantula track` and its subcommands (paths as typed after
/// `tarantula track`).
const TRACK_EXAMPLES: &[(&[&str], &str)] = &[
    (
        &[],
        "tarantula track markers --ids 0-5 --cols 3 --gap-mm 400 -o wall.svg --map wall.json
  tarantula track poses walk.avi -c camera.yml --map wall.json -o poses.csv
  tarantula help track map",
    ),
    (
        &["markers"],
        "tarantula track markers --ids 0-5 --cols 3 --gap-mm 400 -o wall.svg --map wall.json
  tarantula track markers --ids 7 --marker-mm 50 --dpi 300 -o marker7.png",
    ),
    (
        &["calibrate"],
        "tarantula track calibrate views --chessboard 9x6 --square-mm 7.8 -o camera.yml --report views.csv
  tarantula track calibrate img_00.jpg img_01.jpg img_02.jpg --charuco 5x7 --square-mm 40 --marker-mm 20 -o camera.yml",
    ),
    (
        &["detect"],
        "tarantula track detect data/real/singlemarkersoriginal.jpg -d DICT_6X6_250 -o corners.csv
  tarantula track detect frames -c camera.yml --overlay drawn -o corners.csv",
    ),
    (
        &["map"],
        "tarantula track map views --camera camera.yml -o map.json --yaml map.yml
  tarantula track map walk.avi --camera camera.yml --step 4 --marker-mm 99.2 -o walk-map.json",
    ),
    (
        &["poses"],
        "tarantula track poses walk.avi -c camera.yml --map wall.json -o poses.csv --truth walk.truth.csv
  tarantula track poses frames -c camera.yml --map map.json --fps 30 --extrinsic mount.json -o robot.csv",
    ),
    (
        &["path"],
        "tarantula track path poses.csv --reference-m 1,0.6 --reference-angles-deg 90 -o path.json
  tarantula track path poses.csv --split-at-s 4.2 --segments segments.csv",
    ),
    (
        &["render"],
        "tarantula track render -c data/paper_camera.yml --map wall.json -p data/synthetic/path.csv -o walk.avi --fourcc MJPG
  tarantula track render -c data/paper_camera.yml --chessboard 9x6 --square-mm 7.8 -p views.csv -o views",
    ),
];

/// `cmd` with the examples of [`EXAMPLES`] at the end of its subcommands' help.
#[allow(dead_code)] // `tarantula-track` adds its own (add_track)
pub fn add(cmd: clap::Command) -> clap::Command {
    add_from(cmd, EXAMPLES)
}

/// `tarantula-track`'s command with the examples of [`TRACK_EXAMPLES`].
#[allow(dead_code)] // `tarantula` adds its own (add)
pub fn add_track(cmd: clap::Command) -> clap::Command {
    add_from(cmd, TRACK_EXAMPLES)
}

fn add_from(mut cmd: clap::Command, table: &[(&[&str], &str)]) -> clap::Command {
    for (path, text) in table {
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

//! One way to say whether the model's constraints apply: `--constrained` and `--unconstrained`
//! in every command that reads or samples joints (fk, workspace, extract-dh, maneuverability),
//! each meaning the same everywhere, the two together a usage error, and neither the
//! command's stated default.

use crate::support::{MODEL, STANCE, bin, config, fails, runs, write};

/// Leg 1 with every joint given (theta3 is one the constraints set).
const LEG1_ALL: &str =
    "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n10,0.1,-10,0\n30,0.2,-30,45\n";

#[test]
fn fk_reads_every_joint_unless_constrained() {
    let dir = tempfile::tempdir().unwrap();
    let all = write(dir.path(), "all.csv", LEG1_ALL);
    let fk = |flags: &[&str]| {
        let mut c = bin();
        c.args(["fk", "-m", MODEL, "--legs", "leg1"])
            .args(flags)
            .arg(&all);
        c
    };
    let default = runs(fk(&[]));
    assert_eq!(runs(fk(&["--unconstrained"])), default);
    // with the constraints, the column they set is refused
    let err = fails(fk(&["--constrained"]), 1);
    assert!(err.contains("leg1.theta3_deg"), "{err}");
    let err = fails(fk(&["--constrained", "--unconstrained"]), 2);
    assert!(err.contains("--unconstrained"), "{err}");
    // the independent joints with the constraints give the poses of the full table
    let mut c = bin();
    c.args(["fk", "-m", MODEL, "--constrained", STANCE]);
    let constrained = runs(c);
    assert!(constrained.lines().count() > 1);
}

#[test]
fn workspace_samples_every_joint_unless_constrained() {
    let ws = |flags: &[&str]| {
        let mut c = bin();
        c.args([
            "workspace",
            "-m",
            MODEL,
            "--legs",
            "leg1",
            "--samples",
            "50",
            "--seed",
            "3",
            "-q",
        ])
        .args(flags);
        c
    };
    let default = runs(ws(&[]));
    assert_eq!(runs(ws(&["--unconstrained"])), default);
    assert_ne!(runs(ws(&["--constrained"])), default);
    fails(ws(&["--unconstrained", "--constrained"]), 2);
}

#[test]
fn maneuverability_applies_the_constraints_unless_unconstrained() {
    let analyze = |flags: &[&str]| {
        let mut c = config("analyze");
        c.args(flags);
        c
    };
    let default = runs(analyze(&[]));
    assert_eq!(runs(analyze(&["--constrained"])), default);
    // without them --theta1-deg sets theta1 of every leg, which leg 2's limits refuse
    let err = fails(analyze(&["--unconstrained"]), 1);
    assert!(err.contains("leg2.theta1"), "{err}");
    fails(analyze(&["--constrained", "--unconstrained"]), 2);
    // the sweep over a table of the independent joints likewise
    let sweep = |flags: &[&str]| {
        let mut c = bin();
        c.args(["maneuverability", "sweep", "-m", MODEL, "-q"])
            .args(flags)
            .arg(STANCE);
        c
    };
    assert_eq!(runs(sweep(&["--constrained"])), runs(sweep(&[])));
    fails(sweep(&["--constrained", "--unconstrained"]), 2);
}

#[test]
fn extract_dh_has_both_flags() {
    let dir = tempfile::tempdir().unwrap();
    let j = write(
        dir.path(),
        "j.csv",
        "x_m,y_m,z_m\n-0.7038,-1.8386,0.1208\n-0.8728,-1.8400,0.1219\n-0.8693,-2.1265,0.1205\n-0.6994,-2.1242,0.1205\n",
    );
    let trunk = |flags: &[&str]| {
        let mut c = bin();
        c.args(["extract-dh", "--trunk"]).arg(&j).args(flags);
        c
    };
    assert_eq!(runs(trunk(&["--unconstrained"])), runs(trunk(&[])));
    fails(trunk(&["--constrained", "--unconstrained"]), 2);
}

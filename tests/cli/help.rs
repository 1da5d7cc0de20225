//! Help and discoverability: track's subcommands in `tarantula help track`, `--version`
//! everywhere, completions and man pages of the whole tree (track's subcommands included),
//! which end quietly on a closed pipe. (The examples ending every `--help` page are checked by
//! tests/cli/help_options.rs.)

use crate::support::bin;

fn stdout(args: &[&str]) -> String {
    let out = bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

const TRACK: [&str; 6] = ["markers", "calibrate", "map", "poses", "path", "render"];

#[test]
fn help_track_lists_and_explains_its_subcommands() {
    let list = stdout(&["help", "track"]);
    for s in TRACK {
        assert!(list.contains(&format!("  {s} ")), "{s} in {list}");
    }
    assert_eq!(stdout(&["track", "--help"]), list);
    let poses = stdout(&["help", "track", "poses"]);
    assert!(
        poses.contains("--camera") && poses.contains("--map"),
        "{poses}"
    );
    assert_eq!(stdout(&["track", "poses", "--help"]), poses);
    for s in TRACK {
        let v = stdout(&["track", s, "--version"]);
        assert!(v.contains(env!("CARGO_PKG_VERSION")), "{s}: {v}");
    }
    for s in ["fk", "plot", "maneuverability"] {
        let v = stdout(&[s, "--version"]);
        assert!(v.contains(env!("CARGO_PKG_VERSION")), "{s}: {v}");
    }
}

#[test]
fn completions_cover_every_shell_and_the_track_subcommands() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let text = stdout(&["completions", shell]);
        for word in [
            "workspace",
            "maneuverability",
            "odometry",
            "poses",
            "calibrate",
        ] {
            assert!(text.contains(word), "{shell}: {word}");
        }
        // an option of a track subcommand, and one of a tarantula subcommand
        assert!(
            text.contains("camera") && text.contains("psi-deg"),
            "{shell}"
        );
    }
    let out = bin().args(["completions", "tcsh"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn man_pages_cover_the_track_subcommands() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin().args(["man", "-o"]).arg(dir.path()).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for page in [
        "tarantula",
        "tarantula-fk",
        "tarantula-maneuverability-ik",
        "tarantula-track-poses",
    ] {
        let text = std::fs::read_to_string(dir.path().join(format!("{page}.1")))
            .unwrap_or_else(|e| panic!("{page}.1: {e}"));
        assert!(text.starts_with(".ie") || text.contains(".TH"), "{page}");
    }
    let poses = std::fs::read_to_string(dir.path().join("tarantula-track-poses.1")).unwrap();
    assert!(poses.contains("camera"), "{poses}");
    let top = stdout(&["man"]);
    assert!(top.contains(".TH") && top.contains("completions"));
}

#[test]
fn a_closed_pipe_ends_completions_quietly() {
    let exe = assert_cmd::cargo::cargo_bin("tarantula");
    for args in ["completions bash", "man"] {
        let out = std::process::Command::new("sh")
            .arg("-c")
            .arg(format!(
                "'{}' {args} | head -c 10 > /dev/null",
                exe.display()
            ))
            .output()
            .unwrap();
        assert!(out.status.success());
        assert_eq!(String::from_utf8_lossy(&out.stderr), "", "{args}");
    }
}

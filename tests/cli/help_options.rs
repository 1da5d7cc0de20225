//! Every `--help` page of the command tree (track's subcommands included), found by walking
//! the `Commands:` lists from `tarantula --help`: each ends with one to three examples, and
//! each option that takes a value names its unit (in its name, `--psi-deg`, or its text,
//! `(m)`, `leg1.theta4_deg=0`) or is one of the unitless options listed here, and states its
//! default unless it is required: `[default: X]`, "default" in its text, an extra output
//! ("Also write ..."), a repeatable option (none by default), or what happens "without it".

use crate::support::bin;

/// Options whose values carry no unit: files, folders, names, choices, counts, seeds, ratios.
const UNITLESS: &[&str] = &[
    "base",
    "camera",
    "camera-info",
    "camera-topic",
    "child",
    "charuco",
    "chessboard",
    "color",
    "commands",
    "config",
    "convention",
    "corners",
    "cols",
    "dictionary",
    "exposure",
    "extrinsic",
    "fit",
    "format",
    "fourcc",
    "frame",
    "frames",
    "from",
    "full-frame-every",
    "ids",
    "kind",
    "joint-column",
    "joint-table",
    "labels",
    "leg",
    "legs",
    "limits",
    "map",
    "max-rows",
    "min-markers",
    "model",
    "model-out",
    "name",
    "names",
    "nominal",
    "nominal-leg",
    "objective",
    "only",
    "origin",
    "outliers",
    "output",
    "overlay",
    "parent",
    "plane",
    "points",
    "poses",
    "profile",
    "rank-tol",
    "reference",
    "refine",
    "report",
    "row",
    "rows",
    "samples",
    "seed",
    "segments",
    "solver",
    "step",
    "steps",
    "summary",
    "title",
    "tool",
    "tool-links",
    "tool-samples",
    "topic",
    "type",
    "trajectory",
    "trunk",
    "trunk-axes",
    "truth",
    "via",
    "via-velocity",
    "wheel-diff",
    "yaml",
];

/// Unit words an option's text may name.
const UNITS: &[&str] = &[
    "m", "mm", "cm", "deg", "rad", "s", "ms", "px", "Hz", "m/s", "pixels", "cells",
];

fn help(path: &[String]) -> String {
    let out = bin().args(path).arg("--help").output().unwrap();
    assert!(
        out.status.success(),
        "{path:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The subcommands a help page lists (`help` left out).
fn subcommands(page: &str) -> Vec<String> {
    page.lines()
        .skip_while(|l| *l != "Commands:")
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(String::from)
        .collect()
}

/// Every page of the tree: (path after `tarantula`, text).
fn pages() -> Vec<(Vec<String>, String)> {
    let mut todo = vec![Vec::new()];
    let mut done = Vec::new();
    while let Some(path) = todo.pop() {
        let page = help(&path);
        for s in subcommands(&page) {
            let mut p = path.clone();
            p.push(s);
            todo.push(p);
        }
        done.push((path, page));
    }
    done
}

/// An option of a page: long name, whether it takes a value, its help text.
struct Opt {
    name: String,
    value: bool,
    text: String,
}

fn options(page: &str) -> Vec<Opt> {
    let mut out: Vec<Opt> = Vec::new();
    let body = page
        .lines()
        .skip_while(|l| *l != "Options:")
        .skip(1)
        .take_while(|l| l.is_empty() || l.starts_with(' '));
    for line in body {
        let indent = line.len() - line.trim_start().len();
        let trimmed = line.trim_start();
        let header = trimmed.starts_with('-') && (indent == 2 || indent == 6);
        if !header {
            if let Some(o) = out.last_mut().filter(|_| !line.trim().is_empty()) {
                if !o.text.is_empty() {
                    o.text.push(' ');
                }
                o.text.push_str(line.trim());
            }
            continue;
        }
        // `-m, --model <MODEL>  text` or `--psi-deg <PSI_DEG>`
        let long = match trimmed.strip_prefix('-') {
            Some(r) if !r.starts_with('-') => r.split_once(", ").map_or("", |(_, l)| l),
            _ => trimmed,
        };
        let Some(rest) = long.strip_prefix("--") else {
            continue;
        };
        let (spec, text) = rest.split_once("  ").unwrap_or((rest, ""));
        let (name, value) = spec.split_once(' ').unwrap_or((spec, ""));
        out.push(Opt {
            name: name.to_string(),
            value: value.trim_start().starts_with('<'),
            text: text.trim().to_string(),
        });
    }
    out
}

fn names_a_unit(o: &Opt) -> bool {
    let suffixed = [
        "-m", "-mm", "-cm", "-deg", "-rad", "-s", "-ms", "-px", "-hz", "-m-s",
    ]
    .iter()
    .any(|u| o.name.ends_with(u));
    let lower = o.text.to_lowercase();
    suffixed
        || o.text
            // an apostrophe joins ("map's" is no seconds)
            .split(|c: char| !(c.is_alphanumeric() || c == '/' || c == '\''))
            .any(|w| UNITS.contains(&w))
        || ["grey level", "dots per inch", "frames per second"]
            .iter()
            .any(|u| lower.contains(u))
}

fn states_its_default(o: &Opt) -> bool {
    let lower = o.text.to_lowercase();
    lower.contains("default")
        || o.text.starts_with("Also ")
        || lower.contains("repeatable")
        || lower.contains("without it")
}

#[test]
fn every_help_ends_with_examples_and_every_option_gives_its_unit_and_default() {
    let pages = pages();
    // the tree as the README knows it, track's subcommands included
    for expected in [
        vec!["fk"],
        vec!["track", "poses"],
        vec!["plot", "joint-fit"],
        vec!["maneuverability", "sweep"],
        vec!["model", "dh"],
    ] {
        assert!(
            pages.iter().any(|(p, _)| *p == expected),
            "{expected:?} not found"
        );
    }
    assert!(pages.len() >= 39, "{} pages", pages.len());
    let mut problems = Vec::new();
    for (path, page) in &pages {
        let at = format!("tarantula {}", path.join(" "));
        let examples: Vec<&str> = match page.rsplit_once("Examples:\n") {
            Some((_, tail)) => tail.lines().filter(|l| !l.trim().is_empty()).collect(),
            None => Vec::new(),
        };
        if !(1..=3).contains(&examples.len())
            || !examples
                .iter()
                .all(|e| e.trim_start().starts_with("tarantula "))
        {
            problems.push(format!("{at}: examples {examples:?}"));
        }
        let usage = page.lines().find(|l| l.starts_with("Usage:")).unwrap_or("");
        for o in options(page).iter().filter(|o| o.value) {
            if !names_a_unit(o) && !UNITLESS.contains(&o.name.as_str()) {
                problems.push(format!("{at} --{}: no unit in \"{}\"", o.name, o.text));
            }
            let required = usage.contains(&format!("--{} <", o.name));
            if !required && !states_its_default(o) {
                problems.push(format!("{at} --{}: no default in \"{}\"", o.name, o.text));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_option_parser_reads_both_help_layouts() {
    // clap's two layouts: the text beside the option, or under it
    let page = "Usage: x [OPTIONS] --model <MODEL>\n\nOptions:\n  -m, --model <MODEL>  Robot model\n      --psi-deg <PSI_DEG>\n          Inclination (deg)\n          \n          [default: 0]\n\n  -q, --quiet  No progress bar\n\nExamples:\n  tarantula x\n";
    let o = options(page);
    let got: Vec<(&str, bool, &str)> = o
        .iter()
        .map(|o| (o.name.as_str(), o.value, o.text.as_str()))
        .collect();
    assert_eq!(got[0], ("model", true, "Robot model"));
    assert_eq!(got[1].0, "psi-deg");
    assert!(got[1].2.contains("(deg)") && got[1].2.contains("[default: 0]"));
    assert_eq!(got[2], ("quiet", false, "No progress bar"));
    assert!(names_a_unit(&o[1]) && !names_a_unit(&o[0]));
    assert!(states_its_default(&o[1]) && !states_its_default(&o[0]));
}

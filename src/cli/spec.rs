//! A command tree as JSON and back, so that `tarantula` can put the subcommands of the
//! separate `tarantula-track` program into its completions and man pages: `tarantula-track`
//! prints its tree when called with [`FLAG`], `tarantula` rebuilds a clap command from it.
//! The rebuilt command parses nothing; it has the names, help, values and defaults that
//! completions and manuals show.

use serde_json::{Value, json};

/// The hidden first argument that makes a program print its command tree and exit.
pub const FLAG: &str = "--cli-spec-json";

/// The command tree of `cmd` (its own `help` and `version` left to clap to add again).
pub fn to_json(cmd: &clap::Command) -> Value {
    let text = |s: Option<&clap::builder::StyledStr>| s.map(|s| s.to_string());
    let args: Vec<Value> = cmd
        .get_arguments()
        .filter(|a| !matches!(a.get_id().as_str(), "help" | "version"))
        .map(|a| {
            json!({
                "id": a.get_id().as_str(),
                "long": a.get_long(),
                "short": a.get_short().map(String::from),
                "aliases": a.get_visible_aliases().unwrap_or_default(),
                "help": text(a.get_help()),
                "long_help": text(a.get_long_help()),
                "value_names": a.get_value_names().map(|v| v.iter().map(|n| n.as_str()).collect::<Vec<_>>()),
                "takes_value": a.get_action().takes_values(),
                "number": a.get_action().takes_values()
                    && a.get_value_parser().type_id() == std::any::TypeId::of::<f64>(),
                "repeated": matches!(a.get_action(), clap::ArgAction::Append | clap::ArgAction::Count),
                "positional": a.is_positional(),
                "required": a.is_required_set(),
                "hidden": a.is_hide_set(),
                "defaults": a.get_default_values().iter().map(|v| v.to_string_lossy()).collect::<Vec<_>>(),
                "values": a.get_possible_values().iter().map(|v| v.get_name().to_string()).collect::<Vec<_>>(),
                "hint": format!("{:?}", a.get_value_hint()),
            })
        })
        .collect();
    json!({
        "name": cmd.get_name(),
        "version": cmd.get_version(),
        "about": text(cmd.get_about()),
        "long_about": text(cmd.get_long_about()),
        "after_help": text(cmd.get_after_help()),
        "args": args,
        "subcommands": cmd.get_subcommands().filter(|s| s.get_name() != "help").map(to_json).collect::<Vec<_>>(),
    })
}

/// Prints the tree of `cmd` and exits, if the program was called with [`FLAG`].
pub fn print_if_asked(cmd: &clap::Command) {
    if std::env::args_os().nth(1).is_some_and(|a| a == FLAG) {
        println!("{}", to_json(cmd));
        std::process::exit(0);
    }
}

/// A clap command with the names, help, values and defaults of a tree from [`to_json`].
pub fn from_json(v: &Value) -> clap::Command {
    let s = |v: &Value| v.as_str().map(str::to_string);
    let mut cmd = clap::Command::new(s(&v["name"]).unwrap_or_default());
    if let Some(t) = s(&v["version"]) {
        cmd = cmd.version(t);
    }
    if let Some(t) = s(&v["about"]) {
        cmd = cmd.about(t);
    }
    if let Some(t) = s(&v["long_about"]) {
        cmd = cmd.long_about(t);
    }
    if let Some(t) = s(&v["after_help"]) {
        cmd = cmd.after_help(t);
    }
    for a in v["args"].as_array().into_iter().flatten() {
        cmd = cmd.arg(arg(a));
    }
    for sub in v["subcommands"].as_array().into_iter().flatten() {
        cmd = cmd.subcommand(from_json(sub));
    }
    cmd
}

fn arg(a: &Value) -> clap::Arg {
    let s = |v: &Value| v.as_str().map(str::to_string);
    let strings = |v: &Value| -> Vec<String> {
        v.as_array()
            .into_iter()
            .flatten()
            .filter_map(|x| x.as_str().map(str::to_string))
            .collect()
    };
    let takes = a["takes_value"].as_bool().unwrap_or(false);
    let repeated = a["repeated"].as_bool().unwrap_or(false);
    let mut arg = clap::Arg::new(s(&a["id"]).unwrap_or_default())
        .required(a["required"].as_bool().unwrap_or(false))
        .hide(a["hidden"].as_bool().unwrap_or(false))
        .action(match (takes, repeated) {
            (true, true) => clap::ArgAction::Append,
            (true, false) => clap::ArgAction::Set,
            (false, true) => clap::ArgAction::Count,
            (false, false) => clap::ArgAction::SetTrue,
        });
    if !a["positional"].as_bool().unwrap_or(false) {
        if let Some(l) = s(&a["long"]) {
            arg = arg.long(l);
        }
        if let Some(c) = s(&a["short"]).and_then(|c| c.chars().next()) {
            arg = arg.short(c);
        }
        arg = arg.visible_aliases(strings(&a["aliases"]));
    } else if repeated {
        arg = arg.num_args(1..);
    }
    if let Some(h) = s(&a["help"]) {
        arg = arg.help(h);
    }
    if let Some(h) = s(&a["long_help"]) {
        arg = arg.long_help(h);
    }
    let names = strings(&a["value_names"]);
    if takes && !names.is_empty() {
        arg = arg.value_names(names);
    }
    let values = strings(&a["values"]);
    if !values.is_empty() {
        arg = arg.value_parser(clap::builder::PossibleValuesParser::new(values));
    }
    let defaults = strings(&a["defaults"]);
    if !defaults.is_empty() {
        arg = arg.default_values(defaults);
    }
    let hint = match a["hint"].as_str() {
        Some("FilePath") => clap::ValueHint::FilePath,
        Some("DirPath") => clap::ValueHint::DirPath,
        Some("AnyPath") => clap::ValueHint::AnyPath,
        _ => clap::ValueHint::Unknown,
    };
    arg.value_hint(hint)
}

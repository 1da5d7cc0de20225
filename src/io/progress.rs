//! Progress bars on stderr, and the three-digit figures they show.

use super::*;

/// A progress bar on stderr over `len` items (`0`: a count without a total), shown only when
/// stderr is a terminal and `quiet` is false. It fits the terminal's width; rates have three
/// significant digits.
pub fn progress(len: u64, quiet: bool, message: &str) -> indicatif::ProgressBar {
    let template = if len == 0 {
        "{msg} {human_pos} ({rate}) {elapsed}"
    } else {
        "{msg} [{wide_bar}] {human_pos}/{human_len} ({rate}, eta {eta})"
    };
    progress_bar(len, quiet, message, template, |v| {
        format!("{}/s", three_digits(v))
    })
}

/// A progress bar over the `len` bytes of an input (see [`progress`]): sizes and the rate in
/// the same binary units (`12.34 MiB/1.16 GiB (53.66 MiB/s, ...)`).
pub fn byte_progress(len: u64, quiet: bool, message: &str) -> indicatif::ProgressBar {
    let template = if len == 0 {
        "{msg} {bytes} ({rate}) {elapsed}"
    } else {
        "{msg} [{wide_bar}] {bytes}/{total_bytes} ({rate}, eta {eta})"
    };
    progress_bar(len, quiet, message, template, |v| {
        format!("{}/s", three_digits_binary(v))
    })
}

pub(super) fn progress_bar(
    len: u64,
    quiet: bool,
    message: &str,
    template: &str,
    rate: fn(f64) -> String,
) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    handle_interrupts();
    let bar = if len == 0 {
        indicatif::ProgressBar::no_length()
    } else {
        indicatif::ProgressBar::new(len)
    };
    bar.set_draw_target(indicatif::ProgressDrawTarget::term_like_with_hz(
        Box::new(UntilSignalled(console::Term::stderr())),
        20,
    ));
    if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
        let style = style.progress_chars("=> ").with_key(
            "rate",
            move |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = w.write_str(&rate(s.per_sec()));
            },
        );
        bar.set_style(style);
    }
    bar.set_message(message.to_string());
    bar
}

/// A non-negative rate with three significant digits and an SI prefix (`987`, `1.23k`, `45.6M`).
pub fn three_digits(v: f64) -> String {
    scaled(v, 1000.0, &["", "k", "M", "G", "T"])
}

/// A non-negative byte count or rate with three significant digits in the binary units the
/// sizes beside it use (`987 B`, `16.2 MiB`, `0.977 GiB`).
pub fn three_digits_binary(v: f64) -> String {
    scaled(v, 1024.0, &[" B", " KiB", " MiB", " GiB", " TiB"])
}

/// `v` in the largest unit of `units` (each `base` times the one before) that keeps it
/// below 999.5, with three significant digits.
pub(super) fn scaled(v: f64, base: f64, units: &[&str]) -> String {
    if !v.is_finite() || v <= 0.0 {
        return format!("0{}", units[0]);
    }
    let (mut v, mut k) = (v, 0);
    while v >= 999.5 && k + 1 < units.len() {
        v /= base;
        k += 1;
    }
    let decimals = if v >= 99.95 {
        0
    } else if v >= 9.995 {
        1
    } else if v >= 0.9995 {
        2
    } else {
        3
    };
    format!("{v:.decimals$}{}", units[k])
}

//! `tarantula track markers`: printable markers and marker sheets.

use anyhow::Result;
use clap::Parser;
use tarantula::cli::usage;
use tarantula::cli::{is_non_negative, is_positive};
use tarantula_vision::map::sheet::Sheet;
use tarantula_vision::markers::dictionary::{self, Dictionary};

/// Write printable markers: one marker or a sheet of them in a grid, each with its
/// dictionary, id and size printed beneath.
///
/// The output format follows the extension: `.svg` (sized in mm, for printing at 100 %) or
/// `.png` (at --dpi). --map also writes the sheet as a marker map (page frame: origin at the
/// top-left corner, x right, y up, metres).
#[derive(Parser)]
pub struct Args {
    /// Marker ids: `7`, `0-11` or `1,5,9-12`.
    #[arg(long, default_value = "0")]
    ids: String,
    /// Dictionary: a predefined name (DICT_6X6_250, ...), ARUCO_MIP_36H12, or a file.
    #[arg(long, short, default_value = dictionary::DEFAULT)]
    dictionary: String,
    /// Side of the markers' black square, mm (the paper's: 99.2).
    #[arg(long, alias = "size-mm", default_value_t = 99.2)]
    marker_mm: f64,
    /// Gap between markers and around the sheet, mm.
    #[arg(long, default_value_t = 15.0)]
    gap_mm: f64,
    /// Markers per row.
    #[arg(long, default_value_t = 1)]
    cols: usize,
    /// Resolution of a PNG, dots per inch.
    #[arg(long, default_value_t = 300.0)]
    dpi: f64,
    /// No id labels.
    #[arg(long)]
    no_labels: bool,
    /// Output file (.svg or .png).
    #[arg(long, short)]
    output: String,
    /// Also write the sheet as a marker map (JSON).
    #[arg(long)]
    map: Option<String>,
}

/// Parses `1,5,9-12` into ids.
fn parse_ids(spec: &str) -> Result<Vec<u32>> {
    let mut ids = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let bad = || {
            usage(format!(
                "--ids '{spec}': expected ids like 7, 0-11 or 1,5,9-12"
            ))
        };
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b) = (
                    a.trim().parse::<u32>().map_err(|_| bad())?,
                    b.trim().parse::<u32>().map_err(|_| bad())?,
                );
                if b < a || b - a > 100_000 {
                    return Err(bad());
                }
                ids.extend(a..=b);
            }
            None => ids.push(part.parse().map_err(|_| bad())?),
        }
    }
    if ids.is_empty() {
        return Err(usage("--ids: no ids given"));
    }
    let mut sorted = ids.clone();
    sorted.sort_unstable();
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        return Err(usage(format!("--ids: id {} given twice", w[0])));
    }
    Ok(ids)
}

pub fn run(args: Args) -> Result<()> {
    let ids = parse_ids(&args.ids)?;
    if !is_positive(args.marker_mm)
        || !is_non_negative(args.gap_mm)
        || args.cols == 0
        || !is_positive(args.dpi)
    {
        return Err(usage(
            "--marker-mm, --cols and --dpi must be positive, --gap-mm not negative",
        ));
    }
    let dict = Dictionary::load(&args.dictionary)?;
    for &id in &ids {
        dict.check_id(id)?;
    }
    let sheet = Sheet::grid(
        &ids,
        args.marker_mm,
        args.gap_mm,
        args.cols,
        !args.no_labels,
    )?;
    let ext = std::path::Path::new(&args.output)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let map = args.map.as_ref().map(|_| sheet.map(&dict)).transpose()?;
    match ext.as_deref() {
        Some("svg") => {
            use std::io::Write;
            let mut out = tarantula::io::Output::create(Some(&args.output))?;
            out.write_all(sheet.svg(&dict)?.as_bytes())
                .map_err(|e| tarantula::Error::io(&args.output, e))?;
            out.commit()?;
        }
        Some("png") => sheet.png(&dict, args.dpi)?.write(&args.output)?,
        _ => {
            return Err(usage(format!(
                "--output '{}': expected a .svg or .png file",
                args.output
            )));
        }
    }
    if let (Some(path), Some(map)) = (&args.map, map) {
        map.save(path)?;
    }
    Ok(())
}

//! `tarantula track markers` (being built).

use anyhow::Result;
use clap::Parser;

/// Not available yet.
#[derive(Parser)]
pub struct Args {}

pub fn run(_args: Args) -> Result<()> {
    anyhow::bail!("'track markers' is not available in this build yet")
}

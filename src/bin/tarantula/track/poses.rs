//! `tarantula track poses` (being built).

use anyhow::Result;
use clap::Parser;

/// Not available yet.
#[derive(Parser)]
pub struct Args {}

pub fn run(_args: Args) -> Result<()> {
    anyhow::bail!("'track poses' is not available in this build yet")
}

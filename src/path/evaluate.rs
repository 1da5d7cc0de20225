//! A path's segments against reference lengths and angles (the paper's Table 3).

use super::{Analysis, Turn};
use crate::error::{Error, Location, Result};
use crate::units::Quantity;

/// Reference values to compare with (the paper's Table 3 "Ideal" row).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Reference {
    /// One length (m) per segment.
    pub lengths: Vec<f64>,
    /// One angle (rad) between each pair of successive segments; one more (last to first)
    /// makes the comparison cyclic, as in Table 3's angle(EF, AB).
    pub angles: Vec<f64>,
}

/// The `format` of a reference document.
pub const REFERENCE_FORMAT: &str = "tarantula-path-reference/1";

impl Reference {
    /// Parses a reference document: `{"format": "tarantula-path-reference/1",
    /// "lengths_m": [..], "angles_deg": [..]}` (any length and angle unit; either array may
    /// be left out).
    pub fn parse(name: &str, text: &str) -> Result<Reference> {
        let value: serde_json::Value = crate::io::parse_json(name, text)?;
        let mut f = crate::document::Fields::new(name, "", value)?;
        let format = f.string("format")?;
        if format != REFERENCE_FORMAT {
            return Err(f.error(
                "format",
                format!("expected '{REFERENCE_FORMAT}', found '{format}'"),
            ));
        }
        let lengths = f
            .opt_quantity_array("lengths", Quantity::Length)?
            .unwrap_or_default();
        let angles = f
            .opt_quantity_array("angles", Quantity::Angle)?
            .unwrap_or_default();
        f.finish()?;
        Ok(Reference { lengths, angles })
    }
}

/// A measured value beside its reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compared {
    /// Reference (SI).
    pub reference: f64,
    /// Measured (SI).
    pub measured: f64,
}

impl Compared {
    /// Measured minus reference.
    pub fn error(&self) -> f64 {
        self.measured - self.reference
    }
}

/// Compares an analysis with reference lengths and angles.
pub fn evaluate(analysis: &Analysis, reference: &Reference) -> Result<Evaluation> {
    let n = analysis.segments.len();
    let field = || Location::default().at_field("reference");
    if !reference.lengths.is_empty() && reference.lengths.len() != n {
        return Err(Error::input(
            field(),
            format!(
                "{} reference lengths for {n} segments",
                reference.lengths.len()
            ),
        ));
    }
    if let Some(l) = reference
        .lengths
        .iter()
        .find(|l| !(**l > 0.0 && l.is_finite()))
    {
        return Err(Error::input(
            field(),
            format!("reference lengths must be positive, found {l} m"),
        ));
    }
    if let Some(a) = reference.angles.iter().find(|a| !a.is_finite()) {
        return Err(Error::input(
            field(),
            format!("reference angle {a} is not finite"),
        ));
    }
    let cyclic = n >= 3 && reference.angles.len() == n;
    if !reference.angles.is_empty() && reference.angles.len() != n.saturating_sub(1) && !cyclic {
        return Err(Error::input(
            field(),
            format!(
                "{} reference angles for {n} segments: give {} (successive) or {} (also last to first)",
                reference.angles.len(),
                n.saturating_sub(1),
                if n >= 3 { n } else { n.saturating_sub(1) }
            ),
        ));
    }
    let lengths = reference
        .lengths
        .iter()
        .zip(&analysis.segments)
        .map(|(&r, g)| Compared {
            reference: r,
            measured: g.length(),
        })
        .collect();
    let turns = analysis.turns.iter().chain(analysis.closing.iter());
    let angles = reference
        .angles
        .iter()
        .zip(turns)
        .map(|(&r, t)| {
            (
                *t,
                Compared {
                    reference: r,
                    measured: t.angle,
                },
            )
        })
        .collect();
    Ok(Evaluation { lengths, angles })
}

/// Measured vs reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Segment lengths (m), in segment order.
    pub lengths: Vec<Compared>,
    /// Turn angles (rad) with the segments they join.
    pub angles: Vec<(Turn, Compared)>,
}

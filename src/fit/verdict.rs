//! Self-checks of a fitted axis, so that a fit which the data contradict says so: each kind of
//! residual against the noise the user states (a chi-square test, both tails), the largest
//! sample's residual against the noise the fit estimates (family-wise over the sweep), and the
//! share of rows rejected as outliers.

use super::AxisFit;
use super::stats::{chi2_lower, chi2_upper};
use crate::units::to_deg;
use serde_json::{Value, json};

/// Family-wise level of every check: the probability that a good sweep draws the warning.
pub const CHECK_LEVEL: f64 = 1e-3;
/// Share of rejected rows beyond which a sweep is suspect.
pub const MAX_REJECTED_SHARE: f64 = 0.25;

/// The measurement noise the user states (1 sigma): per position coordinate (m) and per
/// orientation axis (rad).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StatedNoise {
    /// Position noise per coordinate (m).
    pub position_m: Option<f64>,
    /// Orientation noise per axis (rad).
    pub orientation_rad: Option<f64>,
}

/// A chi-square test of one kind of residual against a stated noise.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseTest {
    /// `position` or `orientation`.
    pub residuals: &'static str,
    /// The stated sigma (m or rad).
    pub stated: f64,
    /// The sigma the fit estimates (m or rad).
    pub estimated: f64,
    /// Sum of squared residuals over the stated variance.
    pub statistic: f64,
    /// Its degrees of freedom.
    pub dof: f64,
    /// Probability of a statistic at least this large (residuals too large).
    pub p_upper: f64,
    /// Probability of a statistic at most this large (residuals too small).
    pub p_lower: f64,
}

/// The used sample whose residual is largest against the estimated noise.
#[derive(Debug, Clone, PartialEq)]
pub struct Largest {
    /// Its index in the input.
    pub sample: usize,
    /// Its squared residual over the estimated variance.
    pub chi2: f64,
    /// Degrees of freedom of one sample's residual.
    pub dof: f64,
    /// Probability that the largest of the used samples' residuals is at least this large
    /// when none is an outlier.
    pub p_value: f64,
}

/// What the checks found: `ok` when `warnings` is empty.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Verdict {
    /// The tests against the stated noise.
    pub noise_tests: Vec<NoiseTest>,
    /// The largest residual, when samples were used.
    pub largest: Option<Largest>,
    /// One line each, naming the residuals or the row.
    pub warnings: Vec<String>,
}

impl Verdict {
    /// No check failed.
    pub fn ok(&self) -> bool {
        self.warnings.is_empty()
    }

    /// The verdict as the `checks` member of an axis document; `lines` names the samples.
    pub fn to_json(&self, lines: &[u64]) -> Value {
        let tests: Vec<Value> = self
            .noise_tests
            .iter()
            .map(|t| {
                let (unit, k) = match t.residuals {
                    "position" => ("m", 1.0),
                    _ => ("deg", to_deg(1.0)),
                };
                json!({
                    "residuals": t.residuals,
                    format!("stated_sigma_{unit}"): t.stated * k,
                    format!("estimated_sigma_{unit}"): t.estimated * k,
                    "chi_square": t.statistic,
                    "dof": t.dof,
                    "p_upper": t.p_upper,
                    "p_lower": t.p_lower,
                })
            })
            .collect();
        let mut doc = json!({
            "verdict": if self.ok() { "ok" } else { "warn" },
            "warnings": self.warnings,
            "level": CHECK_LEVEL,
            "noise_tests": tests,
        });
        if let Some(l) = &self.largest {
            doc["largest_residual"] = json!({
                "line": line_of(lines, l.sample),
                "chi_square": l.chi2,
                "dof": l.dof,
                "p_value": l.p_value,
            });
        }
        doc
    }
}

fn line_of(lines: &[u64], sample: usize) -> u64 {
    lines.get(sample).copied().unwrap_or(sample as u64 + 1)
}

/// Checks `fit` against `stated` noise and its own; `lines` (by input sample, may be empty)
/// names rows in the warnings.
pub fn check(fit: &AxisFit, stated: StatedNoise, lines: &[u64]) -> Verdict {
    let mut v = Verdict::default();
    let mut test = |residuals: &'static str,
                    stated: Option<f64>,
                    estimated: f64,
                    dof: f64,
                    unit: &str,
                    k: f64| {
        let Some(sigma) = stated else { return };
        let statistic = dof * (estimated / sigma).powi(2);
        let t = NoiseTest {
            residuals,
            stated: sigma,
            estimated,
            statistic,
            dof,
            p_upper: chi2_upper(statistic, dof),
            p_lower: chi2_lower(statistic, dof),
        };
        let what = format!(
            "the {residuals} residuals give {:.4} {unit} of noise against the stated {:.4} {unit} (chi-square {statistic:.1} on {dof:.0} degrees of freedom",
            estimated * k,
            sigma * k
        );
        if t.p_upper < CHECK_LEVEL {
            v.warnings.push(format!(
                "{what}, p = {:.1e}): outliers left in, a bad sweep, a wrong model, or more noise than stated",
                t.p_upper
            ));
        } else if t.p_lower < CHECK_LEVEL {
            v.warnings.push(format!(
                "{what}, p = {:.1e} of so little): less noise than stated, or repeated rows",
                t.p_lower
            ));
        }
        v.noise_tests.push(t);
    };
    test(
        "position",
        stated.position_m,
        fit.noise,
        fit.noise_dof,
        "m",
        1.0,
    );
    if let Some(r) = fit.orientation_noise {
        test(
            "orientation",
            stated.orientation_rad,
            r,
            fit.orientation_noise_dof,
            "deg",
            to_deg(1.0),
        );
    }
    let mut rejected = fit.rejected.iter().peekable();
    let used = fit.residuals.iter().enumerate().filter(|(i, _)| {
        if rejected.peek() == Some(&i) {
            rejected.next();
            false
        } else {
            true
        }
    });
    let n = fit.n_points - fit.rejected.len();
    if let Some((sample, chi2)) = used
        .map(|(i, [p, r])| (i, p * p + r * r))
        .max_by(|a, b| a.1.total_cmp(&b.1))
    {
        let single = chi2_upper(chi2, fit.sample_dof);
        let p_value = -(n as f64 * (-single).ln_1p()).exp_m1();
        if p_value < CHECK_LEVEL {
            v.warnings.push(format!(
                "line {}: its residual is {:.1} sigma of the fit's own noise (chi-square {chi2:.1} on {:.0} degrees of freedom, p = {p_value:.1e} for the largest of {n} rows): an outlier left in (a robust fit rejects it)",
                line_of(lines, sample),
                chi2.sqrt(),
                fit.sample_dof
            ));
        }
        v.largest = Some(Largest {
            sample,
            chi2,
            dof: fit.sample_dof,
            p_value,
        });
    }
    let k = fit.rejected.len();
    if k as f64 > MAX_REJECTED_SHARE * fit.n_points as f64 {
        v.warnings.push(format!(
            "{k} of {} rows were rejected as outliers (more than {:.0} %): a bad sweep, or noise far from Gaussian",
            fit.n_points,
            100.0 * MAX_REJECTED_SHARE
        ));
    }
    v
}

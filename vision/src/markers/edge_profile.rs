//! One straight edge located across an intensity profile sampled along its normal (dark
//! inside first, bright outside last): by the area under the profile, or by a least-squares
//! fit of a Gaussian-blurred step together with its neighbouring edges, the inner edge of a
//! marker's black border (one cell in) and the outer edge of its white card, whose blur
//! reaches the profile when the marker is small for the blur.

/// An edge found by its area, in profile samples.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Edge {
    /// Position from the profile's start.
    pub position: f64,
    /// Grey level of the dark side.
    pub dark: f64,
    /// Grey-level contrast between the two sides.
    pub contrast: f64,
    /// Width: the sigma of the Gaussian blur that spreads a step as much.
    pub width: f64,
}

/// The edge in the profile; `None` when the contrast is too low. The position is the
/// profile's end minus the area above the dark level in units of the contrast: exact for a
/// step under any symmetric blur and any sub-pixel phase of area-sampled pixels, once the
/// profile is centred on the edge. The width is sqrt(pi) times the area of f (1 - f), f the
/// normalised profile: the sigma of a Gaussian blur (too small where the profile's ends are
/// still within the blur).
pub(crate) fn area_edge(profile: &[f64], min_contrast: f64) -> Option<Edge> {
    let n = profile.len();
    let (dark, contrast) = levels(profile, min_contrast)?;
    let f = |v: f64| (v - dark) / contrast;
    let (mut area, mut spread) = (0.0, 0.0);
    // each sample normalised once (a division), the trapezoids from neighbouring pairs
    let mut a = f(profile[0]);
    for &v in &profile[1..] {
        let b = f(v);
        area += 0.5 * (a + b);
        spread += 0.5 * (a * (1.0 - a) + b * (1.0 - b));
        a = b;
    }
    let position = (n - 1) as f64 - area;
    (position > 0.0 && position < (n - 1) as f64).then_some(Edge {
        position,
        dark,
        contrast,
        width: spread * std::f64::consts::PI.sqrt(),
    })
}

/// A profile's dark level and its contrast (bright minus dark), the means of its first and
/// last sixths; `None` when the contrast is below `min_contrast`.
fn levels(profile: &[f64], min_contrast: f64) -> Option<(f64, f64)> {
    let n = profile.len();
    let q = (n / 6).max(1);
    let dark = profile[..q].iter().sum::<f64>() / q as f64;
    let bright = profile[n - q..].iter().sum::<f64>() / q as f64;
    let contrast = bright - dark;
    if contrast < min_contrast {
        return None;
    }
    Some((dark, contrast))
}

/// The edge position in a profile as [`area_edge`] gives it (to rounding), from plain sums
/// of the samples (no level, width or division per sample); `None` when the contrast is
/// below `min_contrast`.
pub(crate) fn area_position(profile: &[f64], min_contrast: f64) -> Option<f64> {
    let n = profile.len();
    if n < 2 {
        return None;
    }
    let (dark, contrast) = levels(profile, min_contrast)?;
    let trapezoids = profile.iter().sum::<f64>() - 0.5 * (profile[0] + profile[n - 1]);
    Some((n - 1) as f64 - (trapezoids - dark * (n - 1) as f64) / contrast)
}

/// The edge in a profile by its steepest rise, for profiles not yet centred on it (the
/// detector's corners): the largest rise between neighbouring samples, placed by a parabola
/// through it and its neighbours, with the lowest level before it and the highest after;
/// `None` when they differ by less than `min_contrast`. No width.
pub(crate) fn steepest_rise(profile: &[f64], min_contrast: f64) -> Option<Edge> {
    let n = profile.len();
    if n < 4 {
        return None;
    }
    let rise = |k: usize| profile[k + 1] - profile[k];
    let j = (0..n - 1).max_by(|&a, &b| rise(a).total_cmp(&rise(b)))?;
    let dark = profile[..=j].iter().copied().fold(f64::INFINITY, f64::min);
    let bright = profile[j + 1..]
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    if bright - dark < min_contrast {
        return None;
    }
    let offset = if j > 0 && j + 2 < n {
        let (a, b, c) = (rise(j - 1), rise(j), rise(j + 1));
        let curvature = a - 2.0 * b + c;
        if curvature < 0.0 {
            (0.5 * (a - c) / curvature).clamp(-0.5, 0.5)
        } else {
            0.0
        }
    } else {
        0.0
    };
    Some(Edge {
        position: j as f64 + 0.5 + offset,
        dark,
        contrast: bright - dark,
        width: f64::NAN,
    })
}

/// The blurred-step model of a profile, in samples: `dark + contrast Phi((s - position) /
/// sigma) + inner_level Phi((position - inner - s) / sigma) + outer_level Phi((s - position -
/// outer) / sigma)`: the edge, the rise to the marker's white cells `inner` samples inside
/// it (where a cell next to the border is white) and the fall from the card to what lies
/// `outer` samples outside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Step {
    pub dark: f64,
    pub contrast: f64,
    pub position: f64,
    pub sigma: f64,
    /// Distance of the inner neighbouring edge, samples (none: no term).
    pub inner: Option<f64>,
    pub inner_level: f64,
    /// Distance of the card's outer edge, samples (none: no term).
    pub outer: Option<f64>,
    pub outer_level: f64,
}

impl Step {
    /// A step with the levels and position of an area edge, blur `sigma` samples, and no
    /// neighbours.
    pub fn from_edge(e: &Edge, sigma: f64) -> Step {
        Step {
            dark: e.dark,
            contrast: e.contrast,
            position: e.position,
            sigma,
            inner: None,
            inner_level: 0.0,
            outer: None,
            outer_level: 0.0,
        }
    }
}

/// Which parameters a fit frees besides the levels and the position.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Free {
    pub sigma: bool,
    pub outer: bool,
    /// The dark level and the contrast (else held at the start's).
    pub levels: bool,
}

/// Parameters: dark, contrast, inner level, outer level, position, sigma, outer distance.
const N: usize = 7;

/// Least-squares fit of the step model to the profile, by Gauss-Newton on the levels, the
/// position and the parameters `free` names, from `start`. `None` when the fit leaves the
/// profile, loses its contrast or is singular.
pub(crate) fn fit_step(profile: &[f64], start: Step, free: Free) -> Option<Step> {
    let gauss = gauss_table();
    let last = (profile.len() - 1) as f64;
    if profile.len() < 5 {
        return None;
    }
    let mut active = [false; N];
    active[..2].fill(free.levels);
    active[2] = start.inner.is_some();
    active[3] = start.outer.is_some();
    active[4] = true;
    active[5] = free.sigma;
    active[6] = free.outer && start.outer.is_some();
    let mut s = start;
    for _ in 0..10 {
        let inv = 1.0 / s.sigma;
        let inner = s.inner.unwrap_or(0.0) * inv;
        let outer = s.outer.unwrap_or(0.0) * inv;
        let mut h = nalgebra::SMatrix::<f64, N, N>::zeros();
        let mut g = nalgebra::SVector::<f64, N>::zeros();
        for (i, &v) in profile.iter().enumerate() {
            let z = (i as f64 - s.position) * inv;
            let (cdf, pdf) = gauss.at(z);
            let mut model = s.dark + s.contrast * cdf;
            let mut j = [0.0; N];
            j[0] = 1.0;
            j[1] = cdf;
            j[4] = -s.contrast * pdf * inv;
            j[5] = -s.contrast * pdf * z * inv;
            if active[2] {
                let zi = -z - inner;
                let (c, p) = gauss.at(zi);
                model += s.inner_level * c;
                j[2] = c;
                j[4] += s.inner_level * p * inv;
                j[5] -= s.inner_level * p * zi * inv;
            }
            if active[3] {
                let zo = z - outer;
                let (c, p) = gauss.at(zo);
                model += s.outer_level * c;
                j[3] = c;
                j[4] -= s.outer_level * p * inv;
                j[5] -= s.outer_level * p * zo * inv;
                j[6] = -s.outer_level * p * inv;
            }
            // Inactive parameters have zero derivatives: accumulate without branches.
            for (a, ja) in j.iter_mut().enumerate() {
                *ja *= f64::from(u8::from(active[a]));
            }
            let r = v - model;
            for a in 0..N {
                g[a] += j[a] * r;
                for b in a..N {
                    h[(a, b)] += j[a] * j[b];
                }
            }
        }
        for a in 0..N {
            if !active[a] {
                h[(a, a)] = 1.0;
            }
            for b in 0..a {
                h[(a, b)] = h[(b, a)];
            }
        }
        let d = h.cholesky()?.solve(&g);
        s.dark += d[0];
        s.contrast += d[1];
        s.inner_level += d[2];
        s.outer_level += d[3];
        s.position += d[4].clamp(-s.sigma, s.sigma);
        s.sigma = (s.sigma + d[5]).clamp(0.5 * s.sigma, 2.0 * s.sigma);
        if let Some(o) = s.outer.as_mut() {
            *o += d[6].clamp(-s.sigma, s.sigma);
        }
        if s.contrast <= 0.0 || !(s.position > 0.0 && s.position < last) {
            return None;
        }
        if d[4].abs() < 1e-2 && d[5].abs() < 1e-3 * s.sigma && d[6].abs() < 1e-2 {
            break;
        }
    }
    Some(s)
}

/// Where the card's outer edge lies in a profile whose edge is at `position` (samples),
/// and how far the profile falls there: the first place beyond the edge's blur (`sigma`
/// samples) where the profile falls half way from its brightest level to its darkest beyond,
/// if it falls by `min_contrast`.
pub(crate) fn outer_edge(
    profile: &[f64],
    position: f64,
    sigma: f64,
    min_contrast: f64,
) -> Option<(f64, f64)> {
    let from = (position + 2.0 * sigma).ceil().max(0.0) as usize;
    let beyond = profile.get(from..)?;
    let (top, &bright) = beyond
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    let dark = beyond[top..].iter().copied().fold(f64::INFINITY, f64::min);
    if bright - dark < min_contrast {
        return None;
    }
    let half = 0.5 * (bright + dark);
    let k = beyond[top..].iter().position(|&v| v < half)? + top;
    // Linear interpolation of the crossing between samples k - 1 and k.
    let (a, b) = (beyond[k - 1], beyond[k]);
    Some((
        (from + k - 1) as f64 + (a - half) / (a - b) - position,
        bright - dark,
    ))
}

/// The standard normal distribution function and density on a fine grid, interpolated.
struct GaussTable {
    cdf: Vec<f64>,
    pdf: Vec<f64>,
}

/// Grid points per unit of z.
const GAUSS_PER_UNIT: f64 = 128.0;
/// The grid covers |z| up to this.
const GAUSS_RANGE: f64 = 8.0;

impl GaussTable {
    /// (Phi(z), phi(z)) by linear interpolation (within 2e-6 of either).
    #[inline]
    fn at(&self, z: f64) -> (f64, f64) {
        let t = (z.clamp(-GAUSS_RANGE, GAUSS_RANGE) + GAUSS_RANGE) * GAUSS_PER_UNIT;
        let i = (t as usize).min(self.cdf.len() - 2);
        let f = t - i as f64;
        (
            self.cdf[i] + f * (self.cdf[i + 1] - self.cdf[i]),
            self.pdf[i] + f * (self.pdf[i + 1] - self.pdf[i]),
        )
    }
}

fn gauss_table() -> &'static GaussTable {
    static TABLE: std::sync::LazyLock<GaussTable> = std::sync::LazyLock::new(|| {
        let n = (2.0 * GAUSS_RANGE * GAUSS_PER_UNIT) as usize + 1;
        let z = |i: usize| i as f64 / GAUSS_PER_UNIT - GAUSS_RANGE;
        GaussTable {
            cdf: (0..n)
                .map(|i| 0.5 * (1.0 + libm::erf(z(i) / std::f64::consts::SQRT_2)))
                .collect(),
            pdf: (0..n)
                .map(|i| (-0.5 * z(i) * z(i)).exp() / (2.0 * std::f64::consts::PI).sqrt())
                .collect(),
        }
    });
    &TABLE
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A profile in steps of 0.5 px: a black border (25) from `-cell` to the edge at `edge`,
    /// white (220) inside it and on the card up to `edge + margin`, background (110)
    /// beyond, all blurred by a Gaussian of `sigma` px (the closed form, through erf).
    fn profile(edge: f64, sigma: f64, cell: f64, margin: f64, n: usize) -> Vec<f64> {
        let phi = |z: f64| 0.5 * (1.0 + libm::erf(z / std::f64::consts::SQRT_2));
        (0..n)
            .map(|j| {
                let s = j as f64 * 0.5;
                25.0 + 195.0 * phi((s - edge) / sigma) + 195.0 * phi((edge - cell - s) / sigma)
                    - 110.0 * phi((s - edge - margin) / sigma)
            })
            .collect()
    }

    #[test]
    fn the_neighbouring_edges_modelled_leave_the_edge_in_place() {
        // Blur 1.63 px, cells of 5.75 px: the 46 px marker at 4.5 m under a blur of 1.6 px.
        let (edge, sigma, cell) = (4.6, 1.63, 5.75);
        let v = profile(edge, sigma, cell, cell, 19);
        let area = area_edge(&v, 20.0).unwrap();
        let free = Free {
            sigma: false,
            outer: false,
            levels: true,
        };
        let plain = Step::from_edge(&area, sigma / 0.5);
        let alone = fit_step(&v, plain, free).unwrap();
        let with = fit_step(
            &v,
            Step {
                inner: Some(cell / 0.5),
                outer: Some(cell / 0.5),
                ..plain
            },
            free,
        )
        .unwrap();
        let err = |s: Step| s.position * 0.5 - edge;
        assert!(
            err(with).abs() < 1e-3,
            "with the neighbours: {} px",
            err(with)
        );
        // Without them the white bit inside pulls the edge inward by a tenth of a pixel.
        assert!(err(alone).abs() > 0.05, "alone: {} px", err(alone));
    }

    #[test]
    fn the_survey_fit_finds_the_blur_and_the_card_edge() {
        let (edge, sigma, cell, margin) = (9.0, 1.2, 5.0, 6.5);
        let v = profile(edge, sigma, cell, margin, 60);
        let (outer, drop) = outer_edge(&v, edge / 0.5, 1.0 / 0.5, 20.0).unwrap();
        assert!(
            (outer * 0.5 - margin).abs() < 0.3 && drop > 80.0,
            "{outer} {drop}"
        );
        let start = Step {
            dark: 30.0,
            contrast: 180.0,
            position: edge / 0.5 + 0.6,
            sigma: 1.0 / 0.5,
            inner: Some(cell / 0.5),
            inner_level: 0.0,
            outer: Some(outer),
            outer_level: -drop,
        };
        let all = Free {
            sigma: true,
            outer: true,
            levels: true,
        };
        let fit = fit_step(&v, start, all).unwrap();
        assert!((fit.position * 0.5 - edge).abs() < 1e-4, "{fit:?}");
        assert!((fit.sigma * 0.5 - sigma).abs() < 1e-4, "{fit:?}");
        assert!((fit.outer.unwrap() * 0.5 - margin).abs() < 1e-3, "{fit:?}");
    }

    #[test]
    fn the_plain_sums_place_the_edge_as_the_area_does() {
        let v = profile(7.0, 0.9, 20.0, 20.0, 29);
        for from in 0..=8 {
            let window = &v[from..from + 21];
            let area = area_edge(window, 20.0).unwrap().position;
            let plain = area_position(window, 20.0).unwrap();
            assert!((area - plain).abs() < 1e-12, "{from}: {area} {plain}");
        }
        assert!(area_position(&v[..21], 1e3).is_none(), "contrast");
    }

    #[test]
    fn the_steepest_rise_finds_an_edge_the_profile_is_not_centred_on() {
        // A profile from a white bit (up to 2.5 px) over the 3 px border to the edge at
        // 5.5 px: the area finds no contrast between its ends, the steepest rise the edge.
        let v = profile(5.5, 0.5, 3.0, 20.0, 17);
        assert!(area_edge(&v, 20.0).is_none());
        let e = steepest_rise(&v, 20.0).unwrap();
        assert!((e.position * 0.5 - 5.5).abs() < 0.1, "{}", e.position * 0.5);
        assert!(steepest_rise(&[50.0; 10], 20.0).is_none());
    }
}

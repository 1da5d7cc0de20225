//! Tail probabilities of the distributions the fits' self-checks use.

/// The probability that a chi-square variable with `k` degrees of freedom exceeds `x`: the
/// regularised upper incomplete gamma function Q(k / 2, x / 2), by its series below a + 1 and
/// its continued fraction (modified Lentz) above.
pub fn chi2_upper(x: f64, k: f64) -> f64 {
    if x.is_nan() || k.is_nan() {
        return f64::NAN;
    }
    if x <= 0.0 {
        return 1.0;
    }
    if !x.is_finite() {
        return 0.0;
    }
    let (a, x) = (0.5 * k, 0.5 * x);
    let front = (a * x.ln() - x - libm::lgamma(a)).exp();
    if x < a + 1.0 {
        // P(a, x) = e^-x x^a / Gamma(a) sum x^n / (a (a + 1) ... (a + n)).
        let (mut term, mut sum, mut d) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000 {
            d += 1.0;
            term *= x / d;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (1.0 - front * sum).clamp(0.0, 1.0)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (front * h).clamp(0.0, 1.0)
    }
}

/// The probability that a chi-square variable with `k` degrees of freedom is below `x`.
pub fn chi2_lower(x: f64, k: f64) -> f64 {
    1.0 - chi2_upper(x, k)
}

/// The `x` a chi-square variable with `k` degrees of freedom exceeds with probability `p`, by
/// bisection on [`chi2_upper`].
pub fn chi2_quantile_upper(p: f64, k: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, k + 100.0 * (2.0 * k).sqrt() + 1000.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if chi2_upper(mid, k) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi_square_tails_match_closed_forms() {
        // k = 2: P(X > x) = exp(-x / 2) exactly.
        for x in [1.0, 5.0, 12.4292, 20.0] {
            let want = (-x / 2.0f64).exp();
            let got = chi2_upper(x, 2.0);
            assert!((got / want - 1.0).abs() < 1e-12, "x {x}: {got} vs {want}");
        }
        // k = 1: P(X > x) = erfc(sqrt(x / 2)); k = 4: exp(-x / 2) (1 + x / 2).
        for x in [0.3, 2.0, 9.0, 30.0, 80.0] {
            let one = libm::erfc((x / 2.0f64).sqrt());
            assert!((chi2_upper(x, 1.0) / one - 1.0).abs() < 1e-10, "k 1, x {x}");
            let four = (-x / 2.0f64).exp() * (1.0 + x / 2.0);
            assert!(
                (chi2_upper(x, 4.0) / four - 1.0).abs() < 1e-10,
                "k 4, x {x}"
            );
        }
        // k = 3: the 0.2 % quantile is 14.796 (tables).
        assert!((chi2_quantile_upper(0.002, 3.0) - 14.796).abs() < 1e-3);
        // k = 100: the median is 99.334 (tables).
        assert!((chi2_lower(99.334, 100.0) - 0.5).abs() < 1e-4);
    }
}

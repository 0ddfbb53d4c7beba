//! The statistics a study reads its runs with: the mean and sample standard deviation of a set
//! of runs, the two paired tests of a change measured packing by packing, and the least-squares
//! slope of a line (a convergence order, a wave's speed).
//!
//! A granular run is chaotic: one run is one sample, and a sweep's every value runs on the same
//! packings (seeds). The change of a figure from one value to another is then measured on each
//! packing, `d_k = x_k(last) − x_k(first)`, free of the spread between packings, and tested:
//!
//! * the **paired t-test**: `t = d̄ / (s_d/√n)` with `n − 1` degrees of freedom, two-sided
//!   `p = I_{ν/(ν+t²)}(ν/2, 1/2)`, `I` the regularised incomplete beta function (Student's
//!   distribution; the continued fraction of Numerical Recipes §6.4, Lentz's method);
//! * the **sign test**: of the `n` packings, `k` move one way; two-sided
//!   `p = min(1, 2·Σ_{i ≤ min(k, n−k)} C(n, i)/2ⁿ)`, exact, with no assumption on the
//!   distribution of the differences. With four packings it cannot go below 1/8, with eight
//!   1/128: the t-test says more of few packings, the sign test assumes less.

/// Least-squares slope of y against x; `None` for fewer than two points.
pub fn slope(points: &[(f64, f64)]) -> Option<f64> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    Some(sxy / sxx)
}

/// Mean and sample standard deviation (n − 1) of `samples`: no mean of none, and no spread of
/// fewer than two.
pub fn mean_and_std(samples: &[f64]) -> (Option<f64>, Option<f64>) {
    let n = samples.len() as f64;
    if samples.is_empty() {
        return (None, None);
    }
    let mean = samples.iter().sum::<f64>() / n;
    if samples.len() == 1 {
        return (Some(mean), None);
    }
    let squares: f64 = samples.iter().map(|x| (x - mean) * (x - mean)).sum();
    (Some(mean), Some((squares / (n - 1.0)).sqrt()))
}

/// The paired t-test of `differences` (two or more): `t` and its two-sided p-value. Differences
/// all equal give `t = ±∞` and p = 0 (or, all zero, t = 0 and p = 1).
pub fn paired_t(differences: &[f64]) -> Option<(f64, f64)> {
    let (Some(mean), Some(std)) = mean_and_std(differences) else {
        return None;
    };
    let n = differences.len() as f64;
    if std == 0.0 {
        return Some(if mean == 0.0 {
            (0.0, 1.0)
        } else {
            (mean.signum() * f64::INFINITY, 0.0)
        });
    }
    let t = mean / (std / n.sqrt());
    Some((t, student_two_sided(t, n - 1.0)))
}

/// The exact two-sided sign test of `k` of `n` packings moving one way.
pub fn sign_test(k: usize, n: usize) -> f64 {
    let tail = k.min(n - k);
    let mut sum = 0.0;
    let mut choose = 1.0; // C(n, 0)
    for i in 0..=tail {
        if i > 0 {
            choose *= (n - i + 1) as f64 / i as f64;
        }
        sum += choose;
    }
    (2.0 * sum / 2f64.powi(n as i32)).min(1.0)
}

/// P(|T| ≥ |t|) for Student's T with `df` degrees of freedom.
fn student_two_sided(t: f64, df: f64) -> f64 {
    if !t.is_finite() {
        return 0.0;
    }
    incomplete_beta(df / (df + t * t), 0.5 * df, 0.5)
}

/// The regularised incomplete beta function `I_x(a, b)`.
fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    // The continued fraction converges fast for x below (a + 1)/(a + b + 2); else the symmetry
    // I_x(a, b) = 1 − I_{1−x}(b, a).
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(x, a, b) / a
    } else {
        1.0 - front * beta_fraction(1.0 - x, b, a) / b
    }
}

/// The continued fraction of the incomplete beta function, by Lentz's method.
fn beta_fraction(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..300 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let step = |numerator: f64, c: &mut f64, d: &mut f64| {
            *d = 1.0 + numerator * *d;
            if d.abs() < TINY {
                *d = TINY;
            }
            *c = 1.0 + numerator / *c;
            if c.abs() < TINY {
                *c = TINY;
            }
            *d = 1.0 / *d;
            *c * *d
        };
        h *= step(m * (b - m) * x / ((qam + m2) * (a + m2)), &mut c, &mut d);
        let last = step(
            -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)),
            &mut c,
            &mut d,
        );
        h *= last;
        if (last - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, nine coefficients: relative error below 1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const COEFFICIENTS: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // The reflection formula.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut sum = COEFFICIENTS[0];
    for (k, c) in COEFFICIENTS.iter().enumerate().skip(1) {
        sum += c / (x + k as f64);
    }
    let t = x + G + 0.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gamma_function_at_known_points() {
        for (x, gamma) in [
            (1.0, 1.0),
            (2.0, 1.0),
            (5.0, 24.0),
            (0.5, std::f64::consts::PI.sqrt()),
        ] as [(f64, f64); 4]
        {
            let found = ln_gamma(x).exp();
            assert!((found / gamma - 1.0).abs() < 1e-13, "Γ({x}) = {found}");
        }
    }

    #[test]
    fn student_t_matches_its_closed_forms_and_tables() {
        // One degree of freedom is Cauchy's: P(|T| ≥ t) = 1 − 2·atan(t)/π.
        for t in [0.3, 1.0, 4.0] {
            let exact = 1.0 - 2.0 * f64::atan(t) / std::f64::consts::PI;
            assert!((student_two_sided(t, 1.0) - exact).abs() < 1e-12, "{t}");
        }
        // Two: P(|T| ≥ t) = 1 − t/√(2 + t²).
        for t in [0.5f64, 2.0, 9.0] {
            let exact = 1.0 - t / (2.0 + t * t).sqrt();
            assert!((student_two_sided(t, 2.0) - exact).abs() < 1e-12, "{t}");
        }
        // The tables' 5 % points: 2.776 445 for 4 + 1 packings, 2.364 624 for 7 + 1.
        assert!((student_two_sided(2.776_445, 4.0) - 0.05).abs() < 1e-6);
        assert!((student_two_sided(2.364_624, 7.0) - 0.05).abs() < 1e-6);
        assert_eq!(student_two_sided(0.0, 5.0), 1.0);
    }

    #[test]
    fn the_sign_test_is_the_binomial_tail() {
        assert_eq!(sign_test(4, 4), 0.125);
        assert_eq!(sign_test(0, 4), 0.125);
        assert_eq!(sign_test(8, 8), 2.0 / 256.0);
        assert_eq!(sign_test(7, 8), 2.0 * 9.0 / 256.0);
        assert_eq!(sign_test(2, 4), 1.0);
    }

    #[test]
    fn the_paired_t_of_differences() {
        let (t, p) = paired_t(&[1.0, 2.0, 3.0]).unwrap();
        // Mean 2, sd 1, n 3: t = 2√3, two degrees of freedom.
        assert!((t - 2.0 * 3f64.sqrt()).abs() < 1e-12);
        assert!((p - (1.0 - t / (2.0 + t * t).sqrt())).abs() < 1e-12);
        assert_eq!(paired_t(&[1.0]), None);
        assert_eq!(paired_t(&[2.0, 2.0]), Some((f64::INFINITY, 0.0)));
        assert_eq!(paired_t(&[0.0, 0.0]), Some((0.0, 1.0)));
        assert_eq!(mean_and_std(&[3.0]), (Some(3.0), None));
    }
}

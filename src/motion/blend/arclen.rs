//! Arc length of a blend curve, ℓ(u) = ∫₀ᵘ |P′(t)| dt, and its inverse u(ℓ).
//!
//! The speed |P′| of a quintic is the square root of a degree-8 polynomial: it has no closed
//! antiderivative, so ℓ is computed numerically. Composite 8-point Gauss–Legendre (exact for
//! polynomials up to degree 15) on `PANELS` equal panels: the speed is smooth and bounded away
//! from zero on a blend, so the error is far below 1e-12 relative (checked in the tests against
//! a 4× finer rule and closed-form cases). The inverse is Newton's method on ℓ(u) − ℓ*,
//! dℓ/du = |P′(u)|, kept inside the panel that brackets ℓ* (bisection when a step leaves it).

use super::quintic::QuinticBezier;

/// Gauss–Legendre panels over u ∈ [0, 1] [1].
const PANELS: usize = 32;

/// Newton steps of the inverse; quadratic convergence needs far fewer from a bracketing panel.
const MAX_NEWTON: usize = 60;

/// The inverse stops when the length error is below this share of the curve length [1].
const INVERSE_TOL: f64 = 1e-14;

/// 8-point Gauss–Legendre nodes on [−1, 1] (positive half; the rule is symmetric).
const GL_X: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
/// The matching weights (they sum to 1 per half).
const GL_W: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// ∫ₐᵇ f with one 8-point Gauss–Legendre rule.
pub(crate) fn gauss(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (m, h) = ((a + b) / 2.0, (b - a) / 2.0);
    let mut sum = 0.0;
    for k in 0..4 {
        sum += GL_W[k] * (f(m - h * GL_X[k]) + f(m + h * GL_X[k]));
    }
    sum * h
}

/// The arc-length table of one curve: cumulative length at each panel boundary.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ArcLength {
    /// cum[i] = ℓ(i / PANELS) [m]; cum[0] = 0, cum[PANELS] = total length.
    cum: [f64; PANELS + 1],
}

impl ArcLength {
    pub(crate) fn new(c: &QuinticBezier) -> Self {
        let speed = |u: f64| c.d1(u).norm();
        let mut cum = [0.0; PANELS + 1];
        for i in 0..PANELS {
            let (a, b) = (i as f64 / PANELS as f64, (i + 1) as f64 / PANELS as f64);
            cum[i + 1] = cum[i] + gauss(&speed, a, b);
        }
        Self { cum }
    }

    /// Total length [m].
    pub(crate) fn total(&self) -> f64 {
        self.cum[PANELS]
    }

    /// ℓ(u) [m], u clamped to [0, 1]; exactly the total at 1.
    pub(crate) fn at(&self, c: &QuinticBezier, u: f64) -> f64 {
        if u <= 0.0 {
            return 0.0;
        }
        if u >= 1.0 {
            return self.total();
        }
        let i = ((u * PANELS as f64) as usize).min(PANELS - 1);
        let a = i as f64 / PANELS as f64;
        self.cum[i] + gauss(&|t: f64| c.d1(t).norm(), a, u)
    }

    /// u(ℓ): the parameter at arc length `l` [m] (clamped to [0, total]).
    pub(crate) fn inverse(&self, c: &QuinticBezier, l: f64) -> f64 {
        let total = self.total();
        if l <= 0.0 {
            return 0.0;
        }
        if l >= total {
            return 1.0;
        }
        // The panel whose cumulative range holds l.
        let i = self.cum.partition_point(|&x| x <= l).clamp(1, PANELS) - 1;
        let (mut lo, mut hi) = (i as f64 / PANELS as f64, (i + 1) as f64 / PANELS as f64);
        let mut u = lo + (hi - lo) * (l - self.cum[i]) / (self.cum[i + 1] - self.cum[i]);
        for _ in 0..MAX_NEWTON {
            let err = self.at(c, u) - l;
            if err.abs() <= INVERSE_TOL * total {
                break;
            }
            if err > 0.0 {
                hi = u;
            } else {
                lo = u;
            }
            let speed = c.d1(u).norm();
            let next = u - err / speed;
            u = if speed > 0.0 && next > lo && next < hi {
                next
            } else {
                (lo + hi) / 2.0
            };
        }
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    #[test]
    fn gauss_rule_is_exact_to_degree_15() {
        assert!((gauss(&|_| 1.0, -1.0, 1.0) - 2.0).abs() < 1e-15);
        let f = |x: f64| x.powi(14) + 3.0 * x.powi(15);
        assert!((gauss(&f, -1.0, 1.0) - 2.0 / 15.0).abs() < 1e-15);
        assert!((gauss(&f, 0.0, 1.0) - (1.0 / 15.0 + 3.0 / 16.0)).abs() < 1e-15);
    }

    #[test]
    fn a_straight_curve_has_its_chord_length() {
        // Uneven speed along a straight line: the length is still the chord.
        let c = QuinticBezier::from_hermite(
            v(0.0, 0.0, 0.0),
            v(0.3, 0.0, 0.0),
            v(0.0, 0.0, 0.0),
            v(2.0, 0.0, 0.0),
            v(4.0, 0.0, 0.0),
            v(-1.0, 0.0, 0.0),
        );
        let a = ArcLength::new(&c);
        assert!((a.total() - 2.0).abs() < 1e-14);
        for i in 0..=10 {
            let u = i as f64 / 10.0;
            assert!((a.at(&c, u) - c.point(u).x).abs() < 1e-14);
        }
    }

    #[test]
    fn length_agrees_with_a_finer_rule_and_inverse_round_trips() {
        let c = QuinticBezier::from_hermite(
            v(0.0, 0.0, 0.0),
            v(1.0, 0.2, -0.3),
            v(0.5, -2.0, 1.0),
            v(1.0, 1.0, 0.5),
            v(0.0, 1.5, 0.2),
            v(-1.0, 0.3, 0.7),
        );
        let a = ArcLength::new(&c);
        let n = 4 * PANELS;
        let fine: f64 = (0..n)
            .map(|i| {
                gauss(
                    &|t: f64| c.d1(t).norm(),
                    i as f64 / n as f64,
                    (i + 1) as f64 / n as f64,
                )
            })
            .sum();
        assert!((a.total() - fine).abs() < 1e-13 * fine);
        for i in 0..=50 {
            let u = i as f64 / 50.0;
            let l = a.at(&c, u);
            assert!((a.inverse(&c, l) - u).abs() < 1e-12, "u {u}");
        }
    }
}

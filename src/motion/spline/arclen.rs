//! Arc length of an SPL piece, ℓ(u) = ∫₀ᵘ |P′(t)| dt, and its inverse u(ℓ), on adaptively
//! refined panels.
//!
//! Why not the blend's fixed 32-panel table (`blend::ArcLength`): a spline through awkward
//! points can slow down sharply somewhere on a piece (|P′| small next to a tight turn), where
//! √(degree-8 polynomial) is far from a polynomial and a fixed panel loses digits; then ℓ(u)
//! from a partial panel disagrees with the table at the panel's end and s jumps. Here a panel
//! is halved until its 8-point Gauss–Legendre value agrees with that of its two halves to
//! `PANEL_TOL` of the piece length, so every panel is resolved to rounding.

use crate::motion::blend::{QuinticBezier, gauss_legendre};

/// Initial equal panels over u ∈ [0, 1] [1].
const START_PANELS: usize = 16;

/// A panel is split while its rule and its halves' differ by more than this share of the
/// piece length [1].
const PANEL_TOL: f64 = 1e-15;

/// Deepest halving of an initial panel (2⁻²⁰ of it) [1].
const MAX_DEPTH: u32 = 20;

/// At most this many panels per piece: refinement stops there, so a pathological piece
/// costs bounded time [1].
const MAX_PANELS: usize = 4096;

/// Newton steps of the inverse.
const MAX_NEWTON: usize = 60;

/// The inverse stops when the length error is below this share of the piece length [1].
const INVERSE_TOL: f64 = 1e-14;

/// The arc-length table of one piece.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct PieceLength {
    /// Panel boundaries in u, from 0 to 1.
    us: Vec<f64>,
    /// ℓ at each boundary [m].
    cum: Vec<f64>,
}

impl PieceLength {
    pub(super) fn new(c: &QuinticBezier) -> Self {
        let speed = |u: f64| c.d1(u).norm();
        let rough: f64 = (0..START_PANELS)
            .map(|i| {
                let n = START_PANELS as f64;
                gauss_legendre(&speed, i as f64 / n, (i + 1) as f64 / n)
            })
            .sum();
        // A piece with non-finite coordinates is rejected by the caller; do not refine it.
        let tol = if rough.is_finite() {
            PANEL_TOL * rough
        } else {
            f64::INFINITY
        };
        let mut us = vec![0.0];
        let mut cum = vec![0.0];
        for i in 0..START_PANELS {
            let n = START_PANELS as f64;
            refine(
                &speed,
                i as f64 / n,
                (i + 1) as f64 / n,
                tol,
                MAX_DEPTH,
                &mut us,
                &mut cum,
            );
        }
        *us.last_mut().expect("panels") = 1.0;
        Self { us, cum }
    }

    /// Total length [m].
    pub(super) fn total(&self) -> f64 {
        *self.cum.last().expect("panels")
    }

    fn panel(&self, u: f64) -> usize {
        (self.us.partition_point(|&x| x <= u).max(1) - 1).min(self.us.len() - 2)
    }

    /// ℓ(u) [m], u clamped to [0, 1]; exactly the total at 1.
    pub(super) fn at(&self, c: &QuinticBezier, u: f64) -> f64 {
        if u.is_nan() || u <= 0.0 {
            return 0.0;
        }
        if u >= 1.0 {
            return self.total();
        }
        let i = self.panel(u);
        self.cum[i] + gauss_legendre(&|t: f64| c.d1(t).norm(), self.us[i], u)
    }

    /// u(ℓ) for `l` [m] (clamped to [0, total]).
    pub(super) fn inverse(&self, c: &QuinticBezier, l: f64) -> f64 {
        let total = self.total();
        if l.is_nan() || l <= 0.0 {
            return 0.0;
        }
        if l >= total {
            return 1.0;
        }
        let i = (self.cum.partition_point(|&x| x <= l).max(1) - 1).min(self.cum.len() - 2);
        let (mut lo, mut hi) = (self.us[i], self.us[i + 1]);
        let span = self.cum[i + 1] - self.cum[i];
        let mut u = if span > 0.0 {
            lo + (hi - lo) * (l - self.cum[i]) / span
        } else {
            lo
        };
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

fn refine(
    f: &impl Fn(f64) -> f64,
    a: f64,
    b: f64,
    tol: f64,
    depth: u32,
    us: &mut Vec<f64>,
    cum: &mut Vec<f64>,
) {
    let whole = gauss_legendre(f, a, b);
    let m = (a + b) / 2.0;
    let (left, right) = (gauss_legendre(f, a, m), gauss_legendre(f, m, b));
    let diff = (whole - left - right).abs();
    if depth > 0 && us.len() < 2 * MAX_PANELS && (diff.is_nan() || diff > tol) {
        refine(f, a, m, tol, depth - 1, us, cum);
        refine(f, m, b, tol, depth - 1, us, cum);
    } else {
        // The halves are the better value.
        let last = *cum.last().expect("starts at 0");
        us.push(m);
        cum.push(last + left);
        us.push(b);
        cum.push(last + left + right);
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
    fn a_straight_piece_has_its_chord_length_and_round_trips() {
        let c = QuinticBezier::from_hermite(
            v(0.0, 0.0, 0.0),
            v(0.3, 0.0, 0.0),
            v(0.0, 0.0, 0.0),
            v(2.0, 0.0, 0.0),
            v(4.0, 0.0, 0.0),
            v(-1.0, 0.0, 0.0),
        );
        let a = PieceLength::new(&c);
        assert!((a.total() - 2.0).abs() < 1e-14);
        for i in 0..=20 {
            let u = i as f64 / 20.0;
            assert!((a.at(&c, u) - c.point(u).x).abs() < 1e-14);
            assert!((a.inverse(&c, c.point(u).x) - u).abs() < 1e-12);
        }
    }

    #[test]
    fn a_near_cusp_is_resolved() {
        // Nearly stops at u = 1/2 (speed 1e-4 there): ℓ is continuous across every panel
        // boundary and agrees with a fine polyline.
        let eps = 1e-4;
        // P(u) = (u − ½)³·k + ε·u along x, plus a bend in y: a cubic, exact in the quintic.
        let p = |u: f64| v(4.0 * (u - 0.5).powi(3) + eps * u, (u - 0.5).powi(2), 0.0);
        let d = |u: f64| v(12.0 * (u - 0.5).powi(2) + eps, 2.0 * (u - 0.5), 0.0);
        let dd = |u: f64| v(24.0 * (u - 0.5), 2.0, 0.0);
        let c = QuinticBezier::from_hermite(p(0.0), d(0.0), dd(0.0), p(1.0), d(1.0), dd(1.0));
        let a = PieceLength::new(&c);
        let n = 200_000;
        let mut poly = 0.0;
        for i in 0..n {
            poly += (c.point((i + 1) as f64 / n as f64) - c.point(i as f64 / n as f64)).norm();
        }
        assert!((a.total() - poly).abs() < 1e-9, "{} vs {poly}", a.total());
        // ℓ is continuous across every panel boundary (the failure of a coarse table).
        for i in 1..a.us.len() - 1 {
            let u = a.us[i];
            let below = a.at(&c, u - 1e-12);
            assert!((a.cum[i] - below).abs() < 1e-11, "panel {i} at u {u}");
        }
        for i in 1..50 {
            let u = i as f64 / 50.0;
            assert!((a.inverse(&c, a.at(&c, u)) - u).abs() < 1e-10, "u {u}");
        }
    }
}

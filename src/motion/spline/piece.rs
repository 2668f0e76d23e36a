//! One segment of a SPLINE block as a position path in its own arc length l ∈ [0, length]:
//! the exact line of an SLIN, the exact arc of an SCIRC, or the quintic piece of an SPL with
//! its numerical arc-length table.

use super::arclen::PieceLength;
use crate::motion::blend::QuinticBezier;
use crate::motion::path::{Arc, Line};
use nalgebra::Vector3;

/// A segment's position path.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Piece {
    /// SLIN.
    Line(Line),
    /// SCIRC.
    Arc(Arc),
    /// SPL: a quintic in u ∈ [0, 1], evaluated in arc length through `arclen`.
    Curve {
        curve: QuinticBezier,
        arclen: PieceLength,
    },
}

impl Piece {
    pub(super) fn curve(curve: QuinticBezier) -> Piece {
        let arclen = PieceLength::new(&curve);
        Piece::Curve { curve, arclen }
    }

    /// Arc length [m].
    pub(super) fn length(&self) -> f64 {
        match self {
            Self::Line(l) => l.length(),
            Self::Arc(a) => a.length(),
            Self::Curve { arclen, .. } => arclen.total(),
        }
    }

    /// Position at `l` [m]; exactly the end points at 0 and length().
    pub(super) fn point(&self, l: f64) -> Vector3<f64> {
        match self {
            Self::Line(x) => x.point(l),
            Self::Arc(a) => a.point(l),
            Self::Curve { curve, arclen } => curve.point(arclen.inverse(curve, l)),
        }
    }

    /// Position, dp/dl (unit) and d²p/dl² (the curvature vector) at `l`.
    pub(super) fn derivatives(&self, l: f64) -> [Vector3<f64>; 3] {
        match self {
            Self::Line(x) => [x.point(l), x.d1(l), Vector3::zeros()],
            Self::Arc(a) => [a.point(l), a.d1(l), a.d2(l)],
            Self::Curve { curve, arclen } => {
                let u = arclen.inverse(curve, l);
                let d1 = curve.d1(u);
                let d2 = curve.d2(u);
                let speed2 = d1.norm_squared();
                [
                    curve.point(u),
                    d1 / speed2.sqrt(),
                    (d2 - d1 * (d2.dot(&d1) / speed2)) / speed2,
                ]
            }
        }
    }

    /// dp/dl at `l` (unit).
    pub(super) fn tangent(&self, l: f64) -> Vector3<f64> {
        match self {
            Self::Line(x) => x.d1(l),
            Self::Arc(a) => a.d1(l),
            Self::Curve { curve, arclen } => curve.d1(arclen.inverse(curve, l)).normalize(),
        }
    }

    /// Whether |dP/du| > `min` [m] everywhere on a quintic piece (always true for a line or
    /// arc, whose speed is 1). A proof, not a sampling: on [u0, u1] the speed is at least
    /// (|P′(u0)| + |P′(u1)| − B·(u1 − u0))/2 with B ≥ max |P″| from the convex hull of P″'s
    /// Bézier control points; intervals where that bound fails are halved.
    pub(super) fn speed_above(&self, min: f64) -> bool {
        let Self::Curve { curve, .. } = self else {
            return true;
        };
        let b = curve.control_points();
        let bound = (0..4)
            .map(|i| ((b[i + 2] - b[i + 1] * 2.0 + b[i]) * 20.0).norm())
            .fold(0.0, f64::max);
        let speed = |u: f64| curve.d1(u).norm();
        let n = SPEED_SAMPLES;
        (0..n).all(|k| {
            let (u0, u1) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
            speed_interval(
                &speed,
                bound,
                min,
                u0,
                u1,
                speed(u0),
                speed(u1),
                SPEED_DEPTH,
            )
        })
    }
}

/// Initial intervals of the speed proof [1].
const SPEED_SAMPLES: usize = 64;

/// Halvings of an interval before the proof gives up (and reports a cusp) [1].
const SPEED_DEPTH: u32 = 24;

fn speed_interval(
    speed: &impl Fn(f64) -> f64,
    bound: f64,
    min: f64,
    u0: f64,
    u1: f64,
    s0: f64,
    s1: f64,
    depth: u32,
) -> bool {
    if !(s0 > min && s1 > min) {
        return false;
    }
    if (s0 + s1 - bound * (u1 - u0)) / 2.0 > min {
        return true;
    }
    if depth == 0 {
        return false;
    }
    let m = (u0 + u1) / 2.0;
    let sm = speed(m);
    speed_interval(speed, bound, min, u0, m, s0, sm, depth - 1)
        && speed_interval(speed, bound, min, m, u1, sm, s1, depth - 1)
}

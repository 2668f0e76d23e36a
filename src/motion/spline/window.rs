//! The part s ∈ [from, to] of a SPLINE block, re-parameterised from 0: what is left of the
//! block between the blends at its ends (the spline counterpart of `path::Window`).

use super::SplinePath;
use crate::geom::Frame;
use crate::motion::path::{Geometry, PathParam};
use nalgebra::Vector3;

/// The part [from, to] of a `SplinePath`.
#[derive(Debug, Clone, PartialEq)]
pub struct SplineWindow {
    path: SplinePath,
    from: f64,
    to: f64,
}

impl SplineWindow {
    /// The part [from, to] of `path` (clamped to the path, `to` ≥ `from`).
    pub fn new(path: SplinePath, from: f64, to: f64) -> SplineWindow {
        let len = path.length();
        let from = if from.is_nan() {
            0.0
        } else {
            from.clamp(0.0, len)
        };
        let to = if to.is_nan() {
            len
        } else {
            to.clamp(from, len)
        };
        SplineWindow { path, from, to }
    }

    /// The whole block.
    pub fn whole(path: SplinePath) -> SplineWindow {
        let len = path.length();
        SplineWindow::new(path, 0.0, len)
    }

    /// The programmed block.
    pub fn path(&self) -> &SplinePath {
        &self.path
    }

    /// Where the window starts and ends on the block [m].
    pub fn range(&self) -> (f64, f64) {
        (self.from, self.to)
    }

    fn on(&self, s: f64) -> f64 {
        (self.from + s).clamp(self.from, self.to)
    }
}

impl Geometry for SplineWindow {
    fn length(&self) -> f64 {
        self.to - self.from
    }
    fn param(&self) -> PathParam {
        if self.to > self.from {
            PathParam::ArcLength
        } else {
            PathParam::Still
        }
    }
    fn pose_at(&self, s: f64) -> Frame {
        self.path.pose_at(self.on(s))
    }
    fn position_at(&self, s: f64) -> Vector3<f64> {
        self.path.position_at(self.on(s))
    }
    fn tangent_at(&self, s: f64) -> Vector3<f64> {
        self.path.tangent_at(self.on(s))
    }
    fn second_derivative_at(&self, s: f64) -> Vector3<f64> {
        self.path.second_derivative_at(self.on(s))
    }
    fn angular_rate_at(&self, s: f64) -> Vector3<f64> {
        self.path.angular_rate_at(self.on(s))
    }
    fn tcp_rate(&self) -> f64 {
        1.0
    }
    fn u_at(&self, s: f64) -> f64 {
        self.path.u_at(self.on(s))
    }
    fn line_at(&self, s: f64) -> Option<u32> {
        self.path.line_at(self.on(s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::spline::{SplineKind, SplinePoint};
    use nalgebra::Isometry3;

    #[test]
    fn a_window_is_the_block_shifted() {
        let at = |x: f64, y: f64| Isometry3::translation(x, y, 0.0);
        let points: Vec<_> = [(0.1, 0.0, 3), (0.2, 0.1, 4), (0.3, 0.0, 5)]
            .iter()
            .map(|&(x, y, line)| SplinePoint {
                kind: SplineKind::Spl,
                target: at(x, y),
                line,
            })
            .collect();
        let p = SplinePath::new(&at(0.0, 0.0), &points).unwrap();
        let (a, b) = (0.05, p.length() - 0.02);
        let w = SplineWindow::new(p.clone(), a, b);
        assert!((w.length() - (b - a)).abs() < 1e-15);
        for s in [0.0, 0.1, w.length()] {
            assert_eq!(w.position_at(s), p.position_at(a + s));
            assert_eq!(w.tangent_at(s), p.tangent_at(a + s));
            assert_eq!(w.line_at(s), p.line_at(a + s));
        }
        assert_eq!(w.position_at(10.0), p.position_at(b));
        assert_eq!(SplineWindow::whole(p.clone()).range(), (0.0, p.length()));
        assert_eq!(SplineWindow::new(p, 1.0, 0.5).param(), PathParam::Still);
    }
}

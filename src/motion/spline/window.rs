//! The part s ∈ [from, to] of a SPLINE block, re-parameterised from 0: what is left of the
//! block between the blends at its ends (`path::Window` over a `SplinePath`).

use super::SplinePath;
use crate::motion::path::Window;

/// The part [from, to] of a `SplinePath`.
pub type SplineWindow = Window<SplinePath>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::path::{Geometry, PathParam};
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

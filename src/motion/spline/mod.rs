//! SPLINE … ENDSPLINE blocks as one Cartesian path: a curve through every programmed point,
//! C2 (position, unit tangent and curvature vector continuous) at every SPL point and where
//! an SPL part meets an SLIN line or SCIRC arc, which stay exact; parameterised by TCP arc
//! length, with a C1 orientation spline through every programmed orientation.
//!
//! See docs/spline.md for the construction and why.

mod arclen;
mod cubic;
mod path;
mod piece;
mod window;

pub use path::SplinePath;
pub use window::SplineWindow;

use crate::geom::Frame;
use crate::motion::path::PathError;
use nalgebra::Vector3;

/// A point this close to the one before it coincides with it [m].
pub const SPLINE_COINCIDENT_EPS: f64 = crate::motion::path::COINCIDENT_EPS;

/// The curve through SPL points is rejected as a cusp when its speed |dP/du| somewhere on a
/// piece falls below this share of the piece's chord [1] (the tangent would be undefined).
pub const CUSP_RATIO: f64 = 1e-6;

/// The segment kind of a point in a SPLINE block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SplineKind {
    /// `SPL`: the smooth spline through the point.
    Spl,
    /// `SLIN`: a straight line to the point.
    Slin,
    /// `SCIRC`: an arc through the auxiliary position `aux` [m, world] to the point, with
    /// KUKA's optional circle angle `ca` [rad] (the arc then ends after |CA|, see `Arc`).
    Scirc {
        /// Auxiliary position [m].
        aux: Vector3<f64>,
        /// Circle angle CA [rad].
        ca: Option<f64>,
    },
}

/// One programmed point of a SPLINE block.
#[derive(Debug, Clone, PartialEq)]
pub struct SplinePoint {
    /// The segment that ends at this point.
    pub kind: SplineKind,
    /// The programmed pose (world frame, metres).
    pub target: Frame,
    /// Source line of the SPL / SLIN / SCIRC statement.
    pub line: u32,
}

/// Bad input to a SPLINE block.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplineError {
    /// No point after the start: a block needs at least two points in all.
    #[error(
        "a SPLINE block needs at least one point after its start (two points in all), got none"
    )]
    NoPoints,
    /// The start pose is NaN or infinite.
    #[error("the start pose of the SPLINE block is not finite")]
    NonFiniteStart,
    /// A point's pose, auxiliary point or circle angle is NaN or infinite.
    #[error("line {line}: the {what} is not finite")]
    NonFinite {
        /// Source line.
        line: u32,
        /// Which input.
        what: &'static str,
    },
    /// A point is where the point before it is (within `SPLINE_COINCIDENT_EPS`).
    #[error("line {line}: the point coincides with the point before it")]
    Coincident {
        /// Source line.
        line: u32,
    },
    /// An SCIRC's circle cannot be built.
    #[error("line {line}: SCIRC: {source}")]
    Circle {
        /// Source line.
        line: u32,
        /// What is wrong with the three points or CA.
        source: PathError,
    },
    /// The smooth curve through the SPL points would stop and turn back (its tangent would be
    /// undefined), as when three points in a row lie on one line and the middle one is not
    /// between the others.
    #[error("line {line}: the spline turns back on itself at or next to this point (a cusp)")]
    Cusp {
        /// Source line of the segment with the cusp.
        line: u32,
    },
}

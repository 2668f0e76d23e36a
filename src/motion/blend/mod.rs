//! The geometry of Cartesian blends (approximated corners): zone reduction, the entry and
//! exit points where the TCP crosses the zone sphere, a C2 blend curve between them that
//! stays inside the sphere, the orientation across it, and why a corner cannot be blended.
//!
//! Pure geometry in SI units; the executor times it. See docs/blending.md for the
//! construction and the reasons behind it.

mod arclen;
mod corner;
mod general;
mod quintic;
mod rotation;
mod zone;

pub(crate) use arclen::gauss as gauss_legendre;
pub(crate) use corner::turn;
pub use corner::{CornerBlend, EndSpeeds, PathCut, blend_corner};
pub use general::{blend_paths, blend_paths_within};
pub use quintic::QuinticBezier;
pub use rotation::OriBlend;
pub(crate) use rotation::shortest_log;
pub use zone::{ZoneLimit, ZoneReduction};

use crate::num::fmt_f64;

/// A zone radius below this is no zone: the corner is an exact stop [m].
pub const MIN_ZONE_RADIUS: f64 = 1e-6;

/// A corner whose tangents turn by more than π minus this is a reversal, which cannot be
/// rounded inside a sphere without a cusp [rad].
pub const REVERSAL_EPS: f64 = 1e-6;

/// Which of the two motions around a corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The motion that ends at the corner.
    Incoming,
    /// The motion that starts at the corner.
    Outgoing,
}

impl std::fmt::Display for Side {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Incoming => "incoming motion",
            Self::Outgoing => "outgoing motion",
        })
    }
}

/// Bad input to the blend geometry.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BlendError {
    /// The zone radius is negative, NaN or infinite.
    #[error("the zone radius must be a finite distance ≥ 0, got {0} m")]
    BadZone(f64),
    /// The outgoing motion does not start where the incoming one ends.
    #[error("the outgoing motion starts {gap} m away from the end of the incoming one")]
    Disjoint {
        /// Distance between the incoming end and the outgoing start [m].
        gap: f64,
    },
}

/// Why a corner is an exact stop although a zone was asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum NoBlend {
    /// The reduced zone is below `MIN_ZONE_RADIUS` (or zero was asked for).
    ZoneVanished {
        /// The reduction that left nothing.
        zone: ZoneReduction,
    },
    /// A neighbouring motion does not move the TCP: its programmed points coincide (a
    /// pure reorientation or no motion at all).
    CoincidentPoints {
        /// Which motion.
        side: Side,
    },
    /// The path turns back on itself at the corner (a 180° turn).
    Reversal {
        /// The angle between the incoming and outgoing tangents at the corner [rad].
        angle: f64,
    },
    /// No curve with the matching end derivatives was found inside the zone sphere (not
    /// expected after zone reduction; reported rather than leaving the zone).
    NoFit {
        /// Which side could not be joined inside the sphere.
        side: Side,
    },
}

impl std::fmt::Display for NoBlend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::ZoneVanished { zone } => {
                if zone.requested < MIN_ZONE_RADIUS {
                    write!(
                        f,
                        "the zone is {} mm: no zone",
                        fmt_f64(zone.requested * 1e3)
                    )
                } else {
                    write!(
                        f,
                        "the zone shrank to nothing ({} mm) because the {}",
                        fmt_f64(zone.effective * 1e3),
                        match zone.limit {
                            ZoneLimit::Requested => "zone is too small".to_string(),
                            ZoneLimit::HalfMotion { side } | ZoneLimit::QuarterTurn { side } =>
                                format!("{side} is too short"),
                        }
                    )
                }
            }
            Self::CoincidentPoints { side } => {
                write!(f, "the {side} does not move the TCP (its points coincide)")
            }
            Self::Reversal { angle } => write!(
                f,
                "the path turns back on itself at the corner ({}° turn)",
                fmt_f64((angle.to_degrees() * 1e6).round() / 1e6)
            ),
            Self::NoFit { side } => {
                write!(f, "no smooth curve joins the {side} inside the zone sphere")
            }
        }
    }
}

/// The result for one corner: a blend, or an exact stop with the reason.
#[derive(Debug, Clone, PartialEq)]
pub enum BlendOutcome {
    /// The corner is rounded.
    Blended(Box<CornerBlend>),
    /// The corner is an exact stop.
    Exact(NoBlend),
}

//! Zone reduction: the requested zone radius (KUKA C_DIS `$APO.CDIS`, ABB zN) cut down so
//! that the zone sphere reaches at most half way along each neighbouring motion, with the
//! reason it was cut.
//!
//! The rule (ABB zonedata; KUKA reports the effective distance the same way): a zone is at most
//! half the distance between the programmed points of each neighbouring motion, half the arc
//! length for a CIRC. So two zones at the two ends of one motion never overlap.
//!
//! For a LIN the sphere of radius r around the corner cuts the line r from the corner, so
//! r ≤ L/2. For a CIRC of radius R the sphere cuts the arc at arc distance σ with chord
//! 2R·sin(σ/2R) = r: reaching at most half the arc (σ ≤ L/2) means r ≤ 2R·sin(L/4R), the
//! chord to the arc's midpoint, which is a little less than L/2. The arc must also still head
//! into the sphere where it enters it, or no curve inside the sphere can join it tangentially
//! (at σ = πR, the far side of the circle, the arc runs along the sphere): Pendant keeps
//! σ ≤ πR/2, a quarter turn, i.e. r ≤ √2·R; this only bites for arcs longer than 180°.

use super::{BlendError, Side};
use crate::motion::path::PositionPath;
use std::f64::consts::FRAC_PI_2;

/// What set the effective zone radius.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZoneLimit {
    /// The requested zone fits: not reduced.
    Requested,
    /// Half the neighbouring motion: half a LIN's length, or the chord to a CIRC's midpoint
    /// (the zone reaches half its arc length).
    HalfMotion {
        /// Which neighbour.
        side: Side,
    },
    /// A CIRC longer than 180°: the zone reaches at most a quarter turn along it.
    QuarterTurn {
        /// Which neighbour.
        side: Side,
    },
}

/// The zone after reduction, and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZoneReduction {
    /// The programmed zone radius [m].
    pub requested: f64,
    /// The radius used [m], ≤ `requested`.
    pub effective: f64,
    /// What set `effective`.
    pub limit: ZoneLimit,
}

impl ZoneReduction {
    /// The rule for two LINs of lengths `incoming_len` and `outgoing_len` [m]: the radius is
    /// at most half of each.
    pub fn for_lengths(
        requested: f64,
        incoming_len: f64,
        outgoing_len: f64,
    ) -> Result<Self, BlendError> {
        check_zone(requested)?;
        let mut z = Self::unreduced(requested);
        z.cap(
            incoming_len / 2.0,
            ZoneLimit::HalfMotion {
                side: Side::Incoming,
            },
        );
        z.cap(
            outgoing_len / 2.0,
            ZoneLimit::HalfMotion {
                side: Side::Outgoing,
            },
        );
        Ok(z)
    }

    /// The rule for the position paths of the two motions around the corner (see the module
    /// doc for a CIRC).
    pub fn new(
        requested: f64,
        incoming: &PositionPath,
        outgoing: &PositionPath,
    ) -> Result<Self, BlendError> {
        check_zone(requested)?;
        let mut z = Self::unreduced(requested);
        for (path, side) in [(incoming, Side::Incoming), (outgoing, Side::Outgoing)] {
            match path {
                PositionPath::Line(l) => {
                    z.cap(l.length() / 2.0, ZoneLimit::HalfMotion { side });
                }
                PositionPath::Arc(a) => {
                    let r = a.radius();
                    let chord = |sigma: f64| 2.0 * r * (sigma / (2.0 * r)).sin();
                    z.cap(chord(a.length() / 2.0), ZoneLimit::HalfMotion { side });
                    z.cap(chord(FRAC_PI_2 * r), ZoneLimit::QuarterTurn { side });
                }
            }
        }
        Ok(z)
    }

    fn unreduced(requested: f64) -> Self {
        Self {
            requested,
            effective: requested,
            limit: ZoneLimit::Requested,
        }
    }

    /// Cuts to `bound` when strictly smaller: on a tie the earlier reason stays.
    pub(super) fn cap(&mut self, bound: f64, why: ZoneLimit) {
        let bound = bound.max(0.0);
        if bound < self.effective {
            self.effective = bound;
            self.limit = why;
        }
    }

    /// Whether the zone was cut.
    pub fn is_reduced(&self) -> bool {
        self.limit != ZoneLimit::Requested
    }

    /// The effective radius as a share of the requested one [%] (100 when not reduced or
    /// when nothing was requested).
    pub fn percent(&self) -> f64 {
        if self.requested > 0.0 {
            100.0 * self.effective / self.requested
        } else {
            100.0
        }
    }
}

fn check_zone(requested: f64) -> Result<(), BlendError> {
    if requested.is_finite() && requested >= 0.0 {
        Ok(())
    } else {
        Err(BlendError::BadZone(requested))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::path::{Arc, Line};
    use nalgebra::Vector3;
    use std::f64::consts::PI;

    fn line(len: f64) -> PositionPath {
        PositionPath::Line(Line::new(Vector3::zeros(), Vector3::new(len, 0.0, 0.0)).unwrap())
    }

    /// An arc of radius `r` sweeping `deg` degrees.
    fn arc(r: f64, deg: f64) -> PositionPath {
        let v = Vector3::new;
        PositionPath::Arc(
            Arc::through(
                v(r, 0.0, 0.0),
                v(0.0, r, 0.0),
                v(-r, 0.0, 0.0),
                Some(deg.to_radians()),
            )
            .unwrap(),
        )
    }

    #[test]
    fn half_the_shorter_neighbour_wins() {
        let z = ZoneReduction::for_lengths(0.1, 0.5, 0.08).unwrap();
        assert_eq!(z.effective, 0.04);
        assert_eq!(
            z.limit,
            ZoneLimit::HalfMotion {
                side: Side::Outgoing
            }
        );
        assert!(z.is_reduced());
        assert!((z.percent() - 40.0).abs() < 1e-12);
        let z = ZoneReduction::for_lengths(0.1, 0.12, 0.5).unwrap();
        assert_eq!(z.effective, 0.06);
        assert_eq!(
            z.limit,
            ZoneLimit::HalfMotion {
                side: Side::Incoming
            }
        );
    }

    #[test]
    fn a_zone_that_fits_is_kept_even_at_exactly_half() {
        let z = ZoneReduction::for_lengths(0.05, 0.1, 0.3).unwrap();
        assert_eq!(z.effective, 0.05);
        assert_eq!(z.limit, ZoneLimit::Requested);
        assert!(!z.is_reduced());
        assert_eq!(z.percent(), 100.0);
        let z = ZoneReduction::new(0.01, &line(0.5), &line(0.5)).unwrap();
        assert_eq!((z.effective, z.limit), (0.01, ZoneLimit::Requested));
    }

    #[test]
    fn a_zero_length_neighbour_leaves_nothing() {
        let z = ZoneReduction::for_lengths(0.01, 0.0, 1.0).unwrap();
        assert_eq!(z.effective, 0.0);
        assert_eq!(z.percent(), 0.0);
    }

    #[test]
    fn bad_zones_are_errors() {
        for bad in [-1e-3, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                ZoneReduction::for_lengths(bad, 1.0, 1.0),
                Err(BlendError::BadZone(_))
            ));
        }
    }

    #[test]
    fn a_circ_reaches_half_its_arc() {
        // A half circle of radius 1: the midpoint is at 90°, chord √2; the arc length is π,
        // so half of it (1.57…) would reach past the midpoint.
        let z = ZoneReduction::new(10.0, &line(10.0), &arc(1.0, 180.0)).unwrap();
        assert!((z.effective - 2f64.sqrt()).abs() < 1e-15);
        assert_eq!(
            z.limit,
            ZoneLimit::HalfMotion {
                side: Side::Outgoing
            }
        );
        assert!(z.effective < PI / 2.0);
        // 60° arc of radius 0.5: chord to the midpoint 2·0.5·sin(15°).
        let z = ZoneReduction::new(1.0, &arc(0.5, 60.0), &line(10.0)).unwrap();
        assert!((z.effective - (15f64).to_radians().sin()).abs() < 1e-15);
    }

    #[test]
    fn a_long_circ_is_cut_to_a_quarter_turn() {
        let z = ZoneReduction::new(10.0, &arc(0.2, 300.0), &line(10.0)).unwrap();
        assert!((z.effective - 0.2 * 2f64.sqrt()).abs() < 1e-15);
        assert_eq!(
            z.limit,
            ZoneLimit::QuarterTurn {
                side: Side::Incoming
            }
        );
        // Small zones are untouched by either CIRC bound.
        let z = ZoneReduction::new(0.01, &arc(0.2, 300.0), &arc(0.2, 30.0)).unwrap();
        assert_eq!(z.limit, ZoneLimit::Requested);
    }
}

//! A corner blend between any two `Geometry` paths (a LIN or CIRC into or out of a SPLINE
//! block, or two blocks): the zone reduction and the cuts of the zone sphere found
//! numerically on the paths, then the same curve as `blend_corner`.
//!
//! With σ the path length measured from the corner and d(σ) = |p(σ) − corner|, the rules of
//! `ZoneReduction::new` are restated for a general path:
//! - half the motion: r ≤ d(reach/2), the distance to the point half way along the motion
//!   next to the corner (L/2 on a LIN, the chord to the midpoint on a CIRC);
//! - quarter turn: the path must still head into the sphere where it enters it. The heading
//!   angle β(σ) between the direction away from the corner and p(σ) − corner is σ/2R on a
//!   circle, so a CIRC's quarter turn σ = πR/2 is where β reaches 45°: r ≤ d(σ_q) with σ_q the
//!   first σ ≤ reach/2 where β = 45°.
//!
//! On [0, σ_end] (σ_q, or reach/2 when β stays below 45°) d′ = cos β ≥ 1/√2, so d rises
//! strictly and the sphere cuts the path there exactly once: the cut is a safeguarded Newton
//! root of d(σ) = r in that bracket. On a LIN or CIRC these give the closed-form values of
//! `blend_corner` to rounding (tested to 1e-9).

use super::corner::{assemble, turn};
use super::{BlendError, BlendOutcome, MIN_ZONE_RADIUS, NoBlend, REVERSAL_EPS, Side};
use super::{ZoneLimit, ZoneReduction};
use crate::motion::path::{COINCIDENT_EPS, Geometry, PathParam};
use nalgebra::Vector3;
use std::f64::consts::FRAC_1_SQRT_2;

/// Samples of the heading angle over [0, reach/2] when looking for the quarter turn [1].
const HEADING_SAMPLES: usize = 128;

/// Bisection steps for the quarter-turn point (2⁻⁶⁰ of a sample step) [1].
const BISECT_STEPS: usize = 60;

/// Newton steps of the sphere cut before falling back on the bracket's midpoint [1].
const MAX_CUT_STEPS: usize = 100;

/// The sphere cut stops when |d(σ) − r| is below this share of r [1].
const CUT_TOL: f64 = 1e-15;

/// Blends the corner where `incoming` ends and `outgoing` starts with the requested zone
/// radius `zone` [m], the zone reaching at most half of each path. The same as
/// `blend_corner` (to rounding) when both are LIN/CIRC paths.
pub fn blend_paths(
    incoming: &dyn Geometry,
    outgoing: &dyn Geometry,
    zone: f64,
) -> Result<BlendOutcome, BlendError> {
    blend_paths_within(
        incoming,
        incoming.length(),
        outgoing,
        outgoing.length(),
        zone,
    )
}

/// As `blend_paths`, with the zone reaching at most half of the programmed motion next to
/// the corner: `incoming_reach` is the length [m] of the last motion of `incoming` (the last
/// segment of a SPLINE block, `SplinePath::last_segment_length`), `outgoing_reach` that of
/// the first motion of `outgoing` (`SplinePath::first_segment_length`). So a blend into a
/// SPLINE block never cuts off its first SPL point. Reaches are clamped to the path lengths.
pub fn blend_paths_within(
    incoming: &dyn Geometry,
    incoming_reach: f64,
    outgoing: &dyn Geometry,
    outgoing_reach: f64,
    zone: f64,
) -> Result<BlendOutcome, BlendError> {
    if !(zone.is_finite() && zone >= 0.0) {
        return Err(BlendError::BadZone(zone));
    }
    let len_in = incoming.length();
    let corner = incoming.position_at(len_in);
    let gap = (outgoing.position_at(0.0) - corner).norm();
    if gap.is_nan() || gap > COINCIDENT_EPS {
        return Err(BlendError::Disjoint { gap });
    }
    let sides = [
        View::new(incoming, Side::Incoming, incoming_reach, corner),
        View::new(outgoing, Side::Outgoing, outgoing_reach, corner),
    ];
    let mut reduction = ZoneReduction {
        requested: zone,
        effective: zone,
        limit: ZoneLimit::Requested,
    };
    // The order of `ZoneReduction::new`, so ties name the same reason.
    for v in &sides {
        let (bound, why) = v.half_bound();
        reduction.cap(bound, why);
        if let Some((bound, why)) = v.quarter_bound() {
            reduction.cap(bound, why);
        }
    }
    for v in &sides {
        if v.path.param() != PathParam::ArcLength || !v.reach_ok() {
            return Ok(BlendOutcome::Exact(NoBlend::CoincidentPoints {
                side: v.side,
            }));
        }
    }
    let r = reduction.effective;
    if r < MIN_ZONE_RADIUS {
        return Ok(BlendOutcome::Exact(NoBlend::ZoneVanished {
            zone: reduction,
        }));
    }
    let angle = turn(&incoming.tangent_at(len_in), &outgoing.tangent_at(0.0));
    if angle.is_nan() || angle > std::f64::consts::PI - REVERSAL_EPS {
        return Ok(BlendOutcome::Exact(NoBlend::Reversal { angle }));
    }
    let sigma_a = sides[0].cut(r);
    let sigma_b = sides[1].cut(r);
    let s_a = (len_in - sigma_a).clamp(0.0, len_in);
    let s_b = sigma_b.clamp(0.0, outgoing.length());
    Ok(assemble(incoming, outgoing, reduction, corner, s_a, s_b))
}

/// One path seen from the corner: σ is the path length from the corner.
struct View<'a> {
    path: &'a dyn Geometry,
    side: Side,
    /// Half the motion next to the corner [m].
    half: f64,
    corner: Vector3<f64>,
    /// The quarter-turn point σ_q, when β reaches 45° before `half` [m].
    quarter: Option<f64>,
}

impl<'a> View<'a> {
    fn new(path: &'a dyn Geometry, side: Side, reach: f64, corner: Vector3<f64>) -> Self {
        let len = if path.param() == PathParam::ArcLength {
            path.length()
        } else {
            0.0
        };
        let reach = if reach.is_finite() {
            reach.clamp(0.0, len)
        } else {
            len
        };
        let mut v = View {
            path,
            side,
            half: reach / 2.0,
            corner,
            quarter: None,
        };
        v.quarter = v.find_quarter();
        v
    }

    fn reach_ok(&self) -> bool {
        self.half > 0.0
    }

    fn s(&self, sigma: f64) -> f64 {
        match self.side {
            Side::Incoming => self.path.length() - sigma,
            Side::Outgoing => sigma,
        }
    }

    /// p(σ) − corner [m].
    fn offset(&self, sigma: f64) -> Vector3<f64> {
        self.path.position_at(self.s(sigma)) - self.corner
    }

    /// The unit direction of motion away from the corner at σ.
    fn away(&self, sigma: f64) -> Vector3<f64> {
        let t = self.path.tangent_at(self.s(sigma));
        match self.side {
            Side::Incoming => -t,
            Side::Outgoing => t,
        }
    }

    /// cos β(σ): 1 at the corner itself (the limit of a smooth path).
    fn cos_heading(&self, sigma: f64) -> f64 {
        let q = self.offset(sigma);
        let d = q.norm();
        if d > 0.0 {
            self.away(sigma).dot(&q) / d
        } else {
            1.0
        }
    }

    fn find_quarter(&self) -> Option<f64> {
        if self.half.is_nan() || self.half <= 0.0 {
            return None;
        }
        let step = self.half / HEADING_SAMPLES as f64;
        let below = |sigma: f64| {
            let c = self.cos_heading(sigma);
            c.is_nan() || c < FRAC_1_SQRT_2
        };
        let k = (1..=HEADING_SAMPLES).find(|&k| below(step * k as f64))?;
        let (mut lo, mut hi) = (step * (k - 1) as f64, step * k as f64);
        for _ in 0..BISECT_STEPS {
            let mid = (lo + hi) / 2.0;
            if below(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(lo)
    }

    fn half_bound(&self) -> (f64, ZoneLimit) {
        (
            self.offset(self.half).norm(),
            ZoneLimit::HalfMotion { side: self.side },
        )
    }

    fn quarter_bound(&self) -> Option<(f64, ZoneLimit)> {
        self.quarter.map(|q| {
            (
                self.offset(q).norm(),
                ZoneLimit::QuarterTurn { side: self.side },
            )
        })
    }

    /// The σ where the sphere of radius r cuts the path: d(σ) = r on [0, σ_end], where d
    /// rises strictly (see the module doc). Starts from σ = r, exact on a line.
    fn cut(&self, r: f64) -> f64 {
        let end = self.quarter.unwrap_or(self.half);
        let (mut lo, mut hi) = (0.0, end);
        let mut sigma = r.clamp(lo, hi);
        for _ in 0..MAX_CUT_STEPS {
            let q = self.offset(sigma);
            let d = q.norm();
            let err = d - r;
            if err.abs() <= CUT_TOL * r {
                break;
            }
            if err > 0.0 {
                hi = sigma;
            } else {
                lo = sigma;
            }
            let slope = if d > 0.0 {
                self.away(sigma).dot(&q) / d
            } else {
                1.0
            };
            let next = sigma - err / slope;
            sigma = if slope > 0.0 && next > lo && next < hi {
                next
            } else {
                (lo + hi) / 2.0
            };
            if hi - lo <= f64::EPSILON * end {
                break;
            }
        }
        sigma
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Frame;
    use crate::motion::blend::{CornerBlend, blend_corner};
    use crate::motion::path::{CartesianPath, CircType, OriType};
    use nalgebra::Isometry3;

    fn at(x: f64, y: f64, z: f64) -> Frame {
        Isometry3::translation(x, y, z)
    }

    fn lin(a: Frame, b: Frame) -> CartesianPath {
        CartesianPath::lin(&a, &b, OriType::Var).unwrap()
    }

    /// The unit circle about the origin in the xy plane, from angle 0 sweeping `deg`.
    fn circ(deg: f64) -> CartesianPath {
        let a = deg.to_radians();
        let p = |t: f64| at(t.cos(), t.sin(), 0.0);
        let aux = Vector3::new((a / 2.0).cos(), (a / 2.0).sin(), 0.0);
        CartesianPath::circ(&p(0.0), &aux, &p(a), None, OriType::Var, CircType::Base).unwrap()
    }

    fn blended(o: BlendOutcome) -> CornerBlend {
        match o {
            BlendOutcome::Blended(b) => *b,
            BlendOutcome::Exact(why) => panic!("no blend: {why}"),
        }
    }

    fn same(a: &CornerBlend, b: &CornerBlend) {
        assert_eq!(a.zone().limit, b.zone().limit);
        assert!((a.zone().effective - b.zone().effective).abs() < 1e-12);
        assert!((a.entry().s - b.entry().s).abs() < 1e-12);
        assert!((a.exit().s - b.exit().s).abs() < 1e-12);
        for (p, q) in a
            .curve()
            .control_points()
            .iter()
            .zip(b.curve().control_points())
        {
            assert!((p - q).norm() < 1e-12);
        }
        assert!((a.length() - b.length()).abs() < 1e-12);
    }

    #[test]
    fn lin_lin_matches_blend_corner() {
        let p = lin(at(0.0, 0.0, 0.0), at(1.0, 0.0, 0.0));
        let q = lin(at(1.0, 0.0, 0.0), at(1.3, 0.6, 0.2));
        for zone in [0.01, 0.2, 5.0] {
            let g = blended(blend_paths(&p, &q, zone).unwrap());
            same(&g, &blended(blend_corner(&p, &q, zone).unwrap()));
        }
    }

    #[test]
    fn long_arcs_are_cut_at_the_quarter_turn_and_half_way() {
        // 300°: the quarter turn (r ≤ √2 R); 600°: half way (the chord to 300°, R).
        let out = |c: &CartesianPath| {
            let e = c.end_pose().translation.vector;
            lin(at(e.x, e.y, e.z), at(e.x, e.y, e.z + 10.0))
        };
        for (deg, limit, r) in [
            (
                300.0,
                ZoneLimit::QuarterTurn {
                    side: Side::Incoming,
                },
                2f64.sqrt(),
            ),
            (
                600.0,
                ZoneLimit::HalfMotion {
                    side: Side::Incoming,
                },
                1.0,
            ),
        ] {
            let (c, l) = (circ(deg), out(&circ(deg)));
            let g = blended(blend_paths(&c, &l, 10.0).unwrap());
            assert_eq!(g.zone().limit, limit, "{deg}°");
            assert!((g.zone().effective - r).abs() < 1e-12, "{deg}°");
            same(&g, &blended(blend_corner(&c, &l, 10.0).unwrap()));
        }
    }

    #[test]
    fn the_reach_limits_the_zone() {
        let p = lin(at(0.0, 0.0, 0.0), at(1.0, 0.0, 0.0));
        let q = lin(at(1.0, 0.0, 0.0), at(1.0, 1.0, 0.0));
        let g = blended(blend_paths_within(&p, 1.0, &q, 0.1, 0.2).unwrap());
        assert!((g.zone().effective - 0.05).abs() < 1e-15);
        assert_eq!(
            g.zone().limit,
            ZoneLimit::HalfMotion {
                side: Side::Outgoing
            }
        );
        assert!((g.exit().s - 0.05).abs() < 1e-15);
    }

    #[test]
    fn degenerate_corners_match_blend_corner() {
        let o = at(0.0, 0.0, 0.0);
        let x = at(1.0, 0.0, 0.0);
        for (p, q, zone) in [
            (lin(o, x), lin(x, at(0.5, 0.0, 0.0)), 0.1),
            (lin(x, x), lin(x, o), 0.1),
            (lin(o, x), lin(x, at(1.0, 1e-6, 0.0)), 0.1),
            (lin(o, x), lin(x, at(1.0, 1.0, 0.0)), 0.0),
        ] {
            assert_eq!(
                blend_paths(&p, &q, zone).unwrap(),
                blend_corner(&p, &q, zone).unwrap()
            );
        }
        let (p, q) = (lin(o, x), lin(at(1.0, 1.0, 0.0), o));
        assert_eq!(blend_paths(&p, &q, 0.1), blend_corner(&p, &q, 0.1));
        for bad in [-1.0, f64::NAN] {
            assert!(matches!(
                blend_paths(&lin(o, x), &lin(x, o), bad),
                Err(BlendError::BadZone(_))
            ));
        }
    }
}

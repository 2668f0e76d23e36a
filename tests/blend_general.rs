//! Seeded property tests of the generic corner blend `blend_paths`: on random LIN/CIRC
//! corners (every combination, CIRCs with and without CA) it gives the same blend as
//! `blend_corner` within 1e-9; into, out of and between SPLINE blocks it keeps the same
//! guarantees: the zone at most half the neighbouring segment, entry and exit on the zone
//! sphere, the curve inside it, position, tangent, curvature vector, orientation and angular
//! rate continuous at both joins, and shorter than the path it replaces.

#[path = "common/random_paths.rs"]
mod random_paths;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use pendant::motion::blend::{
    BlendOutcome, CornerBlend, NoBlend, blend_corner, blend_paths, blend_paths_within,
};
use pendant::motion::path::{Arc, CartesianPath, Geometry, OriType};
use pendant::motion::spline::{SplineKind, SplinePath, SplinePoint};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use random_paths::{close, frame, motion, rotation, unit};

/// Tolerance of the sphere, of the joins and of the agreement with `blend_corner`.
const TOL: f64 = 1e-9;

/// Corners per combination.
const CASES: usize = 1500;

/// `blend_paths` and `blend_corner` agree on one corner.
fn agree(inc: &CartesianPath, out: &CartesianPath, zone: f64, what: &str) -> bool {
    let g = blend_paths(inc, out, zone).unwrap();
    let c = blend_corner(inc, out, zone).unwrap();
    let (g, c) = match (g, c) {
        (BlendOutcome::Blended(g), BlendOutcome::Blended(c)) => (g, c),
        (BlendOutcome::Exact(a), BlendOutcome::Exact(b)) => {
            assert!(
                matches!(
                    (&a, &b),
                    (NoBlend::Reversal { .. }, NoBlend::Reversal { .. })
                ),
                "{what}: {a} vs {b}"
            );
            return false;
        }
        (g, c) => panic!("{what}: {g:?} vs {c:?}"),
    };
    let (zg, zc) = (g.zone(), c.zone());
    assert!((zg.effective - zc.effective).abs() <= TOL, "{what}: zone");
    assert_eq!(zg.limit, zc.limit, "{what}: {zg:?} vs {zc:?}");
    assert!((g.entry().s - c.entry().s).abs() <= TOL, "{what}: entry");
    assert!((g.exit().s - c.exit().s).abs() <= TOL, "{what}: exit");
    for (p, q) in g
        .curve()
        .control_points()
        .iter()
        .zip(c.curve().control_points())
    {
        assert!(close(p, &q, TOL), "{what}: control points");
    }
    assert!((g.length() - c.length()).abs() <= TOL, "{what}: length");
    // Each at the same share of its own length (the lengths differ by rounding).
    for k in 0..=10 {
        let (lg, lc) = (g.length() * k as f64 / 10.0, c.length() * k as f64 / 10.0);
        assert!(
            g.orientation_at(lg).angle_to(&c.orientation_at(lc)) <= TOL,
            "{what}"
        );
        let (wg, wc) = (g.angular_rate_at(lg), c.angular_rate_at(lc));
        assert!(
            close(&wg, &wc, TOL * wc.norm().max(1.0)),
            "{what}: {wg:?} vs {wc:?}"
        );
    }
    true
}

fn same_as_blend_corner(circ_in: bool, circ_out: bool, seed: u64) {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    let mut blended = 0;
    for case in 0..CASES {
        let corner = Vector3::new(
            r.random_range(-1.5..1.5),
            r.random_range(-1.5..1.5),
            r.random_range(-0.5..2.0),
        );
        let q = rotation(&mut r);
        let inc = motion(&mut r, circ_in, corner, q, true);
        let out = motion(&mut r, circ_out, corner, q, false);
        // Zones up to 10 m: also the largest the reduction allows.
        let zone = 10f64.powf(r.random_range(-3.0..1.0));
        if agree(&inc, &out, zone, &format!("seed {seed} case {case}")) {
            blended += 1;
        }
    }
    assert!(blended >= CASES - 2, "{blended} blended");
}

#[test]
fn lin_lin_as_blend_corner() {
    same_as_blend_corner(false, false, 71);
}

#[test]
fn lin_circ_as_blend_corner() {
    same_as_blend_corner(false, true, 72);
}

#[test]
fn circ_lin_as_blend_corner() {
    same_as_blend_corner(true, false, 73);
}

#[test]
fn circ_circ_as_blend_corner() {
    same_as_blend_corner(true, true, 74);
}

/// A random SPLINE block of 2 to 6 points, steps 5 cm to 1 m, from `start`.
fn block(r: &mut ChaCha8Rng, start: Isometry3<f64>) -> SplinePath {
    let n = r.random_range(2..7);
    let mut prev = start.translation.vector;
    let mut q = start.rotation;
    let mut points = Vec::new();
    for i in 0..n {
        let step = unit(r) * r.random_range(0.05..1.0);
        q *= UnitQuaternion::from_scaled_axis(unit(r) * r.random_range(0.0..0.8));
        let kind = match r.random_range(0..6) {
            0..=3 => SplineKind::Spl,
            4 => SplineKind::Slin,
            _ => {
                let side = {
                    let u = unit(r);
                    (u - step * (u.dot(&step) / step.norm_squared())).normalize()
                };
                let aux = prev + step / 2.0 + side * (step.norm() * r.random_range(0.1..0.5));
                SplineKind::Scirc { aux, ca: None }
            }
        };
        points.push(SplinePoint {
            kind,
            target: frame(prev + step, q),
            line: 10 + i as u32,
        });
        prev = match kind {
            SplineKind::Scirc { aux, ca } => {
                Arc::through(prev, aux, prev + step, ca).unwrap().end()
            }
            _ => prev + step,
        };
    }
    SplinePath::new(&start, &points).unwrap()
}

/// Every guarantee of a blend between two general paths, `reach` the lengths of the
/// motions next to the corner.
fn check(
    b: &CornerBlend,
    inc: &dyn Geometry,
    out: &dyn Geometry,
    reach: (f64, f64),
    zone: f64,
    what: &str,
) {
    let r = b.zone().effective;
    let c = b.corner();
    assert!(r > 0.0 && r <= zone, "{what}");
    assert!(
        inc.length() - b.entry().s <= reach.0 / 2.0 + TOL,
        "{what}: entry past half"
    );
    assert!(b.exit().s <= reach.1 / 2.0 + TOL, "{what}: exit past half");
    let (a, e) = (b.entry(), b.exit());
    assert!(
        ((a.point - c).norm() - r).abs() <= TOL,
        "{what}: entry off the sphere"
    );
    assert!(
        ((e.point - c).norm() - r).abs() <= TOL,
        "{what}: exit off the sphere"
    );
    // The path inside the sphere is the part the blend replaces: before the entry and
    // after the exit the paths are outside it (the cut is the first crossing).
    for k in 0..50 {
        let f = k as f64 / 50.0;
        let p = inc.position_at(a.s + (inc.length() - a.s) * f);
        assert!(
            (p - c).norm() <= r + TOL,
            "{what}: incoming leaves the sphere inside it"
        );
        let p = out.position_at(e.s * f);
        assert!(
            (p - c).norm() <= r + TOL,
            "{what}: outgoing leaves the sphere inside it"
        );
    }
    let len = b.length();
    assert_eq!(b.position_at(0.0), a.point, "{what}");
    assert_eq!(b.position_at(len), e.point, "{what}");
    let k_scale = 1.0
        + inc
            .second_derivative_at(a.s)
            .norm()
            .max(out.second_derivative_at(e.s).norm())
            * r;
    assert!(
        close(&b.tangent_at(0.0), &inc.tangent_at(a.s), TOL),
        "{what}"
    );
    assert!(
        close(&b.tangent_at(len), &out.tangent_at(e.s), TOL),
        "{what}"
    );
    assert!(
        close(
            &b.second_derivative_at(0.0),
            &inc.second_derivative_at(a.s),
            TOL * k_scale
        ),
        "{what}: curvature at entry"
    );
    assert!(
        close(
            &b.second_derivative_at(len),
            &out.second_derivative_at(e.s),
            TOL * k_scale
        ),
        "{what}: curvature at exit"
    );
    assert_eq!(b.orientation_at(0.0), inc.pose_at(a.s).rotation, "{what}");
    assert_eq!(b.orientation_at(len), out.pose_at(e.s).rotation, "{what}");
    assert!(
        close(&b.angular_rate_at(0.0), &inc.angular_rate_at(a.s), TOL),
        "{what}"
    );
    assert!(
        close(&b.angular_rate_at(len), &out.angular_rate_at(e.s), TOL),
        "{what}"
    );
    for p in b.curve().control_points() {
        assert!((p - c).norm() <= r + TOL, "{what}: control point outside");
    }
    for k in 0..=200 {
        let p = b.curve().point(k as f64 / 200.0);
        assert!((p - c).norm() <= r + TOL, "{what}: outside");
    }
    assert!(len < b.replaced_length(), "{what}: not shorter");
}

/// LIN or CIRC → SPLINE, SPLINE → LIN or CIRC, SPLINE → SPLINE.
#[test]
fn into_out_of_and_between_splines() {
    let mut r = ChaCha8Rng::seed_from_u64(75);
    let mut blended = 0;
    let cases = 600;
    for case in 0..cases {
        let corner = Vector3::new(r.random_range(-1.0..1.0), r.random_range(-1.0..1.0), 0.5);
        let q = rotation(&mut r);
        let zone = 10f64.powf(r.random_range(-3.0..0.5));
        let what = format!("case {case}");
        let outcome_and_check =
            |inc: &dyn Geometry, ri: f64, out: &dyn Geometry, ro: f64| match blend_paths_within(
                inc, ri, out, ro, zone,
            )
            .unwrap()
            {
                BlendOutcome::Blended(b) => {
                    check(&b, inc, out, (ri, ro), zone, &what);
                    true
                }
                BlendOutcome::Exact(NoBlend::Reversal { .. }) => false,
                BlendOutcome::Exact(why) => panic!("{what}: {why}"),
            };
        let ok = match case % 3 {
            0 => {
                let inc = motion(&mut r, case % 2 == 0, corner, q, true);
                let out = block(&mut r, frame(corner, q));
                outcome_and_check(&inc, inc.length(), &out, out.first_segment_length())
            }
            1 => {
                // The corner is where the block ends.
                let inc = block(&mut r, frame(corner, q));
                let end = inc.end_pose();
                let out = motion(
                    &mut r,
                    case % 2 == 0,
                    end.translation.vector,
                    end.rotation,
                    false,
                );
                outcome_and_check(&inc, inc.last_segment_length(), &out, out.length())
            }
            _ => {
                let inc = block(&mut r, frame(corner, q));
                let out = block(&mut r, inc.end_pose());
                outcome_and_check(
                    &inc,
                    inc.last_segment_length(),
                    &out,
                    out.first_segment_length(),
                )
            }
        };
        blended += ok as usize;
    }
    assert!(blended >= cases - 5, "{blended} of {cases} blended");
}

/// A whole block as a plain `blend_paths` neighbour: the zone may then reach half the block.
#[test]
fn a_whole_block_reaches_half_its_length() {
    let mut r = ChaCha8Rng::seed_from_u64(76);
    let inc = CartesianPath::lin(
        &frame(Vector3::new(-1.0, 0.0, 0.0), UnitQuaternion::identity()),
        &frame(Vector3::zeros(), UnitQuaternion::identity()),
        OriType::Var,
    )
    .unwrap();
    let out = block(&mut r, frame(Vector3::zeros(), UnitQuaternion::identity()));
    let wide = blend_paths(&inc, &out, 10.0).unwrap();
    let narrow = blend_paths_within(&inc, 1.0, &out, out.first_segment_length(), 10.0).unwrap();
    match (wide, narrow) {
        (BlendOutcome::Blended(w), BlendOutcome::Blended(n)) => {
            assert!(w.exit().s <= out.length() / 2.0 + TOL);
            assert!(n.exit().s <= out.first_segment_length() / 2.0 + TOL);
            assert!(w.zone().effective >= n.zone().effective);
        }
        other => panic!("{other:?}"),
    }
}

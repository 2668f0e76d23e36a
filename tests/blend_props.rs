//! Seeded property tests of the corner blend geometry over random LIN→LIN, LIN→CIRC,
//! CIRC→LIN and CIRC→CIRC corners: the blend stays in the zone sphere, joins both paths with
//! matching position, tangent, curvature, orientation and angular rate, its derivatives agree
//! with finite differences, its arc length with a fine polyline, and it is shorter than the
//! two legs it replaces.

#[path = "common/random_paths.rs"]
mod random_paths;
use nalgebra::Vector3;
use pendant::motion::blend::{
    BlendOutcome, CornerBlend, NoBlend, REVERSAL_EPS, ZoneLimit, blend_corner,
};
use pendant::motion::path::{CartesianPath, OriType};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use random_paths::{close, frame, motion, plane, rotation};
use std::f64::consts::PI;

/// Tolerance of the sphere and of the joins [m, 1, 1/m].
const TOL: f64 = 1e-9;

/// Corners per combination.
const CASES: usize = 1500;

/// Every property of one blend; `what` names the case in failures.
fn check(b: &CornerBlend, inc: &CartesianPath, out: &CartesianPath, zone: f64, what: &str) {
    let z = b.zone();
    let r = z.effective;
    let c = b.corner();
    // Zone reduction: never more than asked, never past half of either motion.
    assert!(r <= zone && r > 0.0, "{what}");
    assert!(
        b.entry().s >= inc.length() / 2.0 - TOL,
        "{what}: entry past half"
    );
    assert!(
        b.exit().s <= out.length() / 2.0 + TOL,
        "{what}: exit past half"
    );
    if z.limit == ZoneLimit::Requested {
        assert_eq!(r, zone, "{what}");
    }
    // Entry and exit on the paths and on the sphere.
    let (a, e) = (b.entry(), b.exit());
    assert_eq!(a.point, inc.position_at(a.s), "{what}");
    assert_eq!(e.point, out.position_at(e.s), "{what}");
    assert!(((a.point - c).norm() - r).abs() <= TOL, "{what}");
    assert!(((e.point - c).norm() - r).abs() <= TOL, "{what}");
    // Joins: position exact, tangent and curvature vector within TOL.
    let len = b.length();
    assert_eq!(b.position_at(0.0), a.point, "{what}");
    assert_eq!(b.position_at(len), e.point, "{what}");
    assert!(
        close(&b.tangent_at(0.0), &inc.tangent_at(a.s), TOL),
        "{what}"
    );
    assert!(
        close(&b.tangent_at(len), &out.tangent_at(e.s), TOL),
        "{what}"
    );
    let k_scale = 1.0 + inc.curvature().max(out.curvature()) * r;
    assert!(
        close(
            &b.second_derivative_at(0.0),
            &inc.second_derivative_at(a.s),
            TOL * k_scale
        ),
        "{what}: {:?} vs {:?}",
        b.second_derivative_at(0.0),
        inc.second_derivative_at(a.s)
    );
    assert!(
        close(
            &b.second_derivative_at(len),
            &out.second_derivative_at(e.s),
            TOL * k_scale
        ),
        "{what}"
    );
    // Orientation: exact at the ends, angular rate continuous.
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
    // Inside the sphere: the control points (convex hull) and dense samples.
    for p in b.curve().control_points() {
        assert!((p - c).norm() <= r + TOL, "{what}: control point outside");
    }
    let n = 400;
    let mut polyline = 0.0;
    let mut prev = b.curve().point(0.0);
    for i in 0..=n {
        let u = i as f64 / n as f64;
        let p = b.curve().point(u);
        assert!((p - c).norm() <= r + TOL, "{what}: outside at u {u}");
        polyline += (p - prev).norm();
        prev = p;
    }
    // Arc length: a fine polyline is a lower bound that converges as O(1/n²).
    let fine = {
        let m = 20_000;
        let mut s = 0.0;
        let mut q = b.curve().point(0.0);
        for i in 1..=m {
            let p = b.curve().point(i as f64 / m as f64);
            s += (p - q).norm();
            q = p;
        }
        s
    };
    assert!(polyline <= len + TOL && fine <= len + TOL, "{what}");
    assert!(len - fine <= 1e-6 * len, "{what}: {len} vs polyline {fine}");
    // Never longer than the two legs it replaces (equal only on a straight corner; `run`
    // asserts strictly shorter for its random corners).
    assert!(len <= b.replaced_length() * (1.0 + 1e-12), "{what}: longer");
    // Derivatives vs central differences, in u and in arc length.
    let h = 1e-6;
    for i in 1..10 {
        let u = i as f64 / 10.0;
        let cv = b.curve();
        let fd1 = (cv.point(u + h) - cv.point(u - h)) / (2.0 * h);
        let fd2 = (cv.d1(u + h) - cv.d1(u - h)) / (2.0 * h);
        let s1 = cv.d1(u).norm().max(1e-3);
        assert!(close(&fd1, &cv.d1(u), 1e-6 * s1), "{what}: P′ at {u}");
        assert!(
            close(&fd2, &cv.d2(u), 1e-6 * cv.d2(u).norm().max(s1)),
            "{what}: P″ at {u}"
        );
        // Arc length: dℓ/du = |P′|, and the ℓ-derivatives.
        let dl = (b.length_at(u + h) - b.length_at(u - h)) / (2.0 * h);
        assert!((dl - cv.d1(u).norm()).abs() <= 1e-6 * s1, "{what}: dℓ/du");
        let l = b.length_at(u);
        assert!((b.u_at(l) - u).abs() < 1e-10, "{what}: u(ℓ(u))");
        let hl = 1e-6 * len;
        let t_fd = (b.position_at(l + hl) - b.position_at(l - hl)) / (2.0 * hl);
        assert!(
            close(&t_fd, &b.tangent_at(l), 1e-6),
            "{what}: tangent at {u}"
        );
        let k = b.second_derivative_at(l);
        let [p3, t3, k3] = b.derivatives_at(l);
        assert_eq!(
            (p3, t3, k3),
            (b.position_at(l), b.tangent_at(l), k),
            "{what}"
        );
        let k_fd = (b.tangent_at(l + hl) - b.tangent_at(l - hl)) / (2.0 * hl);
        assert!(
            close(&k_fd, &k, 1e-5 * k.norm().max(1.0 / len)),
            "{what}: curvature at {u}: {k_fd:?} vs {k:?}"
        );
        let w = b.angular_rate_at(l);
        let dq = b.orientation_at(l + hl) * b.orientation_at(l - hl).inverse();
        let w_fd = dq.scaled_axis() / (2.0 * hl);
        assert!(
            close(&w_fd, &w, 1e-6 * w.norm().max(1.0 / len)),
            "{what}: angular rate at {u}"
        );
    }
}

fn run(circ_in: bool, circ_out: bool, seed: u64) {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    let (mut blended, mut exact) = (0, 0);
    for case in 0..CASES {
        let corner = Vector3::new(
            r.random_range(-1.5..1.5),
            r.random_range(-1.5..1.5),
            r.random_range(-0.5..2.0),
        );
        let q = rotation(&mut r);
        let inc = motion(&mut r, circ_in, corner, q, true);
        let out = motion(&mut r, circ_out, corner, q, false);
        let zone = 10f64.powf(r.random_range(-3.0..0.3));
        let what = format!("seed {seed} case {case}");
        match blend_corner(&inc, &out, zone).unwrap() {
            BlendOutcome::Blended(b) => {
                check(&b, &inc, &out, zone, &what);
                assert!(b.length() < b.replaced_length(), "{what}: not shorter");
                blended += 1;
            }
            BlendOutcome::Exact(NoBlend::Reversal { angle }) => {
                assert!(angle > PI - REVERSAL_EPS, "{what}");
                exact += 1;
            }
            BlendOutcome::Exact(why) => panic!("{what}: no blend: {why}"),
        }
    }
    assert!(blended >= CASES - 2, "{blended} blended, {exact} reversals");
}

#[test]
fn lin_lin() {
    run(false, false, 61);
}

#[test]
fn lin_circ() {
    run(false, true, 62);
}

#[test]
fn circ_lin() {
    run(true, false, 63);
}

#[test]
fn circ_circ() {
    run(true, true, 64);
}

/// LIN→LIN corners from a straight continuation to within a degree of a reversal.
#[test]
fn sharp_and_shallow_turns() {
    let mut r = ChaCha8Rng::seed_from_u64(65);
    for deg in [
        0.0f64, 1e-6, 0.5, 10.0, 45.0, 90.0, 135.0, 170.0, 175.0, 179.0,
    ] {
        for _ in 0..50 {
            let (e1, e2) = plane(&mut r);
            let a = deg.to_radians();
            let corner = Vector3::new(0.3, -0.2, 0.9);
            let q0 = rotation(&mut r);
            let q1 = rotation(&mut r);
            let q2 = rotation(&mut r);
            let inc = CartesianPath::lin(
                &frame(corner - e1 * 0.5, q0),
                &frame(corner, q1),
                OriType::Var,
            )
            .unwrap();
            let dir = e1 * a.cos() + e2 * a.sin();
            let out = CartesianPath::lin(
                &frame(corner, q1),
                &frame(corner + dir * 0.7, q2),
                OriType::Var,
            )
            .unwrap();
            let zone = 0.1;
            match blend_corner(&inc, &out, zone).unwrap() {
                BlendOutcome::Blended(b) => check(&b, &inc, &out, zone, &format!("{deg}°")),
                BlendOutcome::Exact(why) => panic!("{deg}°: {why}"),
            }
        }
    }
}

/// Figures for docs/blending.md (not a check):
/// `cargo test --release --test blend_props figures -- --ignored --nocapture`.
#[test]
#[ignore]
fn figures() {
    for (name, circ_in, circ_out, seed) in [
        ("LIN→LIN", false, false, 61),
        ("LIN→CIRC", false, true, 62),
        ("CIRC→LIN", true, false, 63),
        ("CIRC→CIRC", true, true, 64),
    ] {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        let (mut blended, mut reduced, mut shrunk) = (0, 0, 0);
        let mut ratios = Vec::new();
        let mut kappa = Vec::new();
        for _ in 0..CASES {
            let corner = Vector3::new(
                r.random_range(-1.5..1.5),
                r.random_range(-1.5..1.5),
                r.random_range(-0.5..2.0),
            );
            let q = rotation(&mut r);
            let inc = motion(&mut r, circ_in, corner, q, true);
            let out = motion(&mut r, circ_out, corner, q, false);
            let zone = 10f64.powf(r.random_range(-3.0..0.3));
            if let BlendOutcome::Blended(b) = blend_corner(&inc, &out, zone).unwrap() {
                blended += 1;
                reduced += usize::from(b.zone().is_reduced());
                let s = b.end_speeds();
                shrunk += usize::from(s.entry < s.nominal) + usize::from(s.exit < s.nominal);
                ratios.push(b.length() / b.replaced_length());
                let rr = b.zone().effective;
                let k = (0..=1000)
                    .map(|i| b.curvature_at(b.length() * i as f64 / 1000.0))
                    .fold(0.0, f64::max);
                kappa.push(k * rr);
            }
        }
        ratios.sort_by(f64::total_cmp);
        kappa.sort_by(f64::total_cmp);
        let med = |v: &[f64]| v[v.len() / 2];
        println!(
            "{name}: {blended}/{CASES} blended, {reduced} zones reduced, {shrunk} of {} ends \
             shrunk; length/legs min {:.4} median {:.4} max {:.4}; max curvature × r median \
             {:.3} max {:.1}",
            2 * blended,
            ratios[0],
            med(&ratios),
            ratios[ratios.len() - 1],
            med(&kappa),
            kappa[kappa.len() - 1],
        );
    }
    // The largest possible zones (reduced by the rule every time): does the nominal end
    // speed ever fail to fit the ball?
    let mut r = ChaCha8Rng::seed_from_u64(99);
    let (mut blended, mut shrunk) = (0, 0);
    for _ in 0..20_000 {
        let q = rotation(&mut r);
        let (ci, co) = (r.random_range(0..2) == 0, r.random_range(0..2) == 0);
        let inc = motion(&mut r, ci, Vector3::zeros(), q, true);
        let out = motion(&mut r, co, Vector3::zeros(), q, false);
        if let BlendOutcome::Blended(b) = blend_corner(&inc, &out, 10.0).unwrap() {
            blended += 1;
            let s = b.end_speeds();
            shrunk += usize::from(s.entry < s.nominal || s.exit < s.nominal);
        }
    }
    println!("largest zones: {blended}/20000 blended, {shrunk} with a shrunk end");
}

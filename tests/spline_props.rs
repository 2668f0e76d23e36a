//! Seeded property tests of SPLINE blocks over random point sets mixing SPL, SLIN and SCIRC
//! (with and without CA): every programmed point passed within 1e-9 m, C2 across every join
//! next to an SPL segment (finite differences of the tangent and curvature vector from both
//! sides), lines straight and arcs on their circle within 1e-9 m, the parameter the arc
//! length (central differences of the position against the chord of a curve of that
//! curvature), orientation through every programmed orientation with a continuous angular
//! rate, and no NaN. A proptest feeds arbitrary, often degenerate blocks (NaN, huge,
//! repeated or reversed points): an error or a finite path, never a panic.

#[path = "common/random_paths.rs"]
mod random_paths;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use pendant::motion::path::{Arc, Geometry};
use pendant::motion::spline::{SplineError, SplineKind, SplinePath, SplinePoint};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use random_paths::{frame, rotation, unit};
use std::f64::consts::PI;

/// Tolerance of positions [m].
const TOL: f64 = 1e-9;

/// Random blocks.
const CASES: usize = 3000;

/// A random block: 1 to 8 points, steps 5 mm to 1 m, SCIRCs sweeping 10° to 300°.
fn block(r: &mut ChaCha8Rng) -> (Isometry3<f64>, Vec<SplinePoint>) {
    let start = frame(unit(r) * r.random_range(0.0..1.0), rotation(r));
    let n = r.random_range(1..9);
    let mut prev = start.translation.vector;
    let mut q = start.rotation;
    let mut points = Vec::new();
    for i in 0..n {
        let step = unit(r) * r.random_range(0.005..1.0);
        // Small turns between orientations, as taught points have.
        q *= UnitQuaternion::from_scaled_axis(unit(r) * r.random_range(0.0..0.8));
        let kind = match r.random_range(0..10) {
            0..=5 => SplineKind::Spl,
            6 | 7 => SplineKind::Slin,
            _ => {
                // A circle through prev with the chord `step`: aux off the chord's midpoint.
                let sweep = r.random_range(10f64..300.0).to_radians();
                let half = step.norm() / 2.0;
                let radius = half / (sweep / 2.0).sin();
                let mut side = unit(r);
                side = (side - step * (side.dot(&step) / step.norm_squared())).normalize();
                // Centre on the far side for sweeps over 180°.
                let h = radius * (sweep / 2.0).cos();
                let centre = prev + step / 2.0 - side * h;
                let aux = centre + side * radius;
                let ca = match r.random_range(0..4) {
                    0 => Some(r.random_range(10f64..400.0).to_radians()),
                    1 => Some(-r.random_range(10f64..400.0).to_radians()),
                    _ => None,
                };
                SplineKind::Scirc { aux, ca }
            }
        };
        let target = prev + step;
        points.push(SplinePoint {
            kind,
            target: frame(target, q),
            line: 100 + i as u32,
        });
        prev = match kind {
            SplineKind::Scirc { aux, ca } => Arc::through(prev, aux, target, ca).unwrap().end(),
            _ => target,
        };
    }
    (start, points)
}

/// Left and right limits at s by linear extrapolation from two points on each side
/// (error O(δ²)).
fn limits(f: impl Fn(f64) -> Vector3<f64>, s: f64, d: f64) -> (Vector3<f64>, Vector3<f64>) {
    (
        f(s - d) * 2.0 - f(s - 2.0 * d),
        f(s + d) * 2.0 - f(s + 2.0 * d),
    )
}

fn check(start: &Isometry3<f64>, points: &[SplinePoint], path: &SplinePath, what: &str) {
    let params = path.point_params();
    assert_eq!(params.len(), points.len() + 1, "{what}");
    assert_eq!(params[0], 0.0);
    assert_eq!(
        path.pose_at(0.0).translation.vector,
        start.translation.vector
    );
    // Nodes: the start, every target (an SCIRC with CA: where its arc ends).
    let mut nodes = vec![start.translation.vector];
    for p in points {
        let prev = *nodes.last().unwrap();
        nodes.push(match p.kind {
            SplineKind::Scirc { aux, ca } => {
                Arc::through(prev, aux, p.target.translation.vector, ca)
                    .unwrap()
                    .end()
            }
            _ => p.target.translation.vector,
        });
    }
    let turns = path.tangent_turns();
    for (i, p) in points.iter().enumerate() {
        let (s0, s1) = (params[i], params[i + 1]);
        assert!(s1 > s0, "{what}");
        let pos = path.position_at(s1);
        assert!(
            (pos - nodes[i + 1]).norm() <= TOL,
            "{what}: point {i} missed"
        );
        let ori = path.pose_at(s1).rotation;
        assert!(
            ori.angle_to(&p.target.rotation) <= TOL,
            "{what}: point {i} ori"
        );
        assert_eq!(path.line_at((s0 + s1) / 2.0), Some(p.line), "{what}");
        let len = s1 - s0;
        // Samples: finite, straight lines, arcs on their circle, arc length.
        let arc = match p.kind {
            SplineKind::Scirc { aux, ca } => {
                Some(Arc::through(nodes[i], aux, p.target.translation.vector, ca).unwrap())
            }
            _ => None,
        };
        let chord = nodes[i + 1] - nodes[i];
        for k in 0..=24 {
            let s = s0 + len * k as f64 / 24.0;
            let x = path.position_at(s);
            let t = path.tangent_at(s);
            let kv = path.second_derivative_at(s);
            let w = path.angular_rate_at(s);
            assert!(
                [x, t, kv, w]
                    .iter()
                    .all(|v| v.iter().all(|c| c.is_finite())),
                "{what}: NaN at s {s}"
            );
            assert!((t.norm() - 1.0).abs() <= 1e-12, "{what}: |dp/ds| at {s}");
            match p.kind {
                SplineKind::Slin => {
                    let q = x - nodes[i];
                    let off = q - chord * (q.dot(&chord) / chord.norm_squared());
                    assert!(off.norm() <= TOL, "{what}: SLIN {i} not straight");
                }
                SplineKind::Scirc { .. } => {
                    let d = arc.as_ref().unwrap().distance_to_circle(&x);
                    assert!(d <= TOL, "{what}: SCIRC {i} off its circle by {d}");
                }
                SplineKind::Spl => {}
            }
            // Arc length: the chord of ±h around s is 2h·(1 − κ²h²/6 + O(h⁴)).
            if k > 0 && k < 24 {
                let h = 1e-5 * len;
                let fd = (path.position_at(s + h) - path.position_at(s - h)).norm() / (2.0 * h);
                let kappa = kv.norm();
                let want = 1.0 - kappa * kappa * h * h / 6.0;
                // Higher-order terms (κ′, κ⁴) matter only where κh is large: allow a small
                // share of the leading term besides 1e-8.
                assert!(
                    (fd - want).abs() <= 1e-8 + 1e-3 * kappa * kappa * h * h,
                    "{what}: segment {i}: ds is not arc length at {s}: {fd} vs {want}"
                );
                // The curvature vector against central differences of the tangent.
                let hk = 1e-6 * len;
                let kfd = (path.tangent_at(s + hk) - path.tangent_at(s - hk)) / (2.0 * hk);
                assert!(
                    (kfd - kv).norm() <= 1e-5 * kappa.max(1.0 / len),
                    "{what}: segment {i}: curvature at {s}: {kfd:?} vs {kv:?}"
                );
            }
        }
        // Joins next to an SPL segment: C2 from both sides.
        if i + 1 < points.len() {
            let spl_here = matches!(p.kind, SplineKind::Spl);
            let spl_next = matches!(points[i + 1].kind, SplineKind::Spl);
            // The step shrinks with the curvature, so that κ·d stays small.
            let kappa = path.second_derivative_at(s1).norm();
            let d = (1e-6 * len.min(params[i + 2] - s1)).min(1e-4 / kappa.max(1e-9));
            let (tl, tr) = limits(|s| path.tangent_at(s), s1, d);
            let (kl, kr) = limits(|s| path.second_derivative_at(s), s1, d);
            let (wl, wr) = limits(|s| path.angular_rate_at(s), s1, d);
            let kscale = kl.norm().max(1.0 / len);
            assert!(
                (wl - wr).norm() <= 1e-6 * wl.norm().max(1.0),
                "{what}: angular rate jumps at point {i}"
            );
            if spl_here || spl_next {
                assert!(turns[i] <= 1e-9, "{what}: corner at point {i}");
                assert!(
                    (tl - tr).norm() <= 1e-7,
                    "{what}: tangent jumps at point {i}"
                );
                assert!(
                    (kl - kr).norm() <= 1e-5 * kscale,
                    "{what}: curvature jumps at point {i}: {kl:?} vs {kr:?}"
                );
            }
        }
    }
    assert_eq!(path.pose_at(path.length()), path.end_pose(), "{what}");
}

#[test]
fn random_blocks() {
    let mut r = ChaCha8Rng::seed_from_u64(6);
    let mut cusps = 0;
    for case in 0..CASES {
        let (start, points) = block(&mut r);
        match SplinePath::new(&start, &points) {
            Ok(path) => check(&start, &points, &path, &format!("case {case}")),
            Err(SplineError::Cusp { .. }) => cusps += 1,
            Err(e) => panic!("case {case}: {e}"),
        }
    }
    // A cusp needs points that double back exactly; random steps hardly ever do.
    eprintln!("{cusps} of {CASES} random blocks have a cusp");
    assert!(cusps <= CASES / 100, "{cusps} cusps");
}

#[test]
fn a_circle_of_spl_points_stays_near_the_circle() {
    // 24 SPL points 15° apart on a circle of radius 0.2 m, then closing: the spline through
    // them keeps within 0.1 mm of the circle away from its free ends (natural ends: C″ = 0).
    let r = 0.2;
    let at = |deg: f64| {
        let a = deg.to_radians();
        Vector3::new(r * a.cos(), r * a.sin(), 0.5)
    };
    let points: Vec<_> = (1..=24)
        .map(|i| SplinePoint {
            kind: SplineKind::Spl,
            target: frame(at(15.0 * i as f64), UnitQuaternion::identity()),
            line: i,
        })
        .collect();
    let start = frame(at(0.0), UnitQuaternion::identity());
    let path = SplinePath::new(&start, &points).unwrap();
    check(&start, &points, &path, "circle");
    let s = path.point_params();
    for k in 0..=400 {
        let x = s[4] + (s[20] - s[4]) * k as f64 / 400.0;
        let p = path.position_at(x);
        let d = (Vector3::new(p.x, p.y, 0.0).norm() - r).hypot(p.z - 0.5);
        assert!(d < 1e-4, "{d} m off at s {x}");
    }
    let len = path.length();
    assert!(
        (len - 2.0 * PI * r).abs() < 2e-4,
        "{len} vs {}",
        2.0 * PI * r
    );
}

/// Coordinates on a coarse grid, so that coincident and collinear points are common.
fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => (-3i32..=3).prop_map(|i| i as f64 * 0.1),
        8 => -1.0f64..1.0,
        1 => Just(f64::NAN),
        1 => Just(1e300),
    ]
}

fn point() -> impl Strategy<Value = (u8, [f64; 3], [f64; 3], Option<f64>, [f64; 3])> {
    (
        0u8..5,
        [coord(), coord(), coord()],
        [coord(), coord(), coord()],
        prop_oneof![Just(None), (-10.0f64..10.0).prop_map(Some)],
        [-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0],
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    #[test]
    fn never_a_panic_or_nan(
        pts in proptest::collection::vec(point(), 0..6),
    ) {
        let start = frame(Vector3::zeros(), UnitQuaternion::identity());
        // Kind 3 repeats the point before (coincident points), 4 reverses the last step
        // (a cusp when it is an SPL).
        let mut points: Vec<SplinePoint> = Vec::new();
        for (i, (k, p, aux, ca, rv)) in pts.iter().enumerate() {
            let prev = points.last().map_or(start, |q| q.target).translation.vector;
            let before = if points.len() >= 2 {
                points[points.len() - 2].target.translation.vector
            } else {
                start.translation.vector
            };
            let (kind, pos) = match k {
                0 => (SplineKind::Spl, Vector3::from(*p)),
                1 => (SplineKind::Slin, Vector3::from(*p)),
                2 => (SplineKind::Scirc { aux: Vector3::from(*aux), ca: *ca }, Vector3::from(*p)),
                3 => (SplineKind::Spl, prev),
                _ => (SplineKind::Spl, before),
            };
            points.push(SplinePoint {
                kind,
                target: frame(pos, UnitQuaternion::from_scaled_axis(Vector3::from(*rv))),
                line: i as u32 + 1,
            });
        }
        if let Ok(path) = SplinePath::new(&start, &points) {
            let len = path.length();
            prop_assert!(len.is_finite() && len > 0.0);
            for k in 0..=50 {
                let s = len * k as f64 / 50.0;
                let pose = path.pose_at(s);
                let all = [
                    pose.translation.vector,
                    pose.rotation.quaternion().imag(),
                    path.tangent_at(s),
                    path.second_derivative_at(s),
                    path.angular_rate_at(s),
                ];
                prop_assert!(all.iter().all(|v| v.iter().all(|c| c.is_finite())), "NaN at {}", s);
            }
        }
    }
}

/// Figures for docs/spline.md (not a check):
/// `cargo test --release --test spline_props figures -- --ignored --nocapture`.
#[test]
#[ignore]
fn figures() {
    let mut r = ChaCha8Rng::seed_from_u64(6);
    let (mut built, mut cusps, mut segments) = (0, 0, 0);
    let (mut miss, mut turn, mut ori_miss) = (0f64, 0f64, 0f64);
    let mut kappa_len = Vec::new();
    for _ in 0..CASES {
        let (start, points) = block(&mut r);
        let Ok(path) = SplinePath::new(&start, &points) else {
            cusps += 1;
            continue;
        };
        built += 1;
        segments += points.len();
        let mut prev = start.translation.vector;
        for (i, p) in points.iter().enumerate() {
            let node = match p.kind {
                SplineKind::Scirc { aux, ca } => {
                    Arc::through(prev, aux, p.target.translation.vector, ca)
                        .unwrap()
                        .end()
                }
                _ => p.target.translation.vector,
            };
            let s = path.point_params()[i + 1];
            miss = miss.max((path.position_at(s) - node).norm());
            ori_miss = ori_miss.max(path.pose_at(s).rotation.angle_to(&p.target.rotation));
            prev = node;
        }
        for (i, t) in path.tangent_turns().iter().enumerate() {
            let smooth = matches!(points[i].kind, SplineKind::Spl)
                || matches!(points[i + 1].kind, SplineKind::Spl);
            if smooth {
                turn = turn.max(*t);
            }
        }
        let len = path.length();
        let kmax = (0..=2000)
            .map(|k| path.second_derivative_at(len * k as f64 / 2000.0).norm())
            .fold(0.0, f64::max);
        kappa_len.push(kmax * len);
    }
    kappa_len.sort_by(f64::total_cmp);
    println!(
        "{built} blocks ({segments} segments), {cusps} cusps; max point miss {miss:e} m, \
         max orientation miss {ori_miss:e} rad, max tangent turn at smooth joins {turn:e} rad; \
         max κ·L median {:.1}, max {:.1}",
        kappa_len[kappa_len.len() / 2],
        kappa_len[kappa_len.len() - 1]
    );
}

//! Random frames, orientation types and LIN/CIRC motions around a corner, shared by the
//! seeded corner-blend and spline property tests (`#[path]`-included: each test uses its part).
#![allow(dead_code)]

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use pendant::motion::path::{CartesianPath, CircType, OriType};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

pub(crate) fn unit(r: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            r.random_range(-1.0..1.0),
            r.random_range(-1.0..1.0),
            r.random_range(-1.0..1.0),
        );
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

pub(crate) fn rotation(r: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(unit(r) * r.random_range(0.0..PI))
}

pub(crate) fn frame(p: Vector3<f64>, q: UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(p), q)
}

pub(crate) fn ori_type(r: &mut ChaCha8Rng) -> OriType {
    if r.random_range(0..4) == 0 {
        OriType::Constant
    } else {
        OriType::Var
    }
}

/// Orthonormal e1, e2 of a random plane.
pub(crate) fn plane(r: &mut ChaCha8Rng) -> (Vector3<f64>, Vector3<f64>) {
    let e1 = unit(r);
    let mut e2 = unit(r);
    while e1.cross(&e2).norm() < 0.2 {
        e2 = unit(r);
    }
    let e2 = (e2 - e1 * e1.dot(&e2)).normalize();
    (e1, e2)
}

/// A random motion ending (`ends_at_corner`) or starting at `corner`, with orientation
/// `q_corner` there.
pub(crate) fn motion(
    r: &mut ChaCha8Rng,
    circ: bool,
    corner: Vector3<f64>,
    q_corner: UnitQuaternion<f64>,
    ends_at_corner: bool,
) -> CartesianPath {
    let q_far = rotation(r);
    if !circ {
        let far = corner + unit(r) * r.random_range(0.005..2.0);
        let (a, b) = if ends_at_corner {
            (frame(far, q_far), frame(corner, q_corner))
        } else {
            (frame(corner, q_corner), frame(far, q_far))
        };
        return CartesianPath::lin(&a, &b, ori_type(r)).unwrap();
    }
    let radius = r.random_range(0.02..2.0);
    let sweep = r.random_range(5f64..340.0).to_radians();
    let (e1, e2) = plane(r);
    let at = |center: Vector3<f64>, th: f64| center + (e1 * th.cos() + e2 * th.sin()) * radius;
    let circ_type = if r.random_range(0..2) == 0 {
        CircType::Base
    } else {
        CircType::Path
    };
    let ori = ori_type(r);
    if ends_at_corner {
        // start at angle 0, corner at the sweep.
        let center = corner - (e1 * sweep.cos() + e2 * sweep.sin()) * radius;
        let start = frame(at(center, 0.0), q_far);
        let aux = at(center, sweep / 2.0);
        CartesianPath::circ(&start, &aux, &frame(corner, q_corner), None, ori, circ_type).unwrap()
    } else {
        let center = corner - e1 * radius;
        let aux = at(center, sweep / 2.0);
        let end = frame(at(center, sweep), q_far);
        // Sometimes KUKA's CA, either way round the circle.
        let ca = match r.random_range(0..4) {
            0 => Some(r.random_range(10f64..500.0).to_radians()),
            1 => Some(-r.random_range(10f64..500.0).to_radians()),
            _ => None,
        };
        CartesianPath::circ(&frame(corner, q_corner), &aux, &end, ca, ori, circ_type).unwrap()
    }
}

pub(crate) fn close(a: &Vector3<f64>, b: &Vector3<f64>, tol: f64) -> bool {
    (a - b).norm() <= tol
}

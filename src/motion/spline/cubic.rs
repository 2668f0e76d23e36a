//! The C2 cubic spline C(t) through a run of SPL points, t the cumulative chord length, with
//! a clamped unit tangent or a natural end (C″ = 0) at each end: its first and second
//! derivatives at every point are the end data of the quintic pieces.
//!
//! Moment form: with h_i = |p_{i+1} − p_i|, Δ_i = (p_{i+1} − p_i)/h_i and M_i = C″(t_i),
//! continuity of C′ at every inner point gives
//! h_{i−1}·M_{i−1} + 2(h_{i−1} + h_i)·M_i + h_i·M_{i+1} = 6(Δ_i − Δ_{i−1}),
//! a clamped start C′(t_0) = d_0 gives 2h_0·M_0 + h_0·M_1 = 6(Δ_0 − d_0) (and the mirror row at
//! the end), a natural end M = 0. The system is tridiagonal and strictly diagonally dominant,
//! so the Thomas algorithm solves it stably. Why chord length: |C′| stays near 1, so the
//! curve neither bunches nor overshoots where the points are unevenly spaced.

use nalgebra::Vector3;

/// The condition at one end of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum End {
    /// C″ = 0 (the block's free start or end).
    Natural,
    /// C′ = this unit tangent (the neighbouring SLIN or SCIRC's).
    Clamped(Vector3<f64>),
}

/// C′(t_i) and C″(t_i) at every point of `p` (at least two, consecutive points distinct).
pub(super) fn node_derivatives(
    p: &[Vector3<f64>],
    start: End,
    end: End,
) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    let m = p.len() - 1;
    let h: Vec<f64> = (0..m).map(|i| (p[i + 1] - p[i]).norm()).collect();
    let delta: Vec<Vector3<f64>> = (0..m).map(|i| (p[i + 1] - p[i]) / h[i]).collect();
    let z = Vector3::zeros();
    // Rows: sub[i]·M_{i−1} + diag[i]·M_i + sup[i]·M_{i+1} = rhs[i].
    let mut sub = vec![0.0; m + 1];
    let mut diag = vec![1.0; m + 1];
    let mut sup = vec![0.0; m + 1];
    let mut rhs = vec![z; m + 1];
    if let End::Clamped(d0) = start {
        diag[0] = 2.0 * h[0];
        sup[0] = h[0];
        rhs[0] = (delta[0] - d0) * 6.0;
    }
    for i in 1..m {
        sub[i] = h[i - 1];
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        sup[i] = h[i];
        rhs[i] = (delta[i] - delta[i - 1]) * 6.0;
    }
    if let End::Clamped(dm) = end {
        sub[m] = h[m - 1];
        diag[m] = 2.0 * h[m - 1];
        rhs[m] = (dm - delta[m - 1]) * 6.0;
    }
    let moments = thomas(&sub, &diag, &sup, &rhs);
    (0..=m)
        .map(|i| {
            let d1 = if i < m {
                delta[i] - (moments[i] * 2.0 + moments[i + 1]) * (h[i] / 6.0)
            } else {
                delta[m - 1] + (moments[m - 1] + moments[m] * 2.0) * (h[m - 1] / 6.0)
            };
            (d1, moments[i])
        })
        .collect()
}

/// Solves a tridiagonal system (diagonally dominant: no pivoting needed).
fn thomas(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let n = diag.len();
    let mut c = vec![0.0; n];
    let mut d = vec![Vector3::zeros(); n];
    c[0] = sup[0] / diag[0];
    d[0] = rhs[0] / diag[0];
    for i in 1..n {
        let w = diag[i] - sub[i] * c[i - 1];
        c[i] = sup[i] / w;
        d[i] = (rhs[i] - d[i - 1] * sub[i]) / w;
    }
    let mut x = vec![Vector3::zeros(); n];
    x[n - 1] = d[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = d[i] - x[i + 1] * c[i];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// C′ at t_{i} from the piece on the left, as the moment form writes it.
    fn left_d1(p: &[Vector3<f64>], d: &[(Vector3<f64>, Vector3<f64>)], i: usize) -> Vector3<f64> {
        let h = (p[i] - p[i - 1]).norm();
        (p[i] - p[i - 1]) / h + (d[i - 1].1 + d[i].1 * 2.0) * (h / 6.0)
    }

    #[test]
    fn points_on_a_line_give_a_straight_unit_speed_curve() {
        let dir = v(1.0, 2.0, -2.0) / 3.0;
        let p: Vec<_> = [0.0, 0.1, 0.5, 0.6, 2.0].iter().map(|&t| dir * t).collect();
        for (start, end) in [
            (End::Natural, End::Natural),
            (End::Clamped(dir), End::Natural),
            (End::Clamped(dir), End::Clamped(dir)),
        ] {
            for (d1, d2) in node_derivatives(&p, start, end) {
                assert!((d1 - dir).norm() < 1e-14);
                assert!(d2.norm() < 1e-13);
            }
        }
    }

    #[test]
    fn first_derivative_is_continuous_and_ends_hold() {
        let p = vec![
            v(0.0, 0.0, 0.0),
            v(0.3, 0.1, 0.0),
            v(0.5, 0.4, 0.2),
            v(0.4, 0.8, 0.1),
            v(0.9, 0.9, -0.3),
        ];
        let t0 = v(1.0, 0.0, 0.0);
        let t4 = v(0.0, 0.6, 0.8);
        let d = node_derivatives(&p, End::Clamped(t0), End::Clamped(t4));
        assert!((d[0].0 - t0).norm() < 1e-14);
        assert!((d[4].0 - t4).norm() < 1e-14);
        for i in 1..4 {
            assert!((left_d1(&p, &d, i) - d[i].0).norm() < 1e-13, "point {i}");
        }
        let n = node_derivatives(&p, End::Natural, End::Natural);
        assert_eq!(n[0].1, Vector3::zeros());
        assert_eq!(n[4].1, Vector3::zeros());
        for i in 1..5 {
            assert!((left_d1(&p, &n, i) - n[i].0).norm() < 1e-13, "point {i}");
        }
    }

    #[test]
    fn points_on_a_circle_give_nearly_its_tangent_and_curvature() {
        // 13 points 15° apart on the unit circle; inner tangents within 1e-3 of the circle's.
        let p: Vec<_> = (0..13)
            .map(|i| {
                let a = (i as f64 * 15.0).to_radians();
                v(a.cos(), a.sin(), 0.0)
            })
            .collect();
        let tan = |i: usize| {
            let a = (i as f64 * 15.0).to_radians();
            v(-a.sin(), a.cos(), 0.0)
        };
        let d = node_derivatives(&p, End::Clamped(tan(0)), End::Clamped(tan(12)));
        for i in 3..10 {
            let t = d[i].0.normalize();
            assert!((t - tan(i)).norm() < 1e-3, "point {i}");
            let k = (d[i].1 - t * d[i].1.dot(&t)) / d[i].0.norm_squared();
            assert!((k + p[i]).norm() < 1e-2, "point {i}: {k:?}");
        }
    }
}

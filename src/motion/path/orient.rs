//! Orientation interpolation along a path parameter u ∈ [0, 1]: constant, SLERP (shortest
//! rotation at a constant rate) and the arc-frame interpolation of CIRC `#PATH`; with each,
//! the angular rate so that the executor can cap the orientation speed.
//!
//! `ArcFrame` (KUKA `$CIRC_TYPE = #PATH`): the orientation is held relative to the arc's
//! moving frame (tangent, normal, binormal), which turns about the circle's axis k by the
//! swept angle φ; the orientation relative to that frame is SLERPed from its start value to
//! its end value. With R_k(θ) that turn, R(u) = R_k(u·φ) · q0 · exp(u·δ), δ the tool-frame
//! rotation vector of (R_k(φ)·q0)⁻¹·q1. Without an end orientation (`#CONSTANT` with
//! `#PATH`) δ = 0: the tool keeps its pose relative to the path. The angular velocity
//! per unit u, ω = φ·k + R(u)·δ, has a constant magnitude, because R(u)·δ turns about k
//! only through R_k, and k·R_k(x) = k·x.

use super::ANGLE_EPS;
use nalgebra::{Quaternion, Unit, UnitQuaternion, Vector3};

/// An orientation interpolator over u ∈ [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub enum OriInterp {
    /// The orientation never changes (`#CONSTANT`, or `#CONSTANT` with `$CIRC_TYPE #BASE`).
    Constant {
        /// The held orientation.
        q: UnitQuaternion<f64>,
    },
    /// Shortest rotation from `q0` to `q1` at a constant rate (`#VAR`).
    Slerp {
        /// Start orientation.
        q0: UnitQuaternion<f64>,
        /// End orientation, returned exactly at u = 1.
        q1: UnitQuaternion<f64>,
        /// Rotation vector of q0⁻¹·q1 in the tool frame, angle in [0, π] [rad].
        rel: Vector3<f64>,
    },
    /// Orientation carried with the arc's frame, corrected toward `q1` (see the module doc).
    ArcFrame {
        /// Start orientation.
        q0: UnitQuaternion<f64>,
        /// End orientation (u = 1), exact.
        q1: UnitQuaternion<f64>,
        /// Unit axis about which the arc turns positively (world).
        k: Vector3<f64>,
        /// Swept angle φ > 0 [rad].
        sweep: f64,
        /// Tool-frame correction rotation vector δ, angle in [0, π] [rad].
        delta: Vector3<f64>,
    },
}

/// Orientation rates per unit of path parameter [rad per unit] relative to a tool direction d
/// (a unit vector in the tool frame; KUKA's working direction is the tool's X axis, see
/// `KUKA_TOOL_DIRECTION`): the whole angular rate, its part that swivels d (KUKA ORI1) and its
/// part about d (KUKA ORI2).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OriRates {
    /// |ω| [rad/unit].
    pub total: f64,
    /// |ω − (ω·d) d| [rad/unit].
    pub swivel: f64,
    /// |ω·d| [rad/unit].
    pub about_tool_axis: f64,
}

/// KUKA's tool working direction: the X axis of the tool frame (KSS default
/// `$TOOL_DIRECTION = #X`); ORI2 is the rotation about it, ORI1 its swivel.
pub const KUKA_TOOL_DIRECTION: Vector3<f64> = Vector3::new(1.0, 0.0, 0.0);

/// The rotation vector of `q` with angle in [0, π] (the shortest rotation).
fn shortest_log(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let q = q.quaternion();
    let (w, v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let s = v.norm();
    if s == 0.0 {
        return Vector3::zeros();
    }
    v * (2.0 * s.atan2(w) / s)
}

/// The unit quaternion of the rotation vector `v` (angle |v| about v/|v|), built directly:
/// one norm and one sin_cos, no renormalisation (this runs every cycle).
fn exp(v: Vector3<f64>) -> UnitQuaternion<f64> {
    let angle = v.norm();
    if angle == 0.0 {
        return UnitQuaternion::identity();
    }
    let (s, c) = (angle / 2.0).sin_cos();
    let k = s / angle;
    UnitQuaternion::new_unchecked(Quaternion::new(c, v.x * k, v.y * k, v.z * k))
}

impl OriInterp {
    /// Constant orientation.
    pub fn constant(q: UnitQuaternion<f64>) -> Self {
        Self::Constant { q }
    }

    /// SLERP from `q0` to `q1`, always the shorter way (angle ≤ 180°; at exactly 180° the
    /// axis is the one of q0⁻¹·q1's quaternion, deterministic).
    pub fn slerp(q0: UnitQuaternion<f64>, q1: UnitQuaternion<f64>) -> Self {
        Self::Slerp {
            q0,
            q1,
            rel: shortest_log(&(q0.inverse() * q1)),
        }
    }

    /// Carried with an arc turning by `sweep` [rad] about the unit axis `k`, corrected toward
    /// `q1` when given (else held relative to the arc frame; the end orientation follows).
    pub fn arc_frame(
        q0: UnitQuaternion<f64>,
        q1: Option<UnitQuaternion<f64>>,
        k: Vector3<f64>,
        sweep: f64,
    ) -> Self {
        let turn = exp(k * sweep);
        let carried = turn * q0;
        let (q1, delta) = match q1 {
            Some(q1) => (q1, shortest_log(&(carried.inverse() * q1))),
            None => (carried, Vector3::zeros()),
        };
        Self::ArcFrame {
            q0,
            q1,
            k,
            sweep,
            delta,
        }
    }

    /// Orientation at `u` ∈ [0, 1] (clamped); exactly the end orientation at 1.
    pub fn at(&self, u: f64) -> UnitQuaternion<f64> {
        match self {
            Self::Constant { q } => *q,
            Self::Slerp { q0, q1, rel } => {
                if u >= 1.0 {
                    *q1
                } else if u <= 0.0 {
                    *q0
                } else {
                    q0 * exp(rel * u)
                }
            }
            Self::ArcFrame {
                q0,
                q1,
                k,
                sweep,
                delta,
            } => {
                if u >= 1.0 {
                    *q1
                } else if u <= 0.0 {
                    *q0
                } else {
                    exp(k * (u * sweep)) * q0 * exp(delta * u)
                }
            }
        }
    }

    /// The end orientation (u = 1).
    pub fn end(&self) -> UnitQuaternion<f64> {
        self.at(1.0)
    }

    /// Angular velocity per unit u in the world frame [rad/unit].
    pub fn rate_world(&self, u: f64) -> Vector3<f64> {
        match self {
            Self::Constant { .. } => Vector3::zeros(),
            Self::Slerp { .. } => self.at(u) * self.rate_tool(u),
            Self::ArcFrame { k, sweep, .. } => k * *sweep + self.at(u) * self.rate_tool_delta(),
        }
    }

    /// [`Self::rate_world`] at the u where the orientation is `q` (which must be `at(u)`):
    /// the same value, without evaluating the interpolation again.
    pub fn rate_world_at(&self, q: &UnitQuaternion<f64>) -> Vector3<f64> {
        match self {
            Self::Constant { .. } => Vector3::zeros(),
            Self::Slerp { rel, .. } => q * *rel,
            Self::ArcFrame { k, sweep, .. } => k * *sweep + q * self.rate_tool_delta(),
        }
    }

    /// d/du of the world angular velocity [rad/unit²], in closed form: zero for a constant
    /// orientation and for SLERP (ω = q₀·rel does not change), and for the arc frame, where
    /// ω = φk + R(u)δ and dR/du = [φk]×R + R[δ]×, the term d(Rδ)/du = φk × Rδ (δ × δ = 0).
    pub fn rate_world_derivative(&self, u: f64) -> Vector3<f64> {
        match self {
            Self::Constant { .. } | Self::Slerp { .. } => Vector3::zeros(),
            Self::ArcFrame { k, sweep, .. } => {
                (k * *sweep).cross(&(self.at(u) * self.rate_tool_delta()))
            }
        }
    }

    /// Angular velocity per unit u in the tool frame [rad/unit].
    pub fn rate_tool(&self, u: f64) -> Vector3<f64> {
        match self {
            Self::Constant { .. } => Vector3::zeros(),
            Self::Slerp { rel, .. } => *rel,
            Self::ArcFrame { k, sweep, .. } => {
                self.at(u).inverse() * (k * *sweep) + self.rate_tool_delta()
            }
        }
    }

    fn rate_tool_delta(&self) -> Vector3<f64> {
        match self {
            Self::ArcFrame { delta, .. } => *delta,
            _ => Vector3::zeros(),
        }
    }

    /// |ω| per unit u, constant along the whole interpolation [rad/unit]: the SLERP angle, or
    /// |φ·k + R·δ| for the arc frame.
    pub fn angle(&self) -> f64 {
        self.rate_tool(0.0).norm()
    }

    /// The largest swivel and about-axis rates over u ∈ [0, 1] relative to the tool
    /// direction `dir` (unit, tool frame); exact (see `arc_frame_rates`).
    pub fn max_rates(&self, dir: &Vector3<f64>) -> OriRates {
        match self {
            Self::Constant { .. } => OriRates::default(),
            Self::Slerp { rel, .. } => {
                let along = rel.dot(dir);
                OriRates {
                    total: rel.norm(),
                    swivel: (rel - dir * along).norm(),
                    about_tool_axis: along.abs(),
                }
            }
            Self::ArcFrame {
                q0,
                k,
                sweep,
                delta,
                ..
            } => arc_frame_rates(q0, k, *sweep, delta, dir),
        }
    }
}

/// Extreme rates of the arc frame. In the tool frame ω(u) = φ·E(u)·w + δ with w = q0⁻¹·k and
/// E(u) = exp(−u·δ) a rotation about δ, so the part along d is f(β) = A + B cos β + C sin β,
/// β = −u·|δ| ∈ [−|δ|, 0]; its extremes lie at the ends or where tan β = C/B. |ω| is
/// constant, so the swivel part is largest where |f| is smallest.
fn arc_frame_rates(
    q0: &UnitQuaternion<f64>,
    k: &Vector3<f64>,
    sweep: f64,
    delta: &Vector3<f64>,
    dir: &Vector3<f64>,
) -> OriRates {
    let w = q0.inverse() * k;
    let total = (w * sweep + delta).norm();
    let d = delta.norm();
    let (f_min_abs, f_max_abs) = if d < ANGLE_EPS {
        let f = (sweep * w.dot(dir) + delta.dot(dir)).abs();
        (f, f)
    } else {
        let n = Unit::new_normalize(*delta);
        let wn = w.dot(&n);
        let a = sweep * wn * n.dot(dir) + delta.dot(dir);
        let b = sweep * (w - n.into_inner() * wn).dot(dir);
        let c = sweep * n.cross(&w).dot(dir);
        let f = |beta: f64| a + b * beta.cos() + c * beta.sin();
        let mut betas = vec![-d, 0.0];
        let base = c.atan2(b);
        for m in -3..=3 {
            let beta = base + m as f64 * std::f64::consts::PI;
            if (-d..=0.0).contains(&beta) {
                betas.push(beta);
            }
        }
        let vals: Vec<f64> = betas.iter().map(|&x| f(x)).collect();
        let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min_abs = if lo <= 0.0 && hi >= 0.0 {
            0.0
        } else {
            lo.abs().min(hi.abs())
        };
        (min_abs, lo.abs().max(hi.abs()))
    };
    OriRates {
        total,
        swivel: (total * total - f_min_abs * f_min_abs).max(0.0).sqrt(),
        about_tool_axis: f_max_abs.min(total),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn q(r: f64, p: f64, y: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_euler_angles(r, p, y)
    }

    /// World angular velocity by central differences of at(u).
    fn fd_rate(o: &OriInterp, u: f64) -> Vector3<f64> {
        let h = 1e-6;
        let d = o.at(u + h) * o.at(u - h).inverse();
        shortest_log(&d) / (2.0 * h)
    }

    /// The rate from a given orientation is bit for bit the rate at u.
    #[test]
    fn rate_from_the_orientation_is_the_rate_at_u() {
        let k = Vector3::new(0.2, -0.5, 0.8).normalize();
        let cases = [
            OriInterp::constant(q(0.1, 0.2, 0.3)),
            OriInterp::slerp(q(0.1, 0.2, 0.3), q(-0.7, 1.1, 2.0)),
            OriInterp::arc_frame(q(0.1, 0.2, 0.3), Some(q(-0.7, 1.1, 2.0)), k, 1.9),
        ];
        for o in &cases {
            for i in 0..=20 {
                let u = i as f64 / 20.0;
                assert_eq!(o.rate_world_at(&o.at(u)), o.rate_world(u));
            }
        }
    }

    /// The closed-form dω/du against a central difference of `rate_world`, for every kind of
    /// interpolation (the arc frame with and without an end orientation to reach).
    #[test]
    fn rate_derivative_matches_finite_differences() {
        let k = Vector3::new(0.2, -0.5, 0.8).normalize();
        let cases = [
            OriInterp::constant(q(0.1, 0.2, 0.3)),
            OriInterp::slerp(q(0.1, 0.2, 0.3), q(-0.7, 1.1, 2.0)),
            OriInterp::arc_frame(q(0.1, 0.2, 0.3), Some(q(-0.7, 1.1, 2.0)), k, 1.9),
            OriInterp::arc_frame(q(0.4, -0.2, 1.3), None, k, -2.7),
        ];
        let h = 1e-5;
        for (c, o) in cases.iter().enumerate() {
            for i in 1..20 {
                let u = i as f64 / 20.0;
                let fd = (o.rate_world(u + h) - o.rate_world(u - h)) / (2.0 * h);
                let got = o.rate_world_derivative(u);
                assert!(
                    (got - fd).norm() < 1e-8 * (1.0 + fd.norm()),
                    "case {c} u {u}: {got:?} vs {fd:?}"
                );
            }
        }
        // The arc frame's derivative is not trivially zero.
        assert!(cases[2].rate_world_derivative(0.5).norm() > 0.1);
    }

    #[test]
    fn exp_matches_nalgebra_and_inverts_log() {
        for v in [
            Vector3::new(0.3, -1.2, 2.0),
            Vector3::new(1e-9, 0.0, 0.0),
            Vector3::new(0.0, 0.0, 7.0),
        ] {
            let a = exp(v);
            let b = UnitQuaternion::from_scaled_axis(v);
            assert!(a.angle_to(&b) < 1e-12);
            assert!((a.norm() - 1.0).abs() < 1e-15);
        }
        let v = Vector3::new(0.3, -1.2, 2.0);
        assert!((shortest_log(&exp(v)) - v).norm() < 1e-12);
    }

    #[test]
    fn slerp_ends_exact_shortest_and_constant_rate() {
        let (q0, q1) = (q(0.3, -0.2, 1.0), q(-1.0, 0.5, -2.0));
        let o = OriInterp::slerp(q0, q1);
        assert_eq!(o.at(0.0), q0);
        assert_eq!(o.at(1.0), q1);
        let angle = q0.angle_to(&q1);
        assert!((o.angle() - angle).abs() < 1e-12 && angle <= PI);
        // Equal steps turn by equal angles.
        for i in 0..10 {
            let (a, b) = (i as f64 / 10.0, (i + 1) as f64 / 10.0);
            assert!((o.at(a).angle_to(&o.at(b)) - angle / 10.0).abs() < 1e-12);
        }
        // The negated quaternion is the same rotation: same path.
        let neg = UnitQuaternion::new_unchecked(-q1.into_inner());
        let o2 = OriInterp::slerp(q0, neg);
        assert!(o2.at(0.5).angle_to(&o.at(0.5)) < 1e-12);
        assert!((fd_rate(&o, 0.4) - o.rate_world(0.4)).norm() < 1e-7);
    }

    #[test]
    fn arc_frame_rates_match_finite_differences_and_are_constant() {
        let k = Vector3::new(0.2, -0.3, 0.9).normalize();
        let o = OriInterp::arc_frame(q(0.1, 0.2, 0.3), Some(q(1.0, -0.4, 2.5)), k, 4.0);
        assert_eq!(o.at(1.0), q(1.0, -0.4, 2.5));
        let total = o.angle();
        for dir in [
            KUKA_TOOL_DIRECTION,
            Vector3::z(),
            Vector3::new(0.6, 0.0, 0.8),
        ] {
            let mut max_sw: f64 = 0.0;
            let mut max_ax: f64 = 0.0;
            for i in 0..=2000 {
                let u = i as f64 / 2000.0;
                let w = o.rate_world(u);
                if i % 10 == 5 {
                    assert!((fd_rate(&o, u) - w).norm() < 1e-6 * total, "u {u}");
                }
                assert!((w.norm() - total).abs() < 1e-12 * total);
                let t = o.rate_tool(u);
                let along = t.dot(&dir);
                max_sw = max_sw.max((t - dir * along).norm());
                max_ax = max_ax.max(along.abs());
            }
            let m = o.max_rates(&dir);
            assert!(m.swivel >= max_sw - 1e-12 && m.swivel <= max_sw + 1e-4 * total);
            assert!(
                m.about_tool_axis >= max_ax - 1e-12 && m.about_tool_axis <= max_ax + 1e-4 * total
            );
        }
    }

    #[test]
    fn arc_frame_without_end_keeps_the_pose_relative_to_the_arc() {
        let k = Vector3::z();
        let o = OriInterp::arc_frame(q(0.4, 0.1, -0.2), None, k, 1.5 * PI);
        for i in 0..=10 {
            let u = i as f64 / 10.0;
            // The tangent of a circle about z turned by u·φ, seen from the tool.
            let th = u * 1.5 * PI;
            let tangent = Vector3::new(-th.sin(), th.cos(), 0.0);
            let seen = o.at(u).inverse() * tangent;
            let seen0 = o.at(0.0).inverse() * Vector3::y();
            assert!((seen - seen0).norm() < 1e-12);
        }
        assert!((o.angle() - 1.5 * PI).abs() < 1e-12);
    }
}

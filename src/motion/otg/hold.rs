//! Prescribed-duration profiles that hold a free acceleration: one ramp from a0 to A, a hold
//! at A, then a pulse to the target (and the time-reversed order). They cover durations the
//! cruise profiles cannot meet when the start or target acceleration is far from zero.
//!
//! For a given A the duration equation r1 + h + t_pulse(v1 + A·h) = T fixes the hold h (the
//! smallest root), and the position equation becomes a residual in A.

use super::problem::Problem;
use super::profile::Main;
use super::pulse::pulse_shape;
use super::roots::for_each_root_to_edges;
use crate::motion::state::State1;

/// Pulse shapes tried after the hold (0 = up, 1 = down).
const SHAPES: [usize; 2] = [0, 1];

/// Hold-duration roots tried per acceleration (the duration equation may have several).
const HOLD_ROOTS: usize = 3;

/// The phases for acceleration `a` with pulse shape `k` and the `m`-th hold root, lasting `t`.
fn build(q: &Problem, a: f64, k: usize, m: usize, t: f64) -> Option<Main> {
    let l = &q.lim;
    let j = l.j_max;
    let (v0, a0) = (q.start.v, q.start.a);
    let r1 = (a - a0).abs() / j;
    let s1 = if a >= a0 { j } else { -j };
    let v1 = v0 + 0.5 * (a0 + a) * r1;
    if r1 > t {
        return None;
    }
    let pulse_at = |h: f64| {
        pulse_shape(
            k,
            v1 + a * h,
            a,
            q.target.v,
            q.target.a,
            l.a_max,
            l.a_min,
            j,
        )
    };
    let g = |h: f64| pulse_at(h).map(|p| r1 + h + p.duration() - t);
    let mut h_found = None;
    let mut seen = 0;
    let tiny = 1e-13 * t.max(1.0);
    for_each_root_to_edges(0.0, t - r1, &[], tiny, &g, &mut |h| {
        if seen == m {
            h_found = Some(h);
        }
        seen += 1;
    });
    let h = h_found?;
    let p = pulse_at(h)?;
    let mut ph = Main::new();
    (ph.push(r1, s1) && ph.push(h, 0.0) && p.push_into(&mut ph)).then_some(ph)
}

/// Forward order only (ramp, hold, pulse), with the `m`-th hold root.
fn forward(q: &Problem, t: f64, m: usize) -> Option<Main> {
    let s0 = State1 {
        p: 0.0,
        j: 0.0,
        ..q.start
    };
    let dp = q.target.p - q.start.p;
    let tiny = super::min_time::ROOT_TINY_REL * dp.abs().max(1.0);
    // A denser grid than the minimum-time families: this residual is a fallback with less
    // structure (the inner hold root may appear and vanish).
    let mut sp = [0.0; 15];
    let (lo, hi) = (q.lim.a_min, q.lim.a_max);
    for (i, x) in sp.iter_mut().enumerate().take(12) {
        *x = lo + (hi - lo) * ((i as f64 + 0.5) / 12.0);
    }
    sp[12..].copy_from_slice(&[q.start.a, q.target.a, 0.0]);
    for k in SHAPES {
        let f = |a: f64| build(q, a, k, m, t).map(|ph| ph.end_state(s0).p - dp);
        let mut best = None;
        for_each_root_to_edges(lo, hi, &sp, tiny, &f, &mut |a| {
            if best.is_none()
                && let Some(ph) = build(q, a, k, m, t)
                && q.accepts(&ph, 1.0)
                && (ph.duration() - t).abs() <= 1e-12 * t.max(1.0)
            {
                best = Some(ph);
            }
        });
        if best.is_some() {
            return best;
        }
    }
    None
}

/// A hold profile of `q` lasting `t` (jerks in the original frame), either order.
pub(crate) fn fit_hold(q: &Problem, t: f64) -> Option<Main> {
    // The first hold root of either order is by far the most common answer: try it first.
    (0..HOLD_ROOTS).find_map(|m| fit_hold_root(q, t, m))
}

/// [`fit_hold`] with the `m`-th hold root.
fn fit_hold_root(q: &Problem, t: f64, m: usize) -> Option<Main> {
    if let Some(ph) = forward(q, t, m) {
        return Some(ph);
    }
    // Time reversal: p̃(τ) = p(t − τ) has ṽ = −v, ã = a, j̃ = −j, and velocity limits swapped.
    let rev = Problem {
        start: State1 {
            p: q.target.p,
            v: -q.target.v,
            a: q.target.a,
            j: 0.0,
        },
        target: State1 {
            p: q.start.p,
            v: -q.start.v,
            a: q.start.a,
            j: 0.0,
        },
        lim: super::problem::Limits1 {
            v_max: -q.lim.v_min,
            v_min: -q.lim.v_max,
            ..q.lim
        },
    };
    let r = forward(&rev, t, m)?;
    let mut ph = Main::new();
    for i in (0..r.n).rev() {
        ph.push(r.t[i], -r.j[i]);
    }
    q.accepts(&ph, 1.0).then_some(ph)
}

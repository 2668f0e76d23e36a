//! The profile of one DoF for a prescribed duration T (no shorter than its minimum).
//!
//! If an extremal profile already takes exactly T, it is used. Otherwise the profile is two
//! time-optimal pulses joined by a cruise at a velocity vc below the limit: the pulse from the
//! start to (vc, 0), a cruise for T − (pulse durations), the pulse from (vc, 0) to the target.
//! Its end position is a continuous function of vc, so the position equation is a scalar
//! residual in vc, solved by bracketing.

use super::min_time::{Candidate, Candidates};
use super::problem::Problem;
use super::profile::{Direction, Main, Reached, Shape, integrate, settle};
use super::pulse::{Pulse, pulse_shape};
use super::roots::{SAMPLES, for_each_root_to_edges, refine};
use crate::motion::state::State1;

/// Relative gap under which an extremal profile's duration counts as the prescribed one [1].
const SAME_DURATION_REL: f64 = 1e-12;

/// Which pulse shapes (0 = up, 1 = down) the cruise profile uses before and after the cruise.
type Combo = (usize, usize);

/// The two pulses around a cruise at `vc` with the shapes of `combo`.
fn pulses(q: &Problem, vc: f64, combo: Combo) -> Option<(Pulse, Pulse)> {
    let l = &q.lim;
    let p1 = pulse_shape(
        combo.0, q.start.v, q.start.a, vc, 0.0, l.a_max, l.a_min, l.j_max,
    )?;
    let p2 = pulse_shape(
        combo.1, vc, 0.0, q.target.v, q.target.a, l.a_max, l.a_min, l.j_max,
    )?;
    Some((p1, p2))
}

/// The cruise profile through (vc, 0) of total duration `t`, if its phases are non-negative.
fn cruise(q: &Problem, vc: f64, t: f64, combo: Combo) -> Option<Main> {
    let (p1, p2) = pulses(q, vc, combo)?;
    let tc = t - p1.duration() - p2.duration();
    if !(tc >= 0.0) {
        return None;
    }
    let mut ph = Main::new();
    (p1.push_into(&mut ph) && ph.push(tc, 0.0) && p2.push_into(&mut ph)).then_some(ph)
}

/// The end position of [`cruise`] from `s0` without building its phases: the same phases,
/// integrated in the same order (so the same value, to the bit), for the residual search.
fn cruise_end(q: &Problem, vc: f64, t: f64, combo: Combo, s0: State1) -> Option<f64> {
    let (p1, p2) = pulses(q, vc, combo)?;
    let tc = t - p1.duration() - p2.duration();
    if !(tc >= 0.0) {
        return None;
    }
    let phases = [
        (p1.r1, p1.j1),
        (p1.hold, 0.0),
        (p1.r2, -p1.j1),
        (tc, 0.0),
        (p2.r1, p2.j1),
        (p2.hold, 0.0),
        (p2.r2, -p2.j1),
    ];
    let mut s = s0;
    let mut a_ref = s.a.abs();
    for (dt, j) in phases {
        if !(dt >= 0.0) || !dt.is_finite() {
            return None;
        }
        // Zero-length phases are dropped, as `Phases::push` drops them.
        if dt > 0.0 {
            s = integrate(settle(s, j, a_ref), j, dt);
            a_ref = a_ref.max(s.a.abs());
        }
    }
    Some(s.p)
}

/// Bisection steps on the reduced jerk (each a full minimum-time solve; used rarely).
const JERK_BISECTIONS: usize = 64;
/// Smallest jerk tried, relative to the limit [1].
const MIN_JERK_REL: f64 = 1e-6;
/// Relative duration mismatch accepted from the reduced-jerk search [1].
const JERK_DURATION_REL: f64 = 1e-12;

/// The fallback for durations the cruise profiles cannot meet: the time-optimal profile under
/// a reduced jerk limit j′. Its minimum duration grows monotonically as j′ shrinks (fewer
/// profiles are allowed), so bisection on j′ finds the one that takes `t`.
fn reduced_jerk(q: &Problem, t: f64) -> Option<(Main, Shape)> {
    let t_of = |j: f64| {
        let qj = Problem {
            lim: super::problem::Limits1 { j_max: j, ..q.lim },
            ..*q
        };
        let c = super::min_time::candidates(&qj);
        (c.n > 0).then(|| c.items[0])
    };
    let close = |c: &Candidate| (c.duration - t).abs() <= JERK_DURATION_REL * t.max(1.0);
    let done =
        |c: Candidate| (close(&c) && q.accepts(&c.phases, 1.0)).then_some((c.phases, c.shape));
    // Bracket by halving the jerk until the minimum duration exceeds t (usually one or two
    // steps), then Illinois on the smooth monotone duration; plain bisection where a smaller
    // jerk leaves no profile at all (the start would need a brake under it).
    let mut hi = q.lim.j_max;
    let mut lo = hi;
    let mut lo_val = None;
    while lo > q.lim.j_max * MIN_JERK_REL {
        lo *= 0.5;
        match t_of(lo) {
            Some(c) if c.duration > t => {
                lo_val = Some(c.duration - t);
                break;
            }
            Some(c) if close(&c) => return done(c),
            Some(_) => hi = lo,
            None => break,
        }
    }
    if let Some(g_lo) = lo_val {
        let g = |j: f64| t_of(j).map(|c| c.duration - t);
        let g_hi = g(hi)?;
        let j = super::roots::refine(lo, g_lo, hi, g_hi, &g)?;
        return done(t_of(j)?);
    }
    let mut found = None;
    for _ in 0..JERK_BISECTIONS {
        let m = 0.5 * (lo + hi);
        match t_of(m) {
            Some(c) if c.duration <= t => {
                hi = m;
                found = Some(c);
                if close(&c) {
                    break;
                }
            }
            _ => lo = m,
        }
    }
    done(found?)
}

/// Slack of the cruise: t − (pulse durations) [s], or −∞ where a pulse does not exist.
fn slack(q: &Problem, vc: f64, t: f64, combo: Combo) -> f64 {
    match pulses(q, vc, combo) {
        Some((p1, p2)) => t - p1.duration() - p2.duration(),
        None => f64::NEG_INFINITY,
    }
}

/// Steps of a few f64 each tried when moving a closed-form existence end inward.
const INWARD_STEPS: usize = 8;
/// Iterations of the domain-end search (it stops far earlier, at the f64 resolution).
const DOMAIN_ITER: usize = 100;
/// Width of the boundary pair the domain-end search stops at, relative to the velocity band:
/// below the resolution of the 32 bisection steps it stands in for [1].
const DOMAIN_PAIR_REL: f64 = 1.0 / (1u64 << 34) as f64;

/// The velocity change a pulse shape needs at least, in its own frame (up: `s` = 1): its peak
/// √(j·Δv + (a0² + af²)/2) must reach max(a0, af) [·/s].
fn min_change(s: f64, a0: f64, af: f64, j: f64) -> f64 {
    let lo = (s * a0).max(s * af).max(0.0);
    (lo * lo - (a0 * a0 + af * af) / 2.0) / j
}

/// The cruise velocities where both pulses of `combo` can exist, from the closed form of each
/// shape's smallest velocity change (ends only up to round-off; see [`inward`]).
fn existence(q: &Problem, combo: Combo) -> (f64, f64) {
    let j = q.lim.j_max;
    let sign = |k: usize| if k == 0 { 1.0 } else { -1.0 };
    let (s1, s2) = (sign(combo.0), sign(combo.1));
    let (v0, a0, vf, af) = (q.start.v, q.start.a, q.target.v, q.target.a);
    // First pulse v0 → vc: s1·(vc − v0) ≥ m1; second vc → vf: s2·(vf − vc) ≥ m2.
    let e1 = v0 + s1 * min_change(s1, a0, 0.0, j);
    let e2 = vf - s2 * min_change(s2, 0.0, af, j);
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    if s1 > 0.0 {
        lo = lo.max(e1);
    } else {
        hi = hi.min(e1);
    }
    if s2 > 0.0 {
        hi = hi.min(e2);
    } else {
        lo = lo.max(e2);
    }
    (lo, hi)
}

/// The first point from `e` towards `inside` (a few f64 steps at most) where both pulses
/// exist, with its slack.
fn inward(q: &Problem, e: f64, inside: f64, t: f64, combo: Combo) -> Option<(f64, f64)> {
    let dir = if inside > e { 1.0 } else { -1.0 };
    let mut step = 4.0 * f64::EPSILON * e.abs().max(f64::MIN_POSITIVE);
    let mut x = e;
    for _ in 0..INWARD_STEPS {
        if (dir > 0.0 && x > inside) || (dir < 0.0 && x < inside) {
            return None;
        }
        let h = slack(q, x, t, combo);
        if h > f64::NEG_INFINITY {
            return Some((x, h));
        }
        x = e + dir * step;
        step *= 4.0;
    }
    None
}

/// The last cruise velocity with non-negative slack between `inside` (slack `h_in` ≥ 0) and
/// `outside` (negative slack, possibly −∞): Illinois where both slacks are finite (the slack
/// is smooth and monotone there), bisection where a pulse does not exist.
fn domain_end(
    q: &Problem,
    inside: f64,
    h_in: f64,
    outside: f64,
    t: f64,
    combo: Combo,
) -> (f64, f64) {
    let (mut a, mut ga) = (inside, h_in);
    let mut b = outside;
    let mut gb = slack(q, b, t, combo);
    let mut side = 0i8;
    // Only as fine as the bisection it stands in for (see `replay_bisection`, which evaluates
    // the few steps landing inside the pair): 2⁻³⁴ of the velocity band.
    let tol = (q.lim.v_max - q.lim.v_min) * DOMAIN_PAIR_REL;
    for _ in 0..DOMAIN_ITER {
        if (b - a).abs() <= tol {
            break;
        }
        let mut m = if gb.is_finite() {
            (a * gb - b * ga) / (gb - ga)
        } else {
            0.5 * (a + b)
        };
        if !(m > a.min(b) && m < a.max(b)) {
            m = 0.5 * (a + b);
        }
        let gm = slack(q, m, t, combo);
        if gm >= 0.0 {
            (a, ga) = (m, gm);
            if side == -1 && gb.is_finite() {
                gb /= 2.0;
            }
            side = -1;
            if gm == 0.0 {
                break;
            }
        } else {
            (b, gb) = (m, gm);
            if side == 1 {
                ga /= 2.0;
            }
            side = 1;
        }
    }
    (a, b)
}

/// Bisection steps locating an end of the cruise domain from the best point to the limit.
/// The end is where these steps land (not the exact boundary): the fitted profiles, and so
/// every sampled setpoint downstream, depend on it to the last bit.
const DOMAIN_BISECTIONS: usize = 32;

/// The end of `DOMAIN_BISECTIONS` bisection steps between `v_in` (inside) and `limit`
/// (outside), replayed against a known boundary pair: `a` inside, `b` outside, with every
/// point from `v_in` to `a` inside and every point from `b` on outside (the slack is unimodal
/// there). Only steps landing between `a` and `b` evaluate the slack, so the bisection costs
/// comparisons, and its result is the one plain bisection gives.
fn replay_bisection(q: &Problem, v_in: f64, limit: f64, ab: (f64, f64), t: f64, c: Combo) -> f64 {
    let (mut a, mut b) = ab;
    let dir = if limit > v_in { 1.0 } else { -1.0 };
    let (mut inside, mut outside) = (v_in, limit);
    for _ in 0..DOMAIN_BISECTIONS {
        let m = 0.5 * (inside + outside);
        let is_in = if dir * (m - a) <= 0.0 {
            true
        } else if dir * (m - b) >= 0.0 {
            false
        } else {
            let g = slack(q, m, t, c) >= 0.0;
            if g {
                a = m;
            } else {
                b = m;
            }
            g
        };
        if is_in {
            inside = m;
        } else {
            outside = m;
        }
    }
    inside
}

/// Plain bisection, the reference the replay stands in for (used if its premise fails).
fn bisection(q: &Problem, v_in: f64, limit: f64, t: f64, c: Combo) -> f64 {
    let (mut inside, mut outside) = (v_in, limit);
    for _ in 0..DOMAIN_BISECTIONS {
        let m = 0.5 * (inside + outside);
        if slack(q, m, t, c) >= 0.0 {
            inside = m;
        } else {
            outside = m;
        }
    }
    inside
}

/// The interval of cruise velocities whose pulses fit into `t`. Each pulse's duration grows
/// monotonically away from its natural velocity (where only the acceleration ramps to zero), so
/// the slack is largest between the two natural velocities or at an extremal profile's peak;
/// from the best such point the two ends are found by bisection.
fn cruise_domain(q: &Problem, cands: &Candidates, t: f64, combo: Combo) -> Option<(f64, f64)> {
    let l = &q.lim;
    let j = l.j_max;
    let (s, f) = (q.start, q.target);
    let n1 = s.v + s.a * s.a.abs() / (2.0 * j);
    let n2 = f.v - f.a * f.a.abs() / (2.0 * j);
    let consider = |best: &mut (f64, f64), vc: f64| {
        let vc = vc.clamp(l.v_min, l.v_max);
        let h = slack(q, vc, t, combo);
        if h > best.0 {
            *best = (h, vc);
        }
    };
    let mut best = (f64::NEG_INFINITY, 0.0);
    for k in 0..=4 {
        consider(&mut best, n1 + (n2 - n1) * (k as f64 / 4.0));
    }
    for c in cands.as_slice() {
        // The velocity where each extremal profile's acceleration crosses zero.
        let mut st = State1 {
            p: 0.0,
            j: 0.0,
            ..s
        };
        for i in 0..c.phases.n {
            let (dt, jj) = (c.phases.t[i], c.phases.j[i]);
            if jj != 0.0 {
                let tz = -st.a / jj;
                if tz > 0.0 && tz < dt {
                    consider(&mut best, st.v - st.a * st.a / (2.0 * jj));
                }
            }
            st = super::profile::integrate(st, jj, dt);
        }
    }
    if !(best.0 >= 0.0) {
        for k in 0..=SAMPLES {
            consider(
                &mut best,
                l.v_min + (l.v_max - l.v_min) * (k as f64 / SAMPLES as f64),
            );
        }
    }
    let (h, v_in) = best;
    if !(h >= 0.0) {
        return None;
    }
    let (e_lo, e_hi) = existence(q, combo);
    // A close pair (inside, outside) at the domain's end towards `limit`.
    let pair = |limit: f64| {
        let e = if limit < v_in { e_lo } else { e_hi };
        if e.is_finite()
            && (e - limit) * (e - v_in) <= 0.0
            && let Some((x, hx)) = inward(q, e, v_in, t, combo)
        {
            if !(hx >= 0.0) {
                return domain_end(q, v_in, h, x, t, combo);
            }
            // Where the pulses stop existing the domain may end with slack to spare: the
            // point just past the existence end is then outside.
            let dir = if limit > v_in { 1.0 } else { -1.0 };
            let y = x + dir * 4.0 * f64::EPSILON * x.abs().max(f64::MIN_POSITIVE);
            if (y - limit) * dir < 0.0 {
                let hy = slack(q, y, t, combo);
                if !(hy >= 0.0) {
                    return (x, y);
                }
                return domain_end(q, y, hy, limit, t, combo);
            }
        }
        domain_end(q, v_in, h, limit, t, combo)
    };
    let edge = |limit: f64| {
        if slack(q, limit, t, combo) >= 0.0 {
            return limit;
        }
        let x = replay_bisection(q, v_in, limit, pair(limit), t, combo);
        if slack(q, x, t, combo) >= 0.0 {
            x
        } else {
            bisection(q, v_in, limit, t, combo)
        }
    };
    Some((edge(l.v_min), edge(l.v_max)))
}

/// A profile of `q` lasting exactly `t`, with jerks in the original frame.
///
/// The fallbacks beyond the cruise profiles are tried only when `t` is past every extremal
/// duration, where no duration is blocked. Between two extremal durations a failure of the
/// cruise profiles almost always means a blocked interval, and proving it with the fallbacks
/// costs far more than moving on to the next extremal duration (which the caller then does).
pub(crate) fn fit(q: &Problem, cands: &Candidates, t: f64) -> Option<(Main, Shape)> {
    for c in cands.as_slice() {
        if (c.duration - t).abs() <= SAME_DURATION_REL * t.max(1.0) {
            return Some((c.phases, c.shape));
        }
    }
    let s0 = State1 {
        p: 0.0,
        j: 0.0,
        ..q.start
    };
    let dp = q.target.p - q.start.p;
    let tiny = super::min_time::ROOT_TINY_REL * dp.abs().max(1.0);
    let mut best: Option<Main> = None;
    // Try first the shapes a cruise at the mean velocity would use: up into it when it lies
    // above where the start acceleration settles, down out of it towards the target.
    let j = q.lim.j_max;
    let vm = dp / t;
    let n1 = q.start.v + q.start.a * q.start.a.abs() / (2.0 * j);
    let n2 = q.target.v - q.target.a * q.target.a.abs() / (2.0 * j);
    let first = (usize::from(vm < n1), usize::from(vm >= n2));
    let order = [
        first,
        (1 - first.0, first.1),
        (first.0, 1 - first.1),
        (1 - first.0, 1 - first.1),
    ];
    for combo in order {
        let f = |vc: f64| cruise_end(q, vc, t, combo, s0).map(|p| p - dp);
        let Some((lo, hi)) = cruise_domain(q, cands, t, combo) else {
            continue;
        };
        // Quick path: the residual usually changes sign once across the domain.
        if let (Some(fl), Some(fh)) = (f(lo), f(hi))
            && fl != 0.0
            && (fl < 0.0) != (fh < 0.0)
            && let Some(vc) = refine(lo, fl, hi, fh, &f)
            && let Some(ph) = cruise(q, vc, t, combo)
            && q.accepts(&ph, 1.0)
        {
            best = Some(ph);
            break;
        }
        let sp = [q.start.v, q.target.v, dp / t, 0.0];
        for_each_root_to_edges(lo, hi, &sp, tiny, &f, &mut |vc| {
            if best.is_none()
                && let Some(ph) = cruise(q, vc, t, combo)
                && q.accepts(&ph, 1.0)
            {
                best = Some(ph);
            }
        });
        if best.is_some() {
            break;
        }
    }
    let past_all = cands.as_slice().last().is_none_or(|c| t > c.duration);
    if best.is_none() && !past_all {
        return None;
    }
    if best.is_none() {
        // The reduced-jerk search is cheaper than the hold family (a handful of minimum-time
        // solves against a nested root search), so it goes first.
        if let Some(found) = reduced_jerk(q, t) {
            return Some(found);
        }
        best = super::hold::fit_hold(q, t);
    }
    best.map(|ph| {
        let direction = if ph.n > 0 && ph.j[0] < 0.0 {
            Direction::Down
        } else {
            Direction::Up
        };
        (
            ph,
            Shape {
                direction,
                reached: Reached::Cruise,
            },
        )
    })
}

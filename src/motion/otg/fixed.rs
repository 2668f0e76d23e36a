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
use super::roots::refine;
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

/// The end position of [`cruise`] from `s0` and its derivative in vc, without building the
/// phases: the same phases, integrated in the same order (so the same value, to the bit).
///
/// The derivative in closed form: with M1 = ∫ t·a dt over the first pulse and
/// N2 = ∫ (d2 − t)·a dt over the second, the end position is p0 + vc·T − M1 + N2 (integration
/// by parts, each pulse having a = 0 at the cruise). Varying vc moves only the part of a pulse
/// behind its peak ramp's start (the peak's ramp, or the hold's end), which gives
/// dM1/dvc = d1 − r2,1/2 and dN2/dvc = −(d2 − r1,2/2) in either shape, so
/// dp/dvc = tc + (r2,1 + r1,2)/2 ≥ 0: the end position never falls as vc grows, and a
/// piece of the cruise domain holds at most one root (or an interval of them where the
/// derivative is zero, which needs tc = 0 and no inner ramps).
fn cruise_end(q: &Problem, vc: f64, t: f64, combo: Combo, s0: State1) -> Option<(f64, f64)> {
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
    Some((s.p, tc + 0.5 * (p1.r2 + p2.r1)))
}

/// Most Newton steps of the residual search (quadratic: it stops far earlier).
const NEWTON_ITER: usize = 40;

/// The root of the non-decreasing residual `g` (value, slope) in a sign-changing bracket:
/// Newton, kept inside the bracket (bisection where a step would leave it), from the
/// regula-falsi point; Illinois where `g` leaves its domain.
fn newton_root(
    mut a: f64,
    mut fa: f64,
    mut b: f64,
    mut fb: f64,
    g: &impl Fn(f64) -> Option<(f64, f64)>,
) -> Option<f64> {
    let (a0, fa0, b0, fb0) = (a, fa, b, fb);
    let mut x = (a * fb - b * fa) / (fb - fa);
    if !(x > a && x < b) {
        x = 0.5 * (a + b);
    }
    for _ in 0..NEWTON_ITER {
        let Some((fx, dx)) = g(x) else {
            return refine(a0, fa0, b0, fb0, &|v| g(v).map(|r| r.0));
        };
        if fx == 0.0 {
            return Some(x);
        }
        if fx < 0.0 {
            (a, fa) = (x, fx);
        } else {
            (b, fb) = (x, fx);
        }
        let step = -fx / dx;
        if step.abs() <= 2.0 * f64::EPSILON * x.abs() {
            return Some(x);
        }
        let mut nx = x + step;
        if !(nx > a && nx < b) {
            nx = 0.5 * (a + b);
        }
        if nx == x || (b - a) <= 2.0 * f64::EPSILON * a.abs().max(b.abs()) {
            return Some(if fa.abs() < fb.abs() { a } else { b });
        }
        x = nx;
    }
    Some(x)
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

/// The sign of pulse shape `k` (0 = up, 1 = down).
fn sign(k: usize) -> f64 {
    if k == 0 { 1.0 } else { -1.0 }
}

/// The slack and its derivative in vc, where both pulses exist. A pulse's duration grows with
/// its velocity change Δv (own frame) at the rate 1/|peak|: the two ramps while the peak
/// √(j·Δv + (a0² + af²)/2) is below the limit, the hold at the limit (the same rate there).
fn slack_d(q: &Problem, vc: f64, t: f64, combo: Combo) -> Option<(f64, f64)> {
    let (p1, p2) = pulses(q, vc, combo)?;
    let h = t - p1.duration() - p2.duration();
    // Δv1 = s1·(vc − v0), Δv2 = s2·(vf − vc).
    let d = -sign(combo.0) / p1.peak.abs() + sign(combo.1) / p2.peak.abs();
    Some((h, d))
}

/// Steps of a few f64 each tried when moving a closed-form existence end inward.
const INWARD_STEPS: usize = 8;
/// Iterations of the domain-end search (Newton, quadratic: it stops far earlier).
const DOMAIN_ITER: usize = 64;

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

/// The last cruise velocity with non-negative slack from `inside` (slack ≥ 0) towards
/// `outside` (slack < 0), the slack being convex between them. Newton from the inside: on a
/// convex function each tangent step lands short of the root, so every iterate keeps its
/// slack ≥ 0 and the steps converge quadratically; bisection where the slope is unusable
/// (infinite at a pulse's existence end, where its peak is zero).
fn domain_end(q: &Problem, inside: f64, outside: f64, t: f64, combo: Combo) -> f64 {
    let (mut a, mut b) = (inside, outside);
    let mut first = true;
    for _ in 0..DOMAIN_ITER {
        if (b - a).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs()) {
            break;
        }
        let Some((h, d)) = slack_d(q, a, t, combo) else {
            break;
        };
        if h == 0.0 {
            break;
        }
        let step = -h / d;
        let newton = a + step;
        let usable = d != 0.0
            && d.is_finite()
            && (newton - a) * (b - a) > 0.0
            && (newton - a).abs() < (b - a).abs()
            && !(first && step.abs() < (b - a).abs() / 64.0);
        first = false;
        if usable && step.abs() <= 2.0 * f64::EPSILON * a.abs() {
            break;
        }
        let m = if usable { newton } else { 0.5 * (a + b) };
        if slack(q, m, t, combo) >= 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    a
}

/// Most pieces of a cruise domain.
const MAX_PIECES: usize = 2;

/// The intervals of cruise velocities whose pulses fit into `t` (within the velocity limits).
///
/// Each pulse's duration is a concave function of its velocity change (its slope 1/|peak|
/// only falls as the peak grows, and stays at 1/a_lim on the hold), and each change is affine
/// in vc, so the slack is convex in vc on the interval where both pulses exist (closed form,
/// [`existence`]). It is therefore largest at that interval's ends, and the slack ≥ 0 set is
/// the whole interval, a piece at either end, or both pieces. The slack is smallest where
/// its slope −s1/|peak1| + s2/|peak2| vanishes: at an end for opposite shapes, where the two
/// peaks are equal for equal ones (closed form). Each piece's inner end comes from
/// [`domain_end`].
fn cruise_domain(q: &Problem, t: f64, combo: Combo) -> ([(f64, f64); MAX_PIECES], usize) {
    let mut out = [(0.0, 0.0); MAX_PIECES];
    let l = &q.lim;
    let (e_lo, e_hi) = existence(q, combo);
    let (lo, hi) = (e_lo.max(l.v_min), e_hi.min(l.v_max));
    if !(lo <= hi) {
        return (out, 0);
    }
    let Some((x0, h0)) = inward(q, lo, hi, t, combo) else {
        return (out, 0);
    };
    let Some((x1, h1)) = inward(q, hi, x0, t, combo) else {
        return (out, 0);
    };
    if !(h0 >= 0.0) && !(h1 >= 0.0) {
        return (out, 0);
    }
    let j = l.j_max;
    let (v0, a0, vf, af) = (q.start.v, q.start.a, q.target.v, q.target.a);
    let m = match combo {
        (0, 1) => x1,
        (1, 0) => x0,
        (0, _) => (0.5 * (v0 + vf) + (af * af - a0 * a0) / (4.0 * j)).clamp(x0, x1),
        _ => (0.5 * (v0 + vf) + (a0 * a0 - af * af) / (4.0 * j)).clamp(x0, x1),
    };
    let hm = slack(q, m, t, combo);
    if hm >= 0.0 && h0 >= 0.0 && h1 >= 0.0 {
        out[0] = (x0, x1);
        return (out, 1);
    }
    let mut n = 0;
    if h0 >= 0.0 {
        let e = if hm >= 0.0 {
            m
        } else {
            domain_end(q, x0, m, t, combo)
        };
        // With the smallest slack at m ≥ 0 the piece runs on past m towards x1.
        let e = if hm >= 0.0 {
            domain_end(q, e, x1, t, combo)
        } else {
            e
        };
        out[n] = (x0, e);
        n += 1;
    }
    if h1 >= 0.0 {
        let e = if hm >= 0.0 {
            m
        } else {
            domain_end(q, x1, m, t, combo)
        };
        let e = if hm >= 0.0 {
            domain_end(q, e, x0, t, combo)
        } else {
            e
        };
        out[n] = (e, x1);
        n += 1;
    }
    (out, n)
}

/// The cruise velocity on the domain piece [lo, hi] whose profile ends at the target. The
/// end position does not fall as vc grows (see [`cruise_end`]), so the piece holds a root
/// only where its ends' residuals differ in sign or one end's is within `tiny` of zero.
#[allow(clippy::too_many_arguments)]
fn piece_root(
    q: &Problem,
    lo: f64,
    hi: f64,
    t: f64,
    combo: Combo,
    s0: State1,
    dp: f64,
    tiny: f64,
) -> Option<f64> {
    let g = |vc: f64| cruise_end(q, vc, t, combo, s0).map(|(p, d)| (p - dp, d));
    let (fl, _) = g(lo)?;
    if fl >= 0.0 {
        return (fl.abs() <= tiny).then_some(lo);
    }
    let (fh, _) = g(hi)?;
    if fh <= 0.0 {
        return (fh.abs() <= tiny).then_some(hi);
    }
    newton_root(lo, fl, hi, fh, &g)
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
        let (pieces, n) = cruise_domain(q, t, combo);
        for &(lo, hi) in &pieces[..n] {
            if let Some(vc) = piece_root(q, lo, hi, t, combo, s0, dp, tiny)
                && let Some(ph) = cruise(q, vc, t, combo)
                && q.accepts(&ph, 1.0)
            {
                best = Some(ph);
                break;
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::otg::problem::Limits1;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_problem(rng: &mut ChaCha8Rng) -> Problem {
        let (v, a, j) = (
            rng.random_range(0.2..5.0),
            rng.random_range(0.2..5.0),
            rng.random_range(0.2..20.0),
        );
        let lim = Limits1::symmetric(v, a, j);
        let state = |rng: &mut ChaCha8Rng| {
            let cap = (1.8 * j * v).sqrt();
            let acc: f64 = rng.random_range(-0.9 * a..0.9 * a).clamp(-cap, cap);
            let m = acc * acc / (2.0 * j);
            State1 {
                p: rng.random_range(-5.0..5.0),
                v: rng.random_range(-0.9 * v..0.9 * v).clamp(-v + m, v - m),
                a: acc,
                j: 0.0,
            }
        };
        Problem {
            start: state(rng),
            target: state(rng),
            lim,
        }
    }

    /// The closed-form slope of the end position matches a central difference, the end
    /// position never falls along a domain piece, every piece point has slack ≥ 0, and just
    /// past a piece's inner end the slack is negative (the pieces are the whole domain).
    #[test]
    fn domain_pieces_and_residual_slope() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut checked = 0;
        for _ in 0..400 {
            let q = random_problem(&mut rng);
            let t_min = super::super::min_time::candidates(&q).items[0].duration;
            let t = t_min * rng.random_range(1.0..2.0);
            let s0 = State1 {
                p: 0.0,
                j: 0.0,
                ..q.start
            };
            let band = q.lim.v_max - q.lim.v_min;
            for combo in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                let (pieces, n) = cruise_domain(&q, t, combo);
                for &(lo, hi) in &pieces[..n] {
                    assert!(lo <= hi, "{q:?} {combo:?} {lo} {hi}");
                    let mut last = f64::NEG_INFINITY;
                    for k in 0..=16 {
                        let vc = if k == 16 {
                            hi
                        } else {
                            lo + (hi - lo) * (k as f64 / 16.0)
                        };
                        let h = slack(&q, vc, t, combo);
                        assert!(h >= -1e-12 * t, "{q:?} {combo:?} vc {vc} slack {h}");
                        let Some((p, d)) = cruise_end(&q, vc, t, combo, s0) else {
                            continue;
                        };
                        assert!(p >= last - 1e-12 * (1.0 + p.abs()), "{q:?} {combo:?}");
                        last = p;
                        let e = 1e-6 * band;
                        if let (Some((pa, _)), Some((pb, _))) = (
                            cruise_end(&q, vc - e, t, combo, s0),
                            cruise_end(&q, vc + e, t, combo, s0),
                        ) {
                            let fd = (pb - pa) / (2.0 * e);
                            assert!(
                                (fd - d).abs() <= 1e-5 * (1.0 + d.abs()),
                                "{q:?} {combo:?} vc {vc}: slope {d} vs {fd}"
                            );
                            checked += 1;
                        }
                    }
                    let (e_lo, e_hi) = existence(&q, combo);
                    for (end, out) in [(lo, -1.0), (hi, 1.0)] {
                        let x = end + out * 1e-9 * band;
                        let inside_band = x > q.lim.v_min && x < q.lim.v_max;
                        let inside_existence = x > e_lo && x < e_hi;
                        let other_piece = pieces[..n].iter().any(|&(a, b)| x >= a && x <= b);
                        if inside_band && inside_existence && !other_piece {
                            assert!(
                                slack(&q, x, t, combo) < 0.0,
                                "{q:?} {combo:?} piece ({lo}, {hi}) not maximal at {x}"
                            );
                        }
                    }
                }
            }
        }
        assert!(checked > 1000, "{checked}");
    }
}

//! Seeded random invariants of the trajectory generator over random states and limits:
//! limits kept at every sample and phase boundary, target reached, synchronised duration no
//! shorter than any DoF's own minimum, and re-planning from an intermediate state leaving the
//! same remaining duration. `PENDANT_OTG_CASES` sets the number of cases (default 100 000);
//! `PENDANT_OTG_FROM=k` plans and checks whole cases only from case k on (the earlier ones are
//! still drawn, and their re-planning check still runs, so case k is the same case), to repeat
//! one case of a long run quickly.

use pendant::motion::otg::{DofInput, Limits1, Sync, Trajectory, analyse1, plan};
use pendant::motion::state::{Profile1, State1};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Default number of random cases.
const DEFAULT_CASES: usize = 100_000;
/// Slack on every limit at a sample [1], scaled by max(1, limit).
const LIMIT_TOL: f64 = 1e-9;
/// Slack on the end state [1], scaled by max(1, |Δp|) or the limit.
const END_TOL: f64 = 1e-8;
/// Slack on the re-planned remaining duration [s], scaled by max(1, T).
const REPLAN_TOL: f64 = 1e-9;
/// Samples per trajectory between phase boundaries.
const SAMPLES: usize = 16;

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn cases() -> usize {
    env_usize("PENDANT_OTG_CASES", DEFAULT_CASES)
}

/// What kind of start state a case has.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Rest,
    Moving,
    Brake,
}

fn random_dof(rng: &mut ChaCha8Rng, kind: Kind) -> DofInput {
    let v = rng.random_range(0.2..5.0);
    let a = rng.random_range(0.2..5.0);
    let j = rng.random_range(0.2..20.0);
    let asym = rng.random_range(0.0..1.0) < 0.3;
    let lim = if asym {
        Limits1 {
            v_max: v,
            v_min: -v * rng.random_range(0.3..2.0),
            a_max: a,
            a_min: -a * rng.random_range(0.3..2.0),
            j_max: j,
        }
    } else {
        Limits1::symmetric(v, a, j)
    };
    let p0 = rng.random_range(-5.0..5.0);
    let pf = rng.random_range(-5.0..5.0);
    // Keep accelerations able to settle inside the velocity band (see docs/otg.md).
    let band = lim.v_max - lim.v_min;
    let cap = (0.9 * j * band).sqrt();
    let (mut v0, mut a0, mut vf, mut af) = (0.0, 0.0, 0.0, 0.0);
    match kind {
        Kind::Rest => {}
        Kind::Moving | Kind::Brake => {
            // Brake cases start up to 50 % beyond a limit, with accelerations small enough for
            // the velocity band (a narrower band cannot be re-entered: see docs/otg.md).
            let (s, c) = if matches!(kind, Kind::Brake) {
                (1.5, 0.5 * cap)
            } else {
                (0.95, cap)
            };
            a0 = rng.random_range(lim.a_min * s..lim.a_max * s).clamp(-c, c);
            v0 = rng.random_range(lim.v_min * s..lim.v_max * s);
            if matches!(kind, Kind::Moving) {
                // Inside: the velocity stays in its band while the acceleration ramps to zero.
                let hi = lim.v_max - a0.max(0.0).powi(2) / (2.0 * j);
                let lo = lim.v_min + a0.min(0.0).powi(2) / (2.0 * j);
                v0 = if lo <= hi {
                    v0.clamp(lo, hi)
                } else {
                    0.5 * (lo + hi)
                };
            }
            if rng.random_range(0.0..1.0) < 0.7 {
                af = rng
                    .random_range(lim.a_min * 0.95..lim.a_max * 0.95)
                    .clamp(-cap, cap);
                vf = rng.random_range(lim.v_min * 0.95..lim.v_max * 0.95);
                // Reachable (arriving with af < 0 means coming from a higher velocity) and
                // inside (holding on, the acceleration can ramp to zero within the band).
                let m = af * af / (2.0 * j);
                let (lo, hi) = (lim.v_min + m, lim.v_max - m);
                vf = if lo <= hi {
                    vf.clamp(lo, hi)
                } else {
                    0.5 * (lo + hi)
                };
            }
        }
    }
    DofInput {
        start: State1 {
            p: p0,
            v: v0,
            a: a0,
            j: 0.0,
        },
        target: State1 {
            p: pf,
            v: vf,
            a: af,
            j: 0.0,
        },
        limits: lim,
    }
}

fn within(x: f64, lo: f64, hi: f64) -> bool {
    x >= lo - LIMIT_TOL * lo.abs().max(1.0) && x <= hi + LIMIT_TOL * hi.abs().max(1.0)
}

/// Checks one state; the velocity only once `v_inside` (see `check_trajectory`).
fn check_state(s: &State1, l: &Limits1, what: &str, v_inside: &mut bool) {
    assert!(
        s.p.is_finite() && s.v.is_finite() && s.a.is_finite() && s.j.is_finite(),
        "{what}: NaN {s:?}"
    );
    *v_inside |= within(s.v, l.v_min, l.v_max);
    assert!(
        !*v_inside || within(s.v, l.v_min, l.v_max),
        "{what}: velocity {s:?} outside {l:?}"
    );
    assert!(
        within(s.a, l.a_min, l.a_max),
        "{what}: acceleration {s:?} outside {l:?}"
    );
    assert!(
        within(s.j, -l.j_max, l.j_max),
        "{what}: jerk {s:?} outside {l:?}"
    );
}

fn check_trajectory(dofs: &[DofInput], tr: &Trajectory, case: usize) {
    let t_end = tr.duration();
    assert!(t_end.is_finite() && t_end >= 0.0);
    for (i, &m) in tr.independent_min_durations().iter().enumerate() {
        assert!(
            t_end >= m - 1e-12 * m.max(1.0),
            "case {case}: duration {t_end} < DoF {i} minimum {m}"
        );
    }
    for (i, (d, p)) in dofs.iter().zip(tr.profiles()).enumerate() {
        let what = format!("case {case} DoF {i}");
        let l = &d.limits;
        let brake = p.brake_duration();
        // The integrated end state (not the stored target) must match the target.
        let end = *p.boundary_states().last().unwrap();
        let f = d.target;
        assert!(
            (end.p - f.p).abs() <= END_TOL * (f.p - d.start.p).abs().max(1.0),
            "{what}: end position {} vs {}",
            end.p,
            f.p
        );
        assert!(
            (end.v - f.v).abs() <= END_TOL * (l.v_max - l.v_min).max(1.0),
            "{what}: end velocity"
        );
        assert!(
            (end.a - f.a).abs() <= END_TOL * (l.a_max - l.a_min).max(1.0),
            "{what}: end acceleration"
        );
        let d_i = p.duration();
        if matches!(tr.profiles().len(), 1) || d_i > 0.0 {
            assert!(
                (d_i - t_end).abs() <= 1e-9 * t_end.max(1.0) || d_i <= t_end,
                "{what}: profile {d_i} vs {t_end}"
            );
        }
        // Phase boundaries after the brake, and samples inside every phase. The velocity is
        // checked from the first moment it is inside: after a brake from a state whose velocity
        // band is too narrow for its acceleration it returns inside only during the first ramp.
        let mut v_inside = false;
        let ends = p.phase_ends();
        let mut t0 = 0.0;
        for (k, (&te, s)) in ends.iter().zip(p.boundary_states()).enumerate() {
            if t0 >= brake - 1e-12 {
                check_state(s, l, &format!("{what} boundary {k}"), &mut v_inside);
                for m in 1..SAMPLES {
                    let t = t0 + (te - t0) * m as f64 / SAMPLES as f64;
                    check_state(&p.state_at(t), l, &format!("{what} t={t}"), &mut v_inside);
                }
            }
            t0 = te;
        }
        if !ends.is_empty() && t0 >= brake {
            v_inside = true;
            check_state(
                &State1 { j: 0.0, ..end },
                l,
                &format!("{what} end"),
                &mut v_inside,
            );
        }
    }
}

#[test]
fn random_cases_keep_every_invariant() {
    let n = cases();
    let from = env_usize("PENDANT_OTG_FROM", 0);
    let mut rng = ChaCha8Rng::seed_from_u64(0x07_96);
    let mut failures = 0usize;
    let mut buf = vec![State1::default(); 8];
    for case in 0..n {
        let kind = match case % 4 {
            0 => Kind::Rest,
            3 => Kind::Brake,
            _ => Kind::Moving,
        };
        let ndof = 1 + (case % 7) % 6;
        let dofs: Vec<DofInput> = (0..ndof).map(|_| random_dof(&mut rng, kind)).collect();
        if case >= from {
            let tr = match plan(&dofs, Sync::Time) {
                Ok(t) => t,
                Err(e) => {
                    failures += 1;
                    eprintln!("case {case} ({kind:?}): {e} {dofs:?}");
                    continue;
                }
            };
            check_trajectory(&dofs, &tr, case);
            tr.state_at(0.5 * tr.duration(), &mut buf);
        }

        // Re-planning from an intermediate state of a time-optimal one-DoF profile (no brake)
        // leaves exactly the remaining time.
        let d = dofs[0];
        let one = match analyse1(d.start, d.target, d.limits) {
            Ok(one) => one,
            // Not planned above: a case without a plan draws nothing more.
            Err(_) if case < from => continue,
            Err(e) => panic!("case {case}: planned above, but alone: {e}"),
        };
        let prof = one.min_profile();
        if prof.brake_duration() == 0.0 && prof.duration() > 0.0 {
            let t = prof.duration() * rng.random_range(0.05..0.95);
            let s = prof.state_at(t);
            let again = analyse1(State1 { j: 0.0, ..s }, d.target, d.limits)
                .unwrap_or_else(|e| panic!("case {case}: replan from {s:?} at t={t}: {e} {d:?}"));
            let rest = again.min_duration();
            // Intermediate states are inside the limits by construction, so no brake is due.
            assert_eq!(
                again.min_profile().brake_duration(),
                0.0,
                "case {case}: brake at {s:?}"
            );
            assert!(
                (rest - (prof.duration() - t)).abs() <= REPLAN_TOL * prof.duration().max(1.0),
                "case {case}: replanned {rest} vs remaining {} ({d:?} at t={t})",
                prof.duration() - t
            );
        }
    }
    eprintln!("{n} cases, {failures} without a plan");
    assert_eq!(failures, 0);
}

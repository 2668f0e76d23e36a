//! Hand-derived cases of the trajectory generator with known answers, the many-DoF modes, the
//! prescribed-duration variants and every validation error.

use pendant::motion::otg::{
    DofInput, Input, Limits1, MAX_DURATION, OtgError, Reached, Sync, analyse1, plan, plan_cycles,
    plan_with_duration,
};
use pendant::motion::state::{Profile1, State1};

/// Agreement with a closed-form duration [s].
const EXACT: f64 = 1e-12;

fn st(p: f64, v: f64, a: f64) -> State1 {
    State1 { p, v, a, j: 0.0 }
}

fn dof(p0: f64, pf: f64, l: Limits1) -> DofInput {
    DofInput {
        start: st(p0, 0.0, 0.0),
        target: st(pf, 0.0, 0.0),
        limits: l,
    }
}

fn min_time(start: State1, target: State1, l: Limits1) -> f64 {
    analyse1(start, target, l).expect("plans").min_duration()
}

#[test]
fn rest_to_rest_unit_limits_takes_two_cube_roots_of_four() {
    // Four ramps of τ: each half covers j·τ³ (peak velocity 2^(-2/3) < 1, peak acceleration
    // 2^(-1/3) < 1), so 2τ³ = 1 and T = 4τ = 2·∛4.
    let l = Limits1::symmetric(1.0, 1.0, 1.0);
    let t = min_time(st(0.0, 0.0, 0.0), st(1.0, 0.0, 0.0), l);
    assert!((t - 2.0 * 4f64.cbrt()).abs() < EXACT);
    assert!((t - 3.1748021039).abs() < 1e-10);
    for sync in [Sync::Time, Sync::Phase, Sync::None] {
        let tr = plan(&[dof(0.0, 1.0, l)], sync).unwrap();
        assert!((tr.duration() - t).abs() < EXACT);
        assert_eq!(tr.profiles()[0].shape().reached, Reached::None);
    }
}

#[test]
fn long_moves_reach_the_limits() {
    // v = a = j = 1 over 10: each velocity change takes 2 s and 1 of distance, cruise 8 s.
    let l = Limits1::symmetric(1.0, 1.0, 1.0);
    assert!((min_time(st(0.0, 0.0, 0.0), st(10.0, 0.0, 0.0), l) - 12.0).abs() < EXACT);
    // v = 2: ramp 1 s, hold 1 s, ramp 1 s covers 3 in 3 s; cruise (10 − 6)/2 = 2 s.
    let l2 = Limits1::symmetric(2.0, 1.0, 1.0);
    let p = analyse1(st(0.0, 0.0, 0.0), st(10.0, 0.0, 0.0), l2).unwrap();
    assert!((p.min_duration() - 8.0).abs() < EXACT);
    assert_eq!(p.min_profile().shape().reached, Reached::Acc0Acc1Vel);
}

#[test]
fn asymmetric_velocity_limit_sets_the_backward_move() {
    // 0 → −1 with v_min = −0.5, a = j = 1: each velocity change to 0.5 peaks at √0.5 (< 1),
    // takes 2√0.5 s and covers j·τ³ = √0.5³; cruise (1 − √0.5)/0.5: total 2 + √2.
    let l = Limits1 {
        v_min: -0.5,
        ..Limits1::symmetric(1.0, 1.0, 1.0)
    };
    let t = min_time(st(0.0, 0.0, 0.0), st(-1.0, 0.0, 0.0), l);
    assert!((t - (2.0 + 2f64.sqrt())).abs() < EXACT, "{t}");
    // Forward, the symmetric side is unchanged.
    assert!((min_time(st(0.0, 0.0, 0.0), st(1.0, 0.0, 0.0), l) - 2.0 * 4f64.cbrt()).abs() < EXACT);
}

#[test]
fn cruising_state_and_target_state() {
    let l = Limits1::symmetric(1.0, 1.0, 1.0);
    // Already cruising at the limit towards a target cruising at the limit: Δp / v.
    assert!((min_time(st(0.0, 1.0, 0.0), st(5.0, 1.0, 0.0), l) - 5.0).abs() < EXACT);
    // At the target: no time at all.
    assert_eq!(min_time(st(2.0, 0.0, 0.0), st(2.0, 0.0, 0.0), l), 0.0);
}

#[test]
fn brake_from_beyond_the_velocity_limit_is_counted() {
    // v0 = 2 > v_max = 1 (a = j = 1): jerk −1 for 1 s (a = −1, v = 1.5, p = 11/6), then a = −1
    // for 0.5 s (v = 1, p += 5/8). From (1, −1) one ramp of 1 s reaches (0.5, 0) and covers 2/3:
    // the target 25/8 is reached after 2.5 s, 1.5 s of them braking.
    let l = Limits1::symmetric(1.0, 1.0, 1.0);
    let p = analyse1(st(0.0, 2.0, 0.0), st(25.0 / 8.0, 0.5, 0.0), l).unwrap();
    assert!(
        (p.min_duration() - 2.5).abs() < 1e-9,
        "{}",
        p.min_duration()
    );
    let prof = p.min_profile();
    assert!((prof.brake_duration() - 1.5).abs() < EXACT);
    let b = prof.state_at(1.5);
    assert!((b.v - 1.0).abs() < EXACT && (b.a + 1.0).abs() < EXACT);
}

#[test]
fn time_sync_slows_the_short_dof_to_the_long_one() {
    let l = Limits1::symmetric(1.0, 1.0, 1.0);
    let tr = plan(&[dof(0.0, 1.0, l), dof(0.0, 0.1, l)], Sync::Time).unwrap();
    let t = 2.0 * 4f64.cbrt();
    assert!((tr.duration() - t).abs() < EXACT);
    assert_eq!(tr.limiting_dof(), 0);
    assert!(tr.independent_min_durations()[1] < t);
    let p1 = &tr.profiles()[1];
    assert!((p1.duration() - t).abs() < 1e-12 * t);
    let end = p1.boundary_states().last().unwrap();
    assert!((end.p - 0.1).abs() < 1e-12 && end.v.abs() < 1e-12 && end.a.abs() < 1e-12);
    let mut out = [State1::default(); 2];
    tr.state_at(t, &mut out);
    assert_eq!((out[0].p, out[1].p), (1.0, 0.1));
    // After the end the final state is held.
    tr.state_at(t + 1.0, &mut out);
    assert_eq!((out[0].p, out[0].v, out[1].p), (1.0, 0.0, 0.1));
}

#[test]
fn phase_sync_keeps_a_straight_line() {
    let lims = [
        Limits1::symmetric(1.0, 2.0, 5.0),
        Limits1::symmetric(0.5, 1.0, 3.0),
        Limits1::symmetric(2.0, 0.7, 9.0),
    ];
    let d = [1.0, 2.0, -0.5];
    let dofs: Vec<DofInput> = (0..3)
        .map(|i| dof(0.3 * i as f64, 0.3 * i as f64 + d[i], lims[i]))
        .collect();
    let phase = plan(&dofs, Sync::Phase).unwrap();
    let time = plan(&dofs, Sync::Time).unwrap();
    assert!(phase.duration() >= time.duration() - 1e-12);
    let mut out = [State1::default(); 3];
    for k in 1..50 {
        let t = phase.duration() * k as f64 / 50.0;
        phase.state_at(t, &mut out);
        let s0 = (out[0].p - dofs[0].start.p) / d[0];
        for i in 1..3 {
            let si = (out[i].p - dofs[i].start.p) / d[i];
            assert!((si - s0).abs() < 1e-12, "t = {t}: {si} vs {s0}");
        }
    }
    // Not collinear (a DoF is moving at the start): falls back to time synchronisation.
    let mut moving = dofs.clone();
    moving[1].start.v = 0.2;
    let p = plan(&moving, Sync::Phase).unwrap();
    let t = plan(&moving, Sync::Time).unwrap();
    assert_eq!(p.duration(), t.duration());
}

#[test]
fn no_sync_lets_every_dof_finish_on_its_own() {
    let l = Limits1::symmetric(1.0, 1.0, 1.0);
    let tr = plan(&[dof(0.0, 0.1, l), dof(0.0, 1.0, l)], Sync::None).unwrap();
    assert_eq!(tr.limiting_dof(), 1);
    assert_eq!(
        tr.profiles()[0].duration(),
        tr.independent_min_durations()[0]
    );
    assert_eq!(tr.duration(), tr.independent_min_durations()[1]);
}

#[test]
fn prescribed_duration_and_whole_cycles() {
    let l = Limits1::symmetric(1.0, 1.0, 1.0);
    let dofs = [dof(0.0, 1.0, l), dof(0.0, -0.3, l)];
    let tr = plan_with_duration(&dofs, 5.0).unwrap();
    assert_eq!(tr.duration(), 5.0);
    for (d, p) in dofs.iter().zip(tr.profiles()) {
        assert!((p.duration() - 5.0).abs() < 1e-12);
        let e = p.boundary_states().last().unwrap();
        assert!((e.p - d.target.p).abs() < 1e-12);
    }
    assert!(matches!(
        plan_with_duration(&dofs, 2.0),
        Err(OtgError::TooShort { dof: 0, .. })
    ));
    assert!(matches!(
        plan_with_duration(&dofs, 2.0 * MAX_DURATION),
        Err(OtgError::TooLong { .. })
    ));
    assert!(matches!(
        plan_with_duration(&dofs, f64::NAN),
        Err(OtgError::BadDuration(_))
    ));

    // 4 ms cycles: the first whole cycle count at or after 2·∛4 s is 794 (3.176 s).
    let dt = 0.004;
    let tr = plan_cycles(&dofs, dt).unwrap();
    assert_eq!(tr.duration(), 794.0 * dt);
    let mut out = [State1::default(); 2];
    tr.state_at(794.0 * dt, &mut out);
    assert_eq!((out[0].p, out[1].p), (1.0, -0.3));
    let e = *tr.profiles()[0].boundary_states().last().unwrap();
    assert!((e.p - 1.0).abs() < 1e-12 && e.v.abs() < 1e-12);
}

/// Two DoFs from seeded random comparisons with Ruckig (`compare_ruckig.py --kind brake
/// --seed 5`, cases 2551 and 1225) that must be stretched from a few seconds to thousands:
/// Ruckig meets 4923.499… s and 5882.342… s. The first starts beyond its acceleration limit
/// (a brake first). Over such a cruise, round-off left in the acceleration entering it
/// (1e-16) would move the end by ½·a·t² ≈ 1e-9, enough to reject every profile.
#[test]
fn long_stretches_are_met_exactly() {
    let cases = [
        (
            st(-4.17805944980622, 0.22748644988039063, -4.252309577285056),
            st(
                -3.980419238222843,
                -0.4494187438222131,
                -0.26836017939450113,
            ),
            Limits1::symmetric(3.00982266672198, 3.5098697985464145, 3.5022885605790317),
            4923.4991948643465,
        ),
        (
            st(1.4860090932889225, 0.04498985603795729, 1.46463633920837),
            st(1.1478453057770537, 0.40524589903589403, -3.9150125519182364),
            Limits1::symmetric(2.9161449467869427, 4.5934482926406766, 4.841059743302495),
            5882.3427205530825,
        ),
    ];
    for (k, &(start, target, limits, t)) in cases.iter().enumerate() {
        let d = DofInput {
            start,
            target,
            limits,
        };
        let tr = plan_with_duration(&[d], t).unwrap_or_else(|e| panic!("case {k}: {e}"));
        let p = &tr.profiles()[0];
        assert!((p.duration() - t).abs() <= 1e-12 * t, "case {k}");
        let e = *p.boundary_states().last().unwrap();
        let scale = (target.p - start.p).abs().max(1.0);
        assert!((e.p - target.p).abs() <= 1e-8 * scale, "case {k}: {e:?}");
        assert!(
            (e.v - target.v).abs() <= 1e-8 * 2.0 * limits.v_max,
            "case {k}: {e:?}"
        );
        assert!(
            (e.a - target.a).abs() <= 1e-8 * 2.0 * limits.a_max,
            "case {k}: {e:?}"
        );
        for s in p.boundary_states() {
            assert!(s.j.abs() <= limits.j_max * (1.0 + 1e-9), "case {k}: {s:?}");
        }
        // Inside the limits after any brake (the brake itself starts outside).
        let b = p.brake_duration();
        for (s, &end) in p.boundary_states().iter().skip(1).zip(p.phase_ends()) {
            if end > b {
                assert!(s.v.abs() <= limits.v_max * (1.0 + 1e-9), "case {k}: {s:?}");
                assert!(s.a.abs() <= limits.a_max * (1.0 + 1e-9), "case {k}: {s:?}");
            }
        }
        let mut out = [State1::default()];
        tr.state_at(p.duration(), &mut out);
        assert_eq!(
            (out[0].p, out[0].v, out[0].a),
            (target.p, target.v, target.a)
        );
    }
}

/// A start on the velocity limit with a tiny a_max and a huge a_min, found by a review: its
/// one profile (5797 s, braking then a hold at a_min) lies between two of the sampled search's
/// samples where the closed form finds nothing, so the plan failed with `NoProfile` until the
/// dense grid was asked before giving up.
#[test]
fn a_profile_only_the_dense_grid_sees_is_found() {
    let start = st(-802.5033953092815, 0.3625646569822027, 0.0);
    let target = st(
        -802.4627005850641,
        0.35545846852549845,
        1.226637106938204e-4,
    );
    let limits = Limits1 {
        v_max: 0.3625646569822027,
        v_min: -0.6917090609214047,
        a_max: 1.226637106938204e-4,
        a_min: -24.027397902077436,
        j_max: 1.1134414598703581,
    };
    let d = DofInput {
        start,
        target,
        limits,
    };
    let tr = plan(&[d], Sync::Time).expect("a profile exists");
    assert!((tr.duration() - 5797.17).abs() < 0.01, "{}", tr.duration());
    let p = &tr.profiles()[0];
    let e = *p.boundary_states().last().unwrap();
    let scale = (target.p - start.p).abs().max(1.0);
    assert!((e.p - target.p).abs() <= 1e-8 * scale, "{e:?}");
    assert!(
        (e.v - target.v).abs() <= 1e-8 * (limits.v_max - limits.v_min),
        "{e:?}"
    );
    assert!(
        (e.a - target.a).abs() <= 1e-8 * (limits.a_max - limits.a_min),
        "{e:?}"
    );
    let tol_v = 1e-9 * (limits.v_max - limits.v_min);
    let tol_a = 1e-9 * (limits.a_max - limits.a_min);
    for s in p.boundary_states() {
        assert!(
            s.v <= limits.v_max + tol_v && s.v >= limits.v_min - tol_v,
            "{s:?}"
        );
        assert!(
            s.a <= limits.a_max + tol_a && s.a >= limits.a_min - tol_a,
            "{s:?}"
        );
        assert!(s.j.abs() <= limits.j_max * (1.0 + 1e-9), "{s:?}");
    }
}

#[test]
fn samples_are_exact_at_phase_boundaries() {
    let l = Limits1::symmetric(2.0, 1.0, 1.0);
    let p = analyse1(st(0.0, 0.3, -0.2), st(7.0, 0.5, 0.1), l)
        .unwrap()
        .min_profile();
    let n = p.phase_count();
    for (k, &t) in p.phase_ends().iter().enumerate() {
        // Inner boundaries give the integrated boundary state; the end gives the exact target.
        let want = if k + 1 == n {
            p.target()
        } else {
            p.boundary_states()[k + 1]
        };
        let got = p.state_at(t);
        assert_eq!(
            (got.p, got.v, got.a),
            (want.p, want.v, want.a),
            "boundary {k}"
        );
    }
    let generic = |x: &dyn Profile1| x.duration();
    assert_eq!(generic(&p), *p.phase_ends().last().unwrap());
}

#[test]
fn sixteen_dofs_and_determinism() {
    let dofs: Vec<DofInput> = (0..16)
        .map(|i| {
            let f = i as f64;
            DofInput {
                start: st(0.1 * f, 0.05 * f - 0.4, 0.02 * f - 0.1),
                target: st(1.0 - 0.2 * f, 0.0, 0.0),
                limits: Limits1::symmetric(1.0 + 0.1 * f, 1.0 + 0.05 * f, 2.0 + f),
            }
        })
        .collect();
    let a = plan(&dofs, Sync::Time).unwrap();
    let b = plan(&dofs, Sync::Time).unwrap();
    assert_eq!(a.profiles(), b.profiles());
    assert_eq!(a.dofs(), 16);
}

fn input() -> Input {
    Input {
        current_position: vec![0.0, 0.0],
        current_velocity: vec![0.0, 0.0],
        current_acceleration: vec![0.0, 0.0],
        target_position: vec![1.0, 1.0],
        target_velocity: vec![0.0, 0.0],
        target_acceleration: vec![0.0, 0.0],
        max_velocity: vec![1.0, 1.0],
        max_acceleration: vec![1.0, 1.0],
        max_jerk: vec![1.0, 1.0],
        min_velocity: None,
        min_acceleration: None,
    }
}

#[test]
fn bad_input_is_an_error_naming_the_dof_and_field() {
    assert!(input().dofs().is_ok());
    let check = |f: &dyn Fn(&mut Input), want: &str| {
        let mut i = input();
        f(&mut i);
        let e = i.dofs().expect_err(want).to_string();
        assert!(e.contains(want), "{e:?} should mention {want:?}");
    };
    check(&|i| i.max_jerk[1] = f64::NAN, "DoF 1: max_jerk is NaN");
    check(
        &|i| i.max_velocity[0] = 0.0,
        "DoF 0: max_velocity is 0, must be finite and positive",
    );
    check(&|i| i.max_acceleration[1] = -2.0, "DoF 1: max_acceleration");
    check(
        &|i| i.min_velocity = Some(vec![-1.0, 0.5]),
        "DoF 1: min_velocity is 0.5, must be finite and negative",
    );
    check(
        &|i| i.target_position[0] = f64::INFINITY,
        "DoF 0: target_position is inf",
    );
    check(
        &|i| i.current_velocity[1] = f64::NAN,
        "DoF 1: current_velocity is NaN",
    );
    check(
        &|i| i.target_velocity[1] = 1.5,
        "DoF 1: target_velocity is 1.5, beyond its limit 1",
    );
    check(
        &|i| i.target_acceleration[0] = -3.0,
        "DoF 0: target_acceleration is -3, beyond its limit -1",
    );
    check(
        &|i| i.max_jerk.pop().map(|_| ()).unwrap(),
        "max_jerk has 1 entries, expected 2",
    );
    check(&|i| i.current_position.clear(), "no degrees of freedom");
    // A duration beyond the maximum: 1e5 at 1 [·/s].
    let l = Limits1::symmetric(1.0, 1.0, 1.0);
    assert!(matches!(
        plan(&[dof(0.0, 1e5, l)], Sync::Time),
        Err(OtgError::TooLong { dof: 0, .. })
    ));
    // Checked before computing through the DofInput path too.
    let bad = DofInput {
        limits: Limits1 { j_max: -1.0, ..l },
        ..dof(0.0, 1.0, l)
    };
    assert!(matches!(
        plan(&[dof(0.0, 1.0, l), bad], Sync::Time),
        Err(OtgError::BadLimit {
            dof: 1,
            field: "max_jerk",
            ..
        })
    ));
}

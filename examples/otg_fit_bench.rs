//! Calculation time of fitting 6 DoFs to a prescribed duration (the time-synchronised
//! duration of seeded random cases, as `otg_bench` draws them): `DofPlan::profile_for` on
//! every DoF, the analyses done beforehand and not timed.
//!
//! `cargo run --release --example otg_fit_bench [-- cases]`

use pendant::motion::otg::{DofInput, DofPlan, Limits1, Sync, analyse1, plan};
use pendant::motion::state::State1;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// Timed repetitions per case; the case's figure is their median.
const REPEATS: usize = 21;

fn case(rng: &mut ChaCha8Rng, moving: bool) -> Vec<DofInput> {
    (0..6)
        .map(|_| {
            let (v, a, j) = (
                rng.random_range(0.2..5.0),
                rng.random_range(0.2..5.0),
                rng.random_range(0.2..20.0),
            );
            let l = Limits1::symmetric(v, a, j);
            let cap = (1.8 * j * v).sqrt();
            let (mut s, mut f) = (State1::default(), State1::default());
            s.p = rng.random_range(-5.0..5.0);
            f.p = rng.random_range(-5.0..5.0);
            if moving {
                s.a = rng.random_range(-0.9 * a..0.9 * a).clamp(-cap, cap);
                let m = s.a * s.a / (2.0 * j);
                s.v = rng.random_range(-0.9 * v..0.9 * v).clamp(-v + m, v - m);
                f.a = rng.random_range(-0.9 * a..0.9 * a).clamp(-cap, cap);
                let m = f.a * f.a / (2.0 * j);
                f.v = rng.random_range(-0.9 * v..0.9 * v).clamp(-v + m, v - m);
            }
            DofInput {
                start: s,
                target: f,
                limits: l,
            }
        })
        .collect()
}

fn median_us(mut f: impl FnMut()) -> f64 {
    let mut t = [0.0; REPEATS];
    for x in t.iter_mut() {
        let t0 = Instant::now();
        f();
        *x = t0.elapsed().as_secs_f64() * 1e6;
    }
    t.sort_by(f64::total_cmp);
    t[REPEATS / 2]
}

fn report(name: &str, mut v: Vec<f64>) {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    println!(
        "{name:<28} median {:8.3} µs   p99 {:8.3} µs   ({} cases)",
        q(0.5),
        q(0.99),
        v.len()
    );
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    for moving in [false, true] {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut fits = Vec::new();
        for _ in 0..n {
            let c = case(&mut rng, moving);
            let Ok(tr) = plan(&c, Sync::Time) else {
                continue;
            };
            let t = tr.duration();
            let plans: Vec<DofPlan> = c
                .iter()
                .filter_map(|d| analyse1(d.start, d.target, d.limits).ok())
                .collect();
            fits.push(median_us(|| {
                for p in &plans {
                    std::hint::black_box(p.profile_for(std::hint::black_box(t)));
                }
            }));
        }
        let kind = if moving { "moving" } else { "rest" };
        report(&format!("6-DoF {kind}: 6 fits"), fits);
    }
}

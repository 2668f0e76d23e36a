//! The seeded random 6-DoF cases the OTG benchmarks share (`otg_bench`, `otg_fit_bench`,
//! `otg_analyse`: the same seed gives the same cases in each), and their timing helpers.
// Each example uses its own part of this module.
#![allow(dead_code)]

use pendant::motion::otg::{DofInput, Limits1};
use pendant::motion::state::State1;
use rand::RngExt;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// Timed repetitions per case; the case's figure is their median.
const REPEATS: usize = 21;
/// The seed every benchmark draws its cases from.
const SEED: u64 = 7;
/// Cases drawn when the command line does not say.
const DEFAULT_CASES: usize = 2000;

/// The case generator's random source, seeded as every benchmark seeds it.
pub(crate) fn seeded() -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(SEED)
}

/// The number of cases: the first command-line argument, else [`DEFAULT_CASES`].
pub(crate) fn cases_arg() -> usize {
    std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(DEFAULT_CASES)
}

pub(crate) fn case(rng: &mut ChaCha8Rng, moving: bool) -> Vec<DofInput> {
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

pub(crate) fn median_us(mut f: impl FnMut()) -> f64 {
    let mut t = [0.0; REPEATS];
    for x in t.iter_mut() {
        let t0 = Instant::now();
        f();
        *x = t0.elapsed().as_secs_f64() * 1e6;
    }
    t.sort_by(f64::total_cmp);
    t[REPEATS / 2]
}

pub(crate) fn report(name: &str, mut v: Vec<f64>) {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    println!(
        "{name:<28} median {:8.2} µs   p99 {:8.2} µs   ({} cases)",
        q(0.5),
        q(0.99),
        v.len()
    );
}

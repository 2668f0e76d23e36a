//! Calculation time of the one-DoF analyses alone (`analyse1`) on the seeded random 6-DoF cases
//! of `otg_bench`, at rest or moving: a loop to profile (`perf record`) and a quick figure.
//!
//! `cargo run --release --example otg_analyse [-- rest|moving [cases [rounds]]]`

use pendant::motion::otg::{Limits1, analyse1};
use pendant::motion::state::State1;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// The DoFs of one case, drawn as `otg_bench` draws them (same seed, same order).
fn case(rng: &mut ChaCha8Rng, moving: bool) -> Vec<(State1, State1, Limits1)> {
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
            (s, f, l)
        })
        .collect()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let moving = args.next().is_some_and(|s| s == "moving");
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(2000);
    let rounds: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(50);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let cases: Vec<_> = (0..n).map(|_| case(&mut rng, moving)).collect();
    let mut per_round = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        let t0 = Instant::now();
        for c in &cases {
            for &(s, f, l) in c {
                std::hint::black_box(analyse1(s, f, l).ok());
            }
        }
        per_round.push(t0.elapsed().as_secs_f64() * 1e6 / n as f64);
    }
    per_round.sort_by(f64::total_cmp);
    println!(
        "{}: 6 analyses, mean over cases, median of {rounds} rounds: {:.2} µs",
        if moving { "moving" } else { "rest" },
        per_round[rounds / 2]
    );
}

//! Calculation time of the one-DoF analyses alone (`analyse1`) on the seeded random 6-DoF cases
//! of `otg_bench`, at rest or moving: a loop to profile (`perf record`) and a quick figure.
//!
//! `cargo run --release --example otg_analyse [-- rest|moving [cases [rounds]]]`

#[path = "otg_common/cases.rs"]
mod cases;
use cases::{case, seeded};

use pendant::motion::otg::analyse1;
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let moving = args.next().is_some_and(|s| s == "moving");
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(2000);
    let rounds: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(50);
    let mut rng = seeded();
    let cases: Vec<_> = (0..n).map(|_| case(&mut rng, moving)).collect();
    let mut per_round = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        let t0 = Instant::now();
        for c in &cases {
            for d in c {
                std::hint::black_box(analyse1(d.start, d.target, d.limits).ok());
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

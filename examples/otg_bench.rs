//! Calculation time of the trajectory generator on seeded random 6-DoF cases, split into the
//! one-DoF analysis (all extremal profiles) and the full time-synchronised plan.
//!
//! `cargo run --release --example otg_bench [-- cases]`

#[path = "otg_common/cases.rs"]
mod cases;
use cases::{case, cases_arg, median_us, report, seeded};

use pendant::motion::otg::{DofInput, Sync, analyse1, plan};

fn main() {
    let n = cases_arg();
    for moving in [false, true] {
        let mut rng = seeded();
        let cases: Vec<Vec<DofInput>> = (0..n).map(|_| case(&mut rng, moving)).collect();
        let (mut one, mut all) = (Vec::new(), Vec::new());
        for c in &cases {
            one.push(median_us(|| {
                for d in c {
                    std::hint::black_box(analyse1(d.start, d.target, d.limits).ok());
                }
            }));
            all.push(median_us(|| {
                std::hint::black_box(plan(std::hint::black_box(c), Sync::Time).ok());
            }));
        }
        let kind = if moving { "moving" } else { "rest" };
        report(&format!("6-DoF {kind}: 6 analyses"), one);
        report(&format!("6-DoF {kind}: plan (time sync)"), all);
    }
}

//! Calculation time of fitting 6 DoFs to a prescribed duration (the time-synchronised
//! duration of seeded random cases, as `otg_bench` draws them): `DofPlan::profile_for` on
//! every DoF, the analyses done beforehand and not timed.
//!
//! `cargo run --release --example otg_fit_bench [-- cases]`

#[path = "otg_common/cases.rs"]
mod cases;
use cases::{case, cases_arg, median_us, report, seeded};

use pendant::motion::otg::{DofPlan, Sync, analyse1, plan};

fn main() {
    let n = cases_arg();
    for moving in [false, true] {
        let mut rng = seeded();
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

//! Bit-exact fingerprint of the trajectory generator on a case file, for checking that a
//! speed-up changes no output: per case, every DoF's extremal durations and blocked intervals,
//! and the time-synchronised profiles' phase ends, jerks and boundary states, as f64 bit
//! patterns.
//!
//! `cargo run --release --example otg_fingerprint < cases.jsonl > fingerprint.txt`

use pendant::motion::otg::{Input, Sync, analyse1, plan};
use serde_json::Value;
use std::fmt::Write as _;
use std::io::{BufRead, Write};

fn numbers(obj: &serde_json::Map<String, Value>, field: &str) -> Option<Vec<f64>> {
    let arr = obj.get(field)?.as_array()?;
    arr.iter()
        .map(|x| match x {
            Value::Number(n) => n.as_f64(),
            Value::String(s) => s.parse().ok(),
            _ => None,
        })
        .collect()
}

fn bits(out: &mut String, x: f64) {
    let _ = write!(out, "{:016x} ", x.to_bits());
}

fn main() {
    let mut out = String::new();
    for line in std::io::stdin().lock().lines() {
        let Ok(line) = line else { break };
        let Ok(Value::Object(obj)) = serde_json::from_str::<Value>(&line) else {
            out.push_str("unparsed\n");
            continue;
        };
        let f = |k: &str| numbers(&obj, k).unwrap_or_default();
        let input = Input {
            current_position: f("current_position"),
            current_velocity: f("current_velocity"),
            current_acceleration: f("current_acceleration"),
            target_position: f("target_position"),
            target_velocity: f("target_velocity"),
            target_acceleration: f("target_acceleration"),
            max_velocity: f("max_velocity"),
            max_acceleration: f("max_acceleration"),
            max_jerk: f("max_jerk"),
            min_velocity: numbers(&obj, "min_velocity"),
            min_acceleration: numbers(&obj, "min_acceleration"),
        };
        let dofs = match input.dofs() {
            Ok(d) => d,
            Err(e) => {
                let _ = writeln!(out, "error {e}");
                continue;
            }
        };
        for d in &dofs {
            match analyse1(d.start, d.target, d.limits) {
                Ok(p) => {
                    out.push_str("ext ");
                    for t in p.extremal_durations() {
                        bits(&mut out, t);
                    }
                    out.push_str("blk ");
                    for b in p.blocked() {
                        let _ = write!(out, "{b:?} ");
                    }
                    out.push('\n');
                }
                Err(e) => {
                    let _ = writeln!(out, "dof error {e}");
                }
            }
        }
        match plan(&dofs, Sync::Time) {
            Ok(tr) => {
                bits(&mut out, tr.duration());
                let _ = writeln!(out, "lim {}", tr.limiting_dof());
                for p in tr.profiles() {
                    let _ = write!(out, "{:?} ", p.shape());
                    for &t in p.phase_ends() {
                        bits(&mut out, t);
                    }
                    for &j in p.phase_jerks() {
                        bits(&mut out, j);
                    }
                    for s in p.boundary_states() {
                        for x in [s.p, s.v, s.a, s.j] {
                            bits(&mut out, x);
                        }
                    }
                    out.push('\n');
                }
            }
            Err(e) => {
                let _ = writeln!(out, "plan error {e}");
            }
        }
    }
    let _ = std::io::stdout().lock().write_all(out.as_bytes());
}

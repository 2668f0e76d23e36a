//! Throughput and memory of the executor: a 6-axis program dominated by LIN and CIRC, repeated
//! by a FOR loop for 1 minute and for 1 hour of robot time, run with CSV output to a file (the
//! path `pendant run -o` takes: atomic file, buffered writer). Prints setpoints per second of
//! wall time (planning, IK every cycle and formatting included) and the peak resident set
//! (VmHWM from /proc/self/status) after each run: equal peaks mean constant memory.
//!
//! `cargo run --release --example run_bench [-- ROBOT]` (default kr6_r900).

use pendant::exec::cycle::Cycle;
use pendant::exec::joint::ProfileKind;
use pendant::exec::run::{RunOptions, run};
use pendant::exec::setpoint::Setpoint;
use pendant::exec::timeline::SetpointSink;
use pendant::lang::inputs::Inputs;
use pendant::sink::atomic::AtomicFile;
use pendant::sink::setpoints::{Format, SetpointWriter};
use std::io;
use std::time::Instant;

/// Robot-time targets [s]: one minute, one hour.
const TARGETS: [f64; 2] = [60.0, 3600.0];

/// The loop body: two lines and two arcs around a rounded rectangle in the tool-down workspace
/// common to the 6-axis models, with a speed change each round.
fn program(rounds: u64) -> String {
    format!(
        "DEF bench()
  DECL INT i
  PTP {{X 430, Y -80, Z 330, A 0, B 100, C 0}}
  FOR i = 1 TO {rounds}
    $VEL.CP = 0.25
    CIRC {{X 450, Y 0, Z 330, A 0, B 100, C 0}}, {{X 430, Y 80, Z 330, A 0, B 100, C 0}}
    LIN {{X 330, Y 80, Z 330, A 0, B 100, C 0}}
    $VEL.CP = 0.2
    CIRC {{X 310, Y 0, Z 330, A 0, B 100, C 0}}, {{X 330, Y -80, Z 330, A 0, B 100, C 0}}
    LIN {{X 430, Y -80, Z 330, A 0, B 100, C 0}} v300
  ENDFOR
END
"
    )
}

struct Sink(SetpointWriter<AtomicFile>);

impl SetpointSink for Sink {
    fn put(&mut self, sp: &Setpoint) -> io::Result<()> {
        self.0.write(sp)
    }
}

/// Peak resident set size [kB] so far.
fn vm_hwm_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1).map(|x| x.parse().unwrap_or(0)))
        })
        .unwrap_or(0)
}

/// Runs `rounds` rounds into a CSV file; returns (robot time [s], setpoints, wall [s], bytes).
fn bench(robot: &pendant::kinematics::Robot, rounds: u64) -> (f64, u64, f64, u64) {
    let text = program(rounds);
    let loaded = pendant::lang::load(text.as_bytes());
    assert!(!loaded.has_errors(), "{:?}", loaded.diags);
    let cycle = Cycle::parse("0.004").unwrap();
    let opts = RunOptions {
        cycle,
        profile: ProfileKind::Scurve,
        max_time: pendant::exec::run::DEFAULT_MAX_TIME,
        start: None,
        exact_stops: false,
    };
    let path = std::env::temp_dir().join(format!("pendant_run_bench_{}.csv", std::process::id()));
    let prismatic: Vec<bool> = (0..robot.dof()).map(|i| !robot.is_revolute(i)).collect();
    let t0 = Instant::now();
    let file = AtomicFile::create(&path).expect("temp file");
    let mut sink = Sink(SetpointWriter::new(file, Format::Csv, cycle, &prismatic).unwrap());
    let (report, res) = run(&loaded, robot, &Inputs::none(), &opts, &mut sink);
    res.expect("the benchmark program runs");
    sink.0.finish().and_then(AtomicFile::commit).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    let bytes = std::fs::metadata(&path).map_or(0, |m| m.len());
    let _ = std::fs::remove_file(&path);
    (report.duration, report.setpoints, wall, bytes)
}

/// The ceiling set by the output alone: `n` setpoints of a moving 6-axis arm through the CSV
/// writer into a file, no planning or IK. Returns setpoints per second.
fn writer_only(n: u64) -> f64 {
    let cycle = Cycle::parse("0.004").unwrap();
    let path = std::env::temp_dir().join(format!("pendant_run_bench_w_{}.csv", std::process::id()));
    let t0 = Instant::now();
    let file = AtomicFile::create(&path).expect("temp file");
    let mut w = SetpointWriter::new(file, Format::Csv, cycle, &[false; 6]).unwrap();
    let mut sp = Setpoint::new(6);
    for k in 0..n {
        // Values that change every row, as real setpoints do (full-length numbers).
        let x = k as f64 * 1.234_567_891e-3;
        sp.k = k;
        for j in 0..6 {
            sp.q[j] = (x + j as f64).sin();
            sp.qd[j] = (x * 0.7 + j as f64).cos();
            sp.qdd[j] = (x * 1.3 - j as f64).sin() * 10.0;
        }
        sp.tcp.translation.vector.x = 0.4 + 0.1 * x.sin();
        sp.v = 0.25 * x.cos().abs();
        w.write(&sp).unwrap();
    }
    w.finish().and_then(AtomicFile::commit).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    let _ = std::fs::remove_file(&path);
    n as f64 / wall
}

fn main() {
    let name = std::env::args().nth(1).unwrap_or_else(|| "kr6_r900".into());
    let robot = pendant::kinematics::builtin::load(&name).expect("robot");
    // One round's robot time, to size the loop.
    let (one, ..) = bench(&robot, 1);
    println!("robot {name}, cycle 0.004 s, one round {one:.3} s of robot time");
    println!(
        "CSV writer alone (no planning, no IK): {:.0} setpoints/s",
        writer_only(1_000_000)
    );
    for target in TARGETS {
        let rounds = (target / one).ceil() as u64;
        let (dur, n, wall, bytes) = bench(&robot, rounds);
        println!(
            "{:>6.0} s robot time ({rounds} rounds): {n} setpoints in {wall:.3} s = {:.0} setpoints/s, {:.1} MB CSV, peak RSS {} kB",
            dur,
            n as f64 / wall,
            bytes as f64 / 1e6,
            vm_hwm_kb()
        );
    }
}

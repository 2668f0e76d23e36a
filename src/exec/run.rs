//! The run: steps the interpreter, plans each command into a segment, places the segments on
//! the timeline (which streams the setpoints), and keeps the report.
//!
//! Every motion ends in an exact stop (approximation is not done yet, and says so), so the
//! robot's actual state is known whenever the interpreter asks for it.

use crate::exec::cart::{CartError, CartRequest, CartSegment, CartSpeeds, OriMode};
use crate::exec::cycle::Cycle;
use crate::exec::joint::{AxisLimits, JointPlan, ProfileKind};
use crate::exec::robot_env::{RobotKin, RunEnv, solve_target};
use crate::exec::segments::{Hold, PtpSegment};
use crate::exec::setpoint::MotionKind;
use crate::exec::timeline::{SetpointSink, Timeline};
use crate::geom::Frame;
use crate::kinematics::Robot;
use crate::lang::Loaded;
use crate::lang::command::{Command, MotionCmd, MoveKind, OriType, Target};
use crate::lang::inputs::Inputs;
use crate::lang::interp::Interp;
use crate::motion::path::{self, CartesianPath};
use crate::sink::report::{ErrorEntry, Event, EventKind, MotionEntry, Report, Warning};
use std::io;

/// A speed share at or above this prints as 100 %, so the slow-down is named by the
/// acceleration instead [1].
const SHARE_SHOWN_AS_FULL: f64 = 0.99995;

/// Default robot-time budget [s]: 24 h.
pub const DEFAULT_MAX_TIME: f64 = 86_400.0;

/// Options of a run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Interpolation cycle.
    pub cycle: Cycle,
    /// Profile for PTP motions and the path parameter.
    pub profile: ProfileKind,
    /// Robot-time budget [s].
    pub max_time: f64,
    /// Start joints (SI) instead of the first PTP target.
    pub start: Option<Vec<f64>>,
}

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The program was rejected (run-time, kinematics or motion error) at a line.
    #[error("{}:{}: {message}", .at.0, .at.1)]
    Rejected {
        /// Line and column (1-based).
        at: (u32, u32),
        /// Stable code.
        code: &'static str,
        /// What went wrong and how to fix it.
        message: String,
    },
    /// Writing the setpoints failed.
    #[error("writing setpoints failed: {0}")]
    Io(#[from] io::Error),
}

fn reject(line: u32, col: u32, code: &'static str, message: impl Into<String>) -> RunError {
    RunError::Rejected {
        at: (line, col),
        code,
        message: message.into(),
    }
}

/// Runs a checked program on `robot`, streaming setpoints into `sink`. The report is returned
/// in both cases; on failure it carries the error entry.
pub fn run(
    loaded: &Loaded,
    robot: &Robot,
    inputs: &Inputs,
    opts: &RunOptions,
    sink: &mut dyn SetpointSink,
) -> (Report, Result<(), RunError>) {
    let mut r = Runner::new(robot, opts);
    let res = r.go(loaded, inputs, sink);
    let mut report = r.report;
    report.duration = r.timeline.now();
    report.setpoints = r.timeline.emitted();
    if let Err(RunError::Rejected { at, message, .. }) = &res {
        report.error = Some(ErrorEntry {
            line: at.0,
            col: at.1,
            message: message.clone(),
        });
    }
    (report, res)
}

struct Runner<'r> {
    robot: &'r Robot,
    opts: &'r RunOptions,
    timeline: Timeline,
    report: Report,
    /// Joints at the current exact stop (None before the start pose is known).
    q: Option<Vec<f64>>,
    /// Line, column and tool of the last motion, for the final resting setpoints.
    last_line: u32,
    last_col: u32,
    last_kind: MotionKind,
    last_tool: Frame,
}

impl<'r> Runner<'r> {
    fn new(robot: &'r Robot, opts: &'r RunOptions) -> Self {
        Runner {
            robot,
            opts,
            timeline: Timeline::new(opts.cycle, robot.dof()),
            report: Report {
                robot: robot.name.clone(),
                cycle: opts.cycle.seconds(),
                ..Report::default()
            },
            q: opts.start.clone(),
            last_line: 0,
            last_col: 1,
            last_kind: MotionKind::Ptp,
            last_tool: robot.tool,
        }
    }

    fn go(
        &mut self,
        loaded: &Loaded,
        inputs: &Inputs,
        sink: &mut dyn SetpointSink,
    ) -> Result<(), RunError> {
        if let Some(q) = &self.q {
            self.robot
                .check_limits(q)
                .map_err(|e| reject(0, 0, "E0501", format!("--start: {e}")))?;
        }
        let mut interp = Interp::new(&loaded.program, &loaded.checked, &loaded.text, inputs);
        let mut env = RunEnv {
            now: 0.0,
            q: self.q.clone(),
            kin: RobotKin(self.robot),
        };
        loop {
            env.now = self.timeline.now();
            env.q.clone_from(&self.q);
            let cmd = match interp.next(&env) {
                Ok(Some(c)) => c,
                Ok(None) => break,
                Err(e) => {
                    let col = crate::diag::line_col(&loaded.text, e.span.start).1 as u32;
                    return Err(reject(e.line, col, e.code, e.message));
                }
            };
            let halted = matches!(cmd, Command::Halt { .. });
            self.command(cmd, sink)?;
            if self.timeline.now() > self.opts.max_time {
                return Err(reject(
                    self.last_line,
                    self.last_col,
                    "E0510",
                    format!(
                        "the program is still running after {} s of robot time (--max-time); it may never end",
                        crate::num::fmt_f64(self.opts.max_time)
                    ),
                ));
            }
            if halted {
                break;
            }
        }
        let Some(q) = self.q.clone() else {
            return Err(reject(
                1,
                1,
                "E0502",
                "the program commands no motion: there is no start pose to run from",
            ));
        };
        let mut rest = Hold::new(
            self.robot,
            &self.last_tool,
            &q,
            0.0,
            self.last_line,
            self.last_kind,
        );
        self.timeline.finish(&mut rest, sink)?;
        Ok(())
    }

    fn command(&mut self, cmd: Command, sink: &mut dyn SetpointSink) -> Result<(), RunError> {
        let now = self.timeline.now();
        let event = |line, what| Event { t: now, line, what };
        match cmd {
            Command::Motion(m) => self.motion(&m, sink)?,
            Command::Spline(s) => {
                return Err(reject(
                    s.line,
                    1,
                    "E0503",
                    "SPLINE blocks are not supported by the executor yet (approximation and splines are planned work); use LIN and CIRC motions",
                ));
            }
            Command::WaitSec { line, seconds } => self.hold(line, seconds, sink)?,
            Command::WaitUntil { line, t, condition } => {
                let until = t.ok_or_else(|| {
                    reject(
                        line,
                        1,
                        "E0504",
                        format!("WAIT FOR {condition}: no robot time"),
                    )
                })?;
                self.hold(line, (until - now).max(0.0), sink)?;
            }
            Command::AdvanceStop { .. } => {}
            Command::Out { line, index, value } => {
                self.report
                    .events
                    .push(event(line, EventKind::Output { index, value }));
            }
            Command::Pulse {
                line,
                index,
                value,
                seconds,
            } => {
                self.report
                    .events
                    .push(event(line, EventKind::Output { index, value }));
                self.report.events.push(Event {
                    t: now + seconds,
                    line,
                    what: EventKind::Output {
                        index,
                        value: !value,
                    },
                });
                self.report.events.sort_by(|a, b| a.t.total_cmp(&b.t));
            }
            Command::Msg { line, text } => self
                .report
                .events
                .push(event(line, EventKind::Message { text })),
            Command::Halt { line } => self.report.events.push(event(line, EventKind::Halt)),
        }
        Ok(())
    }

    fn hold(
        &mut self,
        line: u32,
        seconds: f64,
        sink: &mut dyn SetpointSink,
    ) -> Result<(), RunError> {
        let q = self
            .q
            .clone()
            .ok_or_else(|| reject(line, 1, "E0505", "WAIT before the first motion: the robot has no start pose yet; start the program with a PTP"))?;
        let mut seg = Hold::new(
            self.robot,
            &self.last_tool,
            &q,
            seconds,
            line,
            MotionKind::Wait,
        );
        let (start, end) = self.timeline.push(&mut seg, sink)?;
        self.entry(line, "WAIT", start, end, None);
        self.last_line = line;
        self.last_kind = MotionKind::Wait;
        Ok(())
    }

    fn entry(&mut self, line: u32, kind: &'static str, start: f64, end: f64, note: Option<String>) {
        self.report.motions.push(MotionEntry {
            line,
            kind,
            start,
            end,
            approximated: false,
            zone_mm: None,
            zone_percent: None,
            note,
        });
    }

    fn warn(&mut self, line: u32, code: &'static str, message: String) {
        self.report.warnings.push(Warning {
            line,
            code,
            message,
            blocked_by: None,
        });
    }

    /// Joints for a target, nearest `near` (or with the programmed S/T).
    fn joints_of(
        &self,
        m: &MotionCmd,
        target: &Target,
        near: &[f64],
    ) -> Result<Vec<f64>, RunError> {
        let q = match target {
            Target::Axes(q) => {
                if q.len() != self.robot.dof() {
                    return Err(reject(
                        m.line,
                        m.col,
                        "E0506",
                        format!(
                            "the target has {} axis values but `{}` has {} joints",
                            q.len(),
                            self.robot.name,
                            self.robot.dof()
                        ),
                    ));
                }
                q.clone()
            }
            Target::Cartesian {
                tcp_world,
                status,
                turn,
            } => {
                let st = status.map(|s| (s, turn.unwrap_or(0)));
                solve_target(self.robot, tcp_world, &m.tool, near, st).map_err(|e| {
                    reject(m.line, m.col, "E0507", format!("target out of reach: {e}"))
                })?
            }
        };
        self.robot.check_limits(&q).map_err(|e| {
            reject(
                m.line,
                m.col,
                "E0508",
                format!("target outside the joint limits: {e}"),
            )
        })?;
        Ok(q)
    }

    fn motion(&mut self, m: &MotionCmd, sink: &mut dyn SetpointSink) -> Result<(), RunError> {
        let Some(q0) = self.q.clone() else {
            // The start pose: the first PTP's target (the usual BCO run to HOME).
            if m.kind != MoveKind::Ptp {
                return Err(reject(
                    m.line,
                    m.col,
                    "E0509",
                    format!(
                        "the first motion is a {}: the robot needs a start pose; begin with a PTP (such as PTP HOME) or give --start",
                        m.kind.text()
                    ),
                ));
            }
            let q = self.joints_of(m, &m.target, &self.robot.home.clone())?;
            let t = self.timeline.now();
            self.entry(m.line, "PTP", t, t, Some("start pose".into()));
            let mut pose = Hold::new(self.robot, &m.tool, &q, 0.0, m.line, MotionKind::Ptp);
            self.timeline.emit_instant(&mut pose, sink)?;
            self.q = Some(q);
            self.last_line = m.line;
            self.last_tool = m.tool;
            return Ok(());
        };
        let mut note = None;
        if let Some(a) = m.approx {
            let text = format!(
                "{} approximation is not done yet: the motion ends in an exact stop",
                a.kind.text()
            );
            self.warn(m.line, "W0501", text.clone());
            note = Some(text);
        }
        let (kind_text, kind) = match m.kind {
            MoveKind::Ptp => ("PTP", MotionKind::Ptp),
            MoveKind::Lin => ("LIN", MotionKind::Lin),
            MoveKind::Circ => ("CIRC", MotionKind::Circ),
            other => {
                return Err(reject(
                    m.line,
                    m.col,
                    "E0503",
                    format!("{} outside a SPLINE block", other.text()),
                ));
            }
        };
        let (start, end, q1) = if m.kind == MoveKind::Ptp {
            let q1 = self.joints_of(m, &m.target, &q0)?;
            let limits: Vec<AxisLimits> = self
                .robot
                .limits
                .iter()
                .enumerate()
                .map(|(i, l)| {
                    let vs = m.vel.axis.get(i).copied().unwrap_or(1.0);
                    let as_ = m.acc.axis.get(i).copied().unwrap_or(1.0);
                    AxisLimits {
                        v: l.max_velocity * vs,
                        a: l.max_acceleration * as_,
                        j: l.max_jerk * as_,
                    }
                })
                .collect();
            let plan =
                JointPlan::rest_to_rest(self.opts.profile, &q0, &q1, &limits).map_err(|e| {
                    reject(
                        m.line,
                        m.col,
                        "E0511",
                        format!("PTP could not be planned: {e}"),
                    )
                })?;
            let mut seg = PtpSegment::new(self.robot, m.tool, m.line, plan);
            let (s, e) = self.timeline.push(&mut seg, sink)?;
            (s, e, q1)
        } else {
            self.cartesian(m, kind, &q0, &mut note, sink)?
        };
        self.entry(m.line, kind_text, start, end, note);
        self.q = Some(q1);
        self.last_line = m.line;
        self.last_col = m.col;
        self.last_kind = kind;
        self.last_tool = m.tool;
        Ok(())
    }

    fn cartesian(
        &mut self,
        m: &MotionCmd,
        kind: MotionKind,
        q0: &[f64],
        note: &mut Option<String>,
        sink: &mut dyn SetpointSink,
    ) -> Result<(f64, f64, Vec<f64>), RunError> {
        let start = self.robot.fk_tcp(q0, &m.tool);
        let pose = |t: &Target| match t {
            Target::Cartesian { tcp_world, .. } => *tcp_world,
            Target::Axes(q) => self.robot.fk_tcp(q, &m.tool),
        };
        let end = pose(&m.target);
        let (ori, joint_ori) = match m.ori_type {
            OriType::Var => (path::OriType::Var, false),
            OriType::Constant => (path::OriType::Constant, false),
            OriType::Joint => (path::OriType::Var, true),
        };
        let bad_path =
            |e: path::PathError| reject(m.line, m.col, "E0513", format!("{}: {e}", m.kind.text()));
        let path = if m.kind == MoveKind::Lin {
            CartesianPath::lin(&start, &end, ori).map_err(bad_path)?
        } else {
            let aux = m
                .aux
                .as_ref()
                .map(|a| pose(a).translation.vector)
                .ok_or_else(|| reject(m.line, m.col, "E0513", "CIRC without an auxiliary point"))?;
            let ct = match m.circ_type {
                crate::lang::command::CircType::Base => path::CircType::Base,
                crate::lang::command::CircType::Path => path::CircType::Path,
            };
            CartesianPath::circ(&start, &aux, &end, m.ca, ori, ct).map_err(bad_path)?
        };
        let cart = self.robot.cartesian;
        let v_prog = m.vel.cp.min(cart.max_tcp_velocity);
        let ori_v = m.vel.ori1.min(cart.max_ori_velocity);
        let v = path.speed_limit(
            v_prog,
            ori_v,
            m.vel.ori2.min(cart.max_ori_velocity),
            &path::KUKA_TOOL_DIRECTION,
        );
        let (a, j) = match path.param() {
            path::PathParam::OriAngle => {
                let acc = m.acc.ori1;
                (acc, cart.max_tcp_jerk * acc / cart.max_tcp_acceleration)
            }
            _ => (m.acc.cp.min(cart.max_tcp_acceleration), cart.max_tcp_jerk),
        };
        if !(v > 0.0 && a > 0.0 && j > 0.0) {
            return Err(reject(
                m.line,
                m.col,
                "E0514",
                "the path speed and acceleration must be positive",
            ));
        }
        let mode = if joint_ori {
            self.joint_ori_mode(m, q0, &end)?
        } else {
            OriMode::Cartesian
        };
        let t0 = self.timeline.now();
        let planned = CartSegment::plan(
            self.robot,
            CartRequest {
                tool: m.tool,
                line: m.line,
                kind,
                path: Box::new(path),
                q_start: q0,
                speeds: CartSpeeds { v, a, j },
                profile: self.opts.profile,
                t0,
                cycle: self.opts.cycle,
                mode,
                v_in: 0.0,
                v_out: 0.0,
            },
        );
        let (mut seg, slow) =
            planned.map_err(|e: CartError| reject(m.line, m.col, "E0515", e.to_string()))?;
        if let Some(s) = slow {
            let speed = match s.param {
                path::PathParam::OriAngle => format!(
                    "down to {} °/s",
                    crate::num::fmt_f64((s.param_speed.to_degrees() * 10.0).round() / 10.0)
                ),
                _ => format!(
                    "down to {} mm/s",
                    crate::num::fmt_f64((s.tcp_speed * 1e4).round() / 10.0)
                ),
            };
            let joint = self
                .robot
                .joint_names
                .get(s.joint)
                .cloned()
                .unwrap_or_else(|| format!("{}", s.joint + 1));
            let pct = |x: f64| crate::num::fmt_f64((x * 1e4).round() / 1e2);
            let text = if s.share < SHARE_SHOWN_AS_FULL {
                format!(
                    "joint {joint} {} limit slows the path to {}% of its programmed speed ({speed})",
                    s.limit,
                    pct(s.share)
                )
            } else {
                format!(
                    "joint {joint} {} limit lowers the path acceleration to {}% of $ACC.CP",
                    s.limit,
                    pct(s.acc_share)
                )
            };
            self.warn(m.line, "W0502", text.clone());
            *note = Some(match note.take() {
                Some(n) => format!("{n}; {text}"),
                None => text,
            });
        }
        let q1 = seg.end_joints().to_vec();
        let (s, e) = self.timeline.push(&mut seg, sink)?;
        Ok((s, e, q1))
    }
}

impl Runner<'_> {
    /// `#JOINT`: the wrist axes go from their start values to those of the end pose's solution
    /// nearest the start (a 6-axis arm with a spherical wrist only).
    fn joint_ori_mode(&self, m: &MotionCmd, q0: &[f64], end: &Frame) -> Result<OriMode, RunError> {
        if self.robot.dof() != 6 || self.robot.wrist.is_none() {
            return Err(reject(
                m.line,
                m.col,
                "E0512",
                format!(
                    "$ORI_TYPE = #JOINT interpolates wrist axes 4 to 6, but `{}` has no spherical wrist; use #VAR",
                    self.robot.name
                ),
            ));
        }
        let q1 = solve_target(self.robot, end, &m.tool, q0, None)
            .map_err(|e| reject(m.line, m.col, "E0507", format!("target out of reach: {e}")))?;
        Ok(OriMode::Joint {
            from: [q0[3], q0[4], q0[5]],
            to: [q1[3], q1[4], q1[5]],
        })
    }
}

//! Joint-space segments of the timeline: PTP motions and the robot holding still (WAIT).
//! The TCP pose and speed of every setpoint come from FK and the Jacobian at the joints.

use crate::exec::joint::JointPlan;
use crate::exec::setpoint::{MotionKind, Setpoint};
use crate::exec::timeline::Segment;
use crate::geom::Frame;
use crate::kinematics::Robot;
use crate::kinematics::chain::AxisWorld;
use nalgebra::Matrix6xX;

/// Scratch for the TCP pose and speed of a joint state (allocation-free per cycle).
#[derive(Debug, Clone)]
pub struct TcpProbe {
    axes: Vec<AxisWorld>,
    jac: Matrix6xX<f64>,
}

impl TcpProbe {
    /// Scratch for an arm with `dof` joints.
    pub fn new(dof: usize) -> TcpProbe {
        TcpProbe {
            axes: vec![AxisWorld::default(); dof],
            jac: Matrix6xX::zeros(dof),
        }
    }

    /// Writes the TCP pose and TCP speed |J_v · qd| of `sp`'s joint state into `sp`.
    pub fn fill(&mut self, robot: &Robot, tool: &Frame, sp: &mut Setpoint) {
        sp.tcp = robot.tcp_and_jacobian(&sp.q, tool, &mut self.axes, &mut self.jac);
        let mut v = nalgebra::Vector3::zeros();
        for (i, qd) in sp.qd.iter().enumerate() {
            v += self.jac.fixed_view::<3, 1>(0, i) * *qd;
        }
        sp.v = v.norm();
    }
}

/// A synchronised joint-space motion: a PTP, the part of one between blends, or a joint-space
/// blend.
#[derive(Debug)]
pub struct PtpSegment<'r> {
    robot: &'r Robot,
    tool: Frame,
    line: u32,
    kind: MotionKind,
    plan: JointPlan,
    /// The part of the plan's time the segment runs: [from, until] [s].
    from: f64,
    until: f64,
    probe: TcpProbe,
}

impl<'r> PtpSegment<'r> {
    /// A PTP along the whole of `plan` with `tool` active, for source line `line`.
    pub fn new(robot: &'r Robot, tool: Frame, line: u32, plan: JointPlan) -> Self {
        let until = plan.duration();
        PtpSegment {
            robot,
            tool,
            line,
            kind: MotionKind::Ptp,
            plan,
            from: 0.0,
            until,
            probe: TcpProbe::new(robot.dof()),
        }
    }

    /// The same motion run only over the plan's times [from, until] (clamped to the plan).
    pub fn window(mut self, from: f64, until: f64) -> Self {
        self.until = until.clamp(0.0, self.plan.duration());
        self.from = from.clamp(0.0, self.until);
        self
    }

    /// The kind its setpoints carry (PTP by default; BLEND for a joint-space blend).
    pub fn with_kind(mut self, kind: MotionKind) -> Self {
        self.kind = kind;
        self
    }

    /// The joint plan.
    pub fn plan(&self) -> &JointPlan {
        &self.plan
    }
}

impl Segment for PtpSegment<'_> {
    fn duration(&self) -> f64 {
        self.until - self.from
    }
    fn line(&self) -> u32 {
        self.line
    }
    fn kind(&self) -> MotionKind {
        self.kind
    }
    fn sample(&mut self, t: f64, sp: &mut Setpoint) {
        self.plan
            .state_at(self.from + t, &mut sp.q, &mut sp.qd, &mut sp.qdd);
        self.probe.fill(self.robot, &self.tool, sp);
    }
}

/// The robot at rest at `q` for `duration` seconds (a WAIT, or the start pose).
#[derive(Debug, Clone)]
pub struct Hold {
    q: Vec<f64>,
    tcp: Frame,
    duration: f64,
    line: u32,
    kind: MotionKind,
}

impl Hold {
    /// Rest at `q` (TCP of `tool`) for `duration` [s].
    pub fn new(
        robot: &Robot,
        tool: &Frame,
        q: &[f64],
        duration: f64,
        line: u32,
        kind: MotionKind,
    ) -> Hold {
        Hold {
            q: q.to_vec(),
            tcp: robot.fk_tcp(q, tool),
            duration,
            line,
            kind,
        }
    }
}

impl Segment for Hold {
    fn duration(&self) -> f64 {
        self.duration
    }
    fn line(&self) -> u32 {
        self.line
    }
    fn kind(&self) -> MotionKind {
        self.kind
    }
    fn sample(&mut self, _t: f64, sp: &mut Setpoint) {
        sp.q.copy_from_slice(&self.q);
        sp.qd.iter_mut().for_each(|x| *x = 0.0);
        sp.qdd.iter_mut().for_each(|x| *x = 0.0);
        sp.tcp = self.tcp;
        sp.v = 0.0;
    }
}

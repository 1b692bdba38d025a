//! What the controller measures at every tick on the command it sends: the exact clearance, and how
//! far the constraints' promise fell short of it. Distances in metres, frames in the base frame.

use crate::kinematics::forward::Frame;
use crate::kinematics::pose::Pose;

/// Something evaluated at every tick on the command's frames, e.g. the exact clearance.
pub trait Monitor: Send + std::fmt::Debug {
    /// The clearance \[m\] (negative: penetration) at time `t` for the arm whose frames are given, with
    /// the obstacles at `poses` (indexed as the controller's obstacles; empty: each obstacle's own
    /// motion at `t`), and the largest gap between what the constraints promised and what the exact
    /// distance delivered (`None` when not measured).
    fn observe(&mut self, t: f64, q: &[f64], frames: &[Frame<f64>], poses: &[Pose]) -> Observation;
}

/// What a [`Monitor`] measured at one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Observation {
    /// Exact clearance \[m\] between the link capsules and the obstacles (negative: penetration depth).
    pub clearance: Option<f64>,
    /// Largest shortfall \[m\] of the exact clearance below the margin the constraints claim to keep, over
    /// the constraints that are satisfied (`h ≤ 0`); positive means the pseudo-distance over-promised.
    pub promise_gap: Option<f64>,
    /// Exact self-clearance \[m\]: the smallest signed distance between the checked pairs of the arm's
    /// own bodies ([`crate::avoidance::self_collision`]).
    pub self_clearance: Option<f64>,
    /// The body pair (indices into [`crate::avoidance::arm::ArmGeometry::bodies`]) at the
    /// self-clearance.
    pub self_pair: Option<(usize, usize)>,
}

impl Observation {
    /// Both observations together: the smaller clearances (with their pair), the larger gap.
    pub fn merge(self, o: Observation) -> Observation {
        let min = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, None) => x,
            (None, y) => y,
        };
        let (self_clearance, self_pair) = match (self.self_clearance, o.self_clearance) {
            (Some(x), Some(y)) if y < x => (Some(y), o.self_pair),
            (Some(x), _) => (Some(x), self.self_pair),
            (None, _) => (o.self_clearance, o.self_pair),
        };
        Observation {
            clearance: min(self.clearance, o.clearance),
            promise_gap: match (self.promise_gap, o.promise_gap) {
                (Some(x), Some(y)) => Some(x.max(y)),
                (x, None) => x,
                (None, y) => y,
            },
            self_clearance,
            self_pair,
        }
    }
}

/// Several monitors observed together ([`Observation::merge`]).
#[derive(Debug)]
pub struct Monitors(pub Vec<Box<dyn Monitor>>);

impl Monitor for Monitors {
    fn observe(&mut self, t: f64, q: &[f64], frames: &[Frame<f64>], poses: &[Pose]) -> Observation {
        self.0.iter_mut().fold(Observation::default(), |acc, m| acc.merge(m.observe(t, q, frames, poses)))
    }
}

/// The smaller of the clearance to the obstacles and the self-clearance of an observation.
fn least_clearance(o: Observation) -> Option<f64> {
    match (o.clearance, o.self_clearance) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, None) => a,
        (None, b) => b,
    }
}

/// Every monitor is a clearance check for the IK ([`crate::inverse::ik::Ik::with_clearance`]): the
/// smaller of its clearance to the obstacles (at `t = 0`: each obstacle's own motion at 0) and its
/// self-clearance.
impl<M: Monitor> crate::inverse::ik::ClearanceCheck for M {
    fn clearance(&mut self, q: &[f64], frames: &[Frame<f64>]) -> Option<f64> {
        least_clearance(self.observe(0.0, q, frames, &[]))
    }
}

/// A boxed monitor (e.g. the one a scene builds) is one too.
impl crate::inverse::ik::ClearanceCheck for Box<dyn Monitor> {
    fn clearance(&mut self, q: &[f64], frames: &[Frame<f64>]) -> Option<f64> {
        least_clearance(self.observe(0.0, q, frames, &[]))
    }
}

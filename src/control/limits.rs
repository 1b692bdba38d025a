//! Hard joint limits: the per-tick box every command of the controller lies in.
//!
//! Units: joint positions \[rad\] (revolute) or \[m\] (prismatic), velocities [rad/s or m/s],
//! accelerations [rad/s² or m/s²], jerks [rad/s³ or m/s³], the tick period `dt` \[s\].
//!
//! Joint `i` has a position range `[q_min,i, q_max,i]` (URDF `<limit lower upper>`; unbounded for
//! continuous joints), a velocity limit `V_i` (URDF `<limit velocity>` times
//! [`LimitSettings::velocity_scale`]), and optional acceleration and jerk limits `A_i`, `J_i`. A
//! MoveIt `joint_limits.yaml` ([`LimitSettings::joint_limits`], read by
//! [`crate::model::joint_limits`]) overrides the URDF's values, and the per-joint arrays of
//! [`LimitSettings`] override both. A joint of an enforced set without a velocity limit is refused
//! unless [`LimitSettings::unbounded_velocity`] says it is meant.
//!
//! A command is judged as a robot's 1 kHz joint-position interface judges it: by backward differences
//! of consecutive commands, `v_k = (q_k − q_{k−1})/dt`, `a_k = (v_k − v_{k−1})/dt`,
//! `j_k = (a_k − a_{k−1})/dt`, from rest before the first command. Tick `k` may command any `q_k`
//! with `q_k = q_{k−1} + dt (v_{k−1} + dt x)` for a next acceleration `x` such that
//!
//! ```text
//! |x − a_{k−1}| ≤ J dt,   |x| ≤ A,   |v_k| ≤ V (also while x is ramped back to 0),
//! q_min ≤ q_k ≤ q_max,   and the braking peaks of (q_k, v_k, x) lie in [q_min, q_max]
//! ```
//!
//! (braking viability, [`super::viability`]: the joint can still stop, and bring its acceleration
//! back to zero, within its range and its rate limits). The set of such `x` is an interval, mapped to
//! the box `[lo_i, hi_i]` of `q_k,i`. Because the braking policy's own next step passes the same
//! test, the box is never empty for a state the controller produced; [`TickBox::infeasible`] reports
//! a state that was not (limits changed mid-run). The rate limits are applied with a relative slack
//! of [`RATE_SLACK`] (1e-5), so that the rounding of the commands (≈ 1e-16 rad each, amplified by
//! `1/dt³` in the jerk) never shows in the rate check; positions are clamped exactly. Without
//! acceleration and jerk limits the box is the velocity box `|q_k − q_{k−1}| ≤ V dt` within the
//! range. [`Bounds::tick_box`] computes the box; the clamp `q ← min(max(q, lo), hi)` is exact.

use std::path::PathBuf;

use crate::error::{Error, Result};
use crate::model::chain::Chain;
use crate::model::joint::JointKind;

use super::viability::{Rates, brake_peak, rate_interval};

/// Relative slack kept from each rate limit (velocity, acceleration, jerk) by the tick box.
pub const RATE_SLACK: f64 = 1e-5;

/// How far inside its range \[rad or m\] a joint's braking aims (see [`Bounds::tick_box`]).
pub const POSITION_MARGIN: f64 = 1e-9;

/// Relative tolerance of the braking test on positions (the final clamp to the range is exact).
const POSITION_TOLERANCE: f64 = 4e-15;

/// How far past [`POSITION_TOLERANCE`] a braking peak may evaluate before a state counts as
/// infeasible (rounding between evaluations; still far below the rate slack in `q̈`, `q⃛`).
const ROUNDING_FACTOR: f64 = 16.0;

/// Bisection steps of a braking-viability side of the box (the interval of next accelerations is at
/// most `2 J dt` wide; 44 halvings leave below 1e-12 of it).
const VIABILITY_BISECTIONS: usize = 44;

/// How the controller limits its commands (scenario files: the `[limits]` table).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitSettings {
    /// Whether the limits are enforced (default `true`). `false` reproduces the paper's unlimited
    /// method; the limits are then only measured (reports count the violations).
    #[serde(default = "yes")]
    pub enforce: bool,
    /// Factor in (0, 1] on the URDF's (and the joint-limits file's) velocity limits (default 1).
    #[serde(default = "one")]
    pub velocity_scale: f64,
    /// Per-joint velocity limits [rad/s or m/s] replacing the URDF's and the file's (and the scale).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// Per-joint acceleration limits [rad/s² or m/s²] (default: the file's, else none).
    #[serde(default)]
    pub acceleration: Option<Vec<f64>>,
    /// Per-joint jerk limits [rad/s³ or m/s³] (default: the file's, else none).
    #[serde(default)]
    pub jerk: Option<Vec<f64>>,
    /// A MoveIt `joint_limits.yaml` whose values override the URDF's (scenario files: relative to the
    /// scenario file).
    #[serde(default)]
    pub joint_limits: Option<PathBuf>,
    /// Accept joints without a velocity limit (default `false`: such a joint is refused when the
    /// limits are enforced, since nothing would bound its speed).
    #[serde(default)]
    pub unbounded_velocity: bool,
}

fn yes() -> bool {
    true
}
fn one() -> f64 {
    1.0
}

impl Default for LimitSettings {
    /// Enforced, with the URDF's position and velocity limits and no acceleration or jerk limit.
    fn default() -> Self {
        LimitSettings {
            enforce: true,
            velocity_scale: 1.0,
            velocity: None,
            acceleration: None,
            jerk: None,
            joint_limits: None,
            unbounded_velocity: false,
        }
    }
}

impl LimitSettings {
    /// The paper's unlimited behaviour: limits measured, not enforced.
    pub fn unenforced() -> Self {
        LimitSettings { enforce: false, ..LimitSettings::default() }
    }
}

/// Which limits acted on a tick (a command was clamped to, or a step scaled by, them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Limited {
    /// A joint was held at its position range (or at what it can still brake within).
    pub position: bool,
    /// A joint was held at its velocity bound.
    pub velocity: bool,
    /// A joint was held at its acceleration bound (or the box was infeasible, see
    /// [`TickBox::infeasible`]).
    pub acceleration: bool,
    /// A joint was held at its jerk bound.
    pub jerk: bool,
    /// Even with the saturated joints the task step did not fit: the task was scaled, the tip lags.
    pub scaled: bool,
    /// A limited command that would have moved the arm further into an obstacle constraint's margin
    /// was pulled back (obstacle clearance before the task; see the controller).
    pub obstacle: bool,
}

impl Limited {
    /// Whether any limit acted.
    pub fn any(self) -> bool {
        self.position || self.velocity || self.acceleration || self.jerk || self.scaled || self.obstacle
    }

    /// `position+velocity+…` (empty when none), as written to `trajectory.csv`.
    pub fn label(self) -> String {
        let mut parts = vec![];
        for (on, name) in [
            (self.position, "position"),
            (self.velocity, "velocity"),
            (self.acceleration, "acceleration"),
            (self.jerk, "jerk"),
            (self.scaled, "scaled"),
            (self.obstacle, "obstacle"),
        ] {
            if on {
                parts.push(name);
            }
        }
        parts.join("+")
    }

    /// The union of two sets of flags.
    pub fn union(self, other: Limited) -> Limited {
        Limited {
            position: self.position || other.position,
            velocity: self.velocity || other.velocity,
            acceleration: self.acceleration || other.acceleration,
            jerk: self.jerk || other.jerk,
            scaled: self.scaled || other.scaled,
            obstacle: self.obstacle || other.obstacle,
        }
    }
}

/// Which bound makes one side of a joint's tick box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Side {
    /// The position range, or braking to rest within it.
    #[default]
    Position,
    /// The velocity bound (with the acceleration's ramp back to 0).
    Velocity,
    /// The acceleration bound.
    Acceleration,
    /// The jerk bound.
    Jerk,
}

/// The resolved per-joint limits of a chain (infinite where a joint has none).
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    /// Lower position bounds [rad or m] (`−∞` for continuous joints).
    pub lower: Vec<f64>,
    /// Upper position bounds.
    pub upper: Vec<f64>,
    /// Velocity limits [rad/s or m/s] (`∞` only with [`LimitSettings::unbounded_velocity`] or when
    /// not enforced).
    pub velocity: Vec<f64>,
    /// Acceleration limits [rad/s² or m/s²] (`∞` when none).
    pub acceleration: Vec<f64>,
    /// Jerk limits [rad/s³ or m/s³] (`∞` when none).
    pub jerk: Vec<f64>,
    /// Whether the limits are enforced.
    pub enforce: bool,
}

/// One tick's box `[lo, hi]` and which bound makes each side.
#[derive(Debug, Clone, PartialEq)]
pub struct TickBox {
    /// Lower bound of each joint's command.
    pub lo: Vec<f64>,
    /// Upper bound of each joint's command.
    pub hi: Vec<f64>,
    /// What makes `lo`.
    pub lo_side: Vec<Side>,
    /// What makes `hi`.
    pub hi_side: Vec<Side>,
    /// Some joint's state admitted no command within all its limits (a state the box itself never
    /// produces: a start at speed, or limits changed mid-run); that joint brakes as hard as its
    /// limits allow, positions first.
    pub infeasible: bool,
}

impl TickBox {
    /// An unbounded box for `n` joints.
    pub fn new(n: usize) -> Self {
        TickBox {
            lo: vec![f64::NEG_INFINITY; n],
            hi: vec![f64::INFINITY; n],
            lo_side: vec![Side::Position; n],
            hi_side: vec![Side::Position; n],
            infeasible: false,
        }
    }

    /// Clamps `q` into the box; returns which limits acted (a joint moved by the clamp or at a side).
    pub fn clamp(&self, q: &mut [f64]) -> Limited {
        let mut out = Limited::default();
        for i in 0..q.len() {
            let side = if q[i] < self.lo[i] {
                q[i] = self.lo[i];
                Some(self.lo_side[i])
            } else if q[i] > self.hi[i] {
                q[i] = self.hi[i];
                Some(self.hi_side[i])
            } else {
                None
            };
            if let Some(side) = side {
                out = out.union(Self::flag(side));
            }
        }
        out
    }

    /// Whether `q` lies in the box.
    pub fn contains(&self, q: &[f64]) -> bool {
        q.iter().zip(self.lo.iter().zip(&self.hi)).all(|(v, (l, h))| *l <= *v && *v <= *h)
    }

    /// The flags of the sides joint `i` lies on (`at_lo`/`at_hi`).
    pub fn side_flags(&self, i: usize, at_lo: bool) -> Limited {
        Self::flag(if at_lo { self.lo_side[i] } else { self.hi_side[i] })
    }

    fn flag(side: Side) -> Limited {
        Limited {
            position: side == Side::Position,
            velocity: side == Side::Velocity,
            acceleration: side == Side::Acceleration,
            jerk: side == Side::Jerk,
            ..Limited::default()
        }
    }
}

/// Checks an optional per-joint override: `n` values, each `> 0` (∞ for none).
fn per_joint(name: &str, v: &Option<Vec<f64>>, n: usize) -> Result<Option<Vec<f64>>> {
    let Some(v) = v else { return Ok(None) };
    if v.len() != n {
        return Err(Error::parameter(
            format!("limits.{name}"),
            format!("{} values", v.len()),
            format!("one value per joint ({n})"),
        ));
    }
    if let Some(i) = v.iter().position(|x| x.is_nan() || *x <= 0.0) {
        return Err(Error::parameter(format!("limits.{name}[{i}]"), v[i], "a limit > 0 (inf for none)"));
    }
    Ok(Some(v.clone()))
}

impl Bounds {
    /// The limits of `chain` with `settings` applied (reading `settings.joint_limits` if set).
    /// Checks the overrides' lengths and values, the scale, and that every joint of an enforced set
    /// has a velocity limit (unless [`LimitSettings::unbounded_velocity`]).
    pub fn new(chain: &Chain, settings: &LimitSettings) -> Result<Self> {
        let n = chain.dof();
        let s = settings.velocity_scale;
        if !(s > 0.0 && s <= 1.0) {
            return Err(Error::parameter("limits.velocity_scale", s, "a factor in (0, 1]"));
        }
        let velocity_over = per_joint("velocity", &settings.velocity, n)?;
        let accel = per_joint("acceleration", &settings.acceleration, n)?;
        let jerk = per_joint("jerk", &settings.jerk, n)?;
        let mut b = Bounds {
            lower: vec![f64::NEG_INFINITY; n],
            upper: vec![f64::INFINITY; n],
            velocity: vec![f64::INFINITY; n],
            acceleration: vec![f64::INFINITY; n],
            jerk: vec![f64::INFINITY; n],
            enforce: settings.enforce,
        };
        for k in 0..n {
            let j = chain.actuated_joint(k);
            if let Some(l) = j.limits {
                if j.kind != JointKind::Continuous {
                    b.lower[k] = l.lower;
                    b.upper[k] = l.upper;
                }
                if l.velocity > 0.0 && l.velocity.is_finite() {
                    b.velocity[k] = l.velocity;
                }
            }
        }
        if let Some(path) = &settings.joint_limits {
            let file = crate::model::joint_limits::JointLimitsFile::read(path)?;
            file.apply(chain, &mut b)?;
        }
        for v in &mut b.velocity {
            *v *= s;
        }
        if let Some(v) = velocity_over {
            b.velocity = v;
        }
        if let Some(a) = accel {
            b.acceleration = a;
        }
        if let Some(j) = jerk {
            b.jerk = j;
        }
        if b.enforce && !settings.unbounded_velocity {
            let missing: Vec<&str> = (0..n)
                .filter(|&k| !b.velocity[k].is_finite())
                .map(|k| chain.actuated_joint(k).name.as_str())
                .collect();
            if !missing.is_empty() {
                return Err(Error::parameter(
                    "limits.velocity",
                    format!("no velocity limit for {}", missing.join(", ")),
                    "a velocity limit for every joint: a URDF <limit velocity> > 0, \
                     [limits] velocity = [...], a joint_limits file, or unbounded_velocity = true",
                ));
            }
        }
        Ok(b)
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.lower.len()
    }

    /// Checks that `q` lies within the position ranges; the error names the first joint outside and
    /// its range (`names` in `q` order).
    pub fn check_start(&self, q: &[f64], names: &[&str]) -> Result<()> {
        for i in 0..q.len().min(self.dof()) {
            if !(q[i] >= self.lower[i] && q[i] <= self.upper[i]) {
                return Err(Error::parameter(
                    format!("start q[{i}] ({})", names.get(i).copied().unwrap_or("?")),
                    q[i],
                    format!("a position within the joint's range [{}, {}]", self.lower[i], self.upper[i]),
                ));
            }
        }
        Ok(())
    }

    /// The rate limits of joint `i` with the slack of [`RATE_SLACK`].
    fn rates(&self, i: usize, dt: f64) -> Rates {
        let k = 1.0 - RATE_SLACK;
        Rates {
            velocity: self.velocity[i] * k,
            acceleration: self.acceleration[i] * k,
            delta: self.jerk[i] * k * dt,
            dt,
        }
    }

    /// Writes the box of the tick after the command `q_prev`, whose backward-difference velocity and
    /// acceleration are `qd_prev` and `qdd_prev`, at period `dt` into `out` (see the module docs).
    /// Unenforced bounds give the unbounded box.
    pub fn tick_box(&self, q_prev: &[f64], qd_prev: &[f64], qdd_prev: &[f64], dt: f64, out: &mut TickBox) {
        out.infeasible = false;
        for i in 0..self.dof() {
            if !self.enforce {
                out.lo[i] = f64::NEG_INFINITY;
                out.hi[i] = f64::INFINITY;
                continue;
            }
            let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
            let (q, v, a) = (q_prev[i], finite(qd_prev[i]), finite(qdd_prev[i]));
            let (lower, upper) = (self.lower[i], self.upper[i]);
            let r = self.rates(i, dt);
            let (mut xl, mut xh) = rate_interval(v, a, &r);
            let side_of = |x: f64, jerk: f64, acc: f64| {
                if x == jerk {
                    Side::Jerk
                } else if x == acc {
                    Side::Acceleration
                } else {
                    Side::Velocity
                }
            };
            let (mut ls, mut hs) =
                (side_of(xl, a - r.delta, -r.acceleration), side_of(xh, a + r.delta, r.acceleration));
            // Braking viability: the peak of the upward (downward) braking from the state a next
            // acceleration x leads to must stay below `upper` (above `lower`). Both are monotone in x.
            let up = |x: f64| {
                let v1 = v + dt * x;
                brake_peak(q + dt * v1, v1, x, &r)
            };
            let down = |x: f64| {
                let v1 = v + dt * x;
                -brake_peak(-(q + dt * v1), -v1, -x, &r)
            };
            // The command itself within the range, then its braking (with a rounding tolerance: the
            // final clamp keeps positions exact, and TOL/dt² stays far below the rate slack).
            let tol = POSITION_TOLERANCE * (1.0 + upper.abs().max(lower.abs()).min(1e6));
            let reach = |bound: f64| (bound - q - dt * v) / (dt * dt);
            if upper.is_finite() && reach(upper) < xh {
                (xh, hs) = (reach(upper), Side::Position);
            }
            if lower.is_finite() && reach(lower) > xl {
                (xl, ls) = (reach(lower), Side::Position);
            }
            // The braking aims POSITION_MARGIN inside the range (or at the joint's own position when
            // it is already closer): a braking that follows the hardest braking tick after tick
            // drifts by the rounding of the commands (their backward differences are recomputed
            // from rounded positions), and the margin keeps that drift from ever meeting the final
            // clamp to the range.
            let upper_t = (upper - POSITION_MARGIN).max(q.min(upper));
            let lower_t = (lower + POSITION_MARGIN).min(q.max(lower));
            let (upper_f, lower_f) = (upper + ROUNDING_FACTOR * tol, lower - ROUNDING_FACTOR * tol);
            let far = ROUNDING_FACTOR * tol;
            let mut infeasible = false;
            if upper.is_finite() && xh.is_finite() && up(xh) > upper_t {
                if up(xl) > upper_t {
                    infeasible |= up(xl) > upper_f;
                    xh = xl;
                } else {
                    let (mut ok, mut bad) = (xl, xh);
                    for _ in 0..VIABILITY_BISECTIONS {
                        let mid = 0.5 * (ok + bad);
                        if up(mid) <= upper_t { ok = mid } else { bad = mid }
                    }
                    xh = ok;
                }
                hs = Side::Position;
            }
            if lower.is_finite() && xl.is_finite() && down(xl) < lower_t {
                if down(xh) < lower_t {
                    infeasible |= down(xh) < lower_f;
                    xl = xh;
                } else {
                    let (mut ok, mut bad) = (xh, xl);
                    for _ in 0..VIABILITY_BISECTIONS {
                        let mid = 0.5 * (ok + bad);
                        if down(mid) >= lower_t { ok = mid } else { bad = mid }
                    }
                    xl = ok;
                }
                ls = Side::Position;
            }
            if xl > xh {
                // No next acceleration meets every limit: positions first, then the nearer side.
                infeasible |= (xl - xh) * dt * dt > far;
                let x = if hs == Side::Position {
                    xh
                } else if ls == Side::Position {
                    xl
                } else {
                    0.5 * (xl + xh)
                };
                (xl, xh) = (x, x);
            }
            let at = |x: f64| if x.is_finite() { q + dt * (v + dt * x) } else { x };
            let (mut lo, mut hi) = (at(xl), at(xh));
            if lo <= lower {
                (lo, ls) = (lower, Side::Position);
            }
            if hi >= upper {
                (hi, hs) = (upper, Side::Position);
            }
            if lo > upper {
                (lo, ls) = (upper, Side::Position);
            }
            if hi < lower {
                (hi, hs) = (lower, Side::Position);
            }
            if lo > hi {
                // Degenerate by rounding (or an infeasible state): one point within the range.
                infeasible |= lo - hi > far;
                let x = (0.5 * (lo + hi)).clamp(lower, upper);
                (lo, hi) = (x, x);
            }
            out.infeasible |= infeasible;
            out.lo[i] = lo;
            out.hi[i] = hi;
            out.lo_side[i] = ls;
            out.hi_side[i] = hs;
        }
    }

    /// Whether `q` lies within the position ranges (with a relative tolerance `tol` of the range scale).
    pub fn within_positions(&self, q: &[f64], tol: f64) -> bool {
        q.iter().enumerate().all(|(i, v)| {
            let s = tol * (1.0 + self.lower[i].abs().max(self.upper[i].abs()).min(1e6));
            *v >= self.lower[i] - s && *v <= self.upper[i] + s
        })
    }

    /// `max_i |q̇_i| / v_i` over the joints with a velocity limit (0 when none has one).
    pub fn velocity_ratio(&self, qd: &[f64]) -> f64 {
        qd.iter()
            .zip(&self.velocity)
            .filter(|(_, v)| v.is_finite())
            .map(|(d, v)| d.abs() / v)
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bounds(enforce: bool) -> Bounds {
        Bounds {
            lower: vec![-1.0, f64::NEG_INFINITY],
            upper: vec![1.0, f64::INFINITY],
            velocity: vec![2.0, f64::INFINITY],
            acceleration: vec![f64::INFINITY, 10.0],
            jerk: vec![f64::INFINITY; 2],
            enforce,
        }
    }

    #[test]
    fn box_combines_position_velocity_and_acceleration() {
        let b = bounds(true);
        let mut out = TickBox::new(2);
        b.tick_box(&[0.999, 0.0], &[0.0, 1.0], &[0.0, 0.0], 0.01, &mut out);
        assert!(
            out.hi[0] <= 1.0 - POSITION_MARGIN && out.hi[0] > 1.0 - 2.0 * POSITION_MARGIN,
            "{}",
            out.hi[0]
        );
        assert_eq!(out.hi_side[0], Side::Position);
        approx::assert_relative_eq!(out.lo[0], 0.979, epsilon = 1e-6);
        assert_eq!(out.lo_side[0], Side::Velocity);
        approx::assert_relative_eq!(out.lo[1], (1.0 - 0.1) * 0.01, epsilon = 1e-7);
        approx::assert_relative_eq!(out.hi[1], (1.0 + 0.1) * 0.01, epsilon = 1e-7);
        assert_eq!(out.lo_side[1], Side::Acceleration);
        let mut q = [2.0, -5.0];
        let l = out.clamp(&mut q);
        assert_eq!(q, [out.hi[0], out.lo[1]]);
        assert!(l.position && l.acceleration && !l.velocity);
        assert_eq!(l.label(), "position+acceleration");
    }

    #[test]
    fn unenforced_bounds_give_the_whole_space() {
        let b = bounds(false);
        let mut out = TickBox::new(2);
        b.tick_box(&[0.0, 0.0], &[0.0, 0.0], &[0.0, 0.0], 0.01, &mut out);
        assert!(out.lo.iter().all(|v| *v == f64::NEG_INFINITY) && out.hi.iter().all(|v| *v == f64::INFINITY));
    }

    /// Drives one joint with `pick(lo, hi, k)` for `ticks` ticks and checks every command by
    /// backward differences: positions, velocity, acceleration and jerk within the limits.
    fn drive(b: &Bounds, dt: f64, ticks: usize, mut pick: impl FnMut(f64, f64, usize) -> f64) -> f64 {
        let mut out = TickBox::new(1);
        let (mut q, mut v, mut a) = (0.0, 0.0, 0.0);
        let mut last = (0.0, 0.0, 0.0, 0.0, 0.0);
        for k in 0..ticks {
            b.tick_box(&[q], &[v], &[a], dt, &mut out);
            assert!(
                !out.infeasible,
                "{b:?} dt {dt} tick {k}: infeasible at q {q} v {v} a {a}; before {last:?}"
            );
            last = (q, v, a, out.lo[0], out.hi[0]);
            assert!(out.lo[0] <= out.hi[0]);
            let next = pick(out.lo[0], out.hi[0], k).clamp(out.lo[0], out.hi[0]);
            let v1 = (next - q) / dt;
            let a1 = (v1 - v) / dt;
            let j1 = (a1 - a) / dt;
            assert!(next >= b.lower[0] && next <= b.upper[0], "tick {k}: position {next}");
            assert!(v1.abs() <= b.velocity[0], "tick {k}: velocity {v1}");
            assert!(a1.abs() <= b.acceleration[0], "tick {k}: acceleration {a1}");
            assert!(j1.abs() <= b.jerk[0], "tick {k}: jerk {j1}");
            (q, v, a) = (next, v1, a1);
        }
        q
    }

    #[test]
    fn braking_keeps_a_fast_joint_inside_its_range() {
        // Full speed towards the upper bound: the joint always stops in range, within every rate.
        let b = Bounds {
            lower: vec![-1.0],
            upper: vec![1.0],
            velocity: vec![2.175],
            acceleration: vec![7.5],
            jerk: vec![3750.0],
            enforce: true,
        };
        let q = drive(&b, 0.001, 3000, |_, hi, _| hi);
        assert!(q > 1.0 - 1e-6, "reaches the bound: {q}");
    }

    /// Random limits (with and without acceleration and jerk limits, narrow and wide ranges, several
    /// periods) and random commands in the box (bang-bang, uniform, held at a side): every command
    /// obeys every limit by backward differences and no box is infeasible.
    #[test]
    fn random_commands_in_random_boxes_obey_every_limit() {
        let mut seed = 7u64;
        let mut u = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..60 {
            let half = 0.05 + 3.0 * u();
            let b = Bounds {
                lower: vec![-half],
                upper: vec![half],
                velocity: vec![0.2 + 3.0 * u()],
                acceleration: vec![if case % 5 == 4 { f64::INFINITY } else { 1.0 + 30.0 * u() }],
                jerk: vec![if case % 3 == 2 { f64::INFINITY } else { 50.0 + 1e4 * u() }],
                enforce: true,
            };
            let dt = [0.001, 0.0005, 0.004][case % 3];
            let mut r = u();
            drive(&b, dt, 4000, |lo, hi, k| {
                if k % 97 == 0 {
                    r = u();
                }
                match case % 4 {
                    0 => {
                        if u() < 0.5 {
                            lo
                        } else {
                            hi
                        }
                    }
                    1 => lo + u() * (hi - lo),
                    2 => {
                        if r < 0.5 {
                            lo
                        } else {
                            hi
                        }
                    }
                    _ => {
                        if r < 0.3 {
                            lo
                        } else if r < 0.6 {
                            hi
                        } else {
                            lo + u() * (hi - lo)
                        }
                    }
                }
            });
        }
    }
}

//! Hard joint limits: the per-tick box every command of the controller lies in.
//!
//! Units: joint positions \[rad\] (revolute) or \[m\] (prismatic), velocities [rad/s or m/s],
//! accelerations [rad/s² or m/s²], the tick period `dt` \[s\].
//!
//! Joint `i` has a position range `[q_min,i, q_max,i]` (URDF `<limit lower upper>`; unbounded for
//! continuous joints), a velocity limit `v_i` (URDF `<limit velocity>`, times
//! [`LimitSettings::velocity_scale`], or [`LimitSettings::velocity`]; unbounded when the URDF gives 0
//! and no override is set) and an optional acceleration limit `a_i`. From the previous command
//! `q_{k−1}` and its velocity `q̇_{k−1} = (q_{k−1} − q_{k−2})/dt`, tick `k` may only command
//!
//! ```text
//! lo_i = max( q_min,i ,  q_{k−1,i} − v̄_i dt ,  q_{k−1,i} + (q̇_{k−1,i} − a_i dt) dt )
//! hi_i = min( q_max,i ,  q_{k−1,i} + v̄_i dt ,  q_{k−1,i} + (q̇_{k−1,i} + a_i dt) dt )
//! ```
//!
//! where the velocity bound towards a position limit is reduced to what can still be braked to rest
//! within it, `v̄ = min(v, √(2 a d))` (`d` the distance left; only with an acceleration limit). So
//! `|q_k,i − q_{k−1,i}| ≤ v_i dt` and `q_min,i ≤ q_k,i ≤ q_max,i` hold for every command. A start
//! outside a range is never pushed further out: the range is widened to include `q_{k−1}` (the joint
//! may only move back in). When the acceleration bound cannot be met together with the position and
//! velocity bounds (a joint already too fast to stop), the position and velocity bounds win and the
//! tick reports it. [`Bounds::tick_box`] computes the box; the clamp `q ← min(max(q, lo), hi)` is exact
//! in floating point up to the rounding of `q_{k−1} ± v dt` (≈ 1e-16 relative).

use crate::error::{Error, Result};
use crate::model::chain::Chain;
use crate::model::joint::JointKind;

/// How the controller limits its commands (scenario files: the `[limits]` table).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitSettings {
    /// Whether the limits are enforced (default `true`). `false` reproduces the paper's unlimited
    /// method; the limits are then only measured (reports count the violations).
    #[serde(default = "yes")]
    pub enforce: bool,
    /// Factor on the URDF velocity limits (default 1; `0 < s`).
    #[serde(default = "one")]
    pub velocity_scale: f64,
    /// Per-joint velocity limits [rad/s or m/s] replacing the URDF's (and the scale).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// Per-joint acceleration limits [rad/s² or m/s²] (default: none).
    #[serde(default)]
    pub acceleration: Option<Vec<f64>>,
}

fn yes() -> bool {
    true
}
fn one() -> f64 {
    1.0
}

impl Default for LimitSettings {
    /// Enforced, with the URDF's position and velocity limits and no acceleration limit.
    fn default() -> Self {
        LimitSettings { enforce: true, velocity_scale: 1.0, velocity: None, acceleration: None }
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
    /// A joint was held at its position range.
    pub position: bool,
    /// A joint was held at its velocity bound.
    pub velocity: bool,
    /// A joint was held at its acceleration bound (or the acceleration bound had to give way to the
    /// position and velocity bounds).
    pub acceleration: bool,
    /// Even with the saturated joints the task step did not fit: the task was scaled, the tip lags.
    pub scaled: bool,
    /// A limited command that would have moved the arm further into an obstacle constraint's margin
    /// was pulled back (obstacle clearance before the task; see the controller).
    pub obstacle: bool,
}

impl Limited {
    /// Whether any limit acted.
    pub fn any(self) -> bool {
        self.position || self.velocity || self.acceleration || self.scaled || self.obstacle
    }

    /// `position+velocity+…` (empty when none), as written to `trajectory.csv`.
    pub fn label(self) -> String {
        let mut parts = vec![];
        for (on, name) in [
            (self.position, "position"),
            (self.velocity, "velocity"),
            (self.acceleration, "acceleration"),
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
            scaled: self.scaled || other.scaled,
            obstacle: self.obstacle || other.obstacle,
        }
    }
}

/// Which bound makes one side of a joint's tick box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Side {
    /// The position range.
    #[default]
    Position,
    /// The velocity bound.
    Velocity,
    /// The acceleration bound.
    Acceleration,
}

/// The resolved per-joint limits of a chain (infinite where a joint has none).
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    /// Lower position bounds [rad or m] (`−∞` for continuous joints).
    pub lower: Vec<f64>,
    /// Upper position bounds.
    pub upper: Vec<f64>,
    /// Velocity limits [rad/s or m/s] (`∞` when unknown).
    pub velocity: Vec<f64>,
    /// Acceleration limits [rad/s² or m/s²] (`∞` when none).
    pub acceleration: Vec<f64>,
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
    /// The acceleration bound of some joint could not be met with the others.
    pub acceleration_dropped: bool,
}

impl TickBox {
    /// An unbounded box for `n` joints.
    pub fn new(n: usize) -> Self {
        TickBox {
            lo: vec![f64::NEG_INFINITY; n],
            hi: vec![f64::INFINITY; n],
            lo_side: vec![Side::Position; n],
            hi_side: vec![Side::Position; n],
            acceleration_dropped: false,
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
            match side {
                Some(Side::Position) => out.position = true,
                Some(Side::Velocity) => out.velocity = true,
                Some(Side::Acceleration) => out.acceleration = true,
                None => {}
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
        let side = if at_lo { self.lo_side[i] } else { self.hi_side[i] };
        Limited {
            position: side == Side::Position,
            velocity: side == Side::Velocity,
            acceleration: side == Side::Acceleration,
            ..Limited::default()
        }
    }
}

impl Bounds {
    /// The limits of `chain` with `settings` applied. Checks the overrides' lengths and values.
    pub fn new(chain: &Chain, settings: &LimitSettings) -> Result<Self> {
        let n = chain.dof();
        let s = settings.velocity_scale;
        if !(s > 0.0 && s.is_finite()) {
            return Err(Error::parameter("limits.velocity_scale", s, "a finite factor > 0"));
        }
        let check = |name: &str, v: &Option<Vec<f64>>| -> Result<Option<Vec<f64>>> {
            let Some(v) = v else { return Ok(None) };
            if v.len() != n {
                return Err(Error::parameter(
                    format!("limits.{name}"),
                    format!("{} values", v.len()),
                    format!("one value per joint ({n})"),
                ));
            }
            if let Some(i) = v.iter().position(|x| x.is_nan() || *x <= 0.0) {
                return Err(Error::parameter(
                    format!("limits.{name}[{i}]"),
                    v[i],
                    "a limit > 0 (inf for none)",
                ));
            }
            Ok(Some(v.clone()))
        };
        let velocity_over = check("velocity", &settings.velocity)?;
        let accel = check("acceleration", &settings.acceleration)?;
        let mut b = Bounds {
            lower: vec![f64::NEG_INFINITY; n],
            upper: vec![f64::INFINITY; n],
            velocity: vec![f64::INFINITY; n],
            acceleration: accel.unwrap_or_else(|| vec![f64::INFINITY; n]),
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
                    b.velocity[k] = l.velocity * s;
                }
            }
        }
        if let Some(v) = velocity_over {
            b.velocity = v;
        }
        Ok(b)
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.lower.len()
    }

    /// Writes the box of the tick after `q_prev` (with velocity `qd_prev`) at period `dt` into `out`.
    /// Unenforced bounds give the unbounded box.
    pub fn tick_box(&self, q_prev: &[f64], qd_prev: &[f64], dt: f64, out: &mut TickBox) {
        out.acceleration_dropped = false;
        for i in 0..self.dof() {
            if !self.enforce {
                out.lo[i] = f64::NEG_INFINITY;
                out.hi[i] = f64::INFINITY;
                continue;
            }
            let q = q_prev[i];
            let (pl, pu) = (self.lower[i].min(q), self.upper[i].max(q));
            let a = self.acceleration[i];
            // Braking: from q, at most √(2 a d) towards a bound at distance d.
            let v = self.velocity[i];
            let (v_up, v_dn) = if a.is_finite() {
                (v.min((2.0 * a * (pu - q)).sqrt()), v.min((2.0 * a * (q - pl)).sqrt()))
            } else {
                (v, v)
            };
            let (mut lo, mut ls) = (pl, Side::Position);
            let (mut hi, mut hs) = (pu, Side::Position);
            if v_dn.is_finite() && q - v_dn * dt > lo {
                (lo, ls) = (q - v_dn * dt, Side::Velocity);
            }
            if v_up.is_finite() && q + v_up * dt < hi {
                (hi, hs) = (q + v_up * dt, Side::Velocity);
            }
            if a.is_finite() {
                let qd = if qd_prev[i].is_finite() { qd_prev[i] } else { 0.0 };
                let (al, ah) = (q + (qd - a * dt) * dt, q + (qd + a * dt) * dt);
                let (nlo, nhi) = (lo.max(al), hi.min(ah));
                if nlo <= nhi {
                    if al > lo {
                        (lo, ls) = (al, Side::Acceleration);
                    }
                    if ah < hi {
                        (hi, hs) = (ah, Side::Acceleration);
                    }
                } else {
                    // Too fast to obey the acceleration bound inside the others: brake as hard as
                    // the position and velocity bounds allow, towards the acceleration box.
                    out.acceleration_dropped = true;
                    if ah < lo {
                        hi = lo;
                        hs = ls;
                    } else {
                        lo = hi;
                        ls = hs;
                    }
                }
            }
            // The velocity of a command at a side, (side − q)/dt as reports compute it, must not exceed
            // the limit by rounding: move a velocity side inwards by ulps until it does not.
            if ls == Side::Velocity {
                while (q - lo) / dt > v_dn && lo < q {
                    lo = lo.next_up();
                }
            }
            if hs == Side::Velocity {
                while (hi - q) / dt > v_up && hi > q {
                    hi = hi.next_down();
                }
            }
            if lo > hi {
                // Degenerate by rounding: one point that keeps the position range, and the
                // velocity bound if it can.
                let x = if hs == Side::Position {
                    hi
                } else if ls == Side::Position {
                    lo
                } else {
                    q
                };
                (lo, hi) = (x, x);
            }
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
            enforce,
        }
    }

    #[test]
    fn box_combines_position_velocity_and_acceleration() {
        let b = bounds(true);
        let mut out = TickBox::new(2);
        b.tick_box(&[0.999, 0.0], &[0.0, 1.0], 0.01, &mut out);
        assert_eq!(out.hi[0], 1.0);
        assert_eq!(out.hi_side[0], Side::Position);
        approx::assert_relative_eq!(out.lo[0], 0.979, epsilon = 1e-15);
        assert_eq!(out.lo_side[0], Side::Velocity);
        approx::assert_relative_eq!(out.lo[1], (1.0 - 0.1) * 0.01, epsilon = 1e-15);
        approx::assert_relative_eq!(out.hi[1], (1.0 + 0.1) * 0.01, epsilon = 1e-15);
        assert_eq!(out.lo_side[1], Side::Acceleration);
        let mut q = [2.0, -5.0];
        let l = out.clamp(&mut q);
        assert_eq!(q, [1.0, out.lo[1]]);
        assert!(l.position && l.acceleration && !l.velocity);
        assert_eq!(l.label(), "position+acceleration");
    }

    #[test]
    fn a_start_outside_its_range_may_only_move_back() {
        let b = bounds(true);
        let mut out = TickBox::new(2);
        b.tick_box(&[1.5, 0.0], &[0.0, 0.0], 0.01, &mut out);
        assert_eq!(out.hi[0], 1.5);
        approx::assert_relative_eq!(out.lo[0], 1.48, epsilon = 1e-15);
    }

    #[test]
    fn unenforced_bounds_give_the_whole_space() {
        let b = bounds(false);
        let mut out = TickBox::new(2);
        b.tick_box(&[0.0, 0.0], &[0.0, 0.0], 0.01, &mut out);
        assert!(out.lo.iter().all(|v| *v == f64::NEG_INFINITY) && out.hi.iter().all(|v| *v == f64::INFINITY));
    }

    #[test]
    fn braking_keeps_a_fast_joint_inside_its_range() {
        // Joint 0 with a = 5 rad/s² approaching its upper bound at full speed: it always stops in range.
        let b = Bounds {
            lower: vec![-1.0],
            upper: vec![1.0],
            velocity: vec![2.0],
            acceleration: vec![5.0],
            enforce: true,
        };
        let (dt, mut q, mut qd) = (0.001, 0.0, 0.0);
        let mut out = TickBox::new(1);
        for _ in 0..3000 {
            b.tick_box(&[q], &[qd], dt, &mut out);
            let next = out.hi[0];
            assert!(next <= 1.0 && (next - q).abs() <= 2.0 * dt * (1.0 + 1e-12));
            assert!(((next - q) / dt - qd).abs() <= 5.0 * dt * (1.0 + 1e-9) || out.acceleration_dropped);
            qd = (next - q) / dt;
            q = next;
        }
        assert!(q > 0.99, "reaches the bound: {q}");
    }
}

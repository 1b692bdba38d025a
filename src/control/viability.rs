//! Braking viability of one joint under velocity, acceleration and jerk limits, in discrete time.
//!
//! Units: position \[rad or m\], velocity [rad/s or m/s], acceleration [rad/s² or m/s²], the tick
//! period `dt` \[s\]. Convention: the state of a joint after command `k` is its command and the
//! backward differences a 1 kHz interface computes from the commands,
//!
//! ```text
//! v_k = (q_k − q_{k−1}) / dt,   a_k = (v_k − v_{k−1}) / dt,   j_k = (a_k − a_{k−1}) / dt,
//! ```
//!
//! with rest (`v = a = 0`) before the first command. Choosing the next command is choosing the next
//! acceleration `x = a_{k+1}`: `v_{k+1} = v_k + x dt`, `q_{k+1} = q_k + v_{k+1} dt`. The limits are
//! `|v| ≤ V`, `|a| ≤ A`, `|j| ≤ J`, i.e. `|x − a_k| ≤ δ` with `δ = J dt`.
//!
//! **Upward braking policy.** From a state moving up (`v > 0` or `a > 0`), the joint is stopped by
//! the feedback law
//!
//! ```text
//! x = max(a − δ, −A)                       ramp the acceleration down as fast as the jerk allows
//! unless  v + x dt + dt R(x) < 0 :  x = r(v)  release: ramp back to 0 without reversing
//! ```
//!
//! where `R(x) = Σ_{i≥1} min(0, x + iδ)` is the velocity (÷ dt) still lost when the acceleration
//! is ramped back from `x < 0` to 0 at the jerk limit, and `r(v)` the acceleration from which that
//! release ends exactly at rest. The policy obeys all three rate limits, ends at rest (`v = a = 0`)
//! and never reverses, so the highest position it reaches, [`brake_peak`], is where the joint stops.
//! Being a feedback law, its continuation from the state it produces is its own tail: a state whose
//! braking peak lies within the range has a successor (the policy's own step) whose peak does too.
//! The tick box of [`super::limits`] keeps only commands whose peak lies within the range, so the box
//! is never empty. Downward braking is the mirror image (`q, v, a → −q, −v, −a`).
//!
//! Cost: the ramp phases take at most `2A/δ + 2` steps, the hold at `−A` and the release are closed
//! forms.

/// The rate limits of one joint as the braking analysis uses them (`∞` where none is given).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    /// Velocity limit `V`.
    pub velocity: f64,
    /// Acceleration limit `A`.
    pub acceleration: f64,
    /// Acceleration change per tick `δ = J dt`.
    pub delta: f64,
    /// Tick period `dt` \[s\].
    pub dt: f64,
}

/// Upper bound on the ramp steps of one braking (guards against a degenerate input).
const MAX_STEPS: usize = 1 << 20;

/// `R(x) = Σ_{i≥1} min(0, x + iδ)`: what ramping the acceleration from `x` up to 0 at `δ` per tick
/// adds to the velocity, divided by `dt` (≤ 0; 0 for `x ≥ −δ` or `δ = ∞`).
pub fn release_loss(x: f64, delta: f64) -> f64 {
    if x >= 0.0 || !delta.is_finite() {
        return 0.0;
    }
    let p = ((-x / delta).ceil() - 1.0).max(0.0);
    p * x + delta * p * (p + 1.0) / 2.0
}

/// The `x ≥ 0` with `x + Σ_{i≥1} max(0, x − iδ) = w` (`w ≥ 0`): the largest next acceleration after
/// which ramping it down to 0 at `δ` per tick adds at most `w dt` to the velocity.
fn ramp_solution(w: f64, delta: f64) -> f64 {
    if w <= 0.0 {
        return w;
    }
    if !delta.is_finite() {
        return w;
    }
    let p = (((1.0 + 8.0 * w / delta).sqrt() - 1.0) / 2.0).floor().max(0.0);
    let x = (w + delta * p * (p + 1.0) / 2.0) / (1.0 + p);
    x.clamp(p * delta, (p + 1.0) * delta)
}

/// The largest next acceleration `x` keeping the velocity within `V` now and while the acceleration
/// is ramped back to 0 (`v + x dt + dt Σ_{i≥1} max(0, x − iδ) ≤ V`).
pub fn velocity_cap(v: f64, r: &Rates) -> f64 {
    if !r.velocity.is_finite() {
        return f64::INFINITY;
    }
    ramp_solution((r.velocity - v) / r.dt, r.delta)
}

/// `r(v)` for `v ≥ 0`: the acceleration `x ≤ 0` from which the jerk-limited release ends exactly at
/// rest (`v + x dt + dt R(x) = 0`).
fn release_acceleration(v: f64, r: &Rates) -> f64 {
    -ramp_solution(v / r.dt, r.delta)
}

/// The highest position reached by the upward braking policy from the state `(q, v, a)` (see the
/// module docs); `q` itself when the joint is not moving up. `∞` when it cannot stop (no
/// acceleration and no jerk limit never happens here: the joint then stops within one tick).
pub fn brake_peak(q: f64, v: f64, a: f64, r: &Rates) -> f64 {
    let (mut q, mut v, mut a) = (q, v, a);
    let dt = r.dt;
    let amax = r.acceleration;
    let mut peak = q;
    for _ in 0..MAX_STEPS {
        if v <= 0.0 && a <= 0.0 {
            return peak;
        }
        let mut x = (a - r.delta).max(-amax);
        if x == f64::NEG_INFINITY {
            // Neither an acceleration nor a jerk limit: the velocity can drop to 0 at once.
            x = -v / dt;
        }
        if v + dt * (x + release_loss(x, r.delta)) < 0.0 {
            // Release: from r(v) the acceleration ramps back to 0 at δ per tick and the velocity
            // ends at 0; the displacement of that ramp in closed form.
            let xr = release_acceleration(v.max(0.0), r).max(-amax);
            if xr > a + r.delta {
                // Not releasable without reversing (a state no braking reaches): step by step.
                a += r.delta;
                v += dt * a;
                q += dt * v;
                peak = peak.max(q);
                continue;
            }
            let x = xr;
            let v1 = v + dt * x;
            let q1 = q + dt * v1;
            peak = peak.max(q1);
            if v1 <= 0.0 {
                return peak;
            }
            let p = if r.delta.is_finite() { ((-x / r.delta).ceil() - 1.0).max(0.0) } else { 0.0 };
            let rest = if p > 0.0 {
                dt * (p * v1 + dt * (x * p * (p + 1.0) / 2.0 + r.delta * p * (p + 1.0) * (p + 2.0) / 6.0))
            } else {
                0.0
            };
            return peak.max(q1 + rest.max(0.0));
        }
        if x == -amax && a == -amax {
            // Hold at −A: step s gives v − s A dt; it stays allowed while v − s A dt + dt R(−A) ≥ 0.
            let c = release_loss(-amax, r.delta);
            let m = ((v + dt * c) / (amax * dt)).floor();
            if m >= 2.0 {
                let k = m - 1.0;
                q += dt * (k * v - amax * dt * k * (k + 1.0) / 2.0);
                v -= k * amax * dt;
                peak = peak.max(q);
                continue;
            }
        }
        a = x;
        v += dt * x;
        q += dt * v;
        peak = peak.max(q);
    }
    f64::INFINITY
}

/// The one-tick interval `[lo, hi]` of next accelerations allowed by the rate limits alone (jerk,
/// acceleration, and velocity with its ramp-down) from velocity `v` and acceleration `a`.
pub fn rate_interval(v: f64, a: f64, r: &Rates) -> (f64, f64) {
    let hi = (a + r.delta).min(r.acceleration).min(velocity_cap(v, r));
    let lo = (a - r.delta).max(-r.acceleration).max(-velocity_cap(-v, r));
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panda1() -> Rates {
        Rates { velocity: 2.175, acceleration: 7.5, delta: 3750.0 * 1e-3, dt: 1e-3 }
    }

    /// Simulates the policy step by step (no closed forms) and returns its peak and final state.
    fn simulate(q: f64, v: f64, a: f64, r: &Rates) -> (f64, f64, f64, f64) {
        let (mut q, mut v, mut a) = (q, v, a);
        let mut peak = q;
        for _ in 0..100_000 {
            if v <= 1e-15 && a <= 0.0 {
                break;
            }
            let mut x = (a - r.delta).max(-r.acceleration);
            if v + r.dt * (x + release_loss(x, r.delta)) < 0.0 {
                x = release_acceleration(v.max(0.0), r).min(a + r.delta);
            }
            assert!((x - a).abs() <= r.delta * (1.0 + 1e-12) + 1e-12, "jerk {x} after {a}");
            assert!(x.abs() <= r.acceleration * (1.0 + 1e-12), "acceleration {x}");
            a = x;
            v += r.dt * x;
            q += r.dt * v;
            assert!(v <= r.velocity * (1.0 + 1e-12) && v >= -1e-12, "velocity {v}");
            peak = peak.max(q);
        }
        (peak, q, v, a)
    }

    #[test]
    fn release_loss_sums_the_ramp() {
        let d = 2.0;
        for x in [-7.3, -6.0, -2.0, -1.0, 0.5] {
            let direct: f64 = (1..100).map(|i| (x + i as f64 * d).min(0.0)).sum();
            approx::assert_relative_eq!(release_loss(x, d), direct, epsilon = 1e-12);
        }
    }

    #[test]
    fn closed_forms_match_the_step_by_step_policy() {
        let r = panda1();
        let mut rng = 12345u64;
        let mut next = || {
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let v = next() * r.velocity;
            let a = (2.0 * next() - 1.0) * r.acceleration;
            if v - r.dt * release_loss(-a, r.delta) > r.velocity {
                continue; // not a state the rate limits allow: the ramp-down would exceed V
            }
            let (peak, _, vf, af) = simulate(0.0, v, a, &r);
            let fast = brake_peak(0.0, v, a, &r);
            assert!((fast - peak).abs() <= 1e-12, "v {v} a {a}: closed form {fast}, steps {peak}");
            assert!(vf.abs() < 1e-9 && af.abs() <= r.delta, "ends at rest: v {vf} a {af}");
        }
    }

    #[test]
    fn velocity_cap_keeps_the_ramp_down_below_the_limit() {
        let r = panda1();
        for v in [0.0, 1.0, 2.0, 2.17, 2.175] {
            let x = velocity_cap(v, &r);
            let mut vv = v + r.dt * x;
            let mut a = x;
            while a > 0.0 {
                a = (a - r.delta).max(0.0);
                vv += r.dt * a;
            }
            assert!(vv <= r.velocity * (1.0 + 1e-14), "v {v}: peak {vv}");
            assert!(vv >= r.velocity - 1e-9 || x >= r.acceleration, "tight: {vv}");
        }
    }

    #[test]
    fn without_acceleration_limits_a_joint_stops_in_one_tick() {
        let r = Rates { velocity: 2.0, acceleration: f64::INFINITY, delta: f64::INFINITY, dt: 1e-3 };
        assert_eq!(brake_peak(0.5, 2.0, 0.0, &r), 0.5);
    }
}

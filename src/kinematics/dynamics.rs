//! Joint torques by inverse dynamics: the recursive Newton–Euler algorithm (RNEA).
//!
//! # Model
//!
//! Each actuated joint `k` moves one rigid body: the union of the links rigidly attached between
//! joint `k` and the next actuated joint (links `links[segments[k].joint + 1 ..= next joint index]`,
//! the same grouping as [`Chain::link_radius`]; the last body also carries every link up to the tip).
//! The fixed joints between those links place them by their URDF origins, and joints **locked** by
//! [`Chain::locked`] place them by their origin followed by their motion at the locked value, exactly
//! as [`Chain::new`] folds them into the compiled placements. Each link's [`Inertial`] (mass, centre
//! of mass and inertia-frame rotation in the link frame, inertia about the centre of mass) is
//! expressed in joint `k`'s moved frame and the parts are merged with the parallel-axis theorem into a
//! mass `m` \[kg\], a centre of mass `c` \[m\] and an inertia `I_c` about `c` \[kg·m²\]. Links without an
//! inertial contribute nothing; links before the first actuated joint sit on the fixed base and do not
//! matter. [`Dynamics::new`] does this once.
//!
//! # Frames
//!
//! Body `k`'s frame is joint `k`'s frame after its motion ([`crate::kinematics::forward`]' `frames[k]`), which
//! is also the frame of the link the joint moves. With `(R_k, p_k)` the pose of frame `k` in frame
//! `k − 1` (the base for `k = 0`): `R_k = P_k.rot · Rot(a_k, q_k)`, `p_k = P_k.trans` for a revolute
//! joint and `R_k = P_k.rot`, `p_k = P_k.trans + P_k.rot · a_k q_k` for a prismatic one, where `P_k`
//! is the compiled [`crate::model::chain::Segment::placement`] and `a_k` the unit axis (the same in frame `k`).
//! Every quantity of body `k` below is expressed in frame `k`.
//!
//! # Recursion
//!
//! Forward pass, `k = 0 … n−1`, starting from the base with `ω = ω̇ = 0` and origin acceleration
//! `v̇ = −g` (gravity \[m/s²\] in the base frame: accelerating the base upwards is the same as gravity
//! pulling the bodies down):
//!
//! * revolute: `ω_k = R_kᵀ ω_{k−1} + a q̇_k`, `ω̇_k = R_kᵀ ω̇_{k−1} + (R_kᵀ ω_{k−1}) × a q̇_k + a q̈_k`,
//!   `v̇_k = R_kᵀ (v̇_{k−1} + ω̇_{k−1} × p_k + ω_{k−1} × (ω_{k−1} × p_k))`;
//! * prismatic: `ω_k = R_kᵀ ω_{k−1}`, `ω̇_k = R_kᵀ ω̇_{k−1}`, and `v̇_k` as above plus
//!   `2 ω_k × a q̇_k + a q̈_k`;
//! * then the centre-of-mass acceleration `v̇_c = v̇_k + ω̇_k × c + ω_k × (ω_k × c)`, the net force
//!   `F_k = m v̇_c` \[N\] and the net moment about the centre of mass `N_k = I_c ω̇_k + ω_k × I_c ω_k`
//!   \[N·m\].
//!
//! Backward pass, `k = n−1 … 0`, with `f_n = n_n = 0`: the force and moment that body `k − 1` exerts
//! on body `k` at frame `k`'s origin are `f_k = R_{k+1} f_{k+1} + F_k` and
//! `n_k = N_k + R_{k+1} n_{k+1} + c × F_k + p_{k+1} × (R_{k+1} f_{k+1})`; the joint torque is
//! `τ_k = a · n_k` \[N·m\] (revolute) or the joint force `τ_k = a · f_k` \[N\] (prismatic).
//!
//! The two passes run as one recursion on the call stack (the forward pass on the way down, the
//! backward pass on the way back), so [`Dynamics::torques`] allocates nothing whatever the number of
//! joints.
//!
//! # Sign convention
//!
//! `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)`: `τ_k` is the generalised force the actuator of joint `k` applies
//! to its child body, positive along the joint axis (it drives `q_k` up), in `q` order. Here
//! `g(q) = ∂V/∂q` with the potential energy `V(q) = −Σ m_b g·x_b(q)` (`x_b` a body's centre of mass
//! in the base frame), so at rest `τ` holds the arm against gravity. No friction, no rotor inertia.
//!
//! Units: metres, radians, seconds, kilograms; torques in N·m (forces in N for prismatic joints).

use crate::error::{Error, Result, check_finite};
use crate::model::chain::{Chain, Transform};
use crate::model::joint::{Inertial, JointKind};
use crate::scalar::{IDENTITY, Mat3, Vec3, axis_angle, cross, dot, mat_mul, mat_t_vec, mat_vec};

/// The mass properties of the rigid body moved by one actuated joint, in that joint's moved frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass in the joint's moved frame \[m\] (the origin when the mass is zero).
    pub com: Vec3<f64>,
    /// Inertia tensor about the centre of mass, in the joint's moved frame, rows first \[kg·m²\].
    pub inertia: Mat3<f64>,
}

impl Body {
    /// The body with no mass.
    pub const ZERO: Body = Body { mass: 0.0, com: [0.0; 3], inertia: [[0.0; 3]; 3] };
}

/// Inverse dynamics of a [`Chain`], with the combined rigid bodies pre-computed.
///
/// Build it once per chain with [`Dynamics::new`] and call [`Dynamics::torques`] per state; it must
/// be used with the chain it was built from (the number of joints is checked, the rest is not).
#[derive(Debug, Clone, PartialEq)]
pub struct Dynamics {
    bodies: Vec<Body>,
}

/// Rejects non-finite or negative mass properties with a message naming the link.
fn check_inertial(link: &str, i: &Inertial) -> Result<()> {
    let bad = |what: &str| Err(Error::Chain(format!("link '{link}': inertial {what}")));
    if !(i.mass.is_finite() && i.mass >= 0.0) {
        return bad(&format!("mass {} must be finite and >= 0 [kg]", i.mass));
    }
    if i.com.iter().any(|v| !v.is_finite()) {
        return bad(&format!("origin {:?} must be finite [m]", i.com));
    }
    if i.rotation.iter().flatten().any(|v| !v.is_finite()) {
        return bad("rotation must be finite");
    }
    if i.inertia.iter().flatten().any(|v| !v.is_finite()) {
        return bad("inertia must be finite [kg·m²]");
    }
    Ok(())
}

/// `r · s · rᵀ` for 3×3 matrices.
fn rotate_tensor(r: &Mat3<f64>, s: &Mat3<f64>) -> Mat3<f64> {
    let rs = mat_mul(r, s);
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = rs[i][0] * r[j][0] + rs[i][1] * r[j][1] + rs[i][2] * r[j][2];
        }
    }
    out
}

impl Dynamics {
    /// Combines the links of `chain` into one rigid body per actuated joint (see the module
    /// documentation), accounting for the fixed and locked joints between them.
    ///
    /// Errors with [`Error::Chain`] when an inertial has a non-finite value or a negative mass. The
    /// inertia tensors are symmetrised (`(I + Iᵀ)/2`); they are not checked for positive
    /// definiteness.
    pub fn new(chain: &Chain) -> Result<Self> {
        let joints = chain.joints();
        let links = chain.links();
        let segments = chain.segments();
        let mut bodies = Vec::with_capacity(segments.len());
        for (k, seg) in segments.iter().enumerate() {
            let first = seg.joint + 1;
            let last = segments.get(k + 1).map(|s| s.joint).unwrap_or(joints.len());
            // Pass 1: poses of the links in body k's frame, and the total mass and first moment.
            let mut mass = 0.0;
            let mut moment = [0.0; 3];
            let mut pose = Transform::IDENTITY;
            for l in first..=last {
                if l > first {
                    pose = pose.then(&link_motion(chain, l - 1));
                }
                if let Some(i) = &links[l].inertial {
                    check_inertial(&links[l].name, i)?;
                    let c = transform_point(&pose, &i.com);
                    mass += i.mass;
                    for a in 0..3 {
                        moment[a] += i.mass * c[a];
                    }
                }
            }
            let com =
                if mass > 0.0 { [moment[0] / mass, moment[1] / mass, moment[2] / mass] } else { [0.0; 3] };
            // Pass 2: inertia about the combined centre of mass (parallel-axis theorem).
            let mut inertia = [[0.0; 3]; 3];
            let mut pose = Transform::IDENTITY;
            for l in first..=last {
                if l > first {
                    pose = pose.then(&link_motion(chain, l - 1));
                }
                if let Some(i) = &links[l].inertial {
                    let mut sym = [[0.0; 3]; 3];
                    for a in 0..3 {
                        for b in 0..3 {
                            sym[a][b] = 0.5 * (i.inertia[a][b] + i.inertia[b][a]);
                        }
                    }
                    let rot = mat_mul(&pose.rot, &i.rotation);
                    let local = rotate_tensor(&rot, &sym);
                    let c = transform_point(&pose, &i.com);
                    let d = [c[0] - com[0], c[1] - com[1], c[2] - com[2]];
                    let d2 = dot(&d, &d);
                    for a in 0..3 {
                        for b in 0..3 {
                            let delta = if a == b { d2 } else { 0.0 };
                            inertia[a][b] += local[a][b] + i.mass * (delta - d[a] * d[b]);
                        }
                    }
                }
            }
            bodies.push(Body { mass, com, inertia });
        }
        Ok(Dynamics { bodies })
    }

    /// The combined bodies, one per actuated joint in `q` order, each in its joint's moved frame.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Joint torques `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)` written into `out`, one per actuated joint in
    /// `q` order: \[N·m\] for revolute joints, \[N\] for prismatic ones.
    ///
    /// `q` [rad or m], `qd` [rad/s or m/s], `qdd` [rad/s² or m/s²] and `out` need `chain.dof()`
    /// entries; `gravity` \[m/s²\] is the gravitational acceleration in the base frame (e.g.
    /// `[0, 0, −9.81]`). Errors with [`Error::Dimension`] on a size mismatch (including a chain whose
    /// number of joints differs from the one this was built for) and [`Error::Parameter`] on a
    /// non-finite input. Allocates nothing.
    pub fn torques(
        &self,
        chain: &Chain,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        gravity: [f64; 3],
        out: &mut [f64],
    ) -> Result<()> {
        let n = self.bodies.len();
        if chain.dof() != n {
            return Err(Error::Dimension { what: "chain degrees of freedom", expected: n, got: chain.dof() });
        }
        for (what, v) in [("q", q), ("qd", qd), ("qdd", qdd)] {
            if v.len() != n {
                return Err(Error::Dimension { what, expected: n, got: v.len() });
            }
            check_finite(what, v)?;
        }
        if out.len() != n {
            return Err(Error::Dimension { what: "torque output", expected: n, got: out.len() });
        }
        check_finite("gravity", &gravity)?;
        let base = State { w: [0.0; 3], wd: [0.0; 3], vd: [-gravity[0], -gravity[1], -gravity[2]] };
        let mut ctx = Ctx { chain, bodies: &self.bodies, q, qd, qdd, out };
        ctx.body(0, &base);
        Ok(())
    }
}

/// Motion state of a frame, in that frame: angular velocity \[rad/s\], angular acceleration \[rad/s²\]
/// and linear acceleration of the origin \[m/s²\] (gravity included).
struct State {
    w: Vec3<f64>,
    wd: Vec3<f64>,
    vd: Vec3<f64>,
}

/// The inputs of one RNEA evaluation.
struct Ctx<'a> {
    chain: &'a Chain,
    bodies: &'a [Body],
    q: &'a [f64],
    qd: &'a [f64],
    qdd: &'a [f64],
    out: &'a mut [f64],
}

impl Ctx<'_> {
    /// Forward pass for body `k` given its parent's state, recursion into the children, then the
    /// backward pass: returns the force \[N\] and moment \[N·m\] that the parent exerts on body `k`,
    /// expressed in the parent's frame and taken about the parent frame's origin.
    fn body(&mut self, k: usize, parent: &State) -> (Vec3<f64>, Vec3<f64>) {
        let seg = &self.chain.segments()[k];
        let a = seg.axis;
        let (qk, qdk, qddk) = (self.q[k], self.qd[k], self.qdd[k]);
        let (rot, p) = if seg.prismatic {
            let s = mat_vec(&seg.placement.rot, &a);
            let t = seg.placement.trans;
            (seg.placement.rot, [t[0] + s[0] * qk, t[1] + s[1] * qk, t[2] + s[2] * qk])
        } else {
            (mat_mul(&seg.placement.rot, &axis_angle(&a, qk)), seg.placement.trans)
        };
        // Forward pass.
        let w_in = mat_t_vec(&rot, &parent.w);
        let wd_in = mat_t_vec(&rot, &parent.wd);
        let wp = cross(&parent.w, &p);
        let acc = add3(&add3(&parent.vd, &cross(&parent.wd, &p)), &cross(&parent.w, &wp));
        let mut vd = mat_t_vec(&rot, &acc);
        let (w, wd) = if seg.prismatic {
            let c = cross(&w_in, &a);
            for i in 0..3 {
                vd[i] += 2.0 * c[i] * qdk + a[i] * qddk;
            }
            (w_in, wd_in)
        } else {
            let c = cross(&w_in, &a);
            let w = [w_in[0] + a[0] * qdk, w_in[1] + a[1] * qdk, w_in[2] + a[2] * qdk];
            let wd = [
                wd_in[0] + c[0] * qdk + a[0] * qddk,
                wd_in[1] + c[1] * qdk + a[1] * qddk,
                wd_in[2] + c[2] * qdk + a[2] * qddk,
            ];
            (w, wd)
        };
        let body = &self.bodies[k];
        let com = body.com;
        let vc = add3(&add3(&vd, &cross(&wd, &com)), &cross(&w, &cross(&w, &com)));
        let force = [body.mass * vc[0], body.mass * vc[1], body.mass * vc[2]];
        let iw = mat_vec(&body.inertia, &w);
        let moment = add3(&mat_vec(&body.inertia, &wd), &cross(&w, &iw));
        let state = State { w, wd, vd };
        // Children (their force and moment already in this frame, about this origin).
        let (fc, nc) =
            if k + 1 < self.bodies.len() { self.body(k + 1, &state) } else { ([0.0; 3], [0.0; 3]) };
        // Backward pass.
        let f = add3(&fc, &force);
        let n = add3(&add3(&moment, &nc), &cross(&com, &force));
        self.out[k] = if seg.prismatic { dot(&a, &f) } else { dot(&a, &n) };
        let f_parent = mat_vec(&rot, &f);
        let n_parent = add3(&mat_vec(&rot, &n), &cross(&p, &f_parent));
        (f_parent, n_parent)
    }
}

/// `a + b`.
#[inline(always)]
fn add3(a: &Vec3<f64>, b: &Vec3<f64>) -> Vec3<f64> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `t · x`.
fn transform_point(t: &Transform, x: &Vec3<f64>) -> Vec3<f64> {
    add3(&mat_vec(&t.rot, x), &t.trans)
}

/// The constant transform from the parent link of joint `j` (fixed or locked) to its child link:
/// its origin, then its motion at the locked value for a locked joint.
fn link_motion(chain: &Chain, j: usize) -> Transform {
    let joint = &chain.joints()[j];
    let origin = Transform::from_origin(&joint.origin);
    let lock = chain.locked().iter().find(|(n, _)| *n == joint.name).map(|(_, v)| *v);
    match (joint.kind, lock) {
        (JointKind::Fixed, _) | (_, None) => origin,
        (JointKind::Prismatic, Some(v)) => {
            let a = joint.axis;
            origin.then(&Transform { rot: IDENTITY, trans: [a[0] * v, a[1] * v, a[2] * v] })
        }
        (_, Some(v)) => origin.then(&Transform { rot: axis_angle(&joint.axis, v), trans: [0.0; 3] }),
    }
}

/// Joint torques at one state (builds a [`Dynamics`] and allocates the result; in loops build the
/// [`Dynamics`] once and call [`Dynamics::torques`]).
///
/// `q` [rad or m], `qd` [rad/s or m/s], `qdd` [rad/s² or m/s²], `gravity` \[m/s²\] in the base frame.
/// Returns one torque \[N·m\] (force \[N\] for a prismatic joint) per actuated joint, in `q` order.
pub fn inverse_dynamics(
    chain: &Chain,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    gravity: [f64; 3],
) -> Result<Vec<f64>> {
    let dynamics = Dynamics::new(chain)?;
    let mut out = vec![0.0; chain.dof()];
    dynamics.torques(chain, q, qd, qdd, gravity, &mut out)?;
    Ok(out)
}

/// Joint torques along a joint trajectory sampled every `dt` \[s\]: one torque vector [N·m or N] per
/// sample of `qs` [rad or m].
///
/// Velocities and accelerations come from finite differences of the samples, all of second order
/// in `dt` (exact for trajectories quadratic in time):
///
/// * interior samples, central: `q̇_i = (q_{i+1} − q_{i−1}) / 2dt`,
///   `q̈_i = (q_{i+1} − 2 q_i + q_{i−1}) / dt²`;
/// * first and last samples, one-sided: `q̇_0 = (−3 q_0 + 4 q_1 − q_2) / 2dt`,
///   `q̈_0 = (2 q_0 − 5 q_1 + 4 q_2 − q_3) / dt²` (mirrored at the end).
///
/// With fewer samples the order drops: 3 samples use the single second difference for every
/// acceleration (first order at the ends); 2 samples use the forward difference for both
/// velocities (first order) and zero acceleration; a single sample is taken at rest (gravity
/// torques only); an empty trajectory gives an empty result. Angles are
/// differenced as given (no wrapping of continuous joints).
///
/// Errors with [`Error::Parameter`] when `dt` is not finite and positive or a value is not finite,
/// and [`Error::Dimension`] when a sample does not have `chain.dof()` entries.
pub fn torques_along(chain: &Chain, qs: &[Vec<f64>], dt: f64, gravity: [f64; 3]) -> Result<Vec<Vec<f64>>> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::parameter("dt", dt, "a finite time step > 0 [s]"));
    }
    let n = chain.dof();
    for q in qs {
        if q.len() != n {
            return Err(Error::Dimension { what: "trajectory sample", expected: n, got: q.len() });
        }
        check_finite("trajectory sample", q)?;
    }
    let dynamics = Dynamics::new(chain)?;
    let m = qs.len();
    let mut qd = vec![0.0; n];
    let mut qdd = vec![0.0; n];
    let mut result = Vec::with_capacity(m);
    for i in 0..m {
        for j in 0..n {
            let x = |s: usize| qs[s][j];
            (qd[j], qdd[j]) = match m {
                1 => (0.0, 0.0),
                2 => ((x(1) - x(0)) / dt, 0.0),
                _ => {
                    let v = if i == 0 {
                        (-3.0 * x(0) + 4.0 * x(1) - x(2)) / (2.0 * dt)
                    } else if i == m - 1 {
                        (3.0 * x(i) - 4.0 * x(i - 1) + x(i - 2)) / (2.0 * dt)
                    } else {
                        (x(i + 1) - x(i - 1)) / (2.0 * dt)
                    };
                    let a = if m == 3 {
                        (x(0) - 2.0 * x(1) + x(2)) / (dt * dt)
                    } else if i == 0 {
                        (2.0 * x(0) - 5.0 * x(1) + 4.0 * x(2) - x(3)) / (dt * dt)
                    } else if i == m - 1 {
                        (2.0 * x(i) - 5.0 * x(i - 1) + 4.0 * x(i - 2) - x(i - 3)) / (dt * dt)
                    } else {
                        (x(i + 1) - 2.0 * x(i) + x(i - 1)) / (dt * dt)
                    };
                    (v, a)
                }
            };
        }
        let mut tau = vec![0.0; n];
        dynamics.torques(chain, &qs[i], &qd, &qdd, gravity, &mut tau)?;
        result.push(tau);
    }
    Ok(result)
}

//! Forward kinematics written once over the generic [`Scalar`], and the geometric Jacobian.
//!
//! Frames: every pose is expressed in the base frame (the chain's root link). For actuated joint `k`
//! the frame `frames[k]` is the joint frame after its motion: its origin is the joint's position and
//! link `k` (the body moved by joint `k`) runs from `frames[k].p` to `frames[k + 1].p`; `frames[n]` is
//! the tip frame. Units: metres and radians.
//!
//! Recursion, for `k = 0 … n−1` with `(R, p)` the previous frame (the base for `k = 0`):
//! `R' = R·R_k`, `p' = p + R·t_k` (the constant placement), then `R_k(q) = R'·Rot(a_k, q_k)`
//! (Rodrigues) for a revolute joint, or `p_k(q) = p' + R'·a_k q_k` for a prismatic one. The tip adds
//! the constant tip placement. Plain arithmetic only, so that nested duals run the same code.

use crate::model::chain::Chain;
use crate::scalar::{
    Dual64, Mat3, Scalar, Vec3, add_scaled, axis_angle_sc, c, lift3, mat_mul, mat_mul_f64, mat_vec,
};

/// A frame's pose in the base frame: `x_base = r · x_frame + p`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame<T> {
    /// Rotation, rows first: the columns are the frame's axes in the base frame.
    pub r: Mat3<T>,
    /// Origin \[m\].
    pub p: Vec3<T>,
}

impl<T: Scalar> Default for Frame<T> {
    fn default() -> Self {
        Frame { r: crate::scalar::lift33(&crate::scalar::IDENTITY), p: [T::zero(); 3] }
    }
}

impl<T: Scalar> Frame<T> {
    /// The real part of the frame.
    pub fn re(&self) -> Frame<f64> {
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = self.r[i][j].re();
            }
        }
        Frame { r, p: crate::scalar::re3(&self.p) }
    }
}

/// Computes the frame of every actuated joint and of the tip.
///
/// `frames` must hold `chain.dof() + 1` entries and `q` `chain.dof()`; sizes are checked by the
/// public wrappers (this is the allocation-free inner kernel).
#[inline]
pub fn forward<T: Scalar>(chain: &Chain, q: &[T], frames: &mut [Frame<T>]) {
    forward_with_trig(chain, q, |k| q[k].sin_cos(), frames);
}

/// [`forward`] with the sine and cosine of each revolute joint's position supplied by `trig(k)`
/// (`(sin q_k, cos q_k)`; not called for prismatic joints), e.g. from a cache.
#[inline]
pub fn forward_with_trig<T: Scalar>(
    chain: &Chain,
    q: &[T],
    trig: impl Fn(usize) -> (T, T),
    frames: &mut [Frame<T>],
) {
    debug_assert_eq!(q.len(), chain.dof());
    debug_assert_eq!(frames.len(), chain.dof() + 1);
    let mut r: Mat3<T> = crate::scalar::lift33(&crate::scalar::IDENTITY);
    let mut p: Vec3<T> = [T::zero(); 3];
    for (k, seg) in chain.segments().iter().enumerate() {
        let t = mat_vec(&r, &lift3(&seg.placement.trans));
        p = [p[0] + t[0], p[1] + t[1], p[2] + t[2]];
        if !seg.rot_identity {
            r = mat_mul_f64(&r, &seg.placement.rot);
        }
        if seg.prismatic {
            let a = mat_vec(&r, &lift3(&seg.axis));
            p = add_scaled(&p, q[k], &a);
        } else if let Some((a, b, sign)) = seg.principal {
            // r · Rot(±e_axis, q): only the two columns a, b orthogonal to the axis change.
            let (s0, co) = trig(k);
            let s = s0 * sign;
            for row in r.iter_mut() {
                let (ra, rb) = (row[a], row[b]);
                row[a] = ra * co + rb * s;
                row[b] = rb * co - ra * s;
            }
        } else {
            let (s, co) = trig(k);
            r = mat_mul(&r, &axis_angle_sc(&seg.axis, s, co));
        }
        frames[k] = Frame { r, p };
    }
    let tip = chain.tip_placement();
    let t = mat_vec(&r, &lift3(&tip.trans));
    frames[chain.dof()] = Frame { r: mat_mul_f64(&r, &tip.rot), p: [p[0] + t[0], p[1] + t[1], p[2] + t[2]] };
}

/// [`forward`] on `f64` with the sines and cosines of [`crate::kinematics::trig`] (within 1 ulp of
/// libm's, which [`forward`] uses through num-dual): the same bits as the batch kernel
/// [`crate::kinematics::batch`], and as [`tip_pose`] and [`frames`].
#[inline]
pub fn forward_f64(chain: &Chain, q: &[f64], frames: &mut [Frame<f64>]) {
    forward_with_trig(chain, q, |k| crate::kinematics::trig::sin_cos(q[k]), frames);
}

/// The tip pose at `q`, by [`forward_f64`] (allocates the frame buffer; use [`forward_f64`] in
/// loops).
pub fn tip_pose(chain: &Chain, q: &[f64]) -> crate::Result<Frame<f64>> {
    chain.check_q(q)?;
    let mut frames = vec![Frame::default(); chain.dof() + 1];
    forward_f64(chain, q, &mut frames);
    Ok(frames[chain.dof()])
}

/// All frames at `q`, by [`forward_f64`] (allocates).
pub fn frames(chain: &Chain, q: &[f64]) -> crate::Result<Vec<Frame<f64>>> {
    chain.check_q(q)?;
    let mut frames = vec![Frame::default(); chain.dof() + 1];
    forward_f64(chain, q, &mut frames);
    Ok(frames)
}

/// The geometric Jacobian of the tip, 6 rows `[vx, vy, vz, wx, wy, wz]` by `n` columns, in the base
/// frame: the linear part is the velocity of the tip origin, the angular part the angular velocity.
///
/// Obtained by forward-mode automatic differentiation of [`forward`]: column `k` is
/// `[∂p/∂q_k; vee(∂R/∂q_k · Rᵀ)]`, one [`Dual64`] pass per joint.
pub fn jacobian(chain: &Chain, q: &[f64]) -> crate::Result<nalgebra::DMatrix<f64>> {
    chain.check_q(q)?;
    let n = chain.dof();
    let mut jac = nalgebra::DMatrix::zeros(6, n);
    let mut qd = vec![Dual64::from(0.0); n];
    let mut frames = vec![Frame::<Dual64>::default(); n + 1];
    for k in 0..n {
        for (i, qi) in qd.iter_mut().enumerate() {
            *qi = Dual64::new(q[i], if i == k { 1.0 } else { 0.0 });
        }
        forward(chain, &qd, &mut frames);
        let tip = &frames[n];
        for a in 0..3 {
            jac[(a, k)] = tip.p[a].eps;
        }
        // Ṙ Rᵀ = [ω]×
        let mut w = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                w[i][j] = (0..3).map(|l| tip.r[i][l].eps * tip.r[j][l].re).sum::<f64>();
            }
        }
        jac[(3, k)] = 0.5 * (w[2][1] - w[1][2]);
        jac[(4, k)] = 0.5 * (w[0][2] - w[2][0]);
        jac[(5, k)] = 0.5 * (w[1][0] - w[0][1]);
    }
    Ok(jac)
}

/// Position of the point at fraction `lambda` ∈ [0, 1] along link `k`, from joint `k`'s origin to the
/// next joint's origin (or the tip): `x = p_k + λ (p_{k+1} − p_k)`.
#[inline]
pub fn link_point<T: Scalar>(frames: &[Frame<T>], k: usize, lambda: f64) -> Vec3<T> {
    let a = &frames[k].p;
    let b = &frames[k + 1].p;
    let l = c::<T>(lambda);
    [a[0] + l * (b[0] - a[0]), a[1] + l * (b[1] - a[1]), a[2] + l * (b[2] - a[2])]
}

/// Forward kinematics of the tip at `q` as JSON, in the base (root link) frame:
/// `{"position": [x, y, z], "rotation": [[..], [..], [..]], "jacobian": [[..]; 6]}`.
///
/// `position` is the tip origin (m); `rotation` has 3 rows and maps tip coordinates to root
/// coordinates; `jacobian` has 6 rows `[vx, vy, vz, wx, wy, wz]` of `n` entries each (velocity of the
/// tip origin and angular velocity, see [`jacobian`]).
pub fn fk_json(chain: &Chain, q: &[f64]) -> crate::error::Result<serde_json::Value> {
    let pose = tip_pose(chain, q)?;
    let jac = jacobian(chain, q)?;
    let rows: Vec<Vec<f64>> = (0..6).map(|r| (0..chain.dof()).map(|c| jac[(r, c)]).collect()).collect();
    Ok(serde_json::json!({
        "position": pose.p.to_vec(),
        "rotation": pose.r.iter().map(|row| row.to_vec()).collect::<Vec<_>>(),
        "jacobian": rows,
    }))
}

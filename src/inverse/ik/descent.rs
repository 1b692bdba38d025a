//! One attempt of the IK: a damped Levenberg–Marquardt descent of the task residual from a start
//! configuration, every iterate projected into the joint position limits.
//!
//! Residual (base frame, see [`crate::inverse::task`]): `e = x_d ⊖ f(q)`, the position error
//! `p_d − p` \[m\] and, for poses, the rotation vector `log(R_d Rᵀ)` \[rad\] (the robust log map, exact
//! at π). Its derivative is, to first order in `e`, `−J(q)` with `J` the tip's geometric Jacobian
//! (rows of the task), computed in place from the frames: column `k` is
//! `[w_k × (p_tip − o_k); w_k]` for a revolute joint and `[w_k; 0]` for a prismatic one, with
//! `w_k = R_k a_k` the joint's axis and `o_k` its origin in the base frame.
//!
//! Step: `Δq = Jᵀ (J Jᵀ + λ I)⁻¹ e` (the same as `(JᵀJ + λI)⁻¹ Jᵀ e`, solved on the `m × m` side,
//! `m ≤ 6`, by a Cholesky factor in fixed-size arrays), with the damping of Sugihara (2011)
//! `λ = μ (‖e‖² + λ̄)`: small near a solution (Gauss–Newton's quadratic convergence), large far from
//! it or near a singularity. The trial `q + Δq` is clamped into the limits (continuous joints are not
//! bounded); it is accepted when it lowers `‖e‖²`, with `μ` reset to 1, else rejected with `μ`
//! multiplied by 10. The attempt ends converged when the position error is below its tolerance and
//! the orientation angle below its own, or stalled (so that a restart follows) when
//! [`IkSettings::stall_window`] iterations in a row lowered `‖e‖²` by less than
//! [`IkSettings::stall_ratio`] in total, or at [`IkSettings::iterations`].

use std::time::Instant;

use crate::inverse::ik::settings::IkSettings;
use crate::inverse::task::{Target, Task};
use crate::kinematics::forward::{Frame, forward};
use crate::model::chain::Chain;
use crate::scalar::{cross, mat_vec};

/// How an attempt ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Outcome {
    /// Both errors within their tolerances.
    pub converged: bool,
    /// Iterations spent.
    pub iterations: usize,
    /// Whether the deadline stopped it.
    pub timed_out: bool,
    /// `‖e‖²` at the end.
    pub err2: f64,
    /// Position error at the end \[m\].
    pub position: f64,
    /// Orientation angle at the end \[rad\].
    pub orientation: f64,
}

/// The buffers of the descent, sized once for a chain.
#[derive(Debug, Clone)]
pub(crate) struct Descent {
    n: usize,
    task: Task,
    m: usize,
    /// Clamping bounds (±∞ for continuous joints).
    lower: Vec<f64>,
    upper: Vec<f64>,
    frames: Vec<Frame<f64>>,
    trial: Vec<Frame<f64>>,
    /// Geometric Jacobian columns `[vx, vy, vz, wx, wy, wz]` of the task rows (first `m` used).
    jac: Vec<[f64; 6]>,
    q_trial: Vec<f64>,
}

/// `(‖e_p‖, ‖e_R‖, ‖e‖²)` of a residual.
#[inline]
fn norms(task: Task, e: &[f64; 6]) -> (f64, f64, f64) {
    let mp = task.dim().min(3);
    let p2: f64 = e[..mp].iter().map(|v| v * v).sum();
    let r2: f64 = if task == Task::Pose { e[3..].iter().map(|v| v * v).sum() } else { 0.0 };
    (p2.sqrt(), r2.sqrt(), p2 + r2)
}

impl Descent {
    pub(crate) fn new(chain: &Chain, task: Task, lower: Vec<f64>, upper: Vec<f64>) -> Self {
        let n = chain.dof();
        Descent {
            n,
            task,
            m: task.dim(),
            lower,
            upper,
            frames: vec![Frame::default(); n + 1],
            trial: vec![Frame::default(); n + 1],
            jac: vec![[0.0; 6]; n],
            q_trial: vec![0.0; n],
        }
    }

    /// The frames at the configuration the last [`Descent::run`] ended on.
    pub(crate) fn frames(&self) -> &[Frame<f64>] {
        &self.frames
    }

    /// Clamps `q` into the limits.
    #[inline]
    pub(crate) fn clamp(&self, q: &mut [f64]) {
        for (i, v) in q.iter_mut().enumerate() {
            *v = v.clamp(self.lower[i], self.upper[i]);
        }
    }

    /// The residual at `q` (frames into `frames`), and its norms.
    #[inline]
    fn evaluate(
        chain: &Chain,
        task: Task,
        target: &Target,
        q: &[f64],
        frames: &mut [Frame<f64>],
    ) -> ([f64; 6], (f64, f64, f64)) {
        forward(chain, q, frames);
        let mut e = [0.0; 6];
        task.residual(target, &frames[frames.len() - 1], &mut e);
        (e, norms(task, &e))
    }

    /// The geometric Jacobian of the tip at the frames in `self.frames`.
    #[inline]
    fn jacobian(&mut self, chain: &Chain) {
        let tip = self.frames[self.n].p;
        for (k, seg) in chain.segments().iter().enumerate() {
            let f = &self.frames[k];
            let w = mat_vec(&f.r, &seg.axis);
            self.jac[k] = if seg.prismatic {
                [w[0], w[1], w[2], 0.0, 0.0, 0.0]
            } else {
                let v = cross(&w, &[tip[0] - f.p[0], tip[1] - f.p[1], tip[2] - f.p[2]]);
                [v[0], v[1], v[2], w[0], w[1], w[2]]
            };
        }
    }

    /// `Δq = Jᵀ (J Jᵀ + λ I)⁻¹ e` into `dq` (the first `m` rows of the task).
    #[inline]
    fn step(&self, e: &[f64; 6], lambda: f64, dq: &mut [f64]) -> bool {
        let m = self.m;
        // A = J Jᵀ + λ I (lower triangle).
        let mut a = [[0.0f64; 6]; 6];
        for col in &self.jac {
            for i in 0..m {
                let ci = col[i];
                for j in 0..=i {
                    a[i][j] += ci * col[j];
                }
            }
        }
        for (i, row) in a.iter_mut().enumerate().take(m) {
            row[i] += lambda;
        }
        // Cholesky A = L Lᵀ in place (lower triangle).
        for j in 0..m {
            let mut d = a[j][j];
            for k in 0..j {
                d -= a[j][k] * a[j][k];
            }
            if d.is_nan() || d <= 0.0 {
                return false;
            }
            let d = d.sqrt();
            a[j][j] = d;
            for i in j + 1..m {
                let mut s = a[i][j];
                for k in 0..j {
                    s -= a[i][k] * a[j][k];
                }
                a[i][j] = s / d;
            }
        }
        let mut y = *e;
        for i in 0..m {
            let mut s = y[i];
            for k in 0..i {
                s -= a[i][k] * y[k];
            }
            y[i] = s / a[i][i];
        }
        for i in (0..m).rev() {
            let mut s = y[i];
            for k in i + 1..m {
                s -= a[k][i] * y[k];
            }
            y[i] = s / a[i][i];
        }
        for (k, col) in self.jac.iter().enumerate() {
            dq[k] = (0..m).map(|i| col[i] * y[i]).sum();
        }
        true
    }

    /// Descends from `q` (already within the limits), leaving the last accepted iterate in `q` and
    /// its frames in [`Descent::frames`].
    pub(crate) fn run(
        &mut self,
        chain: &Chain,
        target: &Target,
        q: &mut [f64],
        s: &IkSettings,
        deadline: Option<Instant>,
    ) -> Outcome {
        let task = self.task;
        let (mut e, (mut pos, mut ori, mut err2)) = Self::evaluate(chain, task, target, q, &mut self.frames);
        let mut mu = 1.0;
        let mut reference = err2;
        let mut since = 0;
        let mut dq = std::mem::take(&mut self.q_trial);
        let mut outcome = Outcome {
            converged: false,
            iterations: 0,
            timed_out: false,
            err2,
            position: pos,
            orientation: ori,
        };
        for it in 0..=s.iterations {
            if pos <= s.tolerance_position && ori <= s.tolerance_orientation {
                outcome.converged = true;
                break;
            }
            if it == s.iterations {
                break;
            }
            if deadline.is_some_and(|d| Instant::now() >= d) {
                outcome.timed_out = true;
                break;
            }
            outcome.iterations = it + 1;
            self.jacobian(chain);
            if !self.step(&e, mu * (err2 + s.damping), &mut dq) {
                break;
            }
            for i in 0..self.n {
                dq[i] = (q[i] + dq[i]).clamp(self.lower[i], self.upper[i]);
            }
            let (et, (pt, ot, e2t)) = Self::evaluate(chain, task, target, &dq, &mut self.trial);
            if e2t < err2 {
                std::mem::swap(&mut self.frames, &mut self.trial);
                q.copy_from_slice(&dq);
                (e, pos, ori, err2) = (et, pt, ot, e2t);
                mu = 1.0;
            } else {
                mu *= 10.0;
            }
            if err2 < reference * s.stall_ratio {
                reference = err2;
                since = 0;
            } else {
                since += 1;
                if since >= s.stall_window {
                    break;
                }
            }
        }
        self.q_trial = dq;
        outcome.err2 = err2;
        outcome.position = pos;
        outcome.orientation = ori;
        outcome
    }
}

//! Objective terms: `φₑ(q) = Σᵢ wᵢ φᵢ(q)` (paper eq. 27), minimised in the null space of the task.
//!
//! A term is written **once**, generically over the [`Scalar`], by implementing [`Term`]; elude
//! evaluates it on `f64` for values and on dual numbers for its gradient and Hessian, which enter the
//! extended task vector `F = [f; Nᵀ∇φₑ]` and its Jacobian. A term sees, through [`TermContext`], the
//! joint vector, the frame of every joint and of the tip at `q` (base frame, metres), the previous
//! sample's solution and the sample time, so terms may depend on link positions and on time.
//!
//! [`Term`] has a generic method and so is not object-safe; [`DynTerm`] is its object-safe face,
//! implemented for every `Term` with one method per scalar the solver uses.
//!
//! **Fast path (optional).** A term may also give its weighted value, gradient and Hessian directly
//! through [`Term::derivatives`] (and say so with [`Term::has_derivatives`]), from the exact frame
//! derivatives of [`crate::kinematics::chainrule`]: a function of `q` alone in closed form, or a function of a few
//! link points by the chain rule `∇_q φ = J_Xᵀ ∇_X φ`, `∇²_q φ = J_Xᵀ ∇²_X φ J_X + Σ ∂φ/∂x_a ∇²_q x_a`
//! ([`Accumulator::add_points`]). Terms that do not (the default, e.g. user terms) are differentiated
//! by automatic differentiation of [`Term::value`], as before; the automatic path stays available for
//! every term as the reference ([`crate::inverse::extended::Extended::full_ad`]). Built-in terms:
//! [`MinDisplacement`] (eq. 47), [`Posture`], [`JointLimits`]; obstacle constraints live in
//! [`crate::avoidance::constraint`].
//!
//! **Terms from outside Rust.** [`FunctionTerm`] wraps plain `f64` functions of `q` (value, and
//! optionally gradient and Hessian, else finite differences): the hook for terms written in another
//! language, such as the Python bindings' `PythonTerm`.

mod displacement;
mod function;
mod joint_limits;
mod posture;
mod quadratic;

pub use displacement::MinDisplacement;
pub use function::{FunctionTerm, GradientFn, HessianFn, ValueFn};
pub use joint_limits::JointLimits;
pub use posture::Posture;

pub use crate::kinematics::chainrule::{Accumulator, FrameDerivatives};

use crate::kinematics::forward::Frame;
use crate::model::chain::Chain;
use crate::scalar::{Dual64, HyperDual64, Scalar};

/// What a term sees when it is evaluated.
#[derive(Debug, Clone, Copy)]
pub struct TermContext<'a, T> {
    /// Joint vector `q` (one entry per degree of freedom) [rad or m].
    pub q: &'a [T],
    /// Frames at `q`: `frames[k]` the moved frame of actuated joint `k`, `frames[n]` the tip
    /// (see [`crate::kinematics::forward`]).
    pub frames: &'a [Frame<T>],
    /// The previous sample's solution `q(k − 1)` (equal to `q₀` at the first sample).
    pub q_prev: &'a [f64],
    /// Sample time `t_k` \[s\].
    pub t: f64,
    /// The robot.
    pub chain: &'a Chain,
}

/// Information given to terms once per path sample, before the solve.
#[derive(Debug, Clone, Copy)]
pub struct SampleInfo<'a> {
    /// Sample index `k`.
    pub k: usize,
    /// Sample time `t_k` \[s\].
    pub t: f64,
    /// The previous sample's solution.
    pub q_prev: &'a [f64],
    /// Obstacle poses measured at run time, indexed as the controller's obstacles (empty: every
    /// obstacle follows its own motion at `t`); see [`crate::control::Controller::set_obstacle_pose`].
    pub obstacles: &'a [crate::kinematics::pose::Pose],
}

/// A constraint's state at a solution, for reporting (see [`Term::check`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConstraintCheck {
    /// The largest constraint value `max hᵢ(q)` of the term (`h ≤ 0` means satisfied); `None` for terms
    /// that are not constraints.
    pub h_max: Option<f64>,
    /// Number of violated constraints (`h ≥ 0` for internal penalties, `h > 0` otherwise).
    pub violated: usize,
}

impl ConstraintCheck {
    /// Counts one constraint value `h`, `violated` as its penalty judges it.
    #[inline]
    pub fn add(&mut self, h: f64, violated: bool) {
        self.h_max = Some(self.h_max.map_or(h, |m| m.max(h)));
        self.violated += usize::from(violated);
    }
}

/// A user-writable objective term, generic over the scalar.
pub trait Term: Send + Sync + std::fmt::Debug {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// The term's value `φᵢ(q)` (unweighted).
    fn value<T: Scalar>(&self, ctx: &TermContext<'_, T>) -> T;

    /// The number of joints the term was built for (the length of its per-joint weights or vectors),
    /// checked against the robot by [`crate::inverse::extended::Problem::validate`]; `None` (the default) for a
    /// term that suits any robot.
    fn dof(&self) -> Option<usize> {
        None
    }

    /// Called once per path sample before the solve, e.g. to update moving obstacles to time `t`.
    fn begin_sample(&mut self, _sample: &SampleInfo<'_>) {}

    /// The constraint state at a solution (default: not a constraint).
    fn check(&self, _ctx: &TermContext<'_, f64>) -> ConstraintCheck {
        ConstraintCheck::default()
    }

    /// Whether [`Term::derivatives`] is implemented (default: no; the term is then differentiated
    /// automatically through [`Term::value`]).
    fn has_derivatives(&self) -> bool {
        false
    }

    /// The fast path: adds `weight · φ` to `acc.value`, `weight · ∇φ` to `acc.grad` and, when
    /// [`Accumulator::wants_hessian`], `weight · ∇²φ` to the upper triangle of `acc.hess`, at the
    /// configuration of `ctx` whose exact frame derivatives are `kin`. Called only when
    /// [`Term::has_derivatives`] is true; must agree with the derivatives of [`Term::value`].
    fn derivatives(
        &self,
        _ctx: &TermContext<'_, f64>,
        _kin: &FrameDerivatives,
        _weight: f64,
        _acc: &mut Accumulator<'_>,
    ) {
    }
}

/// The object-safe face of a [`Term`], implemented for every `Term`.
pub trait DynTerm: Send + Sync + std::fmt::Debug {
    /// See [`Term::name`].
    fn name(&self) -> &str;
    /// The value on `f64`.
    fn value_f64(&self, ctx: &TermContext<'_, f64>) -> f64;
    /// The value on first-order duals.
    fn value_dual(&self, ctx: &TermContext<'_, Dual64>) -> Dual64;
    /// The value on hyper-duals (first and mixed second derivatives).
    fn value_hyper(&self, ctx: &TermContext<'_, HyperDual64>) -> HyperDual64;
    /// See [`Term::dof`].
    fn dof(&self) -> Option<usize>;
    /// See [`Term::begin_sample`].
    fn begin_sample(&mut self, sample: &SampleInfo<'_>);
    /// See [`Term::check`].
    fn check(&self, ctx: &TermContext<'_, f64>) -> ConstraintCheck;
    /// See [`Term::has_derivatives`].
    fn has_derivatives(&self) -> bool;
    /// See [`Term::derivatives`].
    fn derivatives(
        &self,
        ctx: &TermContext<'_, f64>,
        kin: &FrameDerivatives,
        weight: f64,
        acc: &mut Accumulator<'_>,
    );
}

impl<X: Term> DynTerm for X {
    fn name(&self) -> &str {
        Term::name(self)
    }
    fn value_f64(&self, ctx: &TermContext<'_, f64>) -> f64 {
        self.value(ctx)
    }
    fn value_dual(&self, ctx: &TermContext<'_, Dual64>) -> Dual64 {
        self.value(ctx)
    }
    fn value_hyper(&self, ctx: &TermContext<'_, HyperDual64>) -> HyperDual64 {
        self.value(ctx)
    }
    fn dof(&self) -> Option<usize> {
        Term::dof(self)
    }
    fn begin_sample(&mut self, sample: &SampleInfo<'_>) {
        Term::begin_sample(self, sample)
    }
    fn check(&self, ctx: &TermContext<'_, f64>) -> ConstraintCheck {
        Term::check(self, ctx)
    }
    fn has_derivatives(&self) -> bool {
        Term::has_derivatives(self)
    }
    fn derivatives(
        &self,
        ctx: &TermContext<'_, f64>,
        kin: &FrameDerivatives,
        weight: f64,
        acc: &mut Accumulator<'_>,
    ) {
        Term::derivatives(self, ctx, kin, weight, acc)
    }
}

/// A scalar the solver evaluates terms on: dispatches to the matching [`DynTerm`] method.
pub trait EvalScalar: Scalar {
    /// Evaluates `term` on this scalar.
    fn eval(term: &dyn DynTerm, ctx: &TermContext<'_, Self>) -> Self;
}

impl EvalScalar for f64 {
    fn eval(term: &dyn DynTerm, ctx: &TermContext<'_, f64>) -> f64 {
        term.value_f64(ctx)
    }
}

impl EvalScalar for Dual64 {
    fn eval(term: &dyn DynTerm, ctx: &TermContext<'_, Dual64>) -> Dual64 {
        term.value_dual(ctx)
    }
}

impl EvalScalar for HyperDual64 {
    fn eval(term: &dyn DynTerm, ctx: &TermContext<'_, HyperDual64>) -> HyperDual64 {
        term.value_hyper(ctx)
    }
}

/// One weighted term.
#[derive(Debug)]
pub struct WeightedTerm {
    /// Its weight `wᵢ` (αᵢ for constraints).
    pub weight: f64,
    /// The term.
    pub term: Box<dyn DynTerm>,
}

/// The objective `φₑ = Σ wᵢ φᵢ`.
#[derive(Debug, Default)]
pub struct Objective {
    terms: Vec<WeightedTerm>,
}

impl Objective {
    /// An empty objective (φₑ = 0: any null-space configuration is optimal).
    pub fn new() -> Self {
        Objective::default()
    }

    /// Adds a term with a weight; a non-finite weight is an error.
    pub fn with(mut self, weight: f64, term: impl Term + 'static) -> crate::Result<Self> {
        self.push(weight, Box::new(term))?;
        Ok(self)
    }

    /// Adds a boxed term.
    pub fn push(&mut self, weight: f64, term: Box<dyn DynTerm>) -> crate::Result<()> {
        if !weight.is_finite() {
            return Err(crate::Error::parameter(
                format!("weight of '{}'", term.name()),
                weight,
                "a finite number",
            ));
        }
        self.terms.push(WeightedTerm { weight, term });
        Ok(())
    }

    /// The terms.
    pub fn terms(&self) -> &[WeightedTerm] {
        &self.terms
    }

    /// `φₑ` on any evaluation scalar.
    #[inline]
    pub fn value<T: EvalScalar>(&self, ctx: &TermContext<'_, T>) -> T {
        let mut s = T::zero();
        for wt in &self.terms {
            if wt.weight != 0.0 {
                s += T::eval(wt.term.as_ref(), ctx) * wt.weight;
            }
        }
        s
    }

    /// `φₑ` over the terms without a fast path only (those [`Objective::accumulate`] skips).
    #[inline]
    pub fn value_automatic<T: EvalScalar>(&self, ctx: &TermContext<'_, T>) -> T {
        let mut s = T::zero();
        for wt in &self.terms {
            if wt.weight != 0.0 && !wt.term.has_derivatives() {
                s += T::eval(wt.term.as_ref(), ctx) * wt.weight;
            }
        }
        s
    }

    /// Whether some weighted term has no fast path (and needs automatic differentiation).
    pub fn needs_automatic(&self) -> bool {
        self.terms.iter().any(|wt| wt.weight != 0.0 && !wt.term.has_derivatives())
    }

    /// Adds the weighted fast-path derivatives of every term that has them ([`Term::derivatives`]).
    #[inline]
    pub fn accumulate(&self, ctx: &TermContext<'_, f64>, kin: &FrameDerivatives, acc: &mut Accumulator<'_>) {
        for wt in &self.terms {
            if wt.weight != 0.0 && wt.term.has_derivatives() {
                wt.term.derivatives(ctx, kin, wt.weight, acc);
            }
        }
        acc.flush_points(kin);
    }

    /// Forwards [`Term::begin_sample`] to every term.
    pub fn begin_sample(&mut self, sample: &SampleInfo<'_>) {
        for wt in &mut self.terms {
            wt.term.begin_sample(sample);
        }
    }

    /// The combined constraint state of all terms.
    pub fn check(&self, ctx: &TermContext<'_, f64>) -> ConstraintCheck {
        let mut out = ConstraintCheck::default();
        for wt in &self.terms {
            let c = wt.term.check(ctx);
            out.violated += c.violated;
            out.h_max = match (out.h_max, c.h_max) {
                (Some(a), Some(b)) => Some(a.max(b)),
                (a, b) => a.or(b),
            };
        }
        out
    }

    /// The number of terms (the length [`Objective::check_terms`] writes).
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether there is no term.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Each term's largest constraint value `max hᵢ` into `out` (one entry per term, `None` for terms
    /// that are not constraints). The terms' units differ (a point constraint's `h` is
    /// dimensionless, a Euclidean or self-collision one is in m²): compare values term by term.
    pub fn check_terms(&self, ctx: &TermContext<'_, f64>, out: &mut [Option<f64>]) {
        for (wt, o) in self.terms.iter().zip(out.iter_mut()) {
            *o = wt.term.check(ctx).h_max;
        }
    }
}

/// Checks a per-joint weight vector.
pub(crate) fn check_weights(name: &str, weights: &[f64], n: usize) -> crate::Result<()> {
    if weights.len() != n {
        return Err(crate::Error::Dimension { what: "weights", expected: n, got: weights.len() });
    }
    crate::error::check_finite(name, weights)
}

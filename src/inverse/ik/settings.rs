//! What one IK solve may spend and how precise it must be ([`IkSettings`], [`Budget`]), and which
//! of the solutions it finds it returns ([`Selection`]). Lengths in metres, angles in radians.

use std::time::Duration;

use crate::error::{Error, Result};
use crate::inverse::objective::Objective;

/// How long a solve may search: it stops at the first limit reached. An attempt is one damped
/// Levenberg–Marquardt descent, from the seed (the first) or from a random configuration within the
/// limits (the others).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Largest number of attempts (≥ 1); `usize::MAX` for a time budget alone.
    pub attempts: usize,
    /// Wall-time limit, checked between iterations (`None`: attempts only, so the result depends on
    /// the inputs alone, not on the machine's load).
    pub time: Option<Duration>,
}

impl Budget {
    /// At most `attempts` attempts, whatever the time.
    pub fn attempts(attempts: usize) -> Self {
        Budget { attempts, time: None }
    }

    /// As many attempts as fit in `time`.
    pub fn time(time: Duration) -> Self {
        Budget { attempts: usize::MAX, time: Some(time) }
    }
}

/// Precision, budget and the parameters of the damped descent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSettings {
    /// Largest accepted position error `|p_d − p|` \[m\].
    pub tolerance_position: f64,
    /// Largest accepted orientation error, the angle of `R_d Rᵀ` \[rad\] (pose tasks).
    pub tolerance_orientation: f64,
    /// What a solve may spend.
    pub budget: Budget,
    /// Seed of the random restarts (ChaCha8): a solve is a function of the target, the seed
    /// configuration, the settings and, with a time budget, of how many attempts fit.
    pub rng_seed: u64,
    /// Largest number of iterations of one attempt.
    pub iterations: usize,
    /// An attempt is abandoned (a restart follows) when `stall_window` consecutive iterations
    /// reduce the squared error `‖e‖²` by less than the factor `stall_ratio` in total.
    pub stall_window: usize,
    /// See [`IkSettings::stall_window`] (in (0, 1]).
    pub stall_ratio: f64,
    /// The constant part `λ̄` of the damping `λ = μ (‖e‖² + λ̄)` (Sugihara 2011) \[m² or rad²\].
    pub damping: f64,
}

impl Default for IkSettings {
    /// 1e-5 m and 1e-5 rad, 5 ms, the descent parameters tuned on the Panda (see the README's
    /// solve-rate table).
    fn default() -> Self {
        IkSettings {
            tolerance_position: 1e-5,
            tolerance_orientation: 1e-5,
            budget: Budget::time(Duration::from_millis(5)),
            rng_seed: 0,
            iterations: 60,
            stall_window: 6,
            stall_ratio: 0.5,
            damping: 1e-9,
        }
    }
}

impl IkSettings {
    /// Checks every field, naming the bad one and its valid range.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::parameter(name, v, "a finite number > 0"))
            }
        };
        positive("tolerance_position", self.tolerance_position)?;
        positive("tolerance_orientation", self.tolerance_orientation)?;
        positive("damping", self.damping)?;
        if self.budget.attempts == 0 {
            return Err(Error::parameter("budget.attempts", 0, "at least 1 attempt"));
        }
        if let Some(t) = self.budget.time {
            if t.is_zero() {
                return Err(Error::parameter("budget.time", "0 s", "a duration > 0"));
            }
        }
        if self.iterations == 0 {
            return Err(Error::parameter("iterations", 0, "at least 1 iteration per attempt"));
        }
        if self.stall_window == 0 {
            return Err(Error::parameter("stall_window", 0, "at least 1 iteration"));
        }
        if !(self.stall_ratio > 0.0 && self.stall_ratio <= 1.0) {
            return Err(Error::parameter("stall_ratio", self.stall_ratio, "a ratio in (0, 1]"));
        }
        Ok(())
    }
}

/// Which solution a solve returns among those found within its budget: a closed set.
///
/// With [`Selection::FirstFound`] the solve stops at the first solution; the other choices spend
/// the whole budget collecting solutions (each attempt after the first starts from a random
/// configuration, so it may find another branch) and return the best by their criterion.
/// Distances are Euclidean in joint space \[rad or m\]; a continuous joint counts the shorter way
/// round.
#[derive(Debug, Default)]
pub enum Selection {
    /// The first solution found (the fastest).
    #[default]
    FirstFound,
    /// The solution nearest the seed configuration.
    NearestSeed,
    /// The solution nearest a rest posture (one value per joint).
    NearestRest(Vec<f64>),
    /// The solution with the smallest value of the objective `φₑ` (evaluated with `q_prev` = the
    /// seed, at `t = 0`).
    Objective(Objective),
}

impl Selection {
    /// The name used in messages and the CLI.
    pub fn name(&self) -> &'static str {
        match self {
            Selection::FirstFound => "first_found",
            Selection::NearestSeed => "nearest_seed",
            Selection::NearestRest(_) => "nearest_rest",
            Selection::Objective(_) => "objective",
        }
    }
}

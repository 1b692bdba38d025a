//! MoveIt's `joint_limits.yaml`: per-joint velocity, acceleration, jerk (and position) limits that
//! override a URDF's.
//!
//! Units as MoveIt writes them: positions \[rad or m\], `max_velocity` [rad/s or m/s],
//! `max_acceleration` [rad/s² or m/s²], `max_jerk` [rad/s³ or m/s³]. The document is
//!
//! ```yaml
//! joint_limits:
//!   panda_joint1:
//!     has_velocity_limits: true
//!     max_velocity: 2.175
//!     has_acceleration_limits: true
//!     max_acceleration: 15.0
//!     has_jerk_limits: true
//!     max_jerk: 7500.0
//! ```
//!
//! A value counts only when its `has_…_limits` flag is `true` (as in MoveIt); `has_position_limits`
//! with `min_position`/`max_position` narrows or replaces the URDF's range. The top-level
//! `default_velocity_scaling_factor` and `default_acceleration_scaling_factor` that MoveIt's planners
//! read are accepted and ignored. A joint that is not one of the chain's actuated joints is an error
//! that names the chain's joints; a chain joint the file does not name keeps its URDF values. Parsed
//! with `serde_yaml`.

use std::collections::BTreeMap;
use std::path::Path;

use crate::control::limits::Bounds;
use crate::error::{Error, Result};
use crate::model::chain::Chain;

/// One joint's entry.
#[derive(Debug, Clone, Default, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointEntry {
    /// Whether `min_position`/`max_position` apply.
    #[serde(default)]
    pub has_position_limits: bool,
    /// Lower position bound.
    pub min_position: Option<f64>,
    /// Upper position bound.
    pub max_position: Option<f64>,
    /// Whether `max_velocity` applies.
    #[serde(default)]
    pub has_velocity_limits: bool,
    /// Velocity limit.
    pub max_velocity: Option<f64>,
    /// Whether `max_acceleration` applies.
    #[serde(default)]
    pub has_acceleration_limits: bool,
    /// Acceleration limit.
    pub max_acceleration: Option<f64>,
    /// Whether `max_jerk` applies.
    #[serde(default)]
    pub has_jerk_limits: bool,
    /// Jerk limit.
    pub max_jerk: Option<f64>,
    /// MoveIt's effort flag (accepted, not used).
    #[serde(default)]
    pub has_effort_limits: bool,
    /// Effort limit (accepted, not used).
    pub max_effort: Option<f64>,
}

/// A parsed `joint_limits.yaml`.
#[derive(Debug, Clone, Default, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointLimitsFile {
    /// Entries by joint name.
    pub joint_limits: BTreeMap<String, JointEntry>,
    /// MoveIt's planner default (ignored).
    pub default_velocity_scaling_factor: Option<f64>,
    /// MoveIt's planner default (ignored).
    pub default_acceleration_scaling_factor: Option<f64>,
    /// Where the document came from, for messages.
    #[serde(skip)]
    pub source: String,
}

impl JointLimitsFile {
    /// Parses a document (`source` names it in messages).
    pub fn parse(text: &str, source: &str) -> Result<Self> {
        let mut f: JointLimitsFile = serde_yaml::from_str(text).map_err(|e| Error::Urdf {
            file: source.to_string(),
            element: "joint_limits".into(),
            message: format!(
                "{e} (expected MoveIt's format: joint_limits: {{<joint>: {{has_velocity_limits, \
                 max_velocity, has_acceleration_limits, max_acceleration, has_jerk_limits, max_jerk}}}})"
            ),
        })?;
        f.source = source.to_string();
        Ok(f)
    }

    /// Reads and parses a file.
    pub fn read(path: &Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).map_err(|error| Error::Io { path: path.to_path_buf(), error })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Writes the file's limits over `bounds` (the chain's, in `q` order). Values must be `> 0`
    /// (positions finite, `min < max`).
    pub fn apply(&self, chain: &Chain, bounds: &mut Bounds) -> Result<()> {
        let names = chain.joint_names();
        for (name, e) in &self.joint_limits {
            let Some(k) = names.iter().position(|n| n == name) else {
                return Err(Error::NotFound { kind: "joint", name: name.clone(), valid: names.join(", ") }
                    .within(format!("{}: joint_limits", self.source)));
            };
            let bad = |key: &str, v: f64, valid: &str| {
                Error::parameter(format!("{}: joint_limits.{name}.{key}", self.source), v, valid)
            };
            let rate = |flag: bool, key: &str, v: Option<f64>, out: &mut f64| -> Result<()> {
                if !flag {
                    return Ok(());
                }
                match v {
                    Some(v) if v > 0.0 => {
                        *out = v;
                        Ok(())
                    }
                    Some(v) => Err(bad(key, v, "a limit > 0")),
                    None => Err(bad(key, f64::NAN, "a value (the has_ flag is true)")),
                }
            };
            rate(e.has_velocity_limits, "max_velocity", e.max_velocity, &mut bounds.velocity[k])?;
            rate(
                e.has_acceleration_limits,
                "max_acceleration",
                e.max_acceleration,
                &mut bounds.acceleration[k],
            )?;
            rate(e.has_jerk_limits, "max_jerk", e.max_jerk, &mut bounds.jerk[k])?;
            if e.has_position_limits {
                let (lo, hi) =
                    (e.min_position.unwrap_or(bounds.lower[k]), e.max_position.unwrap_or(bounds.upper[k]));
                if lo.is_nan() || hi.is_nan() || lo >= hi {
                    return Err(bad("min_position", lo, "min_position < max_position"));
                }
                bounds.lower[k] = lo;
                bounds.upper[k] = hi;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_decide_which_values_count() {
        let f = JointLimitsFile::parse(
            "joint_limits:\n  j1:\n    has_velocity_limits: true\n    max_velocity: 2.0\n    \
             has_acceleration_limits: false\n    max_acceleration: 5.0\n",
            "<string>",
        )
        .unwrap();
        assert_eq!(f.joint_limits["j1"].max_velocity, Some(2.0));
        assert!(!f.joint_limits["j1"].has_acceleration_limits);
        assert!(JointLimitsFile::parse("joint_limits:\n  j1:\n    max_speed: 1\n", "x").is_err());
        assert!(JointLimitsFile::parse("[1, 2", "x").is_err());
    }
}

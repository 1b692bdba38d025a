//! One line in words per scenario, built from the summaries of its runs: whether the arm stayed clear
//! of the obstacles (and what happens without avoidance) and of itself (when self-collision is
//! monitored), whether the tip tracked the path, and
//! whether the joints stayed within their limits. Every problem a summary records is named with its
//! variant: a collision, samples that did not converge, a lagging tip, an unreachable target, a
//! broken joint limit. Distances in metres.

use crate::runs::report::Summary;

/// The verdict on one scenario from the summaries of its runs (in the order they ran), e.g.
/// `collision-free, minimum clearance 0.189 m; without avoidance it collides, −0.124 m; all joints
/// within their position and velocity limits`.
///
/// The run named `avoid` (else the first run that is not `no_avoid`) is the reference; `no_avoid`
/// is reported as what happens without avoidance; the other runs are listed after it with their
/// clearance. An empty slice gives `no run`.
pub fn verdict(runs: &[Summary]) -> String {
    let Some(reference) = runs
        .iter()
        .find(|s| s.variant == "avoid")
        .or_else(|| runs.iter().find(|s| s.variant != "no_avoid"))
        .or(runs.first())
    else {
        return "no run".into();
    };
    let mut parts = vec![];
    // The reference run: clearance, or tracking when there is no obstacle.
    let tracking = |s: &Summary| format!("largest tip error {}", metres(s.ee_error_max));
    match reference.clearance_min {
        Some(c) if c >= 0.0 => parts.push(format!("collision-free, minimum clearance {}", metres(c))),
        Some(c) => parts.push(format!("the arm collides ({} at worst)", signed(c))),
        // A run that only checks the arm against itself starts with its self-clearance.
        None if reference.self_clearance_min.is_some() => {}
        None => parts.push(format!("no obstacle; {}", tracking(reference))),
    }
    if let Some(c) = reference.self_clearance_min {
        parts.push(self_clearance(c, reference.self_clearance_pair.as_deref()));
    }
    if reference.clearance_min.is_some() || reference.self_clearance_min.is_some() {
        parts.push(tracking(reference));
    }
    if let Some(free) = runs.iter().find(|s| s.variant == "no_avoid" && !std::ptr::eq(*s, reference)) {
        parts.push(match free.clearance_min {
            Some(c) if c < 0.0 => format!("without avoidance it collides, {}", signed(c)),
            Some(c) => format!("without avoidance it stays clear too, {}", metres(c)),
            None => "without avoidance: no clearance measured".into(),
        });
    }
    let others: Vec<String> = runs
        .iter()
        .filter(|s| !std::ptr::eq(*s, reference) && s.variant != "no_avoid")
        .map(|s| match s.clearance_min {
            Some(c) if c >= 0.0 => format!("{}: collision-free ({})", s.variant, metres(c)),
            Some(c) => format!("{}: collides ({})", s.variant, signed(c)),
            None => format!("{}: {}", s.variant, tracking(s)),
        })
        .collect();
    if !others.is_empty() {
        parts.push(others.join(", "));
    }
    // The arm meeting itself in the other runs.
    for s in runs.iter().filter(|s| !std::ptr::eq(*s, reference)) {
        if let Some(c) = s.self_clearance_min.filter(|c| *c < 0.0) {
            parts.push(format!("{}: {}", s.variant, self_clearance(c, s.self_clearance_pair.as_deref())));
        }
    }
    // Problems of any run, by variant.
    for s in runs {
        parts.extend(problems(s).into_iter().map(|p| format!("{}: {p}", s.variant)));
    }
    let broke: Vec<&Summary> = runs.iter().filter(|s| broke_limits(s)).collect();
    if broke.is_empty() {
        parts.push(within_limits(reference));
    } else {
        for s in broke {
            parts.push(format!(
                "{} breaks the joint limits{}: {}",
                s.variant,
                if s.limits_enforced { "" } else { " (not enforced)" },
                broken_limits(s).join(", ")
            ));
        }
    }
    parts.join("; ")
}

/// The self-clearance in words, with the pair of links where it was smallest.
fn self_clearance(c: f64, pair: Option<&str>) -> String {
    let at = pair.map_or(String::new(), |p| format!(", {p}"));
    if c >= 0.0 {
        format!("no self-collision, minimum self-clearance {}{at}", metres(c))
    } else {
        format!("the arm hits itself ({}{at})", signed(c))
    }
}

/// "within limits" for the kinds of limit the run's joints have, naming them, and the joints
/// without a velocity limit (a run is never said to be within a limit that was not given).
pub fn within_limits(s: &Summary) -> String {
    let g = s.limits_given;
    let kinds: Vec<&str> = [
        (g.position, "position"),
        (g.velocity, "velocity"),
        (g.acceleration, "acceleration"),
        (g.jerk, "jerk"),
    ]
    .iter()
    .filter(|(n, _)| *n > 0)
    .map(|(_, k)| *k)
    .collect();
    let mut out = match kinds.len() {
        0 => "no joint limit given".to_string(),
        _ => {
            let list = match kinds.split_last() {
                Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
                _ => kinds[0].to_string(),
            };
            format!("all joints within their {list} limits")
        }
    };
    if g.velocity < g.joints {
        out.push_str(&format!("; no velocity limit on {} of {} joints", g.joints - g.velocity, g.joints));
    }
    out
}

/// Whether a run's commands broke a joint limit.
pub fn broke_limits(s: &Summary) -> bool {
    s.qdot_ratio_max > 1.0
        || s.qddot_ratio_max > 1.0
        || s.qdddot_ratio_max > 1.0
        || s.position_limit_violations > 0
}

/// The joint limits a run's commands broke, in words (empty when none).
pub fn broken_limits(s: &Summary) -> Vec<String> {
    let mut what = vec![];
    if s.qdot_ratio_max > 1.0 {
        what.push(format!("joint speeds up to {:.2}× their limit", s.qdot_ratio_max));
    }
    if s.qddot_ratio_max > 1.0 {
        what.push(format!("joint accelerations up to {:.2}× their limit", s.qddot_ratio_max));
    }
    if s.qdddot_ratio_max > 1.0 {
        what.push(format!("joint jerks up to {:.2}× their limit", s.qdddot_ratio_max));
    }
    if s.position_limit_violations > 0 {
        what.push(format!("{} samples outside a position range", s.position_limit_violations));
    }
    what
}

/// What went wrong in a run besides clearance and limits: unconverged samples, lag, unreachable
/// targets, solves inside an obstacle's margin.
pub fn problems(s: &Summary) -> Vec<String> {
    let count = |name: &str| s.statuses.get(name).copied().unwrap_or(0);
    let mut out = vec![];
    let unconverged: Vec<String> = ["iteration_limit", "stalled", "singular", "non_finite"]
        .iter()
        .filter(|n| count(n) > 0)
        .map(|n| format!("{} {}", count(n), n.replace('_', " ")))
        .collect();
    if !unconverged.is_empty() {
        out.push(format!(
            "did not converge at {} samples ({})",
            unconverged_total(s),
            unconverged.join(", ")
        ));
    }
    if count("lagging") > 0 {
        out.push(format!(
            "the tip lagged behind the path at {} samples (largest error while limited {})",
            count("lagging"),
            metres(s.task_lag_max)
        ));
    }
    if count("unreachable") > 0 {
        out.push(format!("the target was out of reach at {} samples", count("unreachable")));
    }
    if count("obstructed") > 0 {
        out.push(format!(
            "inside an obstacle's margin without converging at {} samples",
            count("obstructed")
        ));
    }
    out
}

fn unconverged_total(s: &Summary) -> usize {
    ["iteration_limit", "stalled", "singular", "non_finite"]
        .iter()
        .map(|n| s.statuses.get(*n).copied().unwrap_or(0))
        .sum()
}

/// A length in metres with three decimals (scientific below 1 mm).
fn metres(v: f64) -> String {
    if v.abs() >= 1e-3 || v == 0.0 { format!("{v:.3} m") } else { format!("{v:.1e} m") }
}

/// A signed length with a true minus sign.
fn signed(v: f64) -> String {
    let m = metres(v.abs());
    if v < 0.0 { format!("−{m}") } else { m }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runs::report::LimitedCounts;

    fn summary(variant: &str, clearance: Option<f64>) -> Summary {
        Summary {
            scenario: "s".into(),
            variant: variant.into(),
            samples: 10,
            iterations_max: 2,
            iterations_mean: 1.0,
            nmax_hits: 0,
            not_converged: 0,
            statuses: [("converged".to_string(), 10)].into(),
            ee_error_max: 5e-7,
            ee_orientation_error_max: 0.0,
            ee_error_max_converged: 5e-7,
            converged_all: true,
            time_per_sample_median_us: 1.0,
            repeatability_rad: None,
            clearance_min: clearance,
            clearance_initial: clearance,
            promise_gap_max: None,
            violated_samples: 0,
            fallbacks: 0,
            ee_error_initial: 0.0,
            qdot_ratio_max: 0.5,
            qddot_ratio_max: 0.0,
            qdddot_ratio_max: 0.0,
            limits_given: crate::runs::report::LimitKinds {
                joints: 4,
                position: 4,
                velocity: 4,
                acceleration: 0,
                jerk: 0,
            },
            position_limit_violations: 0,
            limits_enforced: true,
            limited_samples: LimitedCounts::default(),
            task_lag_max: 0.0,
            velocity_reversals: 0,
            time_per_sample_p99_us: 1.0,
            time_per_sample_max_us: 1.0,
            self_clearance_min: None,
            self_clearance_pair: None,
            q0: vec![0.0; 4],
            q0_source: crate::runs::scenario::StartSource::Given,
        }
    }

    #[test]
    fn a_clean_run_and_its_collision_without_avoidance() {
        let v = verdict(&[summary("avoid", Some(0.189)), summary("no_avoid", Some(-0.124))]);
        assert_eq!(
            v,
            "collision-free, minimum clearance 0.189 m; largest tip error 5.0e-7 m; without avoidance it \
             collides, −0.124 m; all joints within their position and velocity limits"
        );
    }

    #[test]
    fn every_problem_is_named_with_its_variant() {
        let mut paper = summary("paper", Some(-0.01));
        paper.qdot_ratio_max = 3.25;
        paper.limits_enforced = false;
        paper.statuses = [("converged".into(), 7), ("iteration_limit".into(), 3)].into();
        let mut avoid = summary("avoid", Some(0.05));
        avoid.statuses = [("converged".into(), 6), ("lagging".into(), 3), ("unreachable".into(), 1)].into();
        avoid.task_lag_max = 0.25;
        let v = verdict(&[avoid, paper]);
        assert!(v.starts_with("collision-free, minimum clearance 0.050 m"), "{v}");
        assert!(v.contains("paper: collides (−0.010 m)"), "{v}");
        assert!(v.contains("paper: did not converge at 3 samples (3 iteration limit)"), "{v}");
        assert!(v.contains("avoid: the tip lagged behind the path at 3 samples"), "{v}");
        assert!(v.contains("avoid: the target was out of reach at 1 samples"), "{v}");
        assert!(v.contains("paper breaks the joint limits (not enforced): joint speeds up to 3.25×"), "{v}");
        assert!(!v.contains("all joints within limits"), "{v}");
    }

    #[test]
    fn without_obstacles_the_verdict_is_about_tracking() {
        let v = verdict(&[summary("newton", None), summary("posture", None)]);
        assert!(v.starts_with("no obstacle; largest tip error 5.0e-7 m; posture: largest tip error"), "{v}");
        assert_eq!(verdict(&[]), "no run");
    }

    #[test]
    fn self_collision_is_reported_for_every_run() {
        let mut avoid = summary("avoid", None);
        avoid.self_clearance_min = Some(0.083);
        avoid.self_clearance_pair = Some("base – tool".into());
        let mut free = summary("no_self", None);
        free.self_clearance_min = Some(-0.026);
        free.self_clearance_pair = Some("base – tool".into());
        let v = verdict(&[avoid, free]);
        assert!(
            v.starts_with(
                "no self-collision, minimum self-clearance 0.083 m, base – tool; largest tip error"
            ),
            "{v}"
        );
        assert!(!v.contains("no obstacle"), "{v}");
        assert!(v.contains("no_self: the arm hits itself (−0.026 m, base – tool)"), "{v}");
    }

    #[test]
    fn a_colliding_reference_is_not_called_collision_free() {
        let v = verdict(&[summary("avoid", Some(-0.002))]);
        assert!(v.starts_with("the arm collides (−0.002 m at worst)"), "{v}");
    }
}

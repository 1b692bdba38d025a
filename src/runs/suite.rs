//! Running scenarios, and the built-in reference suite of the paper (embedded, so the main job needs
//! no file): the nine scenarios of the paper notes on the planar 4R and the 3-D scenarios on `arm7` and the Panda, each with
//! its variants.

use crate::control::tracker::{Tracker, Trajectory};
use crate::error::{Error, Result};
use crate::runs::figures::Figure;
use crate::runs::report::Summary;
use crate::runs::scenario::{Scenario, ScenarioFile};

/// The built-in scenarios: `(name, TOML text)`, in suite order.
pub const BUILTIN: &[(&str, &str)] = &[
    ("s61_euclid_external", include_str!("../../scenarios/s61_euclid_external.toml")),
    ("s61_euclid_internal", include_str!("../../scenarios/s61_euclid_internal.toml")),
    ("s61_euclid_limited", include_str!("../../scenarios/s61_euclid_limited.toml")),
    ("s621_pseudo_circle_internal", include_str!("../../scenarios/s621_pseudo_circle_internal.toml")),
    ("s622_superquadric_rect_limited", include_str!("../../scenarios/s622_superquadric_rect_limited.toml")),
    ("s63_cyclic_free", include_str!("../../scenarios/s63_cyclic_free.toml")),
    ("s63_cyclic_obstacle", include_str!("../../scenarios/s63_cyclic_obstacle.toml")),
    ("s64_moving_fixed_ee", include_str!("../../scenarios/s64_moving_fixed_ee.toml")),
    ("s64_moving_linear", include_str!("../../scenarios/s64_moving_linear.toml")),
    ("s3d_moving_sphere", include_str!("../../scenarios/s3d_moving_sphere.toml")),
    ("s3d_pose_circle_box", include_str!("../../scenarios/s3d_pose_circle_box.toml")),
    ("s3d_samples_multi", include_str!("../../scenarios/s3d_samples_multi.toml")),
    ("s3d_sensed_sphere", include_str!("../../scenarios/s3d_sensed_sphere.toml")),
    ("s3d_jump_reach", include_str!("../../scenarios/s3d_jump_reach.toml")),
    ("arm7_pose_sphere", include_str!("../../scenarios/arm7_pose_sphere.toml")),
    ("arm7_start_ik", include_str!("../../scenarios/arm7_start_ik.toml")),
    ("arm7_jump_turn", include_str!("../../scenarios/arm7_jump_turn.toml")),
    ("arm7_ball_inside_margin", include_str!("../../scenarios/arm7_ball_inside_margin.toml")),
    ("arm7_reach_out", include_str!("../../scenarios/arm7_reach_out.toml")),
    ("panda_pose_sphere", include_str!("../../scenarios/panda_pose_sphere.toml")),
    ("arm7_self_sweep", include_str!("../../scenarios/arm7_self_sweep.toml")),
    ("panda_self_sweep", include_str!("../../scenarios/panda_self_sweep.toml")),
    ("panda_mesh_self", include_str!("../../scenarios/panda_mesh_self.toml")),
    ("panda_ball_inside_margin", include_str!("../../scenarios/panda_ball_inside_margin.toml")),
    ("panda_reach_out", include_str!("../../scenarios/panda_reach_out.toml")),
];

/// The folder the built-in scenarios' relative paths (a sensor's CSV, a URDF) are relative to: the
/// repository's `scenarios/`.
pub fn builtin_dir() -> &'static std::path::Path {
    std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios"))
}

/// A built-in scenario by name.
pub fn builtin(name: &str) -> Result<ScenarioFile> {
    let (_, text) = BUILTIN.iter().find(|(n, _)| *n == name).ok_or_else(|| Error::NotFound {
        kind: "scenario",
        name: name.into(),
        valid: BUILTIN.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", "),
    })?;
    ScenarioFile::parse(text, name, Some(builtin_dir()))
}

/// Every built-in scenario, parsed.
pub fn builtins() -> Result<Vec<ScenarioFile>> {
    BUILTIN.iter().map(|(n, t)| ScenarioFile::parse(t, n, Some(builtin_dir()))).collect()
}

/// What one run produced.
#[derive(Debug)]
pub struct RunOutput {
    /// The summary.
    pub summary: Summary,
    /// Every sample.
    pub trajectory: Trajectory,
    /// Figures.
    pub figures: Vec<Figure>,
    /// The 3-D view of the run: a self-contained HTML page ([`crate::runs::view`]).
    pub view: String,
}

/// Runs a resolved scenario: builds it, tracks its path with the clearance monitor attached, and
/// draws its figures and its 3-D view.
pub fn run(scenario: &Scenario) -> Result<RunOutput> {
    let built = scenario.build()?;
    let mut monitors: Vec<Box<dyn crate::avoidance::monitor::Monitor>> = vec![];
    if let Some(m) = built.scene.monitor(&built.problem.chain)? {
        monitors.push(Box::new(m));
    }
    // The view measures the same self-collision pairs as the monitor.
    let self_pairs: Vec<(usize, usize)> = built.self_monitor.as_ref().map_or(vec![], |m| m.pairs().to_vec());
    if let Some(m) = built.self_monitor {
        monitors.push(Box::new(m));
    }
    let q0_source = built.q0_source;
    let settings = crate::control::ControllerSettings::new(built.settings, built.limits.clone(), built.dt);
    let mut tracker =
        Tracker::with_settings(built.problem, settings, built.path.clone(), &built.q0, built.rotation)?;
    if !monitors.is_empty() {
        tracker = tracker.with_monitor(Box::new(crate::avoidance::monitor::Monitors(monitors)));
    }
    let chain = tracker.problem().chain.clone();
    let task = tracker.problem().task;
    let trajectory = tracker.run();
    let variant = scenario.variant.clone().unwrap_or_else(|| "base".into());
    let mut summary = Summary::new(&scenario.name, &variant, &trajectory, q0_source);
    summary.self_clearance_pair = trajectory
        .samples
        .iter()
        .filter_map(|s| Some((s.observation.self_clearance?, s.observation.self_pair?)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, pair)| built.scene.geometry().pair_name(pair));
    let figures = crate::runs::figures::draw(scenario, &chain, task, &built.scene, &built.path, &trajectory)?;
    let self_pairs = scenario
        .spec
        .self_collision
        .as_ref()
        .map(|spec| crate::runs::view::SelfPairs { pairs: &self_pairs, margin: spec.margin });
    let view =
        crate::runs::view::view_html(&scenario.label(), &chain, task, &built.scene, &trajectory, self_pairs)?;
    Ok(RunOutput { summary, trajectory, figures, view })
}

//! Scenario files (TOML): robot, task, path, objective terms, solver settings, sample period, and named
//! variants that override any of these.
//!
//! ```toml
//! name = "s63_cyclic_free"
//! dt = 0.001                       # sample period [s]
//! q0 = [0.0, 0.3, 0.868, 1.646]    # initial configuration [rad]; without it, the start is the IK
//!                                  # of the path's first pose (see [start])
//! [robot]
//! builtin = "planar_4r"            # or: urdf = "robots/arm7.urdf", root = "base", tip = "tool"
//! [task]
//! kind = "planar"                  # planar | position | pose
//! # rpy = [0.0, 0.0, 0.0]          # pose tasks: constant orientation [rad] (default: the one at q0)
//! [path]
//! kind = "circle"                  # line | circle | fixed | samples | poses
//! center = [0.7, 0.45]
//! radius = 0.3183098861837907
//! speed = 0.8
//! laps = 6
//! start_angle = 1.5707963267948966
//! # kind = "line": from, to, duration, accel = 0.25, decel = 0.25; pose tasks may add
//! #   from_rpy = [r, p, y], to_rpy = [r, p, y] (both or neither), slerped with the position's profile
//! # kind = "poses": timed knots, the first at t = 0 (the tip at q0), times strictly increasing:
//! #   points = [{ t = 0.0, xyz = [0.61, -0.07, 0.33], rpy = [0.1, 0.2, 0.3] },
//! #             { t = 2.0, xyz = [0.63, -0.02, 0.35], rpy = [0.2, 0.1, 0.4] }]
//! #   profile = "linear"           # linear | smooth (3u² − 2u³ per segment: stops at every knot)
//! #   rpy on every knot or on none; held after the last knot; duration = the last time
//! [solver]
//! rule = "newton"                  # newton | inversion_free
//! jacobian = "every_iteration"     # every_iteration | reuse | reuse_unstaged (Newton's chord steps, see crate::inverse::solver)
//! warm_start = "previous"          # previous | linear | quadratic (extrapolated first iterate)
//! [[objective]]
//! kind = "min_displacement"        # min_displacement | posture | joint_limits | …
//! [limits]                         # hard joint limits (crate::control::limits)
//! enforce = true                   # false: the paper's unlimited method (limits only measured)
//! velocity_scale = 1.0             # factor on the URDF velocity limits
//! # velocity = [...]               # per-joint velocity limits [rad/s] replacing the URDF's
//! # acceleration = [...]           # per-joint acceleration limits [rad/s²] (default: none)
//! # jerk = [...]                   # per-joint jerk limits [rad/s³] (default: none)
//! # joint_limits = "limits.yaml"   # MoveIt joint_limits.yaml overriding the URDF (relative to this file)
//! # unbounded_velocity = false     # accept joints without a velocity limit
//! [[obstacles]]
//! shape = { kind = "sphere", r = 0.05 }
//! # motion kinds: static | cosine_blend | waypoints | samples (a sensor replayed from CSV,
//! # see crate::avoidance::obstacle::motion::SampledMotion; `file` relative to this file's folder)
//! motion = { kind = "samples", file = "ball.csv", rate_hz = 30, noise = 0.002, seed = 1 }
//! # [start]                        # only without q0: how the start is solved (crate::inverse::ik)
//! # rest = [0.0, 0.3, 0.9, 1.6]    # the start is the IK solution nearest this posture (default:
//! #                                # the middle of the joint ranges)
//! # attempts = 200                 # IK attempts (the first from rest, the others random)
//! # clearance = 0.0                # reject starts whose exact clearance to the obstacles is below
//! #                                # this [m] (default 0: no start inside an obstacle)
//! [variants.inversion_free]
//! solver = { rule = "inversion_free" }
//! ```
//!
//! `main = ["avoid", "no_avoid", "fast"]` (top level, beside `name`) lists the variants `elude suite`
//! runs by default (`elude suite --all` and `elude run` run every variant).
//!
//! A variant is a TOML table merged into the base document before it is read: tables merge key by
//! key, any other value (numbers, strings, arrays such as `objective`) is replaced. Unknown fields are
//! errors that name the field and list the valid ones. Lengths \[m\], angles \[rad\], times \[s\].
//!
//! Orientation (pose tasks) is given once: either constant in `task.rpy` (or, without it, the tip
//! orientation at `q0`) or along the path (`from_rpy`/`to_rpy` on a line, `rpy` on `poses` knots),
//! never both; an orientation on the path of a `planar` or `position` task is an error. Angles are URDF
//! roll-pitch-yaw, `R = Rz(yaw)·Ry(pitch)·Rx(roll)`. Without `q0`, a pose task needs one of them
//! (the start is solved for it).
//!
//! Without `q0`, the start is the configuration within the joint limits whose tip is on the path's
//! first point (and orientation, for pose tasks) to 1e-9 m and 1e-9 rad, nearest `[start] rest`
//! among the solutions of a seeded IK ([`crate::inverse::ik`], an attempt budget: the same start on
//! every machine); a scenario whose first pose cannot be reached is an error. The run's summary
//! records the start and where it came from (`q0_source`: `given` or `ik`).

use std::collections::BTreeMap;
use std::path::{Path as FsPath, PathBuf};

use serde::Deserialize;

use crate::control::path::Path;
use crate::error::{Error, Result};
use crate::inverse::extended::Problem;
use crate::inverse::objective::{DynTerm, JointLimits, MinDisplacement, Objective, Posture};
use crate::inverse::solver::{JacobianPolicy, Rule, Settings, WarmStart};
use crate::inverse::task::Task;
use crate::model::chain::Chain;
use crate::scalar::{Mat3, Vec3, rpy_matrix};

/// A scenario document with its variants, before a variant is chosen.
#[derive(Debug, Clone)]
pub struct ScenarioFile {
    /// The scenario's name (`name` field, or the file stem).
    pub name: String,
    base: toml::Table,
    variants: Vec<(String, toml::Table)>,
    /// The variants `elude suite` runs by default (`main = [...]`; `None`: every variant).
    main: Option<Vec<String>>,
    dir: Option<PathBuf>,
}

impl ScenarioFile {
    /// Parses scenario text; `dir` resolves relative URDF paths.
    pub fn parse(text: &str, fallback_name: &str, dir: Option<&FsPath>) -> Result<Self> {
        let mut base: toml::Table = text.parse().map_err(|e: toml::de::Error| Error::Scenario {
            scenario: fallback_name.into(),
            message: e.to_string(),
        })?;
        let name = match base.get("name") {
            Some(toml::Value::String(s)) => s.clone(),
            Some(v) => {
                return Err(Error::Scenario {
                    scenario: fallback_name.into(),
                    message: format!("name = {v}: expected a string"),
                });
            }
            None => fallback_name.to_string(),
        };
        let variants = match base.remove("variants") {
            None => vec![],
            Some(toml::Value::Table(t)) => t
                .into_iter()
                .map(|(k, v)| match v {
                    toml::Value::Table(t) => Ok((k, t)),
                    other => Err(Error::Scenario {
                        scenario: name.clone(),
                        message: format!("variants.{k} = {other}: expected a table of overrides"),
                    }),
                })
                .collect::<Result<_>>()?,
            Some(other) => {
                return Err(Error::Scenario {
                    scenario: name,
                    message: format!("variants = {other}: expected a table of named variants"),
                });
            }
        };
        let main = match base.remove("main") {
            None => None,
            Some(toml::Value::Array(list)) => {
                let mut names = vec![];
                for v in list {
                    match v.as_str() {
                        Some(n) if variants.iter().any(|(k, _)| k == n) => names.push(n.to_string()),
                        _ => {
                            return Err(Error::Scenario {
                                scenario: name,
                                message: format!(
                                    "main = [..., {v}, ...]: expected names of variants; valid: {}",
                                    variants.iter().map(|(k, _)| k.as_str()).collect::<Vec<_>>().join(", ")
                                ),
                            });
                        }
                    }
                }
                Some(names)
            }
            Some(other) => {
                return Err(Error::Scenario {
                    scenario: name,
                    message: format!("main = {other}: expected a list of variant names"),
                });
            }
        };
        Ok(ScenarioFile { name, base, variants, main, dir: dir.map(FsPath::to_path_buf) })
    }

    /// Reads a scenario file.
    pub fn load(path: &FsPath) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|error| Error::Io { path: path.into(), error })?;
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scenario");
        Self::parse(&text, stem, path.parent())
    }

    /// The robot file the base document names (`[robot] urdf`, resolved against the scenario's folder)
    /// when it does not exist: such a scenario cannot run here (e.g. one that uses the shared robot
    /// fixtures outside the repository).
    pub fn missing_robot(&self) -> Option<PathBuf> {
        let robot = self.base.get("robot")?.as_table()?;
        let file = PathBuf::from(robot.get("urdf")?.as_str()?);
        let path = match &self.dir {
            Some(d) if file.is_relative() => d.join(file),
            _ => file,
        };
        (!path.exists()).then_some(path)
    }

    /// The variant names, in file order (TOML tables keep key order).
    pub fn variant_names(&self) -> Vec<&str> {
        self.variants.iter().map(|(n, _)| n.as_str()).collect()
    }

    /// The main variants, the ones `elude suite` runs without `--all`: the file's `main` list in
    /// its order, or every variant when the file has none.
    pub fn main_variants(&self) -> Vec<&str> {
        match &self.main {
            Some(m) => m.iter().map(String::as_str).collect(),
            None => self.variant_names(),
        }
    }

    /// The scenario with `variant`'s overrides applied (`None`: the base document).
    pub fn resolve(&self, variant: Option<&str>) -> Result<Scenario> {
        let mut doc = self.base.clone();
        if let Some(v) = variant {
            let (_, over) = self.variants.iter().find(|(n, _)| n == v).ok_or_else(|| Error::NotFound {
                kind: "variant",
                name: v.into(),
                valid: self.variant_names().join(", "),
            })?;
            merge(&mut doc, over);
        }
        let label = match variant {
            Some(v) => format!("{}/{v}", self.name),
            None => self.name.clone(),
        };
        let spec: Spec = toml::Value::Table(doc).try_into().map_err(|e: toml::de::Error| {
            Error::Scenario { scenario: label.clone(), message: e.to_string() }
        })?;
        Ok(Scenario {
            name: self.name.clone(),
            variant: variant.map(str::to_string),
            spec,
            dir: self.dir.clone(),
        })
    }
}

fn merge(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// A resolved scenario: one variant, typed and ready to build.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Scenario name.
    pub name: String,
    /// Variant name, if any.
    pub variant: Option<String>,
    /// The typed document.
    pub spec: Spec,
    dir: Option<PathBuf>,
}

/// The typed scenario document.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Scenario name.
    pub name: Option<String>,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Sample period \[s\].
    pub dt: f64,
    /// Initial configuration (sample 0, not solved); `None`: the IK of the path's first pose.
    pub q0: Option<Vec<f64>>,
    /// How the start is solved when `q0` is absent.
    pub start: Option<StartSpec>,
    /// The robot.
    pub robot: RobotSpec,
    /// The task.
    pub task: TaskSpec,
    /// The path.
    pub path: PathSpec,
    /// Solver settings (defaults: Newton, η = 1, ε_lim = 1e-6, N_max = 50).
    #[serde(default)]
    pub solver: SolverSpec,
    /// Objective terms.
    #[serde(default)]
    pub objective: Vec<TermSpec>,
    /// Whether the obstacles' constraints are active (`false`: obstacles only checked, not avoided).
    #[serde(default = "yes")]
    pub avoid: bool,
    /// Obstacles, each with its constraints.
    #[serde(default)]
    pub obstacles: Vec<crate::avoidance::scene::ObstacleSpec>,
    /// Joint limits (default: the URDF's position and velocity limits, enforced).
    #[serde(default)]
    pub limits: crate::control::LimitSettings,
    /// Self-collision avoidance between the arm's own bodies (absent: not checked).
    pub self_collision: Option<crate::avoidance::self_collision::SelfCollisionSpec>,
    /// Figure options.
    #[serde(default)]
    pub figures: FigureSpec,
}

/// How the start is solved when a scenario has no `q0`.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    /// The start is the IK solution nearest this posture (default: the middle of the joint ranges).
    pub rest: Option<Vec<f64>>,
    /// IK attempts (default 200).
    pub attempts: Option<usize>,
    /// Smallest exact clearance \[m\] to the obstacles a start may have (default 0).
    pub clearance: Option<f64>,
}

/// Where a run's start came from: a closed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StartSource {
    /// The scenario's `q0`.
    Given,
    /// The IK of the path's first pose.
    Ik,
}

/// Which robot.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// A built-in robot: `planar_4r`, `planar_<n>r`, `arm7`.
    pub builtin: Option<String>,
    /// A URDF file (relative paths are relative to the scenario file).
    pub urdf: Option<PathBuf>,
    /// Root link (URDF).
    pub root: Option<String>,
    /// Tip link (URDF).
    pub tip: Option<String>,
    /// Link lengths \[m\] of a planar built-in (overrides the default 0.5 m links).
    pub lengths: Option<Vec<f64>>,
    /// Collision radius r_b \[m\] of links that have none in their description (URDF mesh or box
    /// geometry); required when such links meet obstacles.
    pub link_radius: Option<f64>,
    /// Joints locked at a value [rad or m].
    #[serde(default)]
    pub locked: BTreeMap<String, f64>,
    /// The arm's body model for avoidance and clearance: `collision` (the URDF `<collision>` bodies)
    /// or `segments` (capsules between joint origins). Default: `segments` for the planar built-ins
    /// (the paper's model), `collision` when the URDF has `<collision>` elements.
    pub geometry: Option<crate::avoidance::arm::Geometry>,
    /// Package roots for `package://NAME/…` mesh URIs (relative to the scenario file), searched in
    /// order.
    #[serde(default)]
    pub package_path: Vec<PathBuf>,
    /// An SRDF whose `disable_collisions` pairs self-collision skips (relative to the scenario file).
    pub srdf: Option<PathBuf>,
}

/// The task.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// `planar`, `position` or `pose`.
    pub kind: Task,
    /// Desired orientation for pose tasks as roll, pitch, yaw \[rad\] (default: the initial one).
    pub rpy: Option<[f64; 3]>,
}

/// The path.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PathSpec {
    /// Straight line with a trapezoidal velocity profile.
    Line {
        /// Start \[m\] (2 or 3 coordinates).
        from: Vec<f64>,
        /// End \[m\].
        to: Vec<f64>,
        /// Duration \[s\].
        duration: f64,
        /// Acceleration fraction of the duration (default 0.25).
        #[serde(default = "quarter")]
        accel: f64,
        /// Deceleration fraction of the duration (default 0.25).
        #[serde(default = "quarter")]
        decel: f64,
        /// Start orientation as roll, pitch, yaw \[rad\] (pose tasks; give both or neither of
        /// `from_rpy`, `to_rpy`): slerped to `to_rpy` with the position's profile.
        from_rpy: Option<[f64; 3]>,
        /// End orientation as roll, pitch, yaw \[rad\].
        to_rpy: Option<[f64; 3]>,
    },
    /// Circle at constant speed.
    Circle {
        /// Centre \[m\].
        center: Vec<f64>,
        /// Radius \[m\].
        radius: f64,
        /// Speed \[m/s\].
        speed: f64,
        /// Laps.
        laps: f64,
        /// Start angle \[rad\].
        #[serde(default)]
        start_angle: f64,
        /// In-plane axes (default x and y of the base).
        u: Option<[f64; 3]>,
        /// Second in-plane axis.
        v: Option<[f64; 3]>,
    },
    /// Fixed point.
    Fixed {
        /// The point \[m\].
        point: Vec<f64>,
        /// Duration \[s\].
        duration: f64,
    },
    /// User samples.
    Samples {
        /// One point per solved sample \[m\].
        points: Vec<Vec<f64>>,
    },
    /// Timed knots ([`Path::Poses`]).
    Poses {
        /// The knots: the first at `t = 0`, times strictly increasing.
        points: Vec<KnotSpec>,
        /// `linear` (default) or `smooth` (the tip stops at every knot).
        #[serde(default)]
        profile: crate::control::path::Profile,
    },
}

/// One knot of a `poses` path.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KnotSpec {
    /// Time \[s\].
    pub t: f64,
    /// Position \[m\] (2 or 3 coordinates).
    pub xyz: Vec<f64>,
    /// Orientation as roll, pitch, yaw \[rad\]: on every knot (pose tasks) or on none.
    pub rpy: Option<[f64; 3]>,
}

fn quarter() -> f64 {
    0.25
}

/// Solver settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// `newton` or `inversion_free`.
    #[serde(default = "newton")]
    pub rule: Rule,
    /// Step factor η.
    #[serde(default = "one")]
    pub eta: f64,
    /// Tolerance ε_lim.
    #[serde(default = "micro")]
    pub eps_lim: f64,
    /// Iteration limit N_max.
    #[serde(default = "fifty")]
    pub n_max: usize,
    /// When Newton rebuilds `J_e`: `every_iteration` (default, eq. 18) or `reuse` (chord steps with
    /// the last factor while they contract; see [`crate::inverse::solver`]).
    #[serde(default)]
    pub jacobian: JacobianPolicy,
    /// First iterate of each sample: `previous` (default), `linear` or `quadratic` extrapolation of
    /// the previous solutions (see [`crate::inverse::solver::WarmStart`]).
    #[serde(default)]
    pub warm_start: WarmStart,
}

impl Default for SolverSpec {
    fn default() -> Self {
        SolverSpec {
            rule: Rule::Newton,
            eta: 1.0,
            eps_lim: 1e-6,
            n_max: 50,
            jacobian: JacobianPolicy::default(),
            warm_start: WarmStart::default(),
        }
    }
}

impl SolverSpec {
    /// The solver settings (other fields at their [`Settings::default`]); not yet validated.
    pub fn settings(&self) -> Settings {
        Settings {
            rule: self.rule,
            eta: self.eta,
            eps_lim: self.eps_lim,
            n_max: self.n_max,
            jacobian: self.jacobian,
            warm_start: self.warm_start,
            ..Settings::default()
        }
    }
}

fn yes() -> bool {
    true
}
fn newton() -> Rule {
    Rule::Newton
}
fn one() -> f64 {
    1.0
}
fn micro() -> f64 {
    1e-6
}
fn fifty() -> usize {
    50
}

/// One objective term.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TermSpec {
    /// `½ Σ μᵢ (qᵢ − qᵢ(k−1))²`.
    MinDisplacement {
        /// Term weight (default 1).
        #[serde(default = "one")]
        weight: f64,
        /// Per-joint μ (default all 1).
        mu: Option<Vec<f64>>,
    },
    /// `½ Σ wᵢ (qᵢ − q_restᵢ)²`.
    Posture {
        /// Term weight (default 1).
        #[serde(default = "one")]
        weight: f64,
        /// Per-joint weights (default all 1).
        weights: Option<Vec<f64>>,
        /// Rest posture (default `q0`).
        rest: Option<Vec<f64>>,
    },
    /// Joint-limit distance.
    JointLimits {
        /// Term weight (default 1).
        #[serde(default = "one")]
        weight: f64,
        /// Per-joint weights (default all 1).
        weights: Option<Vec<f64>>,
    },
}

/// Why a [`TermSpec`] could not be built.
#[derive(Debug)]
pub enum TermError {
    /// A per-joint field (`mu`, `weights`, `rest`) has `got` values instead of one per joint.
    Length {
        /// The field.
        field: &'static str,
        /// Its length.
        got: usize,
    },
    /// The term rejected its parameters.
    Invalid(Error),
}

impl TermSpec {
    /// The term's weight and the term for `chain`, starting at `q0` (the default rest posture);
    /// per-joint fields default to all ones.
    pub fn build(
        &self,
        chain: &Chain,
        q0: &[f64],
    ) -> std::result::Result<(f64, Box<dyn DynTerm>), TermError> {
        let n = chain.dof();
        let per_joint = |field: &'static str, v: &Option<Vec<f64>>| match v {
            None => Ok(vec![1.0; n]),
            Some(v) if v.len() == n => Ok(v.clone()),
            Some(v) => Err(TermError::Length { field, got: v.len() }),
        };
        let invalid = TermError::Invalid;
        Ok(match self {
            TermSpec::MinDisplacement { weight, mu } => {
                (*weight, Box::new(MinDisplacement::new(per_joint("mu", mu)?).map_err(invalid)?))
            }
            TermSpec::Posture { weight, weights, rest } => {
                let rest = per_joint("rest", &Some(rest.clone().unwrap_or_else(|| q0.to_vec())))?;
                (*weight, Box::new(Posture::new(per_joint("weights", weights)?, rest).map_err(invalid)?))
            }
            TermSpec::JointLimits { weight, weights } => {
                (*weight, Box::new(JointLimits::new(chain, per_joint("weights", weights)?).map_err(invalid)?))
            }
        })
    }
}

/// Figure options.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FigureSpec {
    /// Time between drawn arm configurations \[s\] (default: about 12 snapshots).
    pub every: Option<f64>,
    /// Draw only the first `window` seconds (e.g. one lap of a cyclic path).
    pub window: Option<f64>,
}

/// Everything needed to run a scenario.
#[derive(Debug)]
pub struct Built {
    /// The problem (robot, task, objective).
    pub problem: Problem,
    /// Solver settings.
    pub settings: Settings,
    /// The path.
    pub path: Path,
    /// Sample period \[s\].
    pub dt: f64,
    /// Initial configuration.
    pub q0: Vec<f64>,
    /// Where `q0` came from.
    pub q0_source: StartSource,
    /// Orientation target for pose tasks.
    pub rotation: Option<Mat3<f64>>,
    /// The obstacles of the scene (for the monitor and the figures).
    pub scene: crate::avoidance::scene::Scene,
    /// Joint limits.
    pub limits: crate::control::LimitSettings,
    /// The self-clearance monitor, when `[self_collision]` is given.
    pub self_monitor: Option<crate::avoidance::self_collision::SelfClearanceMonitor>,
}

impl Built {
    /// The controller settings of the set-up: its solver, its limits and its period.
    pub fn controller_settings(&self) -> crate::control::ControllerSettings {
        crate::control::ControllerSettings::new(self.settings, self.limits.clone(), self.dt)
    }

    /// The path tracker of the set-up (no monitor attached: see [`crate::runs::suite::run`]).
    pub fn tracker(self) -> Result<crate::control::tracker::Tracker> {
        let settings = self.controller_settings();
        crate::control::tracker::Tracker::with_settings(
            self.problem,
            settings,
            self.path,
            &self.q0,
            self.rotation,
        )
    }
}

impl Scenario {
    /// A label `name/variant`.
    pub fn label(&self) -> String {
        match &self.variant {
            Some(v) => format!("{}/{v}", self.name),
            None => self.name.clone(),
        }
    }

    fn err(&self, message: impl Into<String>) -> Error {
        Error::Scenario { scenario: self.label(), message: message.into() }
    }

    /// Loads the robot of the scenario.
    pub fn chain(&self) -> Result<Chain> {
        let r = &self.spec.robot;
        let locked: Vec<(String, f64)> = r.locked.iter().map(|(k, v)| (k.clone(), *v)).collect();
        let chain = match (&r.builtin, &r.urdf) {
            (Some(_), Some(_)) => return Err(self.err("robot: give either `builtin` or `urdf`, not both")),
            (None, None) => {
                return Err(self.err("robot: give `builtin` (planar_4r, planar_<n>r, arm7) or `urdf`"));
            }
            (Some(name), None) => match &r.lengths {
                Some(lengths) => {
                    if !name.starts_with("planar") {
                        return Err(
                            self.err(format!("robot.lengths applies to planar built-ins, not '{name}'"))
                        );
                    }
                    Chain::planar(lengths, r.link_radius.unwrap_or(0.05))?
                }
                None => crate::model::robots::builtin(name)?,
            },
            (None, Some(file)) => {
                let path = match &self.dir {
                    Some(d) if file.is_relative() => d.join(file),
                    _ => file.clone(),
                };
                crate::model::urdf::load_file(&path, r.root.as_deref(), r.tip.as_deref(), &locked)?
            }
        };
        Ok(chain)
    }

    /// A path of the scenario's robot section resolved against the scenario file's folder.
    fn resolve_path(&self, file: &FsPath) -> PathBuf {
        match &self.dir {
            Some(d) if file.is_relative() => d.join(file),
            _ => file.to_path_buf(),
        }
    }

    /// The robot's URDF text, a label for messages and the folder relative mesh paths start from
    /// (`None` for the planar built-ins).
    fn urdf_text(&self) -> Result<Option<(String, String, Option<PathBuf>)>> {
        let r = &self.spec.robot;
        match (&r.builtin, &r.urdf) {
            (Some(name), None) if name == "arm7" => {
                Ok(Some((crate::model::robots::ARM7_URDF.to_string(), "arm7.urdf".into(), None)))
            }
            (None, Some(file)) => {
                let path = self.resolve_path(file);
                let text = std::fs::read_to_string(&path)
                    .map_err(|error| Error::Io { path: path.clone(), error })?;
                let label = path
                    .file_name()
                    .map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into());
                Ok(Some((text, label, path.parent().map(FsPath::to_path_buf))))
            }
            _ => Ok(None),
        }
    }

    /// The arm's body model ([`crate::avoidance::arm`]): `None` for the segment model (built by the
    /// scene from the link radii), else the collision bodies.
    pub fn geometry(&self, chain: &Chain) -> Result<Option<crate::avoidance::arm::ArmGeometry>> {
        use crate::avoidance::arm::{ArmGeometry, Geometry};
        let r = &self.spec.robot;
        let text = self.urdf_text()?;
        let has_collision = text.as_ref().is_some_and(|(t, _, _)| t.contains("<collision"));
        let kind = r.geometry.unwrap_or(if has_collision { Geometry::Collision } else { Geometry::Segments });
        if kind == Geometry::Segments {
            return Ok(None);
        }
        let Some((text, label, dir)) = text else {
            return Err(self.err("robot.geometry = \"collision\" needs a URDF robot (urdf = …, or builtin = \"arm7\"); the planar built-ins have segments only"));
        };
        let roots: Vec<PathBuf> = r.package_path.iter().map(|p| self.resolve_path(p)).collect();
        let parts = crate::model::bodies::load_bodies(&text, &label, chain, &roots, dir.as_deref())?;
        Ok(Some(ArmGeometry::collision(chain, &parts).map_err(|e| e.within(format!("robot ({label})")))?))
    }

    /// The URDF's link names (every link, on the chain or not), for checking an SRDF.
    fn urdf_links(&self) -> Result<Vec<String>> {
        let Some((text, label, _)) = self.urdf_text()? else { return Ok(vec![]) };
        crate::model::urdf::link_names(&text, &label)
    }

    /// The start of a scenario without `q0`: the IK of the path's first pose (see the module docs).
    fn solve_start(
        &self,
        chain: &Chain,
        path: &Path,
        scene: &crate::avoidance::scene::Scene,
        self_monitor: Option<&crate::avoidance::self_collision::SelfClearanceMonitor>,
    ) -> Result<Vec<f64>> {
        use crate::inverse::ik::{Budget, Ik, IkSettings, Selection, mid_range};
        let s = &self.spec;
        let n = chain.dof();
        let start = s.start.clone().unwrap_or_default();
        let rest = match start.rest {
            Some(r) if r.len() != n => {
                return Err(self.err(format!("start.rest has {} values; the robot has {n} joints", r.len())));
            }
            Some(r) => {
                crate::error::check_finite("start.rest", &r).map_err(|e| self.err(e.to_string()))?;
                r
            }
            None => mid_range(chain),
        };
        let attempts = start.attempts.unwrap_or(200);
        if attempts == 0 {
            return Err(self.err("start.attempts = 0: give at least 1 attempt"));
        }
        let margin = start.clearance.unwrap_or(0.0);
        if !margin.is_finite() {
            return Err(self.err(format!("start.clearance = {margin}: give a finite distance [m]")));
        }
        let rotation = match (path.rotation(0, s.dt), s.task.rpy) {
            (Some(r), _) => r,
            (None, Some(rpy)) => rpy_matrix(rpy),
            (None, None) if s.task.kind == Task::Pose => {
                return Err(self.err(
                    "a pose task without q0 needs its orientation: give task.rpy or an orientation on the path \
                     (the start is solved for it), or give q0",
                ));
            }
            (None, None) => crate::scalar::IDENTITY,
        };
        let target = crate::inverse::task::Target { position: path.position(0, s.dt), rotation };
        let settings = IkSettings {
            tolerance_position: 1e-9,
            tolerance_orientation: 1e-9,
            budget: Budget::attempts(attempts),
            ..IkSettings::default()
        };
        let mut ik =
            Ik::new(chain, s.task.kind, settings)?.with_selection(Selection::NearestRest(rest.clone()))?;
        let mut monitors: Vec<Box<dyn crate::avoidance::monitor::Monitor>> = vec![];
        if let Some(m) = scene.monitor(chain)? {
            monitors.push(Box::new(m));
        }
        if let Some(m) = self_monitor {
            monitors.push(Box::new(m.clone()));
        }
        if !monitors.is_empty() {
            ik = ik.with_clearance(Box::new(crate::avoidance::monitor::Monitors(monitors)), margin)?;
        }
        let r = ik.solve(&target, &rest).map_err(|e| self.err(format!("the path's first pose: {e}")))?;
        if !r.solved() {
            return Err(self.err(format!(
                "no start: the path's first point {:?} is not reached within the joint limits{} in {} IK attempts \
                 (closest: {:.3e} m, {:.3e} rad); give q0, or move the path",
                target.position,
                if r.rejected > 0 {
                    format!(
                        " clear of the obstacles and of itself by {margin} m ({} solutions were closer)",
                        r.rejected
                    )
                } else {
                    String::new()
                },
                r.attempts,
                r.position_error,
                r.orientation_error
            )));
        }
        Ok(ik.solution().to_vec())
    }

    /// Builds the problem, settings, path and scene.
    pub fn build(&self) -> Result<Built> {
        let s = &self.spec;
        let chain = self.chain()?;
        let n = chain.dof();
        if let Some(q0) = &s.q0 {
            if q0.len() != n {
                return Err(self.err(format!("q0 has {} values; the robot has {n} joints", q0.len())));
            }
            crate::error::check_finite("q0", q0)?;
            if s.start.is_some() {
                return Err(self
                    .err("give either q0 or [start] (which solves the start when q0 is absent), not both"));
            }
        }
        let dim = match s.task.kind {
            Task::Planar => 2,
            _ => 3,
        };
        let point = |field: &str, v: &[f64]| -> Result<Vec3<f64>> {
            if v.len() != dim && !(dim == 2 && v.len() == 3) {
                return Err(self.err(format!(
                    "path.{field} has {} coordinates; a {} task needs {dim}",
                    v.len(),
                    s.task.kind.name()
                )));
            }
            Ok([v[0], v[1], v.get(2).copied().unwrap_or(0.0)])
        };
        let rpy = |field: &str, v: &[f64; 3]| -> Result<Mat3<f64>> {
            crate::error::check_finite(&format!("path.{field}"), v)?;
            Ok(rpy_matrix(*v))
        };
        let path = match &s.path {
            PathSpec::Line { from, to, duration, accel, decel, from_rpy, to_rpy } => Path::Line {
                from: point("from", from)?,
                to: point("to", to)?,
                duration: *duration,
                accel: *accel,
                decel: *decel,
                orientation: match (from_rpy, to_rpy) {
                    (None, None) => None,
                    (Some(a), Some(b)) => Some([rpy("from_rpy", a)?, rpy("to_rpy", b)?]),
                    _ => {
                        return Err(self.err(
                            "path: give both path.from_rpy and path.to_rpy (start and end orientations) or neither",
                        ));
                    }
                },
            },
            PathSpec::Circle { center, radius, speed, laps, start_angle, u, v } => Path::Circle {
                center: point("center", center)?,
                radius: *radius,
                speed: *speed,
                laps: *laps,
                start_angle: *start_angle,
                u: u.unwrap_or([1.0, 0.0, 0.0]),
                v: v.unwrap_or([0.0, 1.0, 0.0]),
            },
            PathSpec::Fixed { point: p, duration } => {
                Path::Fixed { point: point("point", p)?, duration: *duration }
            }
            PathSpec::Samples { points } => {
                Path::Samples { points: points.iter().map(|p| point("points", p)).collect::<Result<_>>()? }
            }
            PathSpec::Poses { points: knots, profile } => {
                let rotations = match knots.iter().position(|k| k.rpy.is_some()) {
                    None => None,
                    Some(with) => {
                        let mut r = Vec::with_capacity(knots.len());
                        for (i, k) in knots.iter().enumerate() {
                            let Some(v) = &k.rpy else {
                                return Err(self.err(format!(
                                    "path.points[{i}].rpy is missing: give rpy on every knot \
                                     (points[{with}] has one) or on none"
                                )));
                            };
                            r.push(rpy(&format!("points[{i}].rpy"), v)?);
                        }
                        Some(r)
                    }
                };
                Path::Poses {
                    times: knots.iter().map(|k| k.t).collect(),
                    points: knots
                        .iter()
                        .enumerate()
                        .map(|(i, k)| point(&format!("points[{i}].xyz"), &k.xyz))
                        .collect::<Result<_>>()?,
                    rotations,
                    profile: *profile,
                }
            }
        };
        path.validate()?;
        if path.prescribes_orientation() {
            if s.task.kind != Task::Pose {
                return Err(self.err(format!(
                    "the path prescribes an orientation (rpy), which needs task.kind = \"pose\", not \"{}\"",
                    s.task.kind.name()
                )));
            }
            if s.task.rpy.is_some() {
                return Err(self.err(
                    "both task.rpy and the path give an orientation: give the orientation either in \
                     task.rpy or on the path",
                ));
            }
        }
        // Files named by obstacle motions are relative to the scenario file's folder.
        let mut obstacles = s.obstacles.clone();
        if let Some(dir) = &self.dir {
            for m in obstacles.iter_mut().filter_map(|o| o.motion.as_mut()) {
                m.resolve_files(dir);
            }
        }
        let scene = match self.geometry(&chain)? {
            Some(g) => crate::avoidance::scene::Scene::build_on(&obstacles, &chain, g, s.avoid),
            None => crate::avoidance::scene::Scene::build(&obstacles, &chain, s.robot.link_radius, s.avoid),
        }
        .map_err(|e| self.err(e.to_string()))?;
        let (self_monitor, self_term) = match &s.self_collision {
            Some(sc) => {
                let srdf = match &s.robot.srdf {
                    Some(file) => {
                        let srdf = crate::model::srdf::load_srdf(self.resolve_path(file))?;
                        let links = self.urdf_links()?;
                        srdf.check_links(&links.iter().map(String::as_str).collect::<Vec<_>>())?;
                        Some(srdf)
                    }
                    None => None,
                };
                let parts =
                    sc.build(scene.geometry().clone(), srdf.as_ref()).map_err(|e| self.err(e.to_string()))?;
                (Some(parts.monitor), parts.term)
            }
            None => (None, None),
        };
        let (q0, q0_source) = match &s.q0 {
            Some(q0) => (q0.clone(), StartSource::Given),
            None => (self.solve_start(&chain, &path, &scene, self_monitor.as_ref())?, StartSource::Ik),
        };
        let mut objective = Objective::new();
        for t in &s.objective {
            let (weight, term) = t.build(&chain, &q0).map_err(|e| match e {
                TermError::Length { field, got } => {
                    self.err(format!("objective.{field} has {got} values; the robot has {n} joints"))
                }
                TermError::Invalid(e) => e,
            })?;
            objective.push(weight, term)?;
        }
        for term in scene.constraint_terms() {
            objective.push(term.0, term.1)?;
        }
        if let Some((weight, term)) = self_term {
            objective.push(weight, Box::new(term))?;
        }
        let settings = s.solver.settings();
        settings.validate().map_err(|e| self.err(format!("solver: {e}")))?;
        if !(s.dt > 0.0 && s.dt.is_finite()) {
            return Err(self.err(format!("dt = {}: expected a finite sample period > 0 [s]", s.dt)));
        }
        let mut limits = s.limits.clone();
        if let Some(file) = &limits.joint_limits {
            limits.joint_limits = Some(self.resolve_path(file));
        }
        crate::control::Bounds::new(&chain, &limits).map_err(|e| self.err(e.to_string()))?;
        let problem = Problem { chain, task: s.task.kind, objective };
        problem.validate()?;
        Ok(Built {
            problem,
            settings,
            path,
            dt: s.dt,
            q0,
            q0_source,
            rotation: s.task.rpy.map(rpy_matrix),
            scene,
            limits,
            self_monitor,
        })
    }
}

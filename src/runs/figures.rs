//! The figures of a run, as a reader would compare them with the paper's:
//!
//! * `configurations.svg` — successive arm configurations with their link bodies (capsules with
//!   their radii), the obstacles drawn at the matching times (true shapes solid, constraint
//!   boundaries, the margins, dashed) and the desired path (Figs. 12, 14, 16, 18, 19, 21, 24, 25);
//!   3-D tasks get the projections `configurations_xy.svg` and `configurations_xz.svg`;
//! * `joints.svg` — q(t) of each joint [rad or m] with its position range shaded; `joint_velocities.svg`
//!   — q̇(t) = (q_k − q_{k−1})/dt with ±v_max shaded: a curve leaving its band broke that limit;
//! * `iterations.svg` — corrections per sample (Figs. 22–23);
//! * `ee_error.svg` — end-effector position error over time (Fig. 26), log scale \[m\];
//! * `clearance.svg` — exact clearance over time \[m\], when obstacles are monitored;
//! * `torques.svg` — joint torques \[N·m\] by recursive Newton–Euler inverse dynamics of the sampled
//!   joint trajectory (Figs. 13, 15, 17), when the robot description has inertias. Gravity is taken
//!   along the base −z axis (9.81 m/s²): for the planar 4R, whose joints turn about z, the torques are
//!   then purely inertial, as for an arm moving in a horizontal plane.

use crate::avoidance::clearance::ExactShape;
use crate::avoidance::obstacle::motion::Pose;
use crate::avoidance::scene::Scene;
use crate::control::path::Path;
use crate::control::tracker::Trajectory;
use crate::error::Result;
use crate::inverse::task::Task;
use crate::kinematics::forward::{Frame, forward};
use crate::model::chain::Chain;
use crate::runs::plot::{
    ArmFrame, Capsule2d, Panel, Polyline, Series, configurations_svg_axes, panels_svg, step_series_svg,
    time_series_svg,
};
use crate::runs::scenario::Scenario;

/// An SVG figure and the file name it is meant for.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File name, e.g. `configurations.svg`.
    pub file: String,
    /// The SVG document.
    pub svg: String,
}

/// Number of outline points per obstacle.
const OUTLINE_POINTS: usize = 181;

/// Draws every figure of a run.
pub fn draw(
    scenario: &Scenario,
    chain: &Chain,
    task: Task,
    scene: &Scene,
    path: &Path,
    traj: &Trajectory,
) -> Result<Vec<Figure>> {
    let label = scenario.label();
    let dt = traj.dt;
    let k_end = traj.solved();
    let window = scenario.spec.figures.window.map_or(k_end, |w| ((w / dt).round() as usize).min(k_end));
    let every =
        scenario.spec.figures.every.map_or((window / 12).max(1), |e| ((e / dt).round() as usize).max(1));
    let mut frames = vec![Frame::<f64>::default(); chain.dof() + 1];
    let projections: &[(usize, usize, &str)] = match task {
        Task::Planar => &[(0, 1, "configurations.svg")],
        _ => &[(0, 1, "configurations_xy.svg"), (0, 2, "configurations_xz.svg")],
    };
    let exact: Vec<Option<ExactShape>> =
        scene.obstacles().iter().map(|o| o.exact.as_ref().and_then(|e| ExactShape::new(e).ok())).collect();
    let mut figures = vec![];
    for &(a, b, file) in projections {
        let mut arms = vec![];
        // Per obstacle: the last pose drawn and its outlines (a fixed obstacle is traced once).
        let mut traced: Vec<Option<(Pose, Vec<Polyline>)>> = vec![None; scene.obstacles().len()];
        let mut k = 0;
        while k <= window {
            forward(chain, traj.q(k), &mut frames);
            let t = k as f64 * dt;
            let mut joints = vec![[0.0, 0.0]];
            joints.extend(frames.iter().map(|f| [f.p[a], f.p[b]]));
            let mut obstacles = vec![];
            for (i, o) in scene.obstacles().iter().enumerate() {
                let pose = o.motion.pose(t);
                let reuse = traced[i].as_ref().filter(|(p, _)| *p == pose).map(|(_, l)| l.clone());
                let lines = reuse.unwrap_or_else(|| outlines(o, exact[i].as_ref(), &pose, a, b));
                obstacles.extend(lines.iter().cloned());
                traced[i] = Some((pose, lines));
            }
            let capsules = scene
                .geometry()
                .capsules()
                .iter()
                .map(|c| {
                    let (p, q) = c.ends(&frames);
                    Capsule2d { a: [p[a], p[b]], b: [q[a], q[b]], radius: c.radius }
                })
                .collect();
            arms.push(ArmFrame { t, joints, obstacles, capsules });
            k += every;
        }
        let path_pts: Vec<[f64; 2]> =
            (0..=window).map(|k| path.position(k, dt)).map(|p| [p[a], p[b]]).collect();
        let title = format!("{label}: successive configurations");
        let axes = (["x [m]", "y [m]", "z [m]"][a], ["x [m]", "y [m]", "z [m]"][b]);
        let svg = configurations_svg_axes(&title, &arms, &path_pts, &[], axes)?;
        figures.push(Figure { file: file.into(), svg });
    }
    figures.extend(joint_figures(&label, chain, traj)?);
    let solved = &traj.samples[1..];
    let series = |name: &str, f: &dyn Fn(&crate::control::tracker::Sample) -> Option<f64>| Series {
        name: name.into(),
        points: solved.iter().filter_map(|s| f(s).map(|v| [s.t, v])).collect(),
    };
    let its = series("iterations", &|s| s.report.map(|r| r.iterations as f64));
    figures.push(Figure {
        file: "iterations.svg".into(),
        svg: step_series_svg(&format!("{label}: iterations per sample"), "t [s]", "iterations", &[its])?,
    });
    let err = series("position error", &|s| Some(s.error.position));
    figures.push(Figure {
        file: "ee_error.svg".into(),
        svg: time_series_svg(
            &format!("{label}: end-effector position error"),
            "t [s]",
            "error [m]",
            &[err],
            true,
        )?,
    });
    if traj.samples.iter().any(|s| s.observation.clearance.is_some()) {
        let all = &traj.samples[..];
        let clear = Series {
            name: "clearance".into(),
            points: all.iter().filter_map(|s| s.observation.clearance.map(|c| [s.t, c])).collect(),
        };
        figures.push(Figure {
            file: "clearance.svg".into(),
            svg: time_series_svg(
                &format!("{label}: exact clearance"),
                "t [s]",
                "clearance [m]",
                &[clear],
                false,
            )?,
        });
    }
    if chain.links().iter().any(|l| l.inertial.is_some()) {
        let qs: Vec<Vec<f64>> = (0..=k_end).map(|k| traj.q(k).to_vec()).collect();
        let tau = crate::kinematics::dynamics::torques_along(chain, &qs, dt, [0.0, 0.0, -9.81])?;
        let series: Vec<Series> = (0..chain.dof())
            .map(|j| Series {
                name: format!("joint {}", j + 1),
                points: tau.iter().enumerate().map(|(k, t)| [k as f64 * dt, t[j]]).collect(),
            })
            .collect();
        figures.push(Figure {
            file: "torques.svg".into(),
            svg: time_series_svg(
                &format!("{label}: joint torques"),
                "t [s]",
                "torque [N·m]",
                &series,
                false,
            )?,
        });
    }
    Ok(figures)
}

/// The largest number of points drawn per curve of the joint figures (min and max kept per bucket).
const JOINT_POINTS: usize = 2000;

/// `joints.svg` and `joint_velocities.svg`: q(t) and q̇(t) of each joint with the position range and
/// the velocity limits as bands (beyond which a command broke the limit).
fn joint_figures(label: &str, chain: &Chain, traj: &Trajectory) -> Result<Vec<Figure>> {
    let n = traj.n;
    let k_end = traj.solved();
    let b = &traj.bounds;
    let names = chain.joint_names();
    let prismatic: Vec<bool> = chain.segments().iter().map(|s| s.prismatic).collect();
    let finite = |lo: f64, hi: f64| (lo.is_finite() && hi.is_finite()).then_some((lo, hi));
    let mut q_panels = vec![];
    let mut v_panels = vec![];
    for i in 0..n {
        let name = names.get(i).map_or_else(|| format!("joint {}", i + 1), |s| format!("{} ({s})", i + 1));
        let unit = if prismatic.get(i).copied().unwrap_or(false) { "m" } else { "rad" };
        let q: Vec<[f64; 2]> = (0..=k_end).map(|k| [traj.samples[k].t, traj.q(k)[i]]).collect();
        let v: Vec<[f64; 2]> = (1..=k_end).map(|k| [traj.samples[k].t, traj.qd(k, i)]).collect();
        q_panels.push(Panel {
            name: name.clone(),
            y_label: format!("q [{unit}]"),
            points: decimate(&q, JOINT_POINTS),
            band: finite(b.lower[i], b.upper[i]),
        });
        v_panels.push(Panel {
            name,
            y_label: format!("q̇ [{unit}/s]"),
            points: decimate(&v, JOINT_POINTS),
            band: finite(-b.velocity[i], b.velocity[i]),
        });
    }
    let enforced = if b.enforce { "enforced" } else { "not enforced: measured only" };
    Ok(vec![
        Figure {
            file: "joints.svg".into(),
            svg: panels_svg(
                &format!("{label}: joint positions, position ranges shaded ({enforced})"),
                "t [s]",
                &q_panels,
            )?,
        },
        Figure {
            file: "joint_velocities.svg".into(),
            svg: panels_svg(
                &format!("{label}: joint velocities (q_k − q_k−1)/dt, velocity limits shaded ({enforced})"),
                "t [s]",
                &v_panels,
            )?,
        },
    ])
}

/// At most about `max` points of a curve: per bucket of consecutive points, its first point and
/// its smallest and largest values (in order), so that peaks, and excursions beyond a band, stay.
fn decimate(points: &[[f64; 2]], max: usize) -> Vec<[f64; 2]> {
    if points.len() <= max {
        return points.to_vec();
    }
    let per = points.len().div_ceil(max / 3).max(1);
    let mut out = Vec::with_capacity(max + 2);
    for chunk in points.chunks(per) {
        let lo = chunk.iter().enumerate().min_by(|a, b| a.1[1].total_cmp(&b.1[1])).map_or(0, |(i, _)| i);
        let hi = chunk.iter().enumerate().max_by(|a, b| a.1[1].total_cmp(&b.1[1])).map_or(0, |(i, _)| i);
        let mut keep = vec![0, lo, hi];
        keep.sort_unstable();
        keep.dedup();
        out.extend(keep.into_iter().map(|i| chunk[i]));
    }
    if out.last() != points.last() {
        out.extend(points.last().copied());
    }
    out
}

/// The outlines of an obstacle in the plane of base axes `(a, b)` through its centre at `pose`: its
/// true shape (when known), then the boundary `h = 0` of each of its constraint sets (the surface
/// the constrained points keep out of). Each is found along rays from the centre by bisection
/// (the shapes are star-shaped about their centre).
fn outlines(
    o: &crate::avoidance::scene::SceneObstacle,
    exact: Option<&ExactShape>,
    pose: &Pose,
    a: usize,
    b: usize,
) -> Vec<Polyline> {
    let pose = *pose;
    let mut out = vec![];
    if let Some(exact) = exact {
        let placement =
            crate::avoidance::clearance::Placement { rotation: pose.rotation, translation: pose.translation };
        out.push(ray_outline(&pose, a, b, |local, rho| {
            let x = pose.to_base(&[local[0] * rho, local[1] * rho, local[2] * rho]);
            !exact.contains(&placement, x)
        }));
    }
    let mut seen: Vec<(crate::avoidance::obstacle::superquadric::Superquadric, f64)> = vec![];
    for (_, c) in o.constraints() {
        let (shape, level) = c.boundary();
        if seen.contains(&(shape, level)) {
            continue;
        }
        seen.push((shape, level));
        let boundary = ray_outline(&pose, a, b, |local, rho| {
            shape.value(&[local[0] * rho, local[1] * rho, local[2] * rho]) > level
        });
        out.push(Polyline { dashed: true, ..boundary });
    }
    if out.is_empty() {
        let shape = o.shape;
        out.push(ray_outline(&pose, a, b, |local, rho| {
            shape.value(&[local[0] * rho, local[1] * rho, local[2] * rho]) > 0.0
        }));
    }
    out
}

/// A closed outline: along each ray `dir(θ)` in the base plane `(a, b)` from the obstacle centre, the
/// radius where `outside(local direction, ρ)` turns true.
fn ray_outline(
    pose: &crate::avoidance::obstacle::motion::Pose,
    a: usize,
    b: usize,
    outside: impl Fn(&[f64; 3], f64) -> bool,
) -> Polyline {
    let mut points = Vec::with_capacity(OUTLINE_POINTS);
    for i in 0..OUTLINE_POINTS {
        let th = i as f64 / (OUTLINE_POINTS - 1) as f64 * std::f64::consts::TAU;
        let mut dir = [0.0; 3];
        dir[a] = th.cos();
        dir[b] = th.sin();
        // The ray in base axes, expressed in the obstacle frame: Rᵀ dir.
        let r = &pose.rotation;
        let local: [f64; 3] = std::array::from_fn(|j| (0..3).map(|i| r[i][j] * dir[i]).sum());
        let (mut lo, mut hi) = (0.0, 1e-3);
        while !outside(&local, hi) && hi < 1e3 {
            hi *= 2.0;
        }
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if outside(&local, mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let rho = 0.5 * (lo + hi);
        points.push([pose.translation[a] + rho * dir[a], pose.translation[b] + rho * dir[b]]);
    }
    Polyline { points, closed: true, dashed: false }
}

//! Jacobian reuse refreshes an aged LU factor in stages: on a 6-D pose loop around a box obstacle
//! (arm7, two laps of a circle, hard limits on), the ticks that would have rebuilt `J_e` whole
//! because the kept factor aged (`jacobian = "reuse_unstaged"`) carry out one stage each of a
//! staged refresh instead (`"reuse"`), in order; only the path's jump at the lap wrap (and the
//! first tick) still rebuild `J_e`; every tick converges, and both policies command the same motion
//! to within the tolerance of their solutions.

use std::sync::Arc;

use elude::avoidance::constraint::{ConstraintKind, MarginMode, ObstacleConstraint};
use elude::avoidance::obstacle::motion::{Pose, Static};
use elude::avoidance::obstacle::superquadric::Superquadric;
use elude::avoidance::penalty::Penalty;
use elude::control::path::Path;
use elude::control::{Controller, ControllerSettings, LimitSettings};
use elude::inverse::extended::Problem;
use elude::inverse::objective::{MinDisplacement, Objective};
use elude::inverse::solver::{JacobianPolicy, REFRESH_STAGES, Settings, Status, WarmStart};
use elude::inverse::task::{Target, Task};
use elude::kinematics::forward::tip_pose;
use elude::scalar::IDENTITY;

const DT: f64 = 0.001;

/// Per tick: (command, J_e evaluations, refresh stage).
fn run(jacobian: JacobianPolicy, laps: usize) -> Vec<(Vec<f64>, usize, u8)> {
    let chain = elude::model::robots::arm7();
    let q0 = [0.2, 0.6, 0.1, -1.4, 0.1, 0.9, 0.0];
    let n = chain.dof();
    let tip = tip_pose(&chain, &q0).unwrap();
    let p0 = tip.p;
    let radii: Vec<f64> = (0..n).map(|k| chain.link_radius(k).unwrap_or(0.05)).collect();
    let points: Vec<(usize, f64)> = (2..n).flat_map(|k| [(k, 0.5), (k, 1.0)]).collect();
    let horiz = (p0[0] * p0[0] + p0[1] * p0[1]).sqrt();
    let centre = [p0[0] + 0.22 * p0[0] / horiz, p0[1] + 0.22 * p0[1] / horiz, p0[2]];
    let pose = Pose { rotation: IDENTITY, translation: centre };
    let obstacle = ObstacleConstraint::new(
        "box",
        ConstraintKind::Points(points),
        Superquadric::Even { a: 0.06, b: 0.06, c: 0.06, n: 2 },
        0.05,
        MarginMode::Paper,
        Penalty::LimitedInternal { h0: -400.0 },
        Arc::new(Static(pose)),
        &radii,
        None,
    )
    .unwrap();
    let mut objective = Objective::new().with(1.0, MinDisplacement::new(vec![1.0; n]).unwrap()).unwrap();
    objective.push(1e-4, Box::new(obstacle.for_obstacle(0))).unwrap();
    let path = Path::Circle {
        center: [p0[0], p0[1] - 0.1, p0[2]],
        radius: 0.1,
        speed: 0.2,
        laps: 1.0,
        start_angle: 0.0,
        u: [0.0, 1.0, 0.0],
        v: [0.0, 0.0, 1.0],
    };
    let samples = path.samples(DT);
    let settings = Settings { jacobian, warm_start: WarmStart::Quadratic, ..Settings::default() };
    let problem = Problem { chain, task: Task::Pose, objective };
    let mut c =
        Controller::new(problem, ControllerSettings::new(settings, LimitSettings::default(), DT), &q0)
            .unwrap()
            .with_obstacles([("box".to_string(), pose)]);
    let mut out = Vec::new();
    for k in 0..laps * samples {
        let target = Target { position: path.position(k % samples + 1, DT), rotation: tip.r };
        c.set_obstacle_pose(0, &pose, None).unwrap();
        let t = c.step(&target);
        assert_eq!(t.status, Status::Converged, "{jacobian:?}, tick {k}: {:?}", t.report);
        assert!(t.report.residual < settings.eps_lim);
        out.push((c.q().to_vec(), t.report.jacobians, t.report.refresh_stage));
    }
    out
}

#[test]
fn aged_factors_are_refreshed_in_stages_instead_of_rebuilt() {
    let laps = 2;
    let staged = run(JacobianPolicy::Reuse, laps);
    let whole = run(JacobianPolicy::ReuseUnstaged, laps);
    let rebuilds = |r: &[(Vec<f64>, usize, u8)]| r.iter().filter(|t| t.1 > 0).count();
    let stages: Vec<u8> = staged.iter().map(|t| t.2).filter(|&s| s > 0).collect();
    // The first tick and the jump at each lap wrap rebuild J_e; nothing else does.
    assert!(rebuilds(&staged) <= laps, "{} rebuilds", rebuilds(&staged));
    assert!(
        rebuilds(&whole) >= rebuilds(&staged) + 2 * laps,
        "{} vs {}",
        rebuilds(&whole),
        rebuilds(&staged)
    );
    assert!(whole.iter().all(|t| t.2 == 0));
    // Stages run in order, one per tick, and each refresh completes.
    assert!(!stages.is_empty());
    for (k, w) in staged.windows(2).enumerate() {
        let (a, b) = (w[0].2, w[1].2);
        if b > 1 {
            assert_eq!(a + 1, b, "tick {}: stage {b} after stage {a}", k + 1);
        }
        if a > 0 && a < REFRESH_STAGES {
            assert!(b == a + 1 || w[1].1 > 0, "tick {}: refresh stopped after stage {a}", k + 1);
        }
    }
    // No tick carries a stage and a rebuild.
    assert!(staged.iter().all(|t| t.1 == 0 || t.2 == 0));
    // The same motion, to the tolerance of the solutions.
    let worst = staged
        .iter()
        .zip(&whole)
        .flat_map(|(a, b)| a.0.iter().zip(&b.0).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    assert!(worst < 1e-5, "largest joint difference {worst:e} rad");
}

//! Hard limits as an invariant: over seeded random targets — smooth motion, jumps, stretches out of
//! reach, non-finite targets — every command of an enforced controller is finite and passes the rate
//! check of a 1 kHz interface (`common::rate_check`: position, velocity, acceleration and jerk by
//! backward differences from rest, no tolerance), on arm7, the Panda (when `../shared` is present)
//! and the planar 4R, with velocity limits alone and with all four limits.

mod common;

use elude::control::{Controller, ControllerSettings, LimitSettings};
use elude::inverse::extended::Problem;
use elude::inverse::objective::{JointLimits, MinDisplacement, Objective};
use elude::inverse::solver::{JacobianPolicy, Settings, Status, WarmStart};
use elude::inverse::task::{Target, Task};
use elude::kinematics::forward::tip_pose;
use elude::scalar::{Mat3, axis_angle, mat_mul};
use elude::{Chain, Error};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn problem(chain: Chain, task: Task) -> Result<Problem, Error> {
    let n = chain.dof();
    let objective = Objective::new()
        .with(1.0, MinDisplacement::new(vec![1.0; n])?)?
        .with(0.01, JointLimits::new(&chain, vec![1.0; n])?)?;
    Ok(Problem { chain, task, objective })
}

fn fast() -> Settings {
    Settings { jacobian: JacobianPolicy::Reuse, warm_start: WarmStart::Quadratic, ..Settings::default() }
}

fn unit(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let v: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n > 0.1 && n < 1.0 {
            return [v[0] / n, v[1] / n, v[2] / n];
        }
    }
}

/// Drives `ticks` ticks of random targets around the tip at `q0` and checks the invariants; returns
/// the statuses seen.
fn drive(
    chain: Chain,
    task: Task,
    q0: &[f64],
    limits: LimitSettings,
    seed: u64,
    ticks: usize,
) -> Vec<Status> {
    let dt = 0.001;
    let tip0 = tip_pose(&chain, q0).unwrap();
    let reach: f64 = chain
        .segments()
        .iter()
        .map(|s| s.placement.trans.iter().map(|v| v * v).sum::<f64>().sqrt())
        .sum::<f64>()
        + chain.tip_placement().trans.iter().map(|v| v * v).sum::<f64>().sqrt();
    let p = problem(chain, task).unwrap();
    let mut c = Controller::new(p, ControllerSettings::new(fast(), limits, dt), q0).unwrap();
    let b = c.bounds().clone();
    let mut check = common::rate_check::RateCheck::new(&b, dt, q0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut centre = tip0.p;
    let mut rotation: Mat3<f64> = tip0.r;
    let mut velocity = [0.0; 3];
    let mut statuses = vec![];
    for k in 0..ticks {
        // Smooth random walk, a 0.3 m jump now and then, an out-of-reach stretch, a NaN target.
        for a in 0..3 {
            velocity[a] = 0.98 * velocity[a] + 0.02 * rng.random_range(-0.3..0.3);
            centre[a] += velocity[a] * dt;
        }
        if rng.random_bool(0.004) {
            let u = unit(&mut rng);
            for a in 0..3 {
                centre[a] += 0.3 * u[a];
            }
        }
        if task == Task::Pose && rng.random_bool(0.004) {
            rotation = mat_mul(&axis_angle(&unit(&mut rng), rng.random_range(0.0..0.6)), &rotation);
        }
        let phase = k % 1000;
        let mut position = centre;
        if (600..800).contains(&phase) {
            // Far out of reach along the current direction.
            let n = (position[0].powi(2) + position[1].powi(2) + position[2].powi(2)).sqrt().max(1e-3);
            for a in 0..3 {
                position[a] *= 2.0 * reach / n;
            }
        }
        if rng.random_bool(0.002) {
            position[0] = f64::NAN;
        }
        let target = Target { position, rotation };
        let tick = c.step(&target);
        statuses.push(tick.status);
        let q = c.q();
        if let Err(e) = check.command(q) {
            panic!("seed {seed} tick {k} ({:?}, {:?}): {e}", tick.status, tick.limited);
        }
        assert!(tick.error.position.is_finite() && tick.error.orientation.is_finite());
        // A converged tick meets the task: the status tells the truth.
        if tick.status == Status::Converged {
            assert!(
                tick.error.position < 1e-5,
                "seed {seed} tick {k}: converged at {:e}",
                tick.error.position
            );
        }
        if std::env::var("DEBUG_TICKS").is_ok() {
            eprintln!("{k} {:?} {:.3e} {:?}", tick.status, tick.error.position, tick.limited);
        }
        // Move the walk's centre back towards the workspace when it wandered off.
        let d = ((centre[0] - tip0.p[0]).powi(2)
            + (centre[1] - tip0.p[1]).powi(2)
            + (centre[2] - tip0.p[2]).powi(2))
        .sqrt();
        if d > 0.3 {
            for a in 0..3 {
                centre[a] = tip0.p[a] + (centre[a] - tip0.p[a]) * 0.3 / d;
            }
        }
    }
    statuses
}

fn count(statuses: &[Status], s: Status) -> usize {
    statuses.iter().filter(|x| **x == s).count()
}

#[test]
fn arm7_commands_stay_within_limits() {
    let q0 = [0.2, 0.6, 0.1, -1.4, 0.1, 0.9, 0.0];
    for seed in 0..4 {
        for task in [Task::Position, Task::Pose] {
            let chain = elude::model::robots::builtin("arm7").unwrap();
            let st = drive(chain, task, &q0, LimitSettings::default(), seed, 3000);
            // The runs exercise the limits: jumps make the tip lag, the far stretch is out of reach.
            assert!(
                count(&st, Status::Lagging) + count(&st, Status::Unreachable) > 0,
                "{task:?} seed {seed}"
            );
            assert!(
                count(&st, Status::Converged) > 100,
                "{task:?} seed {seed}: {}",
                count(&st, Status::Converged)
            );
        }
    }
}

/// Franka-like rate limits for a 7-joint arm: acceleration [rad/s²] and jerk (500× it) [rad/s³].
fn four_limits(velocity: Option<Vec<f64>>) -> LimitSettings {
    let acceleration = vec![15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];
    LimitSettings {
        velocity,
        jerk: Some(acceleration.iter().map(|a| 500.0 * a).collect()),
        acceleration: Some(acceleration),
        ..LimitSettings::default()
    }
}

#[test]
fn arm7_with_all_four_limits_passes_the_rate_check() {
    let q0 = [0.2, 0.6, 0.1, -1.4, 0.1, 0.9, 0.0];
    for seed in 20..23 {
        for task in [Task::Position, Task::Pose] {
            let chain = elude::model::robots::builtin("arm7").unwrap();
            let st = drive(chain, task, &q0, four_limits(None), seed, 3000);
            // A random walk re-drawn every millisecond asks for more jerk than the limits allow: the
            // tip lags by microns, and a jump takes a few hundred milliseconds to catch up. What
            // is checked is the rate check (in `drive`) and that the statuses say so.
            assert!(count(&st, Status::Lagging) > 100, "{task:?} seed {seed}");
        }
    }
}

#[test]
fn planar_4r_with_all_four_limits_passes_the_rate_check() {
    let q0 = [0.0, 0.3, 0.8682793757156588, 1.6465052572677625];
    let limits = LimitSettings {
        velocity: Some(vec![2.0, 2.5, 3.0, 3.5]),
        acceleration: Some(vec![10.0, 12.0, 15.0, 20.0]),
        jerk: Some(vec![5000.0, 6000.0, 7500.0, 10000.0]),
        ..LimitSettings::default()
    };
    for seed in 30..33 {
        let chain = Chain::planar(&[0.5; 4], 0.05).unwrap();
        let st = drive(chain, Task::Planar, &q0, limits.clone(), seed, 3000);
        assert!(count(&st, Status::Lagging) + count(&st, Status::Unreachable) > 100, "seed {seed}");
    }
}

#[test]
fn arm7_with_acceleration_limits_stays_within_limits() {
    let q0 = [0.2, 0.6, 0.1, -1.4, 0.1, 0.9, 0.0];
    let limits =
        LimitSettings { acceleration: Some(vec![15.0; 7]), velocity_scale: 0.5, ..LimitSettings::default() };
    for seed in 10..12 {
        let chain = elude::model::robots::builtin("arm7").unwrap();
        drive(chain, Task::Pose, &q0, limits.clone(), seed, 3000);
    }
}

#[test]
fn planar_4r_commands_stay_within_limits() {
    let q0 = [0.0, 0.3, 0.8682793757156588, 1.6465052572677625];
    let limits = LimitSettings { velocity: Some(vec![2.0, 2.5, 3.0, 3.5]), ..LimitSettings::default() };
    for seed in 0..4 {
        let chain = Chain::planar(&[0.5; 4], 0.05).unwrap();
        let st = drive(chain, Task::Planar, &q0, limits.clone(), seed, 3000);
        assert!(count(&st, Status::Converged) > 150, "{:?}", count(&st, Status::Converged));
    }
}

#[test]
fn panda_commands_stay_within_limits() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/robots/panda.urdf");
    if !path.exists() {
        eprintln!("skipped: {} is absent", path.display());
        return;
    }
    let q0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    for seed in 0..3 {
        let chain =
            elude::model::urdf::load_file(&path, Some("panda_link0"), Some("panda_hand_tcp"), &[]).unwrap();
        let st = drive(chain, Task::Pose, &q0, LimitSettings::default(), seed, 3000);
        assert!(count(&st, Status::Converged) > 100, "{:?}", count(&st, Status::Converged));
        // Franka's published limits, from the MoveIt file of the repository.
        let franka = LimitSettings {
            joint_limits: Some(
                std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/franka_joint_limits.yaml"),
            ),
            ..LimitSettings::default()
        };
        let chain =
            elude::model::urdf::load_file(&path, Some("panda_link0"), Some("panda_hand_tcp"), &[]).unwrap();
        drive(chain, Task::Pose, &q0, franka, seed + 40, 3000);
    }
}

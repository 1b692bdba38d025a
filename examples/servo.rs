//! A 1 kHz servo loop on the built-in 7-joint arm: the target pose (position and orientation) is
//! known only at run time, a sphere is sensed at 30 Hz with 2 mm of noise, and the controller
//! commands the joints within their URDF position and velocity limits while the whole arm avoids the
//! sphere. It asserts that every command kept the limits, that the exact clearance stayed positive
//! and that no joint chattered (reversed at more than 90 % of its velocity limit), and prints the
//! tick time percentiles.
//!
//! ```sh
//! cargo run --release --example servo
//! ```

use std::time::Instant;

use elude::avoidance::obstacle::motion::Pose;
use elude::control::{Controller, ControllerSettings, LimitSettings, Twist};
use elude::inverse::solver::Status;
use elude::inverse::task::Target;
use elude::kinematics::forward::tip_pose;
use elude::scalar::{IDENTITY, axis_angle, mat_mul};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// arm7 beside a sphere (the path is unused: the loop gives the targets).
const SCENE: &str = include_str!("arm7_sphere.toml");

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    use rand::Rng;
    let (u, v): (f64, f64) = (rng.random_range(1e-12..1.0), rng.random_range(0.0..1.0));
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

fn main() -> Result<(), elude::Error> {
    let built = elude::runs::scenario::ScenarioFile::parse(SCENE, "servo", None)?.resolve(None)?.build()?;
    let chain = built.problem.chain.clone();
    let monitor = built.scene.monitor(&chain)?.expect("the sphere has an exact shape");
    let settings = ControllerSettings::new(built.settings, LimitSettings::default(), built.dt);
    let controller = Controller::new(built.problem, settings, &built.q0)?.with_scene(&built.scene);
    let (mut c, _) = controller.with_monitor(Box::new(monitor));
    let ball = c.obstacle_index("ball")?;
    let tip0 = tip_pose(&chain, &built.q0)?;
    let bounds = c.bounds().clone();
    let dt = c.dt();

    let ticks = 10_000; // 10 s at 1 kHz
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut times = Vec::with_capacity(ticks);
    let (mut q_prev, mut clearance_min, mut error_max) = (built.q0.clone(), f64::INFINITY, 0.0f64);
    let mut last_report: Option<(f64, [f64; 3])> = None;
    let mut statuses = std::collections::BTreeMap::new();
    // Chatter: a joint reversing at more than 90 % of its velocity limit from one tick to the next.
    let (mut qd_prev, mut reversals) = (vec![0.0f64; built.q0.len()], 0usize);
    for k in 1..=ticks {
        let t = k as f64 * dt;
        // The sensor: every 1/30 s, the sphere's true position (sweeping past the forearm) plus
        // noise, with a velocity estimated from the last two reports.
        if (k * 30) / 1000 > ((k - 1) * 30) / 1000 {
            let s = (t / 10.0).min(1.0);
            let truth = [0.25, -0.6 + 1.0 * s, 0.9 - 0.15 * (std::f64::consts::PI * s).sin()];
            let seen: [f64; 3] = std::array::from_fn(|a| truth[a] + 0.002 * gaussian(&mut rng));
            let twist = last_report.map(|(t0, p0)| Twist {
                linear: std::array::from_fn(|a| (seen[a] - p0[a]) / (t - t0)),
                angular: [0.0; 3],
            });
            c.set_obstacle_pose(ball, &Pose { rotation: IDENTITY, translation: seen }, twist.as_ref())?;
            last_report = Some((t, seen));
        }
        // The online target: a circle of 5 cm in the y-z plane, the tool rocking ±0.3 rad.
        let w = 2.0 * std::f64::consts::PI * 0.2 * t;
        let position = [tip0.p[0], tip0.p[1] + 0.05 * w.sin(), tip0.p[2] + 0.05 * (1.0 - w.cos())];
        let rotation = mat_mul(&axis_angle(&[0.0, 0.0, 1.0], 0.3 * w.sin()), &tip0.r);
        let start = Instant::now();
        let tick = c.step(&Target { position, rotation });
        times.push(start.elapsed().as_secs_f64() * 1e6);

        *statuses.entry(tick.status.name()).or_insert(0usize) += 1;
        for (i, q) in c.q().iter().enumerate() {
            assert!(
                q.is_finite() && *q >= bounds.lower[i] && *q <= bounds.upper[i],
                "tick {k}: joint {i} out of range"
            );
            assert!(
                (q - q_prev[i]).abs() <= bounds.velocity[i] * dt * (1.0 + 1e-12),
                "tick {k}: joint {i} too fast"
            );
        }
        q_prev.copy_from_slice(c.q());
        for (i, (a, b)) in c.qd().iter().zip(&qd_prev).enumerate() {
            let fast = 0.9 * bounds.velocity[i];
            if a.abs() > fast && b.abs() > fast && a * b < 0.0 {
                reversals += 1;
            }
        }
        qd_prev.copy_from_slice(c.qd());
        let clearance = tick.observation.clearance.expect("monitored");
        assert!(clearance > 0.0, "tick {k}: collision (clearance {clearance} m)");
        clearance_min = clearance_min.min(clearance);
        if tick.status == Status::Converged {
            error_max = error_max.max(tick.error.position);
        }
    }
    assert_eq!(reversals, 0, "joints chattered at their velocity limits");
    times.sort_by(f64::total_cmp);
    let p = |x: f64| times[((times.len() - 1) as f64 * x).round() as usize];
    println!(
        "{ticks} ticks at 1 kHz on arm7, sphere sensed at 30 Hz: limits kept at every tick, minimum exact clearance {clearance_min:.4} m, largest tip error of converged ticks {error_max:.2e} m"
    );
    println!("statuses: {statuses:?}; joint reversals at > 90 % of the velocity limit: {reversals}");
    println!(
        "tick time: p50 {:.2} µs, p99 {:.2} µs, p99.9 {:.2} µs, max {:.2} µs",
        p(0.5),
        p(0.99),
        p(0.999),
        times[times.len() - 1]
    );
    Ok(())
}

//! The Rust side of the Python bindings' overhead measurement (`python/benches/overhead.py` runs
//! this and the same calls through Python, side by side): the cost of [`Controller::step`] on the
//! built-in 7-joint arm with a sphere whose pose is set every tick, and of the tip's forward
//! kinematics, measured exactly as the Python script measures them, and of the batch kernel behind
//! `Robot.fk_batch` (10 000 configurations drawn uniformly within the limits), on one thread and
//! spread over rayon's threads.
//!
//! Prints one JSON object: per-call times in nanoseconds (the median over repetitions of the mean
//! over a repetition's calls) and, for the controller, the total corrections (so that the Python
//! run can check it did the same work).
//!
//! ```sh
//! cargo run --release --example binding_baseline [-- --reps 7]
//! ```

use std::time::Instant;

use elude::avoidance::obstacle::motion::Pose;
use elude::control::{Controller, ControllerSettings, LimitSettings};
use elude::inverse::task::Target;
use elude::kinematics::batch::{tip_transforms, tip_transforms_parallel};
use elude::kinematics::forward::{Frame, forward_f64};
use elude::scalar::{IDENTITY, axis_angle, mat_mul};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// The scene of `python/benches/overhead.py` (its `BALL`, `SOLVER` and `Q0`).
const SCENE: &str = include_str!("arm7_sphere.toml");

/// Ticks per repetition; repetitions (`--reps N` overrides).
const TICKS: usize = 5000;
const REPS: usize = 7;
/// Forward-kinematics calls per repetition.
const FK_CALLS: usize = 200_000;
/// Calls per repetition of the batch kernel (their median is the repetition's figure).
const BATCH_CALLS: usize = 9;

/// Configurations per batch.
const BATCH: usize = 10_000;

/// The target and the sphere at tick `k` (the same formulas as the Python script).
fn inputs(k: usize, p0: [f64; 3], r0: [[f64; 3]; 3]) -> (Target, [f64; 3]) {
    let t = k as f64 * 0.001;
    let w = 2.0 * std::f64::consts::PI * 0.5 * t;
    let position = [p0[0], p0[1] + 0.05 * w.sin(), p0[2] + 0.05 * (1.0 - w.cos())];
    let rotation = mat_mul(&axis_angle(&[0.0, 0.0, 1.0], 0.3 * w.sin()), &r0);
    let s = (t / 5.0).min(1.0);
    let ball = [0.25, -0.6 + 1.0 * s, 0.9 - 0.15 * (std::f64::consts::PI * s).sin()];
    (Target { position, rotation }, ball)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), elude::Error> {
    let args: Vec<String> = std::env::args().collect();
    let reps = match args.iter().position(|a| a == "--reps") {
        Some(i) => args.get(i + 1).and_then(|v| v.parse().ok()).unwrap_or(REPS).max(1),
        None => REPS,
    };
    let file = elude::runs::scenario::ScenarioFile::parse(SCENE, "binding_baseline", None)?;
    let mut step_ns = Vec::with_capacity(reps);
    let mut iterations = 0;
    for _ in 0..reps {
        let built = file.resolve(None)?.build()?;
        let chain = built.problem.chain.clone();
        let monitor = built.scene.monitor(&chain)?.expect("the sphere has an exact shape");
        let settings = ControllerSettings::new(built.settings, LimitSettings::default(), built.dt);
        let (mut c, _) = Controller::new(built.problem, settings, &built.q0)?
            .with_scene(&built.scene)
            .with_monitor(Box::new(monitor));
        let tip = c.frames()[chain.dof()];
        iterations = 0;
        let start = Instant::now();
        for k in 1..=TICKS {
            let (target, ball) = inputs(k, tip.p, tip.r);
            c.set_obstacle_pose(0, &Pose { rotation: IDENTITY, translation: ball }, None)?;
            let tick = c.step(&target);
            iterations += tick.report.iterations;
            std::hint::black_box(c.q());
        }
        step_ns.push(start.elapsed().as_secs_f64() * 1e9 / TICKS as f64);
    }
    let chain = elude::model::robots::arm7();
    let q = [0.1, -0.2, 0.3, -1.0, 0.5, 0.2, -0.4];
    let mut frames = vec![Frame::default(); chain.dof() + 1];
    let mut fk_ns = Vec::with_capacity(reps);
    for _ in 0..reps {
        let start = Instant::now();
        for _ in 0..FK_CALLS {
            // What Robot.fk does in Rust: check q, forward kinematics into a kept buffer.
            chain.check_q(std::hint::black_box(&q))?;
            forward_f64(&chain, &q, &mut frames);
            std::hint::black_box(&frames[chain.dof()]);
        }
        fk_ns.push(start.elapsed().as_secs_f64() * 1e9 / FK_CALLS as f64);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let ranges = chain.ranges();
    let qs: Vec<f64> = (0..BATCH)
        .flat_map(|_| ranges.clone())
        .map(|(lo, hi)| lo + (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * (hi - lo))
        .collect();
    let mut out = vec![0.0; 16 * BATCH];
    let (mut batch_ns, mut parallel_ns) = (Vec::with_capacity(reps), Vec::with_capacity(reps));
    // Each repetition's figure is the median of BATCH_CALLS calls (as the Python side takes it).
    let median_of = |f: &mut dyn FnMut() -> elude::Result<()>| -> elude::Result<f64> {
        let mut t = Vec::with_capacity(BATCH_CALLS);
        for _ in 0..BATCH_CALLS {
            let start = Instant::now();
            f()?;
            t.push(start.elapsed().as_secs_f64() * 1e9 / BATCH as f64);
        }
        Ok(median(t))
    };
    for _ in 0..reps {
        batch_ns.push(median_of(&mut || tip_transforms(&chain, std::hint::black_box(&qs), &mut out))?);
        parallel_ns
            .push(median_of(&mut || tip_transforms_parallel(&chain, std::hint::black_box(&qs), &mut out))?);
        std::hint::black_box(&out);
    }
    let round = |v: &[f64]| v.iter().map(|v| (v * 10.0).round() / 10.0).collect::<Vec<_>>();
    println!(
        "{{\"step_ns\": {:.1}, \"step_ns_reps\": {:?}, \"step_iterations\": {iterations}, \"ticks\": {TICKS}, \"fk_ns\": {:.1}, \"fk_ns_reps\": {:?}, \"batch_ns\": {:.1}, \"batch_ns_reps\": {:?}, \"batch_parallel_ns\": {:.1}, \"batch_parallel_ns_reps\": {:?}, \"threads\": {}}}",
        median(step_ns.clone()),
        round(&step_ns),
        median(fk_ns.clone()),
        round(&fk_ns),
        median(batch_ns.clone()),
        round(&batch_ns),
        median(parallel_ns.clone()),
        round(&parallel_ns),
        rayon::current_num_threads(),
    );
    Ok(())
}

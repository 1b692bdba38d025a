//! IK solve rate and time, TRAC-IK's protocol: per arm, random configurations uniform within the
//! joint ranges (ChaCha8, seeded), target = their tip pose (6-D), tolerance 1e-5 m and 1e-5 rad,
//! 5 ms cap per solve, seed = the mid-range configuration. Runs elude's `Ik`, the `k` crate's
//! Jacobian IK (one descent from the seed, and with random restarts until the same cap) and, with
//! `--tracik PYTHON`, TRAC-IK through `benches/ik_peers/tracik_rate.py` on the identical targets
//! (written to `target/ik_rate/<robot>_targets.json`). Every returned configuration is checked
//! with elude's forward kinematics: within the joint ranges, position error ≤ 1e-5 m and
//! orientation angle ≤ 1e-5 rad; only those count as solved.
//!
//! ```text
//! cargo run --release --example ik_rate -- panda|ur5|kinova|arm7|all [--samples 10000]
//!     [--timeout-ms 5] [--seed 1] [--tracik benches/ik_peers/.venv/bin/python]
//! ```
//!
//! Arms: `arm7` is built in; `panda`, `ur5`, `kinova` are read from `../shared/robots/` and skipped
//! with a message when it is absent. Times are wall times of each call (TRAC-IK's include the
//! Python call, a few µs).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use elude::inverse::ik::{Budget, Ik, IkSettings, mid_range};
use elude::inverse::task::{Target, Task};
use elude::kinematics::forward::tip_pose;
use elude::model::chain::Chain;
use k::prelude::*;
use rand::{Rng, SeedableRng};

const TOLERANCE: f64 = 1e-5;

/// `(name, URDF file, root link, tip link)`.
fn arm(name: &str) -> Option<(PathBuf, &'static str, &'static str)> {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/robots");
    match name {
        "arm7" => Some((Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/arm7.urdf"), "base", "tool")),
        "panda" => Some((shared.join("panda.urdf"), "panda_link0", "panda_hand_tcp")),
        "ur5" => Some((shared.join("ur5.urdf"), "world", "tool0")),
        "kinova" => Some((shared.join("kinova_j2s6s200.urdf"), "base", "j2s6s200_end_effector")),
        _ => None,
    }
}

/// The statistics of one solver on one arm.
struct Row {
    solver: String,
    solved: usize,
    total: usize,
    times: Vec<f64>,
    /// Solutions past a limit by at most [`LIMIT_SLACK`] (counted as solved).
    past_limit: usize,
    note: String,
}

impl Row {
    fn new(solver: &str, total: usize) -> Self {
        Row {
            solver: solver.into(),
            solved: 0,
            total,
            times: Vec::with_capacity(total),
            past_limit: 0,
            note: String::new(),
        }
    }

    fn print(&mut self) {
        self.times.sort_by(f64::total_cmp);
        let t = &self.times;
        let q = |p: f64| t[((t.len() - 1) as f64 * p).round() as usize];
        let mean = t.iter().sum::<f64>() / t.len() as f64;
        println!(
            "  {:<26} {:>8.2} % {:>10.4} {:>10.4} {:>10.4} {:>10.4}  {}{}",
            self.solver,
            100.0 * self.solved as f64 / self.total as f64,
            mean,
            q(0.5),
            q(0.99),
            q(1.0),
            self.note,
            if self.past_limit > 0 {
                format!("; {} past a limit by ≤ {LIMIT_SLACK:e}", self.past_limit)
            } else {
                String::new()
            }
        );
    }
}

/// Slack [rad or m] on the joint ranges when checking a solution: TRAC-IK keeps the limits in single
/// precision, so its solutions may pass a limit by ~1e-7 (counted apart, see [`Check::past_limit`]).
const LIMIT_SLACK: f64 = 1e-6;

/// The check of one returned configuration against elude's FK.
#[derive(PartialEq)]
enum Check {
    /// Within the ranges and the tolerance.
    Solved,
    /// Within the tolerance, but past a limit by at most [`LIMIT_SLACK`].
    PastLimit,
    /// Not a solution.
    Failed,
}

impl Check {
    fn solved(&self) -> bool {
        *self != Check::Failed
    }
    fn past_limit(&self) -> bool {
        *self == Check::PastLimit
    }
}

/// Whether `q` lies within the ranges and reaches the target to the tolerance (elude's FK).
fn verified(chain: &Chain, ranges: &[(f64, f64)], target: &Target, q: &[f64]) -> Check {
    let continuous: Vec<bool> = (0..chain.dof())
        .map(|k| chain.actuated_joint(k).kind == elude::model::joint::JointKind::Continuous)
        .collect();
    if q.len() != chain.dof() || q.iter().any(|v| !v.is_finite()) {
        return Check::Failed;
    }
    let excess = q
        .iter()
        .enumerate()
        .filter(|(i, _)| !continuous[*i])
        .map(|(i, v)| (ranges[i].0 - v).max(v - ranges[i].1))
        .fold(0.0, f64::max);
    if excess > LIMIT_SLACK {
        return Check::Failed;
    }
    let Ok(tip) = tip_pose(chain, q) else { return Check::Failed };
    let e = Task::Pose.error(target, &tip);
    match (e.position <= TOLERANCE && e.orientation <= TOLERANCE, excess > 0.0) {
        (false, _) => Check::Failed,
        (true, false) => Check::Solved,
        (true, true) => Check::PastLimit,
    }
}

fn k_pose(t: &Target) -> k::Isometry3<f64> {
    let r = &t.rotation;
    let m = k::nalgebra::Matrix3::new(
        r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
    );
    let rot = k::nalgebra::UnitQuaternion::from_matrix(&m);
    k::Isometry3::from_parts(k::Translation3::new(t.position[0], t.position[1], t.position[2]), rot)
}

struct Options {
    samples: usize,
    timeout: Duration,
    seed: u64,
    tracik: Option<PathBuf>,
}

fn run(name: &str, opts: &Options) -> Result<(), Box<dyn std::error::Error>> {
    let (file, root, tip) = arm(name).ok_or("unknown arm")?;
    if !file.exists() {
        println!("{name}: skipped, {} is absent", file.display());
        return Ok(());
    }
    let chain = elude::model::urdf::load_file(&file, Some(root), Some(tip), &[])?;
    let n = chain.dof();
    let ranges = chain.ranges();
    let seed = mid_range(&chain);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(opts.seed);
    let mut targets = Vec::with_capacity(opts.samples);
    for _ in 0..opts.samples {
        let q: Vec<f64> = ranges.iter().map(|&(lo, hi)| rng.random_range(lo..=hi)).collect();
        let p = tip_pose(&chain, &q)?;
        targets.push(Target { position: p.p, rotation: p.r });
    }
    println!(
        "\n{name}: {} ({n} joints, {root} -> {tip}), {} targets, seed {:?}",
        file.display(),
        opts.samples,
        seed.iter().map(|v| (v * 1e4).round() / 1e4).collect::<Vec<_>>()
    );
    println!(
        "  {:<26} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "solver", "solved", "mean ms", "median ms", "p99 ms", "max ms"
    );

    // elude
    let settings = IkSettings { budget: Budget::time(opts.timeout), ..IkSettings::default() };
    let mut ik = Ik::new(&chain, Task::Pose, settings)?;
    let mut row = Row::new("elude Ik", opts.samples);
    let mut attempts = 0usize;
    for t in &targets {
        let start = Instant::now();
        let r = ik.solve(t, &seed)?;
        row.times.push(start.elapsed().as_secs_f64() * 1e3);
        attempts += r.attempts;
        let check = verified(&chain, &ranges, t, ik.solution());
        row.solved += (r.solved() && check.solved()) as usize;
        row.past_limit += (r.solved() && check.past_limit()) as usize;
    }
    row.note = format!("{:.2} attempts per solve", attempts as f64 / opts.samples as f64);
    row.print();

    // k: one descent from the seed, then with random restarts until the cap.
    match k_rows(&file, tip, &chain, &ranges, &seed, &targets, opts) {
        Ok(rows) => {
            for mut r in rows {
                r.print();
            }
        }
        Err(e) => println!("  k: not run: {e}"),
    }

    // TRAC-IK on the same targets.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/ik_rate");
    std::fs::create_dir_all(&dir)?;
    let targets_file = dir.join(format!("{name}_targets.json"));
    let json = serde_json::json!({
        "robot": name,
        "urdf": file.canonicalize()?,
        "root": root,
        "tip": tip,
        "tolerance": TOLERANCE,
        "timeout_s": opts.timeout.as_secs_f64(),
        "seed": seed,
        "lower": ranges.iter().map(|r| r.0).collect::<Vec<_>>(),
        "upper": ranges.iter().map(|r| r.1).collect::<Vec<_>>(),
        "continuous": (0..n)
            .map(|k| chain.actuated_joint(k).kind == elude::model::joint::JointKind::Continuous)
            .collect::<Vec<_>>(),
        "targets": targets.iter().map(|t| serde_json::json!({
            "position": t.position, "rotation": t.rotation,
        })).collect::<Vec<_>>(),
    });
    std::fs::write(&targets_file, serde_json::to_string(&json)?)?;
    let results_file = dir.join(format!("{name}_tracik.json"));
    match &opts.tracik {
        None => println!(
            "  TRAC-IK: not run (give --tracik PYTHON); targets in {}, run: PYTHON benches/ik_peers/tracik_rate.py {} {}",
            targets_file.display(),
            targets_file.display(),
            results_file.display()
        ),
        Some(python) => {
            let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/ik_peers/tracik_rate.py");
            let status = std::process::Command::new(python)
                .arg(&script)
                .arg(&targets_file)
                .arg(&results_file)
                .status()?;
            if !status.success() {
                println!("  TRAC-IK: the script failed ({status})");
                return Ok(());
            }
            let res: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&results_file)?)?;
            for run in res["runs"].as_array().ok_or("runs missing")? {
                let eps = run["epsilon"].as_f64().unwrap_or(f64::NAN);
                let mut row = Row::new(&format!("TRAC-IK eps {eps:.3}"), opts.samples);
                row.solver = format!("TRAC-IK (eps {eps:.2e})");
                let mut reported = 0;
                for (i, r) in run["results"].as_array().ok_or("results missing")?.iter().enumerate() {
                    row.times.push(r["time_s"].as_f64().unwrap_or(f64::NAN) * 1e3);
                    if let Some(q) = r["q"].as_array() {
                        reported += 1;
                        let q: Vec<f64> = q.iter().filter_map(|v| v.as_f64()).collect();
                        let check = verified(&chain, &ranges, &targets[i], &q);
                        row.solved += check.solved() as usize;
                        row.past_limit += check.past_limit() as usize;
                    }
                }
                row.note = format!(
                    "it reports {:.2} % (its test: each twist component ≤ eps)",
                    100.0 * reported as f64 / opts.samples as f64
                );
                row.print();
            }
        }
    }
    Ok(())
}

fn k_rows(
    file: &Path,
    tip: &str,
    chain: &Chain,
    ranges: &[(f64, f64)],
    seed: &[f64],
    targets: &[Target],
    opts: &Options,
) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let kc = k::Chain::<f64>::from_urdf_file(file)?;
    let end = kc.find_link(tip).ok_or("tip link not found by k")?;
    let arm = k::SerialChain::from_end(end);
    if arm.dof() != chain.dof() {
        return Err(format!("k sees {} joints, elude {}", arm.dof(), chain.dof()).into());
    }
    // Same kinematics? (k's chain starts at the URDF's root.)
    arm.set_joint_positions_clamped(seed);
    arm.update_transforms();
    let kt = arm.end_transform();
    let et = tip_pose(chain, seed)?;
    let d = (0..3).map(|a| (kt.translation.vector[a] - et.p[a]).abs()).fold(0.0, f64::max);
    if d > 1e-9 {
        return Err(format!("k's tip differs from elude's by {d:.3e} m").into());
    }
    let solver = k::JacobianIkSolver::new(TOLERANCE, TOLERANCE, 0.5, 100);
    let mut single = Row::new("k 0.32 (one descent)", targets.len());
    let mut restarts = Row::new("k 0.32 (restarts to cap)", targets.len());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(opts.seed ^ 0x5eed);
    let mut tries = 0usize;
    for t in targets {
        let goal = k_pose(t);
        arm.set_joint_positions_clamped(seed);
        let start = Instant::now();
        let ok = solver.solve(&arm, &goal).is_ok();
        single.times.push(start.elapsed().as_secs_f64() * 1e3);
        let check = verified(chain, ranges, t, &arm.joint_positions());
        single.solved += (ok && check.solved()) as usize;
        single.past_limit += (ok && check.past_limit()) as usize;
        arm.set_joint_positions_clamped(seed);
        let start = Instant::now();
        let mut ok = false;
        loop {
            tries += 1;
            if solver.solve(&arm, &goal).is_ok() {
                ok = true;
                break;
            }
            if start.elapsed() >= opts.timeout {
                break;
            }
            let q: Vec<f64> = ranges.iter().map(|&(lo, hi)| rng.random_range(lo..=hi)).collect();
            arm.set_joint_positions_clamped(&q);
        }
        restarts.times.push(start.elapsed().as_secs_f64() * 1e3);
        let check = verified(chain, ranges, t, &arm.joint_positions());
        restarts.solved += (ok && check.solved()) as usize;
        restarts.past_limit += (ok && check.past_limit()) as usize;
    }
    single.note = "100 iterations, step 0.5".into();
    restarts.note = format!("{:.2} descents per solve", tries as f64 / targets.len() as f64);
    Ok(vec![single, restarts])
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: ik_rate panda|ur5|kinova|arm7|all [--samples N] [--timeout-ms MS] [--seed S] [--tracik PYTHON]";
    let Some(robot) = args.first().cloned() else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    let mut opts = Options { samples: 10_000, timeout: Duration::from_millis(5), seed: 1, tracik: None };
    let mut it = args[1..].iter();
    while let Some(a) = it.next() {
        let v = it.next();
        let parsed = match (a.as_str(), v) {
            ("--samples", Some(v)) => v.parse().map(|s| opts.samples = s).is_ok(),
            ("--timeout-ms", Some(v)) => {
                v.parse::<f64>().map(|t| opts.timeout = Duration::from_secs_f64(t * 1e-3)).is_ok()
            }
            ("--seed", Some(v)) => v.parse().map(|s| opts.seed = s).is_ok(),
            ("--tracik", Some(v)) => {
                opts.tracik = Some(PathBuf::from(v));
                true
            }
            _ => false,
        };
        if !parsed {
            eprintln!("bad argument {a} {}\n{usage}", v.map_or("", |s| s.as_str()));
            std::process::exit(2);
        }
    }
    let arms: Vec<&str> = match robot.as_str() {
        "all" => vec!["panda", "ur5", "kinova", "arm7"],
        r if arm(r).is_some() => vec![r],
        other => {
            eprintln!("unknown robot '{other}'; valid: panda, ur5, kinova, arm7, all");
            std::process::exit(2);
        }
    };
    // Times are wall times: the machine's load changes them (and, near the cap, the rates).
    if let Ok(l) = std::fs::read_to_string("/proc/loadavg") {
        println!(
            "load average (1, 5, 15 min) at the start: {}",
            l.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
        );
    }
    for a in arms {
        if let Err(e) = run(a, &opts) {
            eprintln!("{a}: {e}");
            std::process::exit(1);
        }
    }
}

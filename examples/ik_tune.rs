use elude::inverse::ik::{Budget, Ik, IkSettings, mid_range};
use elude::inverse::task::{Target, Task};
use elude::kinematics::forward::tip_pose;
use rand::{Rng, SeedableRng};
use std::time::{Duration, Instant};
fn env(name: &str, d: f64) -> f64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(d)
}
fn main() {
    let samples = env("N", 3000.0) as usize;
    for (file, root, tip) in [
        ("../shared/robots/panda.urdf", "panda_link0", "panda_hand_tcp"),
        ("../shared/robots/ur5.urdf", "world", "tool0"),
        ("../shared/robots/kinova_j2s6s200.urdf", "base", "j2s6s200_end_effector"),
        ("robots/arm7.urdf", "base", "tool"),
    ] {
        let chain =
            elude::model::urdf::load_file(std::path::Path::new(file), Some(root), Some(tip), &[]).unwrap();
        let ranges = chain.ranges();
        let seed = mid_range(&chain);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(env("SEED", 7.0) as u64);
        let d = IkSettings::default();
        let s = IkSettings {
            budget: Budget::time(Duration::from_secs_f64(env("T", 5.0) * 1e-3)),
            iterations: env("IT", d.iterations as f64) as usize,
            stall_window: env("W", d.stall_window as f64) as usize,
            stall_ratio: env("R", d.stall_ratio),
            damping: env("D", d.damping),
            ..d
        };
        let mut ik = Ik::new(&chain, Task::Pose, s).unwrap();
        let (mut ok, mut t, mut att, mut its) = (0, 0.0, 0, 0);
        let mut fails = vec![];
        for _ in 0..samples {
            let q: Vec<f64> = ranges.iter().map(|&(lo, hi)| rng.random_range(lo..=hi)).collect();
            let p = tip_pose(&chain, &q).unwrap();
            let tg = Target { position: p.p, rotation: p.r };
            let st = Instant::now();
            let r = ik.solve(&tg, &seed).unwrap();
            t += st.elapsed().as_secs_f64();
            att += r.attempts;
            its += r.iterations;
            if r.solved() { ok += 1 } else { fails.push(q) }
        }
        println!(
            "{tip:>24}: {:.2} % mean {:.1} us, attempts {:.2}, iterations {:.1}, it/us {:.2}",
            100.0 * ok as f64 / samples as f64,
            t / samples as f64 * 1e6,
            att as f64 / samples as f64,
            its as f64 / samples as f64,
            its as f64 / (t * 1e6)
        );
        if std::env::var("FAILS").is_ok() {
            for q in &fails {
                println!("   fail {:?}", q.iter().map(|v| (v * 1000.0).round() / 1000.0).collect::<Vec<_>>());
            }
        }
    }
}

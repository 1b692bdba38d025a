//! Every main variant of every built-in scenario that enforces the limits passes a 1 kHz
//! interface's rate check (`common::rate_check`: position, velocity, acceleration and jerk by
//! backward differences from rest, no tolerance), and its summary's ratios are the check's. The
//! Panda scenarios need `../shared` and are skipped, with a message, without it.

mod common;

use elude::runs::report::Summary;
use elude::runs::scenario::StartSource;
use elude::runs::suite;

#[test]
fn every_enforced_main_variant_passes_the_rate_check() {
    let mut checked = 0;
    for file in suite::builtins().unwrap() {
        if let Some(missing) = file.missing_robot() {
            eprintln!(
                "{}: SKIPPED: {} not found (the shared folder is absent)",
                file.name,
                missing.display()
            );
            continue;
        }
        for variant in file.main_variants() {
            let built = file.resolve(Some(variant)).unwrap().build().unwrap();
            if !built.limits.enforce {
                continue;
            }
            let label = format!("{}/{variant}", file.name);
            let (q0, dt) = (built.q0.clone(), built.dt);
            let traj = built.tracker().unwrap().run();
            let mut check = common::rate_check::RateCheck::new(&traj.bounds, dt, &q0);
            for k in 1..traj.samples.len() {
                if let Err(e) = check.command(traj.q(k)) {
                    panic!("{label}: {e}");
                }
            }
            let s = Summary::new(&file.name, variant, &traj, StartSource::Given);
            let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + a.abs());
            assert!(
                same(s.qdot_ratio_max, check.worst[0]),
                "{label}: {} vs {}",
                s.qdot_ratio_max,
                check.worst[0]
            );
            assert!(
                same(s.qddot_ratio_max, check.worst[1]),
                "{label}: {} vs {}",
                s.qddot_ratio_max,
                check.worst[1]
            );
            assert!(
                same(s.qdddot_ratio_max, check.worst[2]),
                "{label}: {} vs {}",
                s.qdddot_ratio_max,
                check.worst[2]
            );
            assert_eq!(s.position_limit_violations, 0, "{label}");
            checked += 1;
        }
    }
    assert!(checked >= 10, "{checked} enforced main variants checked");
}

//! Scenarios without `q0`: the start is the IK of the path's first pose, nearest `[start] rest`,
//! within the limits and clear of the obstacles; the summary records it (`q0`, `q0_source`);
//! scenarios with `q0` keep it; inconsistent start settings are errors.

use elude::inverse::task::{Target, Task};
use elude::kinematics::forward::tip_pose;
use elude::runs::scenario::{ScenarioFile, StartSource};
use elude::runs::suite;

const PLANAR: &str = r#"
name = "t"
dt = 0.001
q0 = [0.0, 0.3, 0.8682793757156588, 1.6465052572677625]
[robot]
builtin = "planar_4r"
[task]
kind = "planar"
[limits]
unbounded_velocity = true
[path]
kind = "line"
from = [0.7, 0.7683098861837907]
to = [0.9, 0.5]
duration = 0.2
[[objective]]
kind = "min_displacement"
"#;

fn build(text: &str) -> elude::Result<elude::runs::scenario::Built> {
    ScenarioFile::parse(text, "t", None)?.resolve(None)?.build()
}

fn err_of(text: &str) -> String {
    build(text).map(|_| ()).unwrap_err().to_string()
}

#[test]
fn the_builtin_scenario_without_q0_starts_on_its_path() {
    let file = suite::builtin("arm7_start_ik").unwrap();
    let mut starts = vec![];
    for v in file.variant_names() {
        let scenario = file.resolve(Some(v)).unwrap();
        assert!(scenario.spec.q0.is_none());
        let built = scenario.build().unwrap();
        assert_eq!(built.q0_source, StartSource::Ik);
        let chain = &built.problem.chain;
        for (&q, (lo, hi)) in built.q0.iter().zip(chain.ranges()) {
            assert!(q >= lo && q <= hi);
        }
        let target = Target {
            position: built.path.position(0, built.dt),
            rotation: built.rotation.expect("the scenario gives task.rpy"),
        };
        let e = Task::Pose.error(&target, &tip_pose(chain, &built.q0).unwrap());
        assert!(e.position <= 1e-9 && e.orientation <= 1e-9, "{v}: {e:?}");
        // The same start on every build.
        assert_eq!(built.q0, scenario.build().unwrap().q0);
        let out = suite::run(&scenario).unwrap();
        let s = &out.summary;
        assert_eq!(s.q0_source, StartSource::Ik);
        assert_eq!(s.q0, built.q0);
        assert!(s.ee_error_initial <= 1e-9);
        assert!(s.clearance_initial.unwrap() >= 0.0);
        let json: serde_json::Value = serde_json::from_str(&s.to_json()).unwrap();
        assert_eq!(json["q0_source"], "ik");
        assert_eq!(json["q0"].as_array().unwrap().len(), 7);
        if v != "no_avoid" {
            assert!(s.clearance_min.unwrap() > 0.0 && s.converged_all, "{v}: {s:?}");
        }
        starts.push((v.to_string(), built.q0.clone(), scenario.spec.start.clone().unwrap().rest.unwrap()));
    }
    // Each variant's start is nearer its own rest posture than the other's start is.
    let d = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>();
    let (avoid, other) = (&starts[0], &starts[2]);
    assert_eq!((avoid.0.as_str(), other.0.as_str()), ("avoid", "other_branch"));
    assert!(d(&avoid.1, &other.1) > 1.0, "two branches");
    assert!(d(&avoid.1, &avoid.2) < d(&other.1, &avoid.2));
    assert!(d(&other.1, &other.2) < d(&avoid.1, &other.2));
}

#[test]
fn scenarios_with_q0_keep_it() {
    let built = build(PLANAR).unwrap();
    assert_eq!(built.q0_source, StartSource::Given);
    assert_eq!(built.q0, vec![0.0, 0.3, 0.8682793757156588, 1.6465052572677625]);
    let s =
        suite::run(&ScenarioFile::parse(PLANAR, "t", None).unwrap().resolve(None).unwrap()).unwrap().summary;
    assert_eq!(s.q0_source, StartSource::Given);
    assert_eq!(s.q0, built.q0);
    for f in suite::builtins().unwrap() {
        if f.name != "arm7_start_ik" && f.missing_robot().is_none() {
            let b = f.resolve(f.variant_names().first().copied()).unwrap().build().unwrap();
            assert_eq!(b.q0_source, StartSource::Given, "{}", f.name);
        }
    }
}

#[test]
fn a_planar_scenario_without_q0_starts_nearest_its_rest() {
    let text = PLANAR.replace("q0 = [0.0, 0.3, 0.8682793757156588, 1.6465052572677625]\n", "");
    let built = build(&text).unwrap();
    assert_eq!(built.q0_source, StartSource::Ik);
    let tip = tip_pose(&built.problem.chain, &built.q0).unwrap();
    let from = built.path.position(0, built.dt);
    assert!(((tip.p[0] - from[0]).powi(2) + (tip.p[1] - from[1]).powi(2)).sqrt() <= 1e-9);
    // With the given q0 as the rest posture, the start is that q0 (the IK solution nearest it).
    let with_rest = text
        .replace("[robot]", "[start]\nrest = [0.0, 0.3, 0.8682793757156588, 1.6465052572677625]\n[robot]");
    let built = build(&with_rest).unwrap();
    let given = [0.0, 0.3, 0.8682793757156588, 1.6465052572677625];
    assert!(built.q0.iter().zip(given).all(|(a, b)| (a - b).abs() < 1e-6), "{:?}", built.q0);
}

#[test]
fn inconsistent_start_settings_are_errors() {
    let e = err_of(&PLANAR.replace("[robot]", "[start]\nrest = [0.0, 0.0, 0.0, 0.0]\n[robot]"));
    assert!(e.contains("q0") && e.contains("[start]"), "{e}");
    let no_q0 = PLANAR.replace("q0 = [0.0, 0.3, 0.8682793757156588, 1.6465052572677625]\n", "");
    let e = err_of(&no_q0.replace("[robot]", "[start]\nrest = [0.0, 0.0]\n[robot]"));
    assert!(e.contains("start.rest has 2 values") && e.contains('4'), "{e}");
    let e = err_of(&no_q0.replace("[robot]", "[start]\nattempts = 0\n[robot]"));
    assert!(e.contains("start.attempts"), "{e}");
    let e = err_of(&no_q0.replace("[robot]", "[start]\nrests = [0.0]\n[robot]"));
    assert!(e.contains("rests") && e.contains("rest"), "{e}");
    // Out of reach (the 4R reaches 2 m).
    let e = err_of(&no_q0.replace("from = [0.7, 0.7683098861837907]", "from = [2.5, 0.0]"));
    assert!(e.contains("no start") && e.contains("give q0"), "{e}");
    // A pose task needs an orientation to solve for.
    let arm7 = include_str!("../scenarios/arm7_start_ik.toml");
    let e = err_of(&arm7.replace("rpy = [3.141592653589793, 0.0, 3.141592653589793]\n", ""));
    assert!(e.contains("task.rpy") && e.contains("q0"), "{e}");
    // A start that would put the arm inside the sphere: a margin no start can keep.
    let e = err_of(&arm7.replace("[start]\n", "[start]\nclearance = 5.0\n"));
    assert!(e.contains("no start") && e.contains("obstacles"), "{e}");
}

#[test]
fn a_start_solved_with_self_collision_keeps_the_arm_clear_of_itself() {
    use elude::avoidance::monitor::Monitor;
    let sweep = include_str!("../scenarios/arm7_self_sweep.toml").replace(
        "q0 = [0.2, -1.2, 0.3, 1.9, 0.3, -1.0, 0.0]",
        // The folded posture of the file, whose tool is inside the base column.
        "[start]\nrest = [0.0, -1.4, 0.0, 1.9, 0.0, -1.45, 0.0]",
    );
    let file = ScenarioFile::parse(&sweep, "sweep", Some(suite::builtin_dir())).unwrap();
    let self_clearance = |b: &mut elude::runs::scenario::Built| {
        let frames = elude::kinematics::forward::frames(&b.problem.chain, &b.q0).unwrap();
        b.self_monitor.as_mut().unwrap().observe(0.0, &b.q0, &frames, &[]).self_clearance.unwrap()
    };
    let mut built = file.resolve(Some("avoid")).unwrap().build().unwrap();
    assert_eq!(built.q0_source, StartSource::Ik);
    let c = self_clearance(&mut built);
    assert!(c >= 0.0, "self-clearance {c} at the start");
    let tip = tip_pose(&built.problem.chain, &built.q0).unwrap();
    let from = built.path.position(0, built.dt);
    assert!((0..3).map(|a| (tip.p[a] - from[a]).powi(2)).sum::<f64>().sqrt() <= 1e-9);
    // A margin asked of the start is kept.
    let with_margin = sweep.replace("[start]\n", "[start]\nclearance = 0.03\n");
    let mut built = ScenarioFile::parse(&with_margin, "sweep", Some(suite::builtin_dir()))
        .unwrap()
        .resolve(Some("avoid"))
        .unwrap()
        .build()
        .unwrap();
    let c = self_clearance(&mut built);
    assert!(c >= 0.03, "self-clearance {c} at the start");
}

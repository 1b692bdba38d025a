//! No heap allocation on the per-sample path: a counting global allocator watches
//! `Tracker::step` on scenarios with obstacles (static and moving) after set-up, with the joint
//! limits measured and enforced, and `Controller::step` in a loop with a sensed obstacle and faulty
//! targets.

#![expect(
    unsafe_code,
    reason = "a global allocator that counts allocations must implement the unsafe GlobalAlloc trait"
)]
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static COUNT: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only the test's own thread is watched: the test harness's threads may allocate meanwhile.
    // (A `const` thread-local `Cell` needs no allocation and no destructor.)
    static ARMED: Cell<bool> = const { Cell::new(false) };
}

fn armed() -> bool {
    ARMED.try_with(Cell::get).unwrap_or(false)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if armed() {
            COUNT.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if armed() {
            COUNT.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_per_run(name: &str, variant: &str) -> (usize, usize) {
    let file = elude::runs::suite::builtin(name).unwrap();
    let built = file.resolve(Some(variant)).unwrap().build().unwrap();
    let mut built = built;
    let monitor = built.scene.monitor(&built.problem.chain).unwrap();
    let self_monitor = built.self_monitor.take();
    let mut t = built.tracker().unwrap();
    let mut monitors: Vec<Box<dyn elude::avoidance::monitor::Monitor>> = vec![];
    if let Some(m) = monitor {
        monitors.push(Box::new(m));
    }
    if let Some(m) = self_monitor {
        monitors.push(Box::new(m));
    }
    if !monitors.is_empty() {
        t = t.with_monitor(Box::new(elude::avoidance::monitor::Monitors(monitors)));
    }
    let mut steps = 0;
    COUNT.store(0, Ordering::SeqCst);
    ARMED.with(|a| a.set(true));
    while t.step().is_some() {
        steps += 1;
    }
    ARMED.with(|a| a.set(false));
    (COUNT.load(Ordering::SeqCst), steps)
}

#[test]
fn tracking_with_obstacles_allocates_nothing_per_sample() {
    // One test function: the counter is global, tests in one binary would share it.
    for (name, variant) in [
        ("s61_euclid_limited", "avoid"),
        ("s61_euclid_limited", "reuse"),
        ("s61_euclid_limited", "predict"),
        ("s61_euclid_limited", "fast"),
        ("s622_superquadric_rect_limited", "avoid"),
        ("s621_pseudo_circle_internal", "avoid"),
        ("s64_moving_linear", "avoid"),
        ("s64_moving_linear", "inversion_free"),
        // Limits enforced and acting (velocity-limited and lagging samples).
        ("s3d_pose_circle_box", "avoid"),
        ("s3d_pose_circle_box", "fast"),
        ("s3d_moving_sphere", "fast"),
        // Collision bodies, self-collision constraints and the self-clearance monitor.
        ("arm7_self_sweep", "avoid"),
    ] {
        let (allocs, steps) = allocations_per_run(name, variant);
        assert!(steps >= 2000);
        assert_eq!(allocs, 0, "{name}/{variant}: {allocs} allocations over {steps} samples");
    }
    for four in [false, true] {
        let (allocs, ticks, limited) = controller_allocations(four);
        assert!(limited > 100, "the limits acted at {limited} ticks");
        assert_eq!(allocs, 0, "controller (four limits: {four}): {allocs} allocations over {ticks} ticks");
    }
    let (allocs, solves) = ik_allocations();
    assert_eq!(allocs, 0, "ik: {allocs} allocations over {solves} solves");
}

/// `Ik::solve` after set-up: pose, position and planar tasks, every selection, a clearance check
/// (the scene's monitor), a time budget, unreachable targets and refused input.
fn ik_allocations() -> (usize, usize) {
    use elude::inverse::ik::{Budget, Ik, IkSettings, Selection};
    use elude::inverse::objective::{Objective, Posture};
    use elude::inverse::task::{Target, Task};
    let text = include_str!("data/arm7_sphere_loop.toml");
    let built = elude::runs::scenario::ScenarioFile::parse(text, "loop", None)
        .unwrap()
        .resolve(None)
        .unwrap()
        .build()
        .unwrap();
    let chain = built.problem.chain.clone();
    let monitor = built.scene.monitor(&chain).unwrap().unwrap();
    let s = IkSettings { budget: Budget::attempts(30), ..IkSettings::default() };
    let rest = vec![0.1; 7];
    let posture = Objective::new().with(1.0, Posture::new(vec![1.0; 7], rest.clone()).unwrap()).unwrap();
    let mut solvers = [
        Ik::new(&chain, Task::Pose, s).unwrap(),
        Ik::new(&chain, Task::Position, s).unwrap().with_selection(Selection::NearestSeed).unwrap(),
        Ik::new(&chain, Task::Pose, s).unwrap().with_selection(Selection::NearestRest(rest)).unwrap(),
        Ik::new(&chain, Task::Pose, s).unwrap().with_selection(Selection::Objective(posture)).unwrap(),
        Ik::new(&chain, Task::Pose, s).unwrap().with_clearance(Box::new(monitor), 0.05).unwrap(),
        Ik::new(
            &chain,
            Task::Pose,
            IkSettings { budget: Budget::time(std::time::Duration::from_micros(300)), ..s },
        )
        .unwrap(),
    ];
    let planar = elude::model::robots::builtin("planar_4r").unwrap();
    let mut ik_planar = Ik::new(&planar, Task::Planar, s).unwrap();
    let tip = elude::kinematics::forward::tip_pose(&chain, &built.q0).unwrap();
    let reachable = Target { position: tip.p, rotation: tip.r };
    let far = Target { position: [3.0, 0.0, 0.0], rotation: tip.r };
    let mut nan = reachable;
    nan.position[0] = f64::NAN;
    let seed = [0.0; 7];
    let mut solves = 0;
    let mut solved = 0;
    COUNT.store(0, Ordering::SeqCst);
    ARMED.with(|a| a.set(true));
    for ik in solvers.iter_mut() {
        for target in [&reachable, &far] {
            solved += ik.solve(target, &seed).unwrap().solved() as usize;
            solves += 1;
        }
    }
    solved += ik_planar.solve(&Target::at([0.7, 0.9, 0.0]), &[0.1; 4]).unwrap().solved() as usize;
    ARMED.with(|a| a.set(false));
    // Refused input builds an error message (that allocates); outside the count.
    assert!(solvers[0].solve(&nan, &seed).is_err());
    assert_eq!(solved, solvers.len() + 1, "every reachable target is solved, no unreachable one");
    (COUNT.load(Ordering::SeqCst), solves + 1)
}

/// The per-tick controller with limits enforced, a sensed obstacle set every tick (and a dropout), a
/// target that jumps, goes out of reach and becomes NaN: counts allocations over its ticks, and
/// returns how many ticks were limited.
fn controller_allocations(four: bool) -> (usize, usize, usize) {
    use elude::avoidance::obstacle::motion::Pose;
    use elude::control::{Controller, ControllerSettings};
    use elude::inverse::task::Target;
    let text = include_str!("data/arm7_sphere_loop.toml");
    let built = elude::runs::scenario::ScenarioFile::parse(text, "loop", None)
        .unwrap()
        .resolve(None)
        .unwrap()
        .build()
        .unwrap();
    let monitor = built.scene.monitor(&built.problem.chain).unwrap().unwrap();
    let tip = elude::kinematics::forward::tip_pose(&built.problem.chain, &built.q0).unwrap();
    let mut limits = built.limits.clone();
    if four {
        // Position, velocity, acceleration and jerk limits (Franka's published rates).
        limits.acceleration = Some(vec![15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]);
        limits.jerk = Some(vec![7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]);
    }
    let settings = ControllerSettings::new(built.settings, limits, built.dt);
    let c = Controller::new(built.problem, settings, &built.q0).unwrap().with_scene(&built.scene);
    let (mut c, _) = c.with_monitor(Box::new(monitor));
    let mut limited = 0;
    let ticks = 4000;
    COUNT.store(0, Ordering::SeqCst);
    ARMED.with(|a| a.set(true));
    for k in 0..ticks {
        let s = k as f64 * 1e-3;
        let mut target = Target { position: tip.p, rotation: tip.r };
        target.position[1] += 0.05 * (2.0 * s).sin();
        if (1000..1500).contains(&k) {
            target.position[0] += 0.3;
        }
        if (2000..2600).contains(&k) {
            target.position[0] += 2.0;
        }
        if k == 3000 {
            target.position[2] = f64::NAN;
        }
        if k < 3500 {
            let ball = Pose { rotation: elude::scalar::IDENTITY, translation: [0.3, -0.6 + 0.2 * s, 0.9] };
            c.set_obstacle_pose(0, &ball, None).unwrap();
        }
        let t = c.step(&target);
        limited += t.limited.any() as usize;
    }
    ARMED.with(|a| a.set(false));
    (COUNT.load(Ordering::SeqCst), ticks, limited)
}

//! The constraint check of a solution taken from the solver's last evaluation (the fast-path terms
//! record every `h` they compute) agrees with a fresh `Objective::check` at the solution, for every
//! constraint kind, moving obstacles, and the external penalty (violated constraints are counted).

use elude::kinematics::frames;
use elude::objective::TermContext;
use elude::suite;
use elude::tracker::Tracker;

#[test]
fn recorded_check_matches_a_fresh_check_at_every_solution() {
    for (name, variant) in [
        ("s61_euclid_limited", "avoid"),               // Euclidean
        ("s61_euclid_external", "no_avoid"),           // Euclidean, violated (weight 0: fresh check)
        ("s61_euclid_external", "avoid"),              // external penalty: h > 0 at times
        ("s621_pseudo_circle_internal", "fast"),       // closest point
        ("s622_superquadric_rect_limited", "predict"), // points
        ("s64_moving_linear", "avoid"),                // points, moving obstacle
        ("s3d_samples_multi", "fast"),                 // 3-D, closest point and points
    ] {
        let b = suite::builtin(name).unwrap().resolve(Some(variant)).unwrap().build().unwrap();
        let mut t = Tracker::new(b.problem, b.settings, b.path, b.dt, &b.q0, b.rotation).unwrap();
        let (mut recorded, mut samples, mut violated) = (0usize, 0usize, 0usize);
        while let Some(s) = t.step() {
            samples += 1;
            let p = t.problem();
            let fr = frames(&p.chain, t.q()).unwrap();
            let q_prev = t.trajectory().q(s.k - 1).to_vec();
            let fresh = p.objective.check(&TermContext {
                q: t.q(),
                frames: &fr,
                q_prev: &q_prev,
                t: s.t,
                chain: &p.chain,
            });
            assert_eq!(s.violated, fresh.violated, "{name}/{variant} sample {}", s.k);
            violated += fresh.violated;
            if let Some(c) = t.solver().extended().check_at(&p.chain, t.q()) {
                recorded += 1;
                assert_eq!(c.violated, fresh.violated, "{name}/{variant} sample {}", s.k);
                match (c.h_max, fresh.h_max) {
                    (Some(a), Some(b)) => assert!(
                        (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                        "{name}/{variant} sample {}: {a} vs {b}",
                        s.k
                    ),
                    (a, b) => assert_eq!(a, b, "{name}/{variant} sample {}", s.k),
                }
            }
        }
        assert!(
            recorded * 10 >= samples * 9,
            "{name}/{variant}: recorded at {recorded} of {samples} samples"
        );
        if (name, variant) == ("s61_euclid_external", "avoid") {
            assert!(violated > 0, "{name}/{variant}: the external penalty acts on violated constraints only");
        }
        if variant == "no_avoid" {
            assert_eq!(violated, 0, "{name}/{variant}: without avoidance there are no constraint terms");
        }
    }
}

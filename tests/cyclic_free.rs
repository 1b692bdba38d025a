//! `s63_cyclic_free`: the free cyclic circle of the paper (section 6.3), 6 laps of 2500 samples.
//! Newton converges at every sample in at most 4 iterations with an end-effector error ≤ 1e-6 m;
//! the posture variant is repeatable, minimum displacement is not; the inversion-free rule runs.

use elude::runs::suite;

fn run(variant: &str) -> elude::runs::report::Summary {
    let file = suite::builtin("s63_cyclic_free").unwrap();
    suite::run(&file.resolve(Some(variant)).unwrap()).unwrap().summary
}

#[test]
fn newton_converges_everywhere_within_four_iterations() {
    let s = run("newton");
    assert_eq!(s.samples, 15000);
    assert!(s.converged_all, "{:?}", s.statuses);
    assert!(s.iterations_max <= 4, "iterations_max {}", s.iterations_max);
    assert!(s.ee_error_max <= 1e-6, "ee_error_max {}", s.ee_error_max);
    // Minimum displacement depends on the previous sample: it drifts from lap to lap.
    let rep = s.repeatability_rad.unwrap();
    assert!(rep > 1e-2, "minimum displacement unexpectedly repeatable: {rep}");
}

#[test]
fn posture_term_is_repeatable() {
    let s = run("posture");
    assert!(s.converged_all);
    let rep = s.repeatability_rad.unwrap();
    assert!(rep <= 1e-8, "repeatability {rep}");
}

#[test]
fn inversion_free_rule_runs_and_reports_its_iterations() {
    let s = run("inversion_free");
    assert_eq!(s.samples, 15000);
    assert!(s.iterations_mean > 4.0, "linear convergence needs more iterations than Newton");
    assert!(s.iterations_max <= 50);
    assert!(s.ee_error_max.is_finite() && s.ee_error_max < 1e-4, "{}", s.ee_error_max);
}

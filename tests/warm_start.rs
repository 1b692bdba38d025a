//! The extrapolated warm starts: the Newton root estimate of a solution is quadratically closer to
//! the root, and extrapolating root estimates (task directions) and increments (along ker J) lands
//! the first iterate of most samples within ε_lim, so most samples need no correction at all.

use elude::inverse::objective::SampleInfo;
use elude::inverse::solver::{JacobianPolicy, Settings, Solver, Status};
use elude::inverse::task::Target;
use elude::runs::suite;

/// Solved at a loose tolerance, a solution is off its root by up to `‖J_e⁻¹‖·ε_lim`; the estimate
/// `q + J_e⁻¹ ε(q)` (with the factor of the last `J_e`, taken one iterate or, with reuse, some
/// samples earlier) has a residual of order `‖ε‖² + ‖ΔJ_e‖‖ε‖`, far below `‖ε‖`. Checked at every
/// corrected sample of 200 on the limited-internal scenario at ε_lim = 1e-3 (measured ratios:
/// median 2e-3 / worst 9e-3 with every-iteration Newton, 7e-3 / 5e-2 with reuse).
#[test]
fn root_estimate_is_much_closer_to_the_root() {
    for (jacobian, median_max, worst_max) in
        [(JacobianPolicy::EveryIteration, 5e-3, 2e-2), (JacobianPolicy::Reuse, 2e-2, 0.1)]
    {
        let built = suite::builtin("s61_euclid_limited").unwrap().resolve(None).unwrap().build().unwrap();
        let mut problem = built.problem;
        let settings = Settings { eps_lim: 1e-3, jacobian, ..built.settings };
        let mut solver = Solver::new(&problem, settings, &built.q0).unwrap();
        let (mut q, mut q_prev) = (built.q0.clone(), built.q0.clone());
        let mut est = vec![0.0; q.len()];
        let mut ratios = Vec::new();
        for k in 1..=200 {
            let t = k as f64 * built.dt;
            // Every 4th sample jumps ahead on the path, so that it needs corrections.
            let target = Target::at(built.path.position(if k % 4 == 0 { k + 20 } else { k }, built.dt));
            q_prev.copy_from_slice(&q);
            let sample = SampleInfo { k, t, q_prev: &q_prev, obstacles: &[] };
            let r = solver.solve(&mut problem, &target, &sample, &mut q);
            assert_eq!(r.status, Status::Converged, "sample {k}: {r:?}");
            let has_factor = solver.root_estimate(&q, &mut est);
            if !has_factor || r.residual < 1e-6 {
                continue;
            }
            // ‖ε‖ at the estimate: the initial residual of a solve started there.
            let mut q_est = est.clone();
            let again = solver.solve(&mut problem, &target, &sample, &mut q_est);
            assert!(again.initial_residual.is_finite());
            ratios.push(again.initial_residual / r.residual);
        }
        assert!(ratios.len() >= 30, "{jacobian:?}: only {} samples checked", ratios.len());
        // Only the last converged solution has its residual at hand.
        let mut other = q.clone();
        other[0] += 1e-3;
        assert!(!solver.root_estimate(&other, &mut est), "{jacobian:?}: estimate at a point never solved");
        assert_eq!(est, other, "{jacobian:?}: a refused estimate leaves out = q");
        ratios.sort_by(f64::total_cmp);
        let (median, worst) = (ratios[ratios.len() / 2], ratios[ratios.len() - 1]);
        assert!(
            median <= median_max && worst <= worst_max,
            "{jacobian:?}: ratios median {median:e}, worst {worst:e}"
        );
    }
}

/// With the quadratic warm start (variant `fast`), at most 12 % of the samples of every obstacle
/// scenario and of the cyclic free path need a correction (measured: 0.7 % on s63 to 9.9 % on the
/// external penalty, whose gradient has a kink at h = 0; extrapolating the solutions themselves
/// needed one in ~77 % of the samples), and the median first-iterate residual is a tenth of ε_lim
/// or less.
#[test]
fn quadratic_warm_start_lands_within_tolerance_at_most_samples() {
    for name in [
        "s61_euclid_external",
        "s61_euclid_internal",
        "s61_euclid_limited",
        "s621_pseudo_circle_internal",
        "s622_superquadric_rect_limited",
        "s63_cyclic_free",
        "s63_cyclic_obstacle",
        "s64_moving_fixed_ee",
        "s64_moving_linear",
    ] {
        let scenario = suite::builtin(name).unwrap().resolve(Some("fast")).unwrap();
        let eps = scenario.build().unwrap().settings.eps_lim;
        let run = suite::run(&scenario).unwrap();
        let reports: Vec<_> = run.trajectory.samples.iter().filter_map(|s| s.report).collect();
        let corrected = reports.iter().filter(|r| r.iterations > 0).count();
        let share = corrected as f64 / reports.len() as f64;
        assert!(share <= 0.12, "{name}/fast: {corrected} of {} samples needed a correction", reports.len());
        let mut initial: Vec<f64> = reports.iter().map(|r| r.initial_residual).collect();
        initial.sort_by(f64::total_cmp);
        let median = initial[initial.len() / 2];
        assert!(median <= 0.1 * eps, "{name}/fast: median first-iterate residual {median:e}");
    }
}

/// The three warm starts in order of accuracy: on s61_euclid_limited and s63_cyclic_free the median
/// first-iterate residual falls by at least 10× from the previous solution (`O(Δt)`, ~9e-4) to the
/// linear extrapolation (`O(Δt²)`, ~2e-6) and again to the quadratic one (`O(Δt³)`, ~1e-8).
#[test]
fn each_extrapolation_order_lowers_the_first_residual_tenfold() {
    use elude::inverse::solver::WarmStart;
    for name in ["s61_euclid_limited", "s63_cyclic_free"] {
        let medians: Vec<f64> = [WarmStart::Previous, WarmStart::Linear, WarmStart::Quadratic]
            .into_iter()
            .map(|warm_start| {
                let b = suite::builtin(name).unwrap().resolve(None).unwrap().build().unwrap();
                let mut b = b;
                b.settings = Settings { warm_start, ..b.settings };
                let mut t = b.tracker().unwrap();
                let mut r = Vec::new();
                while let Some(s) = t.step() {
                    let rep = s.report.unwrap();
                    assert_eq!(rep.status, Status::Converged, "{name} {warm_start:?} at t = {}", s.t);
                    r.push(rep.initial_residual);
                }
                r.sort_by(f64::total_cmp);
                r[r.len() / 2]
            })
            .collect();
        assert!(
            medians[1] < 0.1 * medians[0] && medians[2] < 0.1 * medians[1],
            "{name}: median first residuals (previous, linear, quadratic) {medians:?}"
        );
    }
}

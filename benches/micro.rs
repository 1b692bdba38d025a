//! Micro-benchmarks of the per-iteration kernels: forward kinematics (`kinematics::forward`), the
//! geometric Jacobian (`kinematics::jacobian`, which allocates its result), the extended value `F`
//! (`Extended::value`: one forward pass with exact frame derivatives, the terms' gradients, the
//! reduced gradient) and `F` with `J_e` (`Extended::full`: the same with second derivatives and the
//! closed-form optimality rows), at the initial configuration of each problem, each call from
//! scratch (no frames reused from the previous call).
//!
//! Ids `micro/<problem>/<kernel>`; problems: `4r_s61` (the 4R of `s61_euclid_limited`, one circle,
//! Euclidean constraints), `arm7_<k>obs` and `panda_<k>obs` (6-D pose, k = 0 or 10 obstacles).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use elude::control::tracker::Tracker;
use elude::inverse::extended::{EvalContext, Extended};
use elude::inverse::task::Target;
use elude::kinematics::forward::{Frame, forward, jacobian};

mod common;
use common::Arm;

fn kernels(c: &mut Criterion, id: &str, t: &Tracker, rotation: elude::scalar::Mat3<f64>) {
    let p = t.problem();
    let q = t.q().to_vec();
    let n = p.dof();
    let mut g = c.benchmark_group("micro");
    let mut frames = vec![Frame::<f64>::default(); n + 1];
    g.bench_function(format!("{id}/fk"), |b| {
        b.iter(|| {
            forward(&p.chain, black_box(&q), &mut frames);
            black_box(&frames);
        })
    });
    g.bench_function(format!("{id}/jacobian"), |b| {
        b.iter(|| black_box(jacobian(&p.chain, black_box(&q)).unwrap()))
    });
    forward(&p.chain, &q, &mut frames);
    let target = Target { position: frames[n].p, rotation };
    let ctx = EvalContext { target: &target, q_prev: &q, t: 0.5 };
    let n0 = t.solver().basis().clone();
    let mut ext = Extended::new(n, p.task.dim());
    g.bench_function(format!("{id}/value"), |b| {
        b.iter(|| {
            // Each call from scratch: without this the frames of the previous call at the same q
            // would be reused.
            ext.invalidate_kinematics();
            ext.value(p, &ctx, &n0, black_box(&q)).unwrap();
            black_box(&ext.residual);
        })
    });
    g.bench_function(format!("{id}/full"), |b| {
        b.iter(|| {
            ext.invalidate_kinematics();
            ext.full(p, &ctx, &n0, black_box(&q)).unwrap();
            black_box(&ext.je);
        })
    });
    g.finish();
}

fn micro(c: &mut Criterion) {
    let t = common::scenario("s61_euclid_limited", "avoid");
    kernels(c, "4r_s61", &t, elude::scalar::IDENTITY);
    for arm in [Arm::Arm7, Arm::Panda] {
        let Some(chain) = arm.chain() else {
            common::panda_missing("micro/panda");
            continue;
        };
        let q0 = arm.q0();
        let (_, r0) = common::tip(&chain, &q0);
        for obstacles in [0, 10] {
            let t = common::arm_tracker(&chain, &q0, obstacles, elude::inverse::solver::Settings::default());
            kernels(c, &format!("{}_{obstacles}obs", arm.name()), &t, r0);
        }
    }
}

criterion_group!(benches, micro);
criterion_main!(benches);

//! A user-written objective term: maximise the manipulability `w = det(J Jᵀ)` of a planar arm while
//! its tip tracks the reference circle, then check that it ends more manipulable than with minimum
//! joint displacement.
//!
//! The term is written once over the generic scalar from the joint frames the solver hands it
//! (`J` column k = z × (p_tip − p_k) for revolute joints about z), and elude differentiates it twice.
//!
//! Run with `cargo run --release --example manipulability`.

use elude::Chain;
use elude::control::path::Path;
use elude::control::tracker::Tracker;
use elude::inverse::extended::Problem;
use elude::inverse::objective::{MinDisplacement, Objective, Term, TermContext};
use elude::inverse::solver::{Settings, Status};
use elude::inverse::task::Task;
use elude::scalar::Scalar;

/// `φ = −det(J Jᵀ)` for a planar arm with joints about z [m⁴].
#[derive(Debug)]
struct Manipulability;

impl Term for Manipulability {
    fn name(&self) -> &str {
        "manipulability"
    }

    fn value<T: Scalar>(&self, ctx: &TermContext<'_, T>) -> T {
        let n = ctx.q.len();
        let tip = ctx.frames[n].p;
        // J = [−(y_tip − y_k); x_tip − x_k] per column; J Jᵀ = [[a, b], [b, c]].
        let (mut a, mut b, mut c) = (T::zero(), T::zero(), T::zero());
        for f in &ctx.frames[..n] {
            let jx = -(tip[1] - f.p[1]);
            let jy = tip[0] - f.p[0];
            a += jx * jx;
            b += jx * jy;
            c += jy * jy;
        }
        -(a * c - b * b)
    }
}

fn manipulability(chain: &Chain, q: &[f64]) -> f64 {
    let j = elude::kinematics::forward::jacobian(chain, q).unwrap();
    let j = j.rows(0, 2);
    (j * j.transpose()).determinant()
}

fn run(objective: Objective) -> (elude::control::tracker::Trajectory, Chain) {
    let chain = Chain::planar(&[0.5; 4], 0.05).unwrap();
    let q0 = [0.0, 0.3, 0.8682793757156588, 1.6465052572677625];
    let path = Path::Circle {
        center: [0.7, 0.45, 0.0],
        radius: 1.0 / std::f64::consts::PI,
        speed: 0.8,
        laps: 1.0,
        start_angle: std::f64::consts::FRAC_PI_2,
        u: [1.0, 0.0, 0.0],
        v: [0.0, 1.0, 0.0],
    };
    let problem = Problem { chain: chain.clone(), task: Task::Planar, objective };
    let traj = Tracker::new(problem, Settings::default(), path, 1e-3, &q0, None).unwrap().run();
    (traj, chain)
}

fn main() {
    let md = Objective::new().with(1.0, MinDisplacement::new(vec![1.0; 4]).unwrap()).unwrap();
    // A small displacement term keeps the self-motion bounded; the manipulability term pulls it.
    let mm = Objective::new()
        .with(1.0, MinDisplacement::new(vec![1.0; 4]).unwrap())
        .unwrap()
        .with(0.2, Manipulability)
        .unwrap();
    let (a, chain) = run(md);
    let (b, _) = run(mm);
    let last = a.solved();
    let wa = manipulability(&chain, a.q(last));
    let wb = manipulability(&chain, b.q(last));
    let converged = b.samples[1..].iter().all(|s| s.status() == Some(Status::Converged));
    println!("manipulability after one lap: minimum displacement {wa:.4}, with manipulability term {wb:.4}");
    assert!(converged, "every sample converges with the user term");
    assert!(wb > wa, "the user term increases manipulability");
}

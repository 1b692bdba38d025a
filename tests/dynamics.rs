//! Inverse dynamics against closed forms (planar 2R) and against energy identities computed from
//! an independent forward kinematics of every link (3-D chain with fixed, locked and prismatic
//! joints and rotated inertia frames).

use approx::{assert_abs_diff_eq, assert_relative_eq};
use elude::error::Error;
use elude::kinematics::dynamics::{Dynamics, inverse_dynamics, torques_along};
use elude::model::chain::Chain;
use elude::model::joint::{Inertial, Joint, JointKind, Limits, Link, Origin};
use elude::scalar::{IDENTITY, Mat3, axis_angle, rpy_matrix};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const G: f64 = 9.81;

fn joint(name: &str, kind: JointKind, parent: &str, child: &str, origin: Origin, axis: [f64; 3]) -> Joint {
    let limits = match kind {
        JointKind::Revolute | JointKind::Prismatic => {
            Some(Limits { lower: -3.0, upper: 3.0, velocity: 0.0, effort: 0.0 })
        }
        _ => None,
    };
    Joint { name: name.into(), kind, parent: parent.into(), child: child.into(), origin, axis, limits }
}

fn link(name: &str, inertial: Option<Inertial>) -> Link {
    Link { name: name.into(), inertial, collision_radius: None }
}

fn diag(a: f64, b: f64, c: f64) -> Mat3<f64> {
    [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]]
}

fn na(m: &Mat3<f64>) -> Matrix3<f64> {
    Matrix3::new(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2])
}

/// Mass properties of a link of the planar 2R: mass, distance of the centre of mass along x, inertia
/// about z at the centre of mass.
#[derive(Clone, Copy)]
struct PlanarLink {
    m: f64,
    lc: f64,
    iz: f64,
}

/// A planar 2R in the xy plane (axes z), lengths `l1`, `l2`, with an optional point payload on a
/// `tip` link attached by a fixed joint at the end of link 2.
fn planar_2r(l1: f64, l2: f64, a: PlanarLink, b: PlanarLink, payload: Option<f64>) -> Chain {
    let inertial = |p: PlanarLink| Inertial {
        mass: p.m,
        com: [p.lc, 0.0, 0.0],
        rotation: IDENTITY,
        // A thin body along x: the x moment is arbitrary for a planar arm; give it a value.
        inertia: diag(0.01 * p.iz, p.iz, p.iz),
    };
    let joints = vec![
        joint("j1", JointKind::Revolute, "base", "l1", Origin::default(), [0.0, 0.0, 1.0]),
        joint("j2", JointKind::Continuous, "l1", "l2", Origin::translation([l1, 0.0, 0.0]), [0.0, 0.0, 1.0]),
        joint(
            "tip_joint",
            JointKind::Fixed,
            "l2",
            "tip",
            Origin::translation([l2, 0.0, 0.0]),
            [1.0, 0.0, 0.0],
        ),
    ];
    let tip =
        payload.map(|m| Inertial { mass: m, com: [0.0; 3], rotation: IDENTITY, inertia: [[0.0; 3]; 3] });
    let links = vec![
        link("base", Some(inertial(PlanarLink { m: 5.0, lc: 0.1, iz: 1.0 }))),
        link("l1", Some(inertial(a))),
        link("l2", Some(inertial(b))),
        link("tip", tip),
    ];
    Chain::new("planar_2r", joints, links, vec![]).unwrap()
}

/// The textbook torques of a planar 2R (Spong, Hutchinson & Vidyasagar, §7.4), gravity `g0` along −y
/// (`g0 = 0`: gravity normal to the plane).
fn planar_2r_closed_form(
    l1: f64,
    a: PlanarLink,
    b: PlanarLink,
    g0: f64,
    q: [f64; 2],
    qd: [f64; 2],
    qdd: [f64; 2],
) -> [f64; 2] {
    let (m1, lc1, i1) = (a.m, a.lc, a.iz);
    let (m2, lc2, i2) = (b.m, b.lc, b.iz);
    let c2 = q[1].cos();
    let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
    let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
    let m22 = m2 * lc2 * lc2 + i2;
    let h = -m2 * l1 * lc2 * q[1].sin();
    let g1 = (m1 * lc1 + m2 * l1) * g0 * q[0].cos() + m2 * lc2 * g0 * (q[0] + q[1]).cos();
    let g2 = m2 * lc2 * g0 * (q[0] + q[1]).cos();
    [
        m11 * qdd[0] + m12 * qdd[1] + h * qd[1] * qd[1] + 2.0 * h * qd[0] * qd[1] + g1,
        m12 * qdd[0] + m22 * qdd[1] - h * qd[0] * qd[0] + g2,
    ]
}

fn random_state(rng: &mut ChaCha8Rng, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut v = || (0..n).map(|_| rng.random_range(-2.0..2.0)).collect::<Vec<f64>>();
    (v(), v(), v())
}

#[test]
fn planar_2r_matches_closed_form() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (l1, l2) = (0.7, 0.5);
    let point = (PlanarLink { m: 1.3, lc: l1, iz: 0.0 }, PlanarLink { m: 0.8, lc: l2, iz: 0.0 });
    let rods = (
        PlanarLink { m: 2.0, lc: l1 / 2.0, iz: 2.0 * l1 * l1 / 12.0 },
        PlanarLink { m: 1.1, lc: l2 / 2.0, iz: 1.1 * l2 * l2 / 12.0 },
    );
    for (a, b) in [point, rods] {
        let chain = planar_2r(l1, l2, a, b, None);
        let dynamics = Dynamics::new(&chain).unwrap();
        let mut tau = [0.0; 2];
        for _ in 0..50 {
            let (q, qd, qdd) = random_state(&mut rng, 2);
            let s = |v: &[f64]| [v[0], v[1]];
            for (gravity, g0) in [([0.0, -G, 0.0], G), ([0.0, 0.0, -G], 0.0)] {
                dynamics.torques(&chain, &q, &qd, &qdd, gravity, &mut tau).unwrap();
                let expected = planar_2r_closed_form(l1, a, b, g0, s(&q), s(&qd), s(&qdd));
                for i in 0..2 {
                    assert_relative_eq!(tau[i], expected[i], epsilon = 1e-12, max_relative = 1e-12);
                }
            }
        }
    }
}

#[test]
fn payload_on_fixed_tip_link_folds_into_last_body() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (l1, l2, mp) = (0.6, 0.45, 0.9);
    let a = PlanarLink { m: 2.0, lc: l1 / 2.0, iz: 2.0 * l1 * l1 / 12.0 };
    let b = PlanarLink { m: 1.1, lc: l2 / 2.0, iz: 1.1 * l2 * l2 / 12.0 };
    let chain = planar_2r(l1, l2, a, b, Some(mp));
    // The equivalent single body: rod plus point mass at the tip.
    let m = b.m + mp;
    let lc = (b.m * b.lc + mp * l2) / m;
    let iz = b.iz + b.m * (b.lc - lc).powi(2) + mp * (l2 - lc).powi(2);
    let combined = PlanarLink { m, lc, iz };
    let body = Dynamics::new(&chain).unwrap().bodies()[1];
    assert_relative_eq!(body.mass, m, epsilon = 1e-15);
    assert_relative_eq!(body.com[0], lc, epsilon = 1e-15);
    assert_relative_eq!(body.inertia[2][2], iz, epsilon = 1e-15);
    for _ in 0..20 {
        let (q, qd, qdd) = random_state(&mut rng, 2);
        let tau = inverse_dynamics(&chain, &q, &qd, &qdd, [0.0, -G, 0.0]).unwrap();
        let expected =
            planar_2r_closed_form(l1, a, combined, G, [q[0], q[1]], [qd[0], qd[1]], [qdd[0], qdd[1]]);
        for i in 0..2 {
            assert_relative_eq!(tau[i], expected[i], epsilon = 1e-12, max_relative = 1e-12);
        }
    }
}

/// A random physically valid inertial: a solid ellipsoid's inertia in a rotated inertia frame,
/// further turned by a second rotation so that the stored tensor is not diagonal.
fn random_inertial(rng: &mut ChaCha8Rng) -> Inertial {
    let mass = rng.random_range(0.5..3.0);
    let (a, b, c): (f64, f64, f64) =
        (rng.random_range(0.02..0.2), rng.random_range(0.02..0.2), rng.random_range(0.02..0.2));
    let d = na(&diag(b * b + c * c, a * a + c * c, a * a + b * b)) * (mass / 5.0);
    let mut rpy = || [rng.random_range(-3.0..3.0), rng.random_range(-1.5..1.5), rng.random_range(-3.0..3.0)];
    let turn = na(&rpy_matrix(rpy()));
    let tensor = turn * d * turn.transpose();
    let mut inertia = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            inertia[i][j] = tensor[(i, j)];
        }
    }
    let rotation = rpy_matrix(rpy());
    let com = [rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2)];
    Inertial { mass, com, rotation, inertia }
}

const LOCKED: f64 = 0.7;

/// A 4-dof spatial chain: revolute, fixed, revolute (skew axis), prismatic, locked revolute,
/// revolute, fixed payload; every link but one has a random inertial.
fn spatial_chain() -> Chain {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    use JointKind::*;
    let o = |xyz: [f64; 3], rpy: [f64; 3]| Origin { xyz, rpy };
    let joints = vec![
        joint("j1", Revolute, "base", "l1", o([0.0, 0.0, 0.3], [0.1, 0.0, 0.2]), [0.0, 0.0, 1.0]),
        joint("f1", Fixed, "l1", "l1b", o([0.05, 0.02, 0.2], [0.3, -0.2, 0.5]), [1.0, 0.0, 0.0]),
        joint("j2", Revolute, "l1b", "l2", o([0.1, 0.0, 0.05], [-0.4, 0.2, 0.1]), [0.2, 1.0, 0.1]),
        joint("j3", Prismatic, "l2", "l3", o([0.3, 0.1, 0.0], [0.0, 0.3, 0.0]), [1.0, 0.3, -0.2]),
        joint("lk", Revolute, "l3", "l4", o([0.0, 0.2, 0.1], [0.2, 0.1, -0.3]), [0.0, 1.0, 0.0]),
        joint("j4", Continuous, "l4", "l5", o([0.25, 0.0, 0.0], [0.0, 0.0, 0.6]), [1.0, 0.0, 0.5]),
        joint("f2", Fixed, "l5", "tool", o([0.1, 0.05, 0.15], [0.5, 0.5, 0.5]), [1.0, 0.0, 0.0]),
    ];
    let names = ["base", "l1", "l1b", "l2", "l3", "l4", "l5", "tool"];
    let links = names
        .iter()
        .map(|&n| link(n, if n == "l2" { None } else { Some(random_inertial(&mut rng)) }))
        .collect();
    Chain::new("spatial", joints, links, vec![("lk".into(), LOCKED)]).unwrap()
}

/// Poses of every link in the base frame, by walking the raw joint list (independent of the compiled
/// segments): `(rotation, origin)`.
fn link_poses(chain: &Chain, q: &[f64]) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
    let mut poses = vec![(Matrix3::identity(), Vector3::zeros())];
    let mut k = 0;
    for j in chain.joints() {
        let (r, p) = *poses.last().unwrap();
        let p = p + r * Vector3::from(j.origin.xyz);
        let r = r * na(&rpy_matrix(j.origin.rpy));
        let lock = chain.locked().iter().find(|(n, _)| *n == j.name).map(|(_, v)| *v);
        let value = match (j.kind, lock) {
            (JointKind::Fixed, _) => None,
            (_, Some(v)) => Some(v),
            (_, None) => {
                k += 1;
                Some(q[k - 1])
            }
        };
        let pose = match (j.kind, value) {
            (_, None) => (r, p),
            (JointKind::Prismatic, Some(v)) => (r, p + r * Vector3::from(j.axis) * v),
            (_, Some(v)) => (r * na(&axis_angle(&j.axis, v)), p),
        };
        poses.push(pose);
    }
    assert_eq!(k, chain.dof());
    poses
}

fn potential(chain: &Chain, q: &[f64], g: &Vector3<f64>) -> f64 {
    let poses = link_poses(chain, q);
    chain
        .links()
        .iter()
        .zip(&poses)
        .filter_map(|(l, (r, p))| l.inertial.map(|i| -i.mass * g.dot(&(p + r * Vector3::from(i.com)))))
        .sum()
}

/// Kinetic energy `Σ ½ (m v_c² + ωᵀ I ω)` with the velocities of every link from central finite
/// differences of its pose along `qd`.
fn kinetic(chain: &Chain, q: &[f64], qd: &[f64]) -> f64 {
    let h = 1e-6;
    let at = |s: f64| link_poses(chain, &q.iter().zip(qd).map(|(a, b)| a + s * b).collect::<Vec<_>>());
    let (plus, minus, here) = (at(h), at(-h), at(0.0));
    let mut t = 0.0;
    for (i, l) in chain.links().iter().enumerate() {
        let Some(inertial) = l.inertial else { continue };
        let c = Vector3::from(inertial.com);
        let com = |(r, p): &(Matrix3<f64>, Vector3<f64>)| p + r * c;
        let v = (com(&plus[i]) - com(&minus[i])) / (2.0 * h);
        let w = (plus[i].0 - minus[i].0) / (2.0 * h) * here[i].0.transpose();
        let omega = Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]) * 0.5;
        let rot = here[i].0 * na(&inertial.rotation);
        let inertia = rot * na(&inertial.inertia) * rot.transpose();
        t += 0.5 * (inertial.mass * v.norm_squared() + omega.dot(&(inertia * omega)));
    }
    t
}

/// The mass matrix from columns `τ(q, 0, e_i)` without gravity.
fn mass_matrix(chain: &Chain, dynamics: &Dynamics, q: &[f64]) -> DMatrix<f64> {
    let n = chain.dof();
    let mut m = DMatrix::zeros(n, n);
    let mut tau = vec![0.0; n];
    let zero = vec![0.0; n];
    for i in 0..n {
        let mut e = zero.clone();
        e[i] = 1.0;
        dynamics.torques(chain, q, &zero, &e, [0.0; 3], &mut tau).unwrap();
        m.set_column(i, &DVector::from_column_slice(&tau));
    }
    m
}

#[test]
fn static_torques_are_the_gradient_of_potential_energy() {
    let chain = spatial_chain();
    let dynamics = Dynamics::new(&chain).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let n = chain.dof();
    let zero = vec![0.0; n];
    let mut tau = vec![0.0; n];
    for gravity in [[0.0, 0.0, -G], [1.2, -3.4, -8.9]] {
        let g = Vector3::from(gravity);
        for _ in 0..10 {
            let (q, _, _) = random_state(&mut rng, n);
            dynamics.torques(&chain, &q, &zero, &zero, gravity, &mut tau).unwrap();
            let h = 1e-6;
            for i in 0..n {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[i] += h;
                qm[i] -= h;
                let grad = (potential(&chain, &qp, &g) - potential(&chain, &qm, &g)) / (2.0 * h);
                assert_abs_diff_eq!(tau[i], grad, epsilon = 1e-7);
            }
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_gives_kinetic_energy() {
    let chain = spatial_chain();
    let dynamics = Dynamics::new(&chain).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let n = chain.dof();
    let zero = vec![0.0; n];
    let (mut tau0, mut tau1) = (vec![0.0; n], vec![0.0; n]);
    for _ in 0..10 {
        let (q, qd, qdd) = random_state(&mut rng, n);
        let m = mass_matrix(&chain, &dynamics, &q);
        // With gravity the columns are τ(q, 0, e_i) − τ(q, 0, 0).
        let gravity = [0.3, -1.0, -G];
        dynamics.torques(&chain, &q, &zero, &zero, gravity, &mut tau0).unwrap();
        for i in 0..n {
            let mut e = zero.clone();
            e[i] = 1.0;
            dynamics.torques(&chain, &q, &zero, &e, gravity, &mut tau1).unwrap();
            for r in 0..n {
                assert_abs_diff_eq!(tau1[r] - tau0[r], m[(r, i)], epsilon = 1e-12);
            }
        }
        for r in 0..n {
            for c in 0..n {
                assert_abs_diff_eq!(m[(r, c)], m[(c, r)], epsilon = 1e-12);
            }
        }
        assert!(m.clone().cholesky().is_some(), "M(q) not positive definite: {m}");
        let qd_v = DVector::from_column_slice(&qd);
        let t_model = 0.5 * qd_v.dot(&(&m * &qd_v));
        let t_poses = kinetic(&chain, &q, &qd);
        assert_relative_eq!(t_model, t_poses, epsilon = 1e-8, max_relative = 1e-7);
        // τ is affine in q̈ with slope M.
        dynamics.torques(&chain, &q, &qd, &zero, gravity, &mut tau0).unwrap();
        dynamics.torques(&chain, &q, &qd, &qdd, gravity, &mut tau1).unwrap();
        let mq = &m * DVector::from_column_slice(&qdd);
        for r in 0..n {
            assert_abs_diff_eq!(tau1[r] - tau0[r], mq[r], epsilon = 1e-10);
        }
    }
}

#[test]
fn velocity_terms_follow_lagrange_equations() {
    // C(q, q̇) q̇ = Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q, with M from the RNEA itself.
    let chain = spatial_chain();
    let dynamics = Dynamics::new(&chain).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let n = chain.dof();
    let zero = vec![0.0; n];
    let mut tau = vec![0.0; n];
    let h = 1e-5;
    for _ in 0..10 {
        let (q, qd, _) = random_state(&mut rng, n);
        dynamics.torques(&chain, &q, &qd, &zero, [0.0; 3], &mut tau).unwrap();
        let qd_v = DVector::from_column_slice(&qd);
        let shifted = |s: &[f64], f: f64| q.iter().zip(s).map(|(a, b)| a + f * b).collect::<Vec<_>>();
        let m_dot = (mass_matrix(&chain, &dynamics, &shifted(&qd, h))
            - mass_matrix(&chain, &dynamics, &shifted(&qd, -h)))
            / (2.0 * h);
        let mut expected = &m_dot * &qd_v;
        for i in 0..n {
            let mut e = zero.clone();
            e[i] = 1.0;
            let quad = |f: f64| {
                let m = mass_matrix(&chain, &dynamics, &shifted(&e, f));
                qd_v.dot(&(&m * &qd_v))
            };
            expected[i] -= 0.5 * (quad(h) - quad(-h)) / (2.0 * h);
        }
        for i in 0..n {
            assert_abs_diff_eq!(tau[i], expected[i], epsilon = 1e-7);
        }
    }
}

#[test]
fn combined_bodies_keep_mass_and_locked_joint_moves_its_link() {
    let chain = spatial_chain();
    let bodies = Dynamics::new(&chain).unwrap();
    let total: f64 = chain.links()[1..].iter().filter_map(|l| l.inertial.map(|i| i.mass)).sum();
    let combined: f64 = bodies.bodies().iter().map(|b| b.mass).sum();
    assert_relative_eq!(total, combined, max_relative = 1e-15);
    // Changing the locked value changes the torques: the locked joint is honoured.
    let relocked = {
        let joints = chain.joints().to_vec();
        let links = chain.links().to_vec();
        Chain::new("spatial", joints, links, vec![("lk".into(), LOCKED + 0.5)]).unwrap()
    };
    let q = [0.3, -0.2, 0.1, 0.4];
    let a = inverse_dynamics(&chain, &q, &[0.0; 4], &[0.0; 4], [0.0, 0.0, -G]).unwrap();
    let b = inverse_dynamics(&relocked, &q, &[0.0; 4], &[0.0; 4], [0.0, 0.0, -G]).unwrap();
    assert!(a.iter().zip(&b).any(|(x, y)| (x - y).abs() > 1e-3));
}

#[test]
fn torques_along_quadratic_trajectory_are_exact() {
    let chain = spatial_chain();
    let n = chain.dof();
    let q0 = [0.2, -0.4, 0.05, 1.0];
    let v = [0.5, -0.3, 0.2, 1.5];
    let a = [-1.0, 0.7, 0.4, -2.0];
    let dt = 0.01;
    let at = |t: f64| (0..n).map(|j| q0[j] + v[j] * t + 0.5 * a[j] * t * t).collect::<Vec<_>>();
    let qs: Vec<Vec<f64>> = (0..8).map(|i| at(i as f64 * dt)).collect();
    let gravity = [0.0, 0.0, -G];
    let taus = torques_along(&chain, &qs, dt, gravity).unwrap();
    assert_eq!(taus.len(), qs.len());
    for (i, tau) in taus.iter().enumerate() {
        let t = i as f64 * dt;
        let qd: Vec<f64> = (0..n).map(|j| v[j] + a[j] * t).collect();
        let expected = inverse_dynamics(&chain, &qs[i], &qd, &a, gravity).unwrap();
        for j in 0..n {
            assert_abs_diff_eq!(tau[j], expected[j], epsilon = 1e-8);
        }
    }
    // Short trajectories: one sample is at rest, two have a constant velocity.
    let one = torques_along(&chain, &qs[..1], dt, gravity).unwrap();
    let rest = inverse_dynamics(&chain, &qs[0], &[0.0; 4], &[0.0; 4], gravity).unwrap();
    assert_eq!(one, vec![rest]);
    assert_eq!(torques_along(&chain, &qs[..2], dt, gravity).unwrap().len(), 2);
    assert_eq!(torques_along(&chain, &qs[..3], dt, gravity).unwrap().len(), 3);
    assert!(torques_along(&chain, &[], dt, gravity).unwrap().is_empty());
}

#[test]
fn invalid_inputs_are_rejected() {
    let chain = spatial_chain();
    let dynamics = Dynamics::new(&chain).unwrap();
    let ok = [0.1; 4];
    let mut out = [0.0; 4];
    let g = [0.0, 0.0, -G];
    let dim = |r: elude::Result<()>| matches!(r, Err(Error::Dimension { .. }));
    let par = |r: elude::Result<()>| matches!(r, Err(Error::Parameter { .. }));
    assert!(dim(dynamics.torques(&chain, &ok[..3], &ok, &ok, g, &mut out)));
    assert!(dim(dynamics.torques(&chain, &ok, &ok[..3], &ok, g, &mut out)));
    assert!(dim(dynamics.torques(&chain, &ok, &ok, &[0.0; 5], g, &mut out)));
    assert!(dim(dynamics.torques(&chain, &ok, &ok, &ok, g, &mut out[..2])));
    assert!(par(dynamics.torques(&chain, &[0.0, f64::NAN, 0.0, 0.0], &ok, &ok, g, &mut out)));
    assert!(par(dynamics.torques(&chain, &ok, &[f64::INFINITY; 4], &ok, g, &mut out)));
    assert!(par(dynamics.torques(&chain, &ok, &ok, &ok, [0.0, f64::NAN, 0.0], &mut out)));
    let planar = Chain::planar(&[0.5, 0.4], 0.05).unwrap();
    assert!(dim(dynamics.torques(&planar, &ok[..2], &ok[..2], &ok[..2], g, &mut out[..2])));
    assert!(matches!(
        torques_along(&chain, &[ok.to_vec(), vec![0.0; 3]], 0.01, g),
        Err(Error::Dimension { .. })
    ));
    for dt in [0.0, -0.1, f64::NAN] {
        assert!(matches!(torques_along(&chain, &[ok.to_vec()], dt, g), Err(Error::Parameter { .. })));
    }
    // Bad mass properties name the link.
    let mut links = chain.links().to_vec();
    if let Some(i) = links[3].inertial.as_mut() {
        i.mass = -1.0;
    } else {
        links[3].inertial =
            Some(Inertial { mass: -1.0, com: [0.0; 3], rotation: IDENTITY, inertia: [[0.0; 3]; 3] });
    }
    let bad = Chain::new("bad", chain.joints().to_vec(), links, vec![("lk".into(), LOCKED)]).unwrap();
    match Dynamics::new(&bad) {
        Err(Error::Chain(msg)) => assert!(msg.contains("l2"), "{msg}"),
        other => panic!("expected a chain error, got {other:?}"),
    }
    // A chain without any inertial has zero torques.
    let bare = Chain::planar(&[0.5, 0.4], 0.05).unwrap();
    let tau = inverse_dynamics(&bare, &[0.3, 0.2], &[1.0, -1.0], &[2.0, 0.5], g).unwrap();
    assert_eq!(tau, vec![0.0, 0.0]);
}

//! The robots shipped with elude load and have the kinematics they claim.

use approx::assert_abs_diff_eq;
use elude::Chain;
use elude::kinematics::forward::{frames, jacobian, tip_pose};
use elude::model::robots::{self, ARM7_URDF, PLANAR_4R_URDF, planar_nr_urdf};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_q(chain: &Chain, rng: &mut ChaCha8Rng) -> Vec<f64> {
    chain.ranges().iter().map(|&(lo, hi)| rng.random_range(lo..=hi)).collect()
}

/// Every frame of `a` equals the same frame of `b` at `q`.
fn assert_same_frames(a: &Chain, b: &Chain, q: &[f64]) {
    let (fa, fb) = (frames(a, q).expect("frames a"), frames(b, q).expect("frames b"));
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(&fb) {
        for i in 0..3 {
            assert_abs_diff_eq!(x.p[i], y.p[i], epsilon = 1e-12);
            for j in 0..3 {
                assert_abs_diff_eq!(x.r[i][j], y.r[i][j], epsilon = 1e-12);
            }
        }
    }
}

#[test]
fn shipped_robots_load() {
    for name in ["planar_4r", "arm7", "planar_4r", "planar_7r", "planar_32r"] {
        let chain = robots::builtin(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(chain.dof() >= 4, "{name}");
    }
    let p =
        elude::model::urdf::load_str(PLANAR_4R_URDF, "planar_4r.urdf", None, None, &[]).expect("planar_4r");
    assert_eq!((p.root_link(), p.tip_link()), ("base", "tip"));
    let a = elude::model::urdf::load_str(ARM7_URDF, "arm7.urdf", None, None, &[]).expect("arm7");
    assert_eq!((a.root_link(), a.tip_link()), ("base", "tool"));
}

#[test]
fn unknown_builtin_lists_the_valid_names() {
    for name in ["planar_3r", "planar_33r", "planar_r", "planar_04r", "ur5", ""] {
        match robots::builtin(name) {
            Err(elude::Error::NotFound { kind, name: n, valid }) => {
                assert_eq!(kind, "robot");
                assert_eq!(n, name);
                assert!(
                    valid.contains("planar_4r") && valid.contains("arm7") && valid.contains("planar_<n>r")
                );
            }
            other => panic!("{name}: expected NotFound, got {other:?}"),
        }
    }
}

#[test]
fn planar_4r_urdf_equals_the_planar_builder() {
    let urdf = robots::planar_4r();
    let built = Chain::planar(&[0.5; 4], 0.05).expect("planar");
    assert_eq!(urdf.dof(), 4);
    assert_eq!(urdf.joint_names(), built.joint_names());
    let names = |c: &Chain| c.links().iter().map(|l| l.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&urdf), names(&built));
    assert_eq!(urdf.ranges(), built.ranges());
    for k in 0..4 {
        assert_eq!(urdf.link_radius(k), Some(0.05));
        let m = urdf.links()[k + 1].inertial.expect("link inertial");
        assert_abs_diff_eq!(m.mass, 1.0);
        assert_abs_diff_eq!(m.com[0], 0.25);
        assert_abs_diff_eq!(m.inertia[2][2], 0.5 * 0.5 / 12.0, epsilon = 1e-15);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..200 {
        let q = random_q(&built, &mut rng);
        assert_same_frames(&urdf, &built, &q);
    }
}

#[test]
fn arm7_has_seven_dof_and_a_sensible_reach() {
    let arm = robots::arm7();
    assert_eq!(arm.dof(), 7);
    assert_eq!(arm.joint_names(), ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "joint7"]);
    let home = tip_pose(&arm, &[0.0; 7]).expect("pose");
    assert_abs_diff_eq!(home.p[2], 1.306, epsilon = 1e-12);
    assert_abs_diff_eq!(home.p[0].hypot(home.p[1]), 0.0, epsilon = 1e-12);
    for k in 0..7 {
        assert!(arm.link_radius(k).is_some_and(|r| r > 0.0 && r < 0.1), "link {k} radius");
    }
    assert!(arm.links().iter().skip(1).take(7).all(|l| l.inertial.is_some_and(|m| m.mass > 0.0)));
    // The shoulder (joint 2) is 0.36 m up; shoulder to flange is at most 0.42 + 0.4 + 0.126 m.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut farthest: f64 = 0.0;
    for _ in 0..500 {
        let q = random_q(&arm, &mut rng);
        let p = tip_pose(&arm, &q).expect("pose").p;
        let from_shoulder = (p[0] * p[0] + p[1] * p[1] + (p[2] - 0.36).powi(2)).sqrt();
        assert!(from_shoulder <= 0.946 + 1e-12, "q {q:?}: {from_shoulder}");
        farthest = farthest.max(p[0].hypot(p[1]));
    }
    assert!(farthest > 0.6 && farthest <= 0.946 + 1e-12, "horizontal reach {farthest}");
}

#[test]
fn generated_planar_chains_equal_the_builder() {
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    for n in 4..=32 {
        let length = 2.0 / n as f64;
        let text = planar_nr_urdf(n, length, 0.03);
        let chain = elude::model::urdf::load_str(&text, "generated", None, None, &[])
            .unwrap_or_else(|e| panic!("{n}: {e}"));
        assert_eq!(chain.dof(), n);
        assert_eq!(chain.name(), format!("planar_{n}r"));
        let built = Chain::planar(&vec![length; n], 0.03).expect("planar");
        assert_eq!(chain.joint_names(), built.joint_names());
        assert_eq!(chain.link_radius(n - 1), Some(0.03));
        for _ in 0..10 {
            let q = random_q(&built, &mut rng);
            assert_same_frames(&chain, &built, &q);
        }
    }
}

/// URDF of a planar 4R arm with the given link lengths.
fn planar_urdf(l: [f64; 4]) -> String {
    let mut s = String::from("<robot name=\"p\"><link name=\"base\"/>");
    for i in 1..=4 {
        s += &format!("<link name=\"link{i}\"/>");
    }
    s += "<link name=\"tip\"/>";
    for i in 1..=4 {
        let parent = if i == 1 { "base".to_string() } else { format!("link{}", i - 1) };
        let x = if i == 1 { 0.0 } else { l[i - 2] };
        s += &format!(
            "<joint name=\"joint{i}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"link{i}\"/>\
             <origin xyz=\"{x} 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-3.2\" upper=\"3.2\" velocity=\"1\"/></joint>"
        );
    }
    s += &format!(
        "<joint name=\"tip_joint\" type=\"fixed\"><parent link=\"link4\"/><child link=\"tip\"/>\
         <origin xyz=\"{} 0 0\"/></joint></robot>",
        l[3]
    );
    s
}

/// Appendix B of Perdereau et al.: with θ_i = q_1 + … + q_i, `x = Σ l_i cos θ_i`, `y = Σ l_i sin θ_i`,
/// `φ = θ_4`, `J_1k = −Σ_{i≥k} l_i sin θ_i`, `J_2k = Σ_{i≥k} l_i cos θ_i`, and the angular velocity
/// about z is `Σ q̇_k`.
#[test]
fn planar_4r_matches_the_closed_forms_of_appendix_b() {
    let l = [0.7, 0.5, 0.4, 0.3];
    let chains = [
        Chain::planar(&l, 0.05).expect("planar"),
        elude::model::urdf::load_str(&planar_urdf(l), "appendix_b", None, None, &[]).expect("urdf"),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(2002);
    for _ in 0..150 {
        let q: Vec<f64> = (0..4).map(|_| rng.random_range(-3.1..3.1)).collect();
        let theta: Vec<f64> = q
            .iter()
            .scan(0.0, |s, qi| {
                *s += qi;
                Some(*s)
            })
            .collect();
        let x: f64 = (0..4).map(|i| l[i] * theta[i].cos()).sum();
        let y: f64 = (0..4).map(|i| l[i] * theta[i].sin()).sum();
        for chain in &chains {
            let pose = tip_pose(chain, &q).expect("pose");
            assert_abs_diff_eq!(pose.p[0], x, epsilon = 1e-12);
            assert_abs_diff_eq!(pose.p[1], y, epsilon = 1e-12);
            assert_abs_diff_eq!(pose.p[2], 0.0, epsilon = 1e-12);
            let (s, c) = theta[3].sin_cos();
            let rz = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
            for i in 0..3 {
                for j in 0..3 {
                    assert_abs_diff_eq!(pose.r[i][j], rz[i][j], epsilon = 1e-12);
                }
            }
            let jac = jacobian(chain, &q).expect("jacobian");
            for k in 0..4 {
                let j1: f64 = -(k..4).map(|i| l[i] * theta[i].sin()).sum::<f64>();
                let j2: f64 = (k..4).map(|i| l[i] * theta[i].cos()).sum();
                assert_abs_diff_eq!(jac[(0, k)], j1, epsilon = 1e-12);
                assert_abs_diff_eq!(jac[(1, k)], j2, epsilon = 1e-12);
                for (row, want) in [(2, 0.0), (3, 0.0), (4, 0.0), (5, 1.0)] {
                    assert_abs_diff_eq!(jac[(row, k)], want, epsilon = 1e-12);
                }
            }
        }
    }
}

/// The frame derivatives' cached trigonometry (angle addition from exact bases, see
/// `chainrule::TRIG_STEP`) gives the frames of `kinematics::forward` (libm `sin_cos` per joint) to
/// rounding, along random walks whose steps cross the base-refresh distance in both directions.
#[test]
fn cached_trigonometry_matches_libm_along_random_walks() {
    use elude::kinematics::chainrule::FrameDerivatives;
    use elude::kinematics::forward::{Frame, forward};
    for chain in [elude::model::robots::planar_4r(), elude::model::robots::arm7()] {
        let n = chain.dof();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut kin = FrameDerivatives::new(n);
        let mut frames = vec![Frame::<f64>::default(); n + 1];
        let mut q: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let mut worst = 0.0f64;
        for step in 0..5000 {
            let scale = if step % 7 == 0 { 0.3 } else { 0.02 };
            for v in q.iter_mut() {
                *v += rng.random_range(-scale..scale);
            }
            kin.compute(&chain, &q);
            forward(&chain, &q, &mut frames);
            for (a, b) in kin.frames().iter().zip(&frames) {
                for i in 0..3 {
                    worst = worst.max((a.p[i] - b.p[i]).abs());
                    for j in 0..3 {
                        worst = worst.max((a.r[i][j] - b.r[i][j]).abs());
                    }
                }
            }
        }
        assert!(worst < 1e-14, "{}: frames differ by {worst}", chain.name());
    }
}

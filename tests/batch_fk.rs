//! The batch forward kinematics equals the single one (`tip_pose`) bit for bit, on every built-in
//! robot and on the shared real-world URDFs (skipped when absent), for batch sizes with and without
//! a remainder of the lane count, by the portable build and the one the CPU gets, on one thread and
//! spread over threads; both agree with the generic kernel on libm's sine and cosine to rounding;
//! and it refuses malformed input.

mod common;

use elude::Chain;
use elude::kinematics::batch::{
    LANES, PARALLEL_CHUNK, PARALLEL_MIN, tip_transforms, tip_transforms_parallel, tip_transforms_portable,
};
use elude::kinematics::forward::tip_pose;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/robots");

/// Whether two results hold the same bits.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn check(chain: &Chain, seed: u64) {
    let n = chain.dof();
    let mut rng = common::rng(seed);
    let ranges = chain.ranges();
    let sizes = [
        1,
        LANES - 1,
        LANES,
        LANES + 1,
        3 * LANES + 2,
        1000,
        PARALLEL_MIN,
        PARALLEL_MIN + PARALLEL_CHUNK / 2 + 3,
    ];
    for m in sizes {
        let mut qs = Vec::with_capacity(m * n);
        for _ in 0..m {
            for (lo, hi) in &ranges {
                let (lo, hi) = (lo.max(-3.5), hi.min(3.5));
                qs.push(common::uniform(&mut rng, 1, lo, hi)[0]);
            }
        }
        let mut out = vec![f64::NAN; 16 * m];
        tip_transforms(chain, &qs, &mut out).unwrap();
        // The portable build (4 lanes, whatever the CPU): the same bits as the one chosen at run
        // time (AVX-512 on 8 lanes or AVX2 on 4 where the CPU has them).
        let mut portable = vec![f64::NAN; 16 * m];
        tip_transforms_portable(chain, &qs, &mut portable).unwrap();
        assert!(same_bits(&out, &portable), "{}: {m} rows, portable build", chain.name());
        // Spread over threads (from PARALLEL_MIN rows on): the same bits.
        let mut parallel = vec![f64::NAN; 16 * m];
        tip_transforms_parallel(chain, &qs, &mut parallel).unwrap();
        assert!(same_bits(&out, &parallel), "{}: {m} rows, spread over threads", chain.name());
        for (row, t) in qs.chunks_exact(n).zip(out.chunks_exact(16)) {
            let f = tip_pose(chain, row).unwrap();
            for i in 0..3 {
                for j in 0..3 {
                    assert_eq!(
                        t[4 * i + j].to_bits(),
                        f.r[i][j].to_bits(),
                        "{}: R[{i}][{j}] at {row:?}",
                        chain.name()
                    );
                }
                assert_eq!(t[4 * i + 3].to_bits(), f.p[i].to_bits(), "{}: p[{i}] at {row:?}", chain.name());
            }
            assert_eq!(&t[12..], &[0.0, 0.0, 0.0, 1.0]);
            // The generic kernel, on libm's sine and cosine (within 1 ulp of elude's): equal to
            // rounding.
            let mut frames = vec![elude::kinematics::forward::Frame::default(); n + 1];
            elude::kinematics::forward::forward(chain, row, &mut frames);
            let g = &frames[n];
            for i in 0..3 {
                for j in 0..3 {
                    assert!(
                        (g.r[i][j] - f.r[i][j]).abs() <= 1e-14,
                        "{}: R[{i}][{j}] at {row:?}",
                        chain.name()
                    );
                }
                assert!((g.p[i] - f.p[i]).abs() <= 1e-14, "{}: p[{i}] at {row:?}", chain.name());
            }
        }
    }
}

#[test]
fn batch_equals_single_on_built_in_robots() {
    check(&elude::model::robots::planar_4r(), 1);
    check(&elude::model::robots::arm7(), 2);
    check(&common::spatial7(), 3);
}

/// Oblique revolute axes (the general Rodrigues branch), a prismatic joint, rotated placements and a
/// rotated tip.
const OBLIQUE: &str = r#"<robot name="oblique">
  <link name="l0"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/><origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/>
    <axis xyz="0.6 0 0.8"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0.1 0 0.2"/>
    <axis xyz="0 0.6 0.8"/><limit lower="-0.5" upper="0.5" velocity="1" effort="1"/></joint>
  <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/><origin xyz="0 0.2 0" rpy="-0.4 0 0.5"/>
    <axis xyz="0 -1 0"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0.3 0 0"/>
    <axis xyz="0.48 0.6 0.64"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <joint name="t" type="fixed"><parent link="l4"/><child link="tip"/><origin xyz="0.05 0.02 0.1" rpy="0.3 -0.2 0.1"/></joint>
</robot>"#;

#[test]
fn batch_equals_single_on_oblique_axes_and_prismatic_joints() {
    let chain = elude::model::urdf::load_str(OBLIQUE, "<string>", None, Some("tip"), &[]).unwrap();
    assert_eq!(chain.dof(), 4);
    check(&chain, 5);
}

#[test]
fn batch_equals_single_on_real_urdfs() {
    for (file, root, tip) in [
        ("panda.urdf", "panda_link0", "panda_hand_tcp"),
        ("ur5.urdf", "world", "tool0"),
        ("kinova_j2s6s200.urdf", "base", "j2s6s200_end_effector"),
    ] {
        let path = std::path::Path::new(SHARED).join(file);
        if !path.exists() {
            eprintln!("batch_fk: SKIPPED {file}: {} not found (the shared folder is absent)", path.display());
            continue;
        }
        let chain = elude::model::urdf::load_file(&path, Some(root), Some(tip), &[]).unwrap();
        check(&chain, 4);
    }
}

#[test]
fn malformed_input_is_refused() {
    let chain = elude::model::robots::arm7();
    let mut out = vec![0.0; 32];
    let e = tip_transforms(&chain, &[0.0; 13], &mut out).unwrap_err();
    assert!(e.to_string().contains("a multiple of the joints"), "{e}");
    let e = tip_transforms(&chain, &[0.0; 14], &mut out[..16]).unwrap_err();
    assert!(e.to_string().contains("expected length 32"), "{e}");
    let mut qs = vec![0.0; 14];
    qs[9] = f64::NAN;
    let e = tip_transforms(&chain, &qs, &mut out).unwrap_err();
    assert!(e.to_string().contains("q[9] = NaN"), "{e}");
    // Spread over threads: the first non-finite value is named, whichever thread met it.
    let m = PARALLEL_MIN + 5;
    let mut qs = vec![0.1; 7 * m];
    qs[7 * (m - 2) + 3] = f64::INFINITY;
    qs[7 * (m - 1)] = f64::NAN;
    let mut out = vec![0.0; 16 * m];
    let e = tip_transforms_parallel(&chain, &qs, &mut out).unwrap_err();
    assert!(e.to_string().contains(&format!("q[{}] = inf", 7 * (m - 2) + 3)), "{e}");
    let e = tip_transforms_parallel(&chain, &qs[..7], &mut out).unwrap_err();
    assert!(e.to_string().contains("expected length 16"), "{e}");
}

//! Joints off the chain and mimic joints are recorded as locked; joints named in `locked` are fixed.

use approx::assert_abs_diff_eq;
use elude::kinematics::forward::tip_pose;
use elude::model::robots::PLANAR_4R_URDF;
use elude::model::urdf::load_str;

const PANDA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/robots/panda.urdf");

#[test]
fn off_chain_and_mimic_joints_are_locked() {
    let Ok(text) = std::fs::read_to_string(PANDA) else {
        eprintln!("urdf_locked: SKIPPED: shared URDF {PANDA} not found (the shared folder is absent)");
        return;
    };
    let chain = load_str(&text, "panda.urdf", None, Some("panda_hand_tcp"), &[]).expect("panda");
    assert_eq!(chain.dof(), 7);
    let names: Vec<&str> = chain.locked().iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["panda_finger_joint1", "panda_finger_joint2"]);
    assert!(chain.locked().iter().all(|&(_, v)| v == 0.0));
    // Values for off-chain joints are kept.
    let chain =
        load_str(&text, "panda.urdf", None, Some("panda_hand_tcp"), &[("panda_finger_joint1".into(), 0.02)])
            .expect("panda");
    assert_eq!(chain.locked()[0], ("panda_finger_joint1".to_string(), 0.02));
    // A finger as tip: the mimic finger joint is on the chain and locked, so 7 DOF remain.
    let chain = load_str(&text, "panda.urdf", None, Some("panda_rightfinger"), &[]).expect("right finger");
    assert_eq!(chain.dof(), 7);
    assert!(chain.locked().iter().any(|(n, _)| n == "panda_finger_joint2"));
    // Several leaves: the default tip is refused, naming them.
    let err = load_str(&text, "panda.urdf", None, None, &[]).expect_err("several leaves");
    let message = err.to_string();
    assert!(message.contains("pass a tip link") && message.contains("panda_hand_tcp"), "{message}");
}

#[test]
fn locking_a_joint_on_the_chain_removes_a_dof() {
    let free = load_str(PLANAR_4R_URDF, "planar_4r.urdf", None, None, &[]).expect("4R");
    let locked =
        load_str(PLANAR_4R_URDF, "planar_4r.urdf", None, None, &[("joint2".into(), 0.4)]).expect("3R");
    assert_eq!(locked.dof(), 3);
    assert_eq!(locked.joint_names(), ["joint1", "joint3", "joint4"]);
    let a = tip_pose(&free, &[0.1, 0.4, -0.2, 0.3]).expect("pose").p;
    let b = tip_pose(&locked, &[0.1, -0.2, 0.3]).expect("pose").p;
    for i in 0..3 {
        assert_abs_diff_eq!(a[i], b[i], epsilon = 1e-14);
    }
    let err = load_str(PLANAR_4R_URDF, "planar_4r.urdf", None, None, &[("joint2".into(), f64::NAN)])
        .expect_err("NaN lock");
    assert!(err.to_string().contains("must be finite"), "{err}");
}

//! `inspect_str` describes the chain; `fk_json` gives the tip pose and Jacobian as JSON.

use elude::kinematics::forward::fk_json;
use elude::model::robots::{ARM7_URDF, PLANAR_4R_URDF};
use elude::model::urdf::inspect_str;

#[test]
fn inspect_describes_the_chain() {
    let report = inspect_str(PLANAR_4R_URDF, "planar_4r.urdf", None, None).expect("inspect");
    assert_eq!(report.chain.dof(), 4);
    let text = report.to_string();
    for needle in [
        "robot 'planar_4r' (planar_4r.urdf)",
        "root link: base",
        "tip link:  tip",
        "DOF:       4 (joint1, joint2, joint3, joint4)",
        "joint2 (revolute): link1 -> link2, axis [0, 0, 1], range [-3.141593, 3.141593]",
        "origin xyz [0.5, 0, 0] rpy [0, 0, 0]",
        "tip_joint (fixed): link4 -> tip",
        "locked joints: none",
        "link3: mass 1 kg, com [0.25, 0, 0], collision radius 0.05 m",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
    let report = inspect_str(ARM7_URDF, "arm7.urdf", None, Some("link7")).expect("inspect arm7");
    assert_eq!(report.chain.tip_link(), "link7");
    assert!(report.to_string().contains("joint4 (revolute): link3 -> link4, axis [0, -1, 0]"));
}

#[test]
fn fk_json_has_position_rotation_and_jacobian() {
    let chain = elude::model::robots::planar_4r();
    let v = fk_json(&chain, &[0.0; 4]).expect("fk");
    assert_eq!(v["position"], serde_json::json!([2.0, 0.0, 0.0]));
    assert_eq!(v["rotation"], serde_json::json!([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]));
    let jac = v["jacobian"].as_array().expect("rows");
    assert_eq!(jac.len(), 6);
    assert!(jac.iter().all(|r| r.as_array().is_some_and(|r| r.len() == 4)));
    assert_eq!(jac[1], serde_json::json!([2.0, 1.5, 1.0, 0.5]));
    assert_eq!(jac[5], serde_json::json!([1.0, 1.0, 1.0, 1.0]));
    assert!(fk_json(&chain, &[0.0; 3]).is_err());
}

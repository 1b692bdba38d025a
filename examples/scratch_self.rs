//! scratch
use elude::avoidance::arm::ArmGeometry;
use elude::avoidance::self_collision::{PairFilter, SelfClearanceMonitor};
fn main() {
    let chain = elude::model::robots::builtin("arm7").unwrap();
    let parts = elude::model::bodies::load_bodies(elude::model::robots::ARM7_URDF, "arm7", &chain, &[], None).unwrap();
    let g = std::sync::Arc::new(ArmGeometry::collision(&chain, &parts).unwrap());
    let f = PairFilter { disabled: vec![("link5".into(), "link7".into()), ("link5".into(), "tool".into())] };
    let m = SelfClearanceMonitor::new(g.clone(), &f);
    let mut frames = vec![elude::kinematics::forward::Frame::default(); 8];
    for arg in std::env::args().skip(1) {
        let q: Vec<f64> = arg.split(',').map(|v| v.parse().unwrap()).collect();
        elude::kinematics::forward::forward(&chain, &q, &mut frames);
        let (d, p) = m.self_clearance(&frames).unwrap();
        println!("{arg}: self {d:.4} {} tip {:?}", m.pair_name(p), frames[7].p);
    }
}

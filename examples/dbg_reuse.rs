use elude::tracker::Tracker;
fn main() {
    let file = elude::suite::builtin("s61_euclid_limited").unwrap();
    let sc = file.resolve(Some("reuse")).unwrap();
    let b = sc.build().unwrap();
    let mut t = Tracker::new(b.problem, b.settings, b.path, b.dt, &b.q0, b.rotation).unwrap();
    let mut k = 0;
    while let Some(s) = t.step() {
        k += 1;
        if k % 300 == 0 || k < 5 {
            let r = s.report.unwrap();
            println!("{k}: it {} jac {} res {:.3e}", r.iterations, r.jacobians, r.residual);
        }
    }
}

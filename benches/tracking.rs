//! Criterion benchmarks: whole path samples as the tracker runs them.

use criterion::{Criterion, criterion_group, criterion_main};
use elude::suite;
use elude::tracker::Tracker;

fn tracker(name: &str, variant: &str) -> Tracker {
    let file = suite::builtin(name).unwrap();
    let built = file.resolve(Some(variant)).unwrap().build().unwrap();
    Tracker::new(built.problem, built.settings, built.path, built.dt, &built.q0, built.rotation).unwrap()
}

/// Times one sample at a time, restarting the path when it ends.
fn per_sample(c: &mut Criterion, id: &str, name: &str, variant: &str) {
    let mut t = tracker(name, variant);
    c.bench_function(id, |b| {
        b.iter(|| {
            if t.step().is_none() {
                t = tracker(name, variant);
                t.step();
            }
        })
    });
}

fn samples_4r(c: &mut Criterion) {
    per_sample(c, "4r/s63_cyclic_free/newton", "s63_cyclic_free", "newton");
    per_sample(c, "4r/s63_cyclic_free/inversion_free", "s63_cyclic_free", "inversion_free");
    per_sample(c, "4r/s61_euclid_limited/newton", "s61_euclid_limited", "avoid");
    per_sample(c, "4r/s622_superquadric_rect_limited/newton", "s622_superquadric_rect_limited", "avoid");
    per_sample(c, "4r/s64_moving_linear/newton", "s64_moving_linear", "avoid");
}

criterion_group!(benches, samples_4r);
criterion_main!(benches);

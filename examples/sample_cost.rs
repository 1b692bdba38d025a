//! Per-sample cost probe for profiling (callgrind, perf): runs a built-in scenario variant or a
//! scenario file and prints the mean solve time per sample, the iteration total, the share of
//! samples that needed a correction and the median first-iterate residual (warm-start quality).
//!
//! `cargo run --release --example sample_cost -- s61_euclid_limited avoid [repeats]`
//! `cargo run --release --example sample_cost -- path/to/file.toml [variant] [repeats]`

use elude::runs::scenario::ScenarioFile;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map(String::as_str).unwrap_or("s61_euclid_limited");
    let variant = args.get(1).map(String::as_str).filter(|v| *v != "-");
    let repeats: usize = args.get(2).map(|r| r.parse()).transpose()?.unwrap_or(1);
    let file = if name.ends_with(".toml") {
        ScenarioFile::load(std::path::Path::new(name))?
    } else {
        elude::runs::suite::builtin(name)?
    };
    let scenario = file.resolve(variant)?;
    let (mut samples, mut iterations, mut micros) = (0usize, 0usize, 0.0f64);
    let (mut corrected, mut initial) = (0usize, Vec::new());
    for _ in 0..repeats {
        let built = scenario.build()?;
        let mut t = built.tracker()?;
        while let Some(s) = t.step() {
            samples += 1;
            if let Some(r) = s.report {
                iterations += r.iterations;
                corrected += usize::from(r.iterations > 0);
                initial.push(r.initial_residual);
            }
            micros += s.micros;
        }
    }
    initial.sort_by(f64::total_cmp);
    let median = initial.get(initial.len() / 2).copied().unwrap_or(f64::NAN);
    println!(
        "{name} {}: {samples} samples, {iterations} iterations, {:.1} % corrected, median first residual {median:.2e}, {:.3} us/sample",
        variant.unwrap_or("base"),
        100.0 * corrected as f64 / samples.max(1) as f64,
        micros / samples as f64
    );
    Ok(())
}

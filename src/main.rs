//! The `elude` command-line program: runs scenarios and the reference suite, inspects robots.
//!
//! `elude` with no arguments runs the built-in scenarios' main variants in parallel (`elude suite
//! --all`: every variant) and writes every run's `summary.json`, `trajectory.csv`, figures and 3-D
//! view (`view.html`) under `elude-out/<scenario>/<variant>/`; it prints the table, one verdict per
//! scenario and where the outputs are. A progress bar shows on stderr when it is a terminal.

use std::fs;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use elude::runs::report::{Summary, write_csv};
use elude::runs::scenario::ScenarioFile;
use elude::runs::suite;

/// `println!` on standard output that ends the program quietly (status 0) when the reader has gone,
/// e.g. `elude | head`, instead of panicking; another write error is reported (status 1).
macro_rules! out {
    ($($arg:tt)*) => {{
        if let Err(e) = writeln!(std::io::stdout(), $($arg)*) {
            stdout_failed(e);
        }
    }};
}

fn stdout_failed(e: std::io::Error) -> ! {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    eprintln!("error: cannot write to standard output: {e}");
    std::process::exit(1);
}

#[derive(Parser)]
#[command(
    name = "elude",
    version,
    about = "Real-time path tracking with whole-arm obstacle avoidance for redundant serial robots"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run the built-in scenarios (the default): their main variants, or every variant with --all.
    Suite {
        /// Output folder.
        #[arg(long, default_value = "elude-out")]
        out: PathBuf,
        /// Only these scenarios (comma separated).
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
        /// Every variant of each scenario (default: the scenario file's `main` variants).
        #[arg(long)]
        all: bool,
    },
    /// Run a scenario file (or a built-in scenario by name).
    Run {
        /// Scenario file (TOML) or built-in scenario name.
        file: String,
        /// Variant to run (default: every variant, or the base document when it has none).
        #[arg(long)]
        variant: Option<String>,
        /// Output folder (default: elude-out/<scenario>). A scenario with variants writes each variant's
        /// outputs to <out>/<variant>/ (also when one is chosen with --variant); a scenario without
        /// variants writes them to <out>/ itself.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print and validate the chain of a URDF file.
    Inspect {
        /// URDF file.
        file: PathBuf,
        /// Root link (default: the tree's root).
        #[arg(long)]
        root: Option<String>,
        /// Tip link (default: the only leaf).
        #[arg(long)]
        tip: Option<String>,
        /// Package root for `package://NAME/rest` mesh URIs (looked up as DIR/NAME/rest), repeatable,
        /// tried in order. With at least one, a collision body that cannot be loaded is an error;
        /// without, the report says why the bodies are missing.
        #[arg(long = "package-path", value_name = "DIR")]
        package_path: Vec<PathBuf>,
    },
    /// Sample configurations within the joint ranges and list how often each checked pair of links
    /// touches (collision bodies, adjacent links and SRDF pairs skipped); prints the pairs that never
    /// or always touch as a `[self_collision] disabled = [...]` line to keep or edit.
    SelfPairs {
        /// URDF file.
        file: PathBuf,
        /// Tip link.
        #[arg(long)]
        tip: String,
        /// Root link (default: the tree's root).
        #[arg(long)]
        root: Option<String>,
        /// Package root for `package://NAME/rest` mesh URIs, repeatable.
        #[arg(long = "package-path", value_name = "DIR")]
        package_path: Vec<PathBuf>,
        /// SRDF whose `disable_collisions` pairs are skipped.
        #[arg(long)]
        srdf: Option<PathBuf>,
        /// Configurations to sample.
        #[arg(long, default_value_t = 10_000)]
        samples: usize,
        /// Random seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Print the tip pose and geometric Jacobian of a URDF chain at a configuration, as JSON.
    Fk {
        /// URDF file.
        file: PathBuf,
        /// Tip link.
        #[arg(long)]
        tip: String,
        /// Root link (default: the tree's root).
        #[arg(long)]
        root: Option<String>,
        /// Joint values, comma separated, spaces allowed [rad or m]: --q 0,0.1 or --q "0, 0.1".
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = joint_value)]
        q: Vec<f64>,
    },
    /// Solve the inverse kinematics of a URDF chain: a configuration within the joint limits whose tip
    /// reaches a pose (or a position), printed as JSON. Exit status: 0 solved, 1 not found within the
    /// budget, 2 bad input.
    Ik(IkArgs),
    /// Measure the pseudo-distance margins against exact distances (table, accuracy.json, figures).
    Accuracy {
        /// Output folder.
        #[arg(long, default_value = "elude-out/accuracy")]
        out: PathBuf,
    },
}

fn main() {
    if let Err(e) = real_main() {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn real_main() -> Result<()> {
    let cli = Cli::parse();
    if let Some(Command::Ik(args)) = cli.command {
        match run_ik(&args) {
            Ok(solved) => std::process::exit(if solved { 0 } else { 1 }),
            Err(e) => {
                eprintln!("error: {e:#}");
                std::process::exit(2);
            }
        }
    }
    match cli.command.unwrap_or(Command::Suite { out: "elude-out".into(), only: vec![], all: false }) {
        Command::Suite { out, only, all } => run_suite(&out, &only, all),
        Command::Run { file, variant, out } => run_file(&file, variant.as_deref(), out),
        Command::Inspect { file, root, tip, package_path } => {
            let strict = !package_path.is_empty();
            let report = elude::model::urdf::inspect_file_with_bodies(
                &file,
                root.as_deref(),
                tip.as_deref(),
                &package_path,
                strict,
            )?;
            out!("{report}");
            Ok(())
        }
        Command::SelfPairs { file, tip, root, package_path, srdf, samples, seed } => {
            use elude::avoidance::self_collision::{PairFilter, sample_pair_contacts};
            let chain = elude::model::urdf::load_file(&file, root.as_deref(), Some(&tip), &[])?;
            let parts = elude::model::bodies::load_bodies_file(&file, &chain, &package_path)?;
            let geometry = elude::avoidance::arm::ArmGeometry::collision(&chain, &parts)?;
            let srdf = srdf.map(elude::model::srdf::load_srdf).transpose()?;
            let filter = PairFilter::new(srdf.as_ref(), &[]);
            let stats = sample_pair_contacts(&chain, &geometry, &filter, samples, seed)?;
            let mut disabled = vec![];
            for s in &stats {
                let share = s.in_contact as f64 / s.samples.max(1) as f64;
                out!("{:>7.3} %  {} – {}", 100.0 * share, s.links.0, s.links.1);
                if s.in_contact == 0 || s.in_contact == s.samples {
                    disabled.push(format!("[\"{}\", \"{}\"]", s.links.0, s.links.1));
                }
            }
            out!("# pairs that never or always touched over {samples} configurations (seed {seed}):");
            out!("disabled = [{}]", disabled.join(", "));
            Ok(())
        }
        Command::Fk { file, tip, root, q } => {
            let chain = elude::model::urdf::load_file(&file, root.as_deref(), Some(&tip), &[])?;
            let json = elude::kinematics::forward::fk_json(&chain, &q)?;
            out!("{}", serde_json::to_string_pretty(&json)?);
            Ok(())
        }
        Command::Accuracy { out } => run_accuracy(&out),
        Command::Ik(_) => unreachable!("handled above"),
    }
}

/// The arguments of `elude ik`.
#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("target").required(true).args(["pose", "position"])))]
struct IkArgs {
    /// URDF file.
    file: PathBuf,
    /// Tip link.
    #[arg(long)]
    tip: String,
    /// Root link (default: the tree's root); the target is in its frame.
    #[arg(long)]
    root: Option<String>,
    /// Target pose: x,y,z \[m\], roll,pitch,yaw \[rad\] (URDF convention R = Rz(yaw)·Ry(pitch)·Rx(roll)).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_parser = coordinate,
        value_name = "X,Y,Z,ROLL,PITCH,YAW"
    )]
    pose: Vec<f64>,
    /// Target position: x,y,z \[m\] (3-D position task), or x,y \[m\] (planar task, the base's x-y plane).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = coordinate, value_name = "X,Y,Z")]
    position: Vec<f64>,
    /// Seed configuration, one value per joint [rad or m] (default: the middle of every range).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = joint_value)]
    seed: Vec<f64>,
    /// Time budget \[ms\].
    #[arg(long, default_value_t = 5.0, allow_hyphen_values = true)]
    timeout_ms: f64,
    /// Largest accepted position error \[m\] and orientation error \[rad\].
    #[arg(long, default_value_t = 1e-5, allow_hyphen_values = true)]
    tolerance: f64,
    /// Also stop after this many attempts (the first from the seed, the others from random
    /// configurations): with a large --timeout-ms, the answer then depends on the inputs alone.
    #[arg(long)]
    attempts: Option<usize>,
    /// Seed of the random restarts.
    #[arg(long, default_value_t = 0)]
    rng_seed: u64,
    /// Package root for `package://` URIs, as for `inspect` (repeatable). The IK reads no mesh, so
    /// it is accepted for a command line shared with `inspect`; the folders must exist.
    #[arg(long = "package-path", value_name = "DIR")]
    package_path: Vec<PathBuf>,
}

/// `elude ik`: prints the JSON report; `Ok(true)` when solved, `Ok(false)` when not found, `Err` on
/// bad input.
fn run_ik(a: &IkArgs) -> Result<bool> {
    use elude::inverse::ik::{Budget, Ik, IkSettings, mid_range};
    use elude::inverse::task::{Target, Task};
    for d in &a.package_path {
        if !d.is_dir() {
            bail!("--package-path {}: not a folder", d.display());
        }
    }
    let chain = elude::model::urdf::load_file(&a.file, a.root.as_deref(), Some(&a.tip), &[])?;
    let n = chain.dof();
    let (task, target) = match (a.pose.len(), a.position.len()) {
        (6, 0) => {
            let p = &a.pose;
            (
                Task::Pose,
                Target {
                    position: [p[0], p[1], p[2]],
                    rotation: elude::scalar::rpy_matrix([p[3], p[4], p[5]]),
                },
            )
        }
        (0, 3) => (Task::Position, Target::at([a.position[0], a.position[1], a.position[2]])),
        (0, 2) => (Task::Planar, Target::at([a.position[0], a.position[1], 0.0])),
        (k, 0) => bail!(
            "--pose has {k} values; give 6: x,y,z [m], roll,pitch,yaw [rad], e.g. --pose 0.4,0,0.5,3.14159,0,0"
        ),
        (_, k) => bail!("--position has {k} values; give x,y,z [m] (position task) or x,y [m] (planar task)"),
    };
    let seed = if a.seed.is_empty() { mid_range(&chain) } else { a.seed.clone() };
    if seed.len() != n {
        bail!(
            "--seed has {} values; the chain {} -> {} has {n} joints: {}",
            seed.len(),
            chain.root_link(),
            chain.tip_link(),
            chain.joint_names().join(", ")
        );
    }
    if !(a.timeout_ms.is_finite() && a.timeout_ms > 0.0) {
        bail!("--timeout-ms {}: give a finite time > 0 [ms], e.g. --timeout-ms 5", a.timeout_ms);
    }
    if !(a.tolerance.is_finite() && a.tolerance > 0.0) {
        bail!("--tolerance {}: give a finite error > 0 [m and rad], e.g. --tolerance 1e-5", a.tolerance);
    }
    if a.attempts == Some(0) {
        bail!("--attempts 0: give at least 1 attempt");
    }
    let budget = Budget {
        attempts: a.attempts.unwrap_or(usize::MAX),
        time: Some(std::time::Duration::from_secs_f64(a.timeout_ms * 1e-3)),
    };
    let settings = IkSettings {
        tolerance_position: a.tolerance,
        tolerance_orientation: a.tolerance,
        budget,
        rng_seed: a.rng_seed,
        ..IkSettings::default()
    };
    let mut ik = Ik::new(&chain, task, settings)?;
    let r = ik.solve(&target, &seed)?;
    /// The printed report, fields in this order.
    #[derive(serde::Serialize)]
    struct Report<'a> {
        status: &'static str,
        q: &'a [f64],
        position_error: f64,
        orientation_error: f64,
        time_us: f64,
        attempts: usize,
        iterations: usize,
        task: &'static str,
        joints: Vec<&'a str>,
    }
    let json = Report {
        status: r.status.name(),
        q: ik.solution(),
        position_error: r.position_error,
        orientation_error: r.orientation_error,
        time_us: r.elapsed.as_secs_f64() * 1e6,
        attempts: r.attempts,
        iterations: r.iterations,
        task: task.name(),
        joints: chain.joint_names(),
    };
    out!("{}", serde_json::to_string_pretty(&json)?);
    Ok(r.solved())
}

/// One value of `fk --q`: a number, with spaces allowed around it (`--q "0, 0.1, -0.2"`).
fn joint_value(s: &str) -> Result<f64, String> {
    let t = s.trim();
    t.parse().map_err(|_| {
        format!(
            "'{t}' is not a number; give one joint value per joint [rad or m], comma separated, \
             e.g. \"0, 0.1, -0.2\""
        )
    })
}

/// One coordinate of `ik --pose` or `--position`: a number, spaces allowed around it.
fn coordinate(s: &str) -> Result<f64, String> {
    let t = s.trim();
    t.parse().map_err(|_| {
        format!(
            "'{t}' is not a number; give comma separated coordinates: --pose x,y,z,roll,pitch,yaw [m, rad] \
             or --position x,y,z [m], e.g. --pose \"0.4, 0, 0.5, 3.14159, 0, 0\""
        )
    })
}

fn run_suite(out: &Path, only: &[String], all: bool) -> Result<()> {
    let files = suite::builtins()?;
    for o in only {
        if !files.iter().any(|f| &f.name == o) {
            bail!(
                "unknown scenario '{o}'; valid: {}",
                files.iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", ")
            );
        }
    }
    let mut jobs: Vec<(&ScenarioFile, &str)> = vec![];
    let mut skipped = vec![];
    for file in files.iter().filter(|f| only.is_empty() || only.contains(&f.name)) {
        if let Some(missing) = file.missing_robot() {
            skipped.push(format!("{}: skipped, its robot file {} is absent", file.name, missing.display()));
            continue;
        }
        let variants = if all { file.variant_names() } else { file.main_variants() };
        jobs.extend(variants.into_iter().map(|v| (file, v)));
    }
    // Every run in parallel (each is deterministic and independent); results kept in suite order.
    let progress = progress_bar(jobs.len() as u64);
    let done: Vec<Result<Done>> = jobs
        .par_iter()
        .map(|(file, v)| {
            progress.set_message(format!("{}/{v}", file.name));
            let r = run_one(file, Some(v), &out.join(&file.name).join(v));
            progress.inc(1);
            r
        })
        .collect();
    progress.finish_and_clear();
    let done: Vec<Done> = done.into_iter().collect::<Result<_>>()?;
    for w in done.iter().flat_map(|d| &d.warnings) {
        eprintln!("warning: {w}");
    }
    let rows: Vec<Summary> = done.into_iter().map(|d| d.summary).collect();
    print_table(&rows);
    print_verdicts(&rows);
    for s in &skipped {
        out!("{s}");
    }
    out!(
        "\nfigures, trajectory.csv, summary.json and view.html (open in a browser) of each run under {}/<scenario>/<variant>/",
        out.display()
    );
    Ok(())
}

/// A progress bar on stderr when it is a terminal; hidden otherwise.
fn progress_bar(len: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} {wide_msg}") {
        bar.set_style(style);
    }
    bar
}

/// One verdict line per scenario, in suite order.
fn print_verdicts(rows: &[Summary]) {
    out!("\nverdicts:");
    let mut i = 0;
    while i < rows.len() {
        let j = rows[i..].iter().position(|s| s.scenario != rows[i].scenario).map_or(rows.len(), |p| i + p);
        out!("  {}: {}", rows[i].scenario, elude::runs::verdict::verdict(&rows[i..j]));
        i = j;
    }
}

fn run_accuracy(out: &Path) -> Result<()> {
    let report = elude::runs::accuracy::study(&elude::runs::accuracy::StudyConfig::default())?;
    fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    fs::write(out.join("accuracy.json"), report.to_json()?)?;
    for f in report.figures() {
        fs::write(out.join(&f.file), &f.svg)?;
    }
    out!("{}", report.table().trim_end_matches('\n'));
    out!("\noutputs under {}/", out.display());
    Ok(())
}

fn run_file(file: &str, variant: Option<&str>, out: Option<PathBuf>) -> Result<()> {
    let path = Path::new(file);
    // A name with an extension or a folder is a file even when it does not exist (the error then
    // names the file); a bare name that is not a file is a built-in scenario.
    let is_file = path.exists() || path.extension().is_some() || path.components().count() > 1;
    let sf = if is_file { ScenarioFile::load(path)? } else { suite::builtin(file)? };
    let variants: Vec<Option<String>> = match variant {
        Some(v) => vec![Some(v.to_string())],
        None if sf.variant_names().is_empty() => vec![None],
        None => sf.variant_names().into_iter().map(|s| Some(s.to_string())).collect(),
    };
    // Variants always get their own folder, so that --variant writes where a full run would.
    let base = out.unwrap_or_else(|| PathBuf::from("elude-out").join(&sf.name));
    let mut rows = vec![];
    for v in &variants {
        let dir = match v {
            Some(v) => base.join(v),
            None => base.clone(),
        };
        let done = run_one(&sf, v.as_deref(), &dir)?;
        for w in &done.warnings {
            eprintln!("warning: {w}");
        }
        rows.push(done.summary);
    }
    print_table(&rows);
    print_verdicts(&rows);
    match variants.first() {
        Some(Some(_)) => out!("outputs under {}/<variant>/", base.display()),
        _ => out!("outputs under {}/", base.display()),
    }
    Ok(())
}

/// What one run left once its files are written: its summary and the warnings about it.
struct Done {
    summary: Summary,
    warnings: Vec<String>,
}

/// Runs one variant and writes its outputs to `dir`; prints nothing (runs go in parallel).
fn run_one(file: &ScenarioFile, variant: Option<&str>, dir: &Path) -> Result<Done> {
    let scenario = file.resolve(variant)?;
    let output = suite::run(&scenario).with_context(|| format!("running {}", scenario.label()))?;
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    fs::write(dir.join("summary.json"), output.summary.to_json())?;
    let mut csv = std::io::BufWriter::new(fs::File::create(dir.join("trajectory.csv"))?);
    write_csv(&output.trajectory, &mut csv)?;
    csv.flush()?;
    for f in &output.figures {
        fs::write(dir.join(&f.file), &f.svg)?;
    }
    fs::write(dir.join("view.html"), &output.view)?;
    let label = scenario.label();
    let s = &output.summary;
    let mut warnings = vec![];
    if elude::runs::verdict::broke_limits(s) {
        warnings.push(format!(
            "{label}: the commands broke the joint limits{}: {}",
            if s.limits_enforced { "" } else { " (limits not enforced)" },
            elude::runs::verdict::broken_limits(s).join(", ")
        ));
    }
    if s.ee_error_initial > 1e-6 {
        warnings.push(format!(
            "{label}: the path starts {:.4} m from the tip at q0; the arm approaches it{}",
            s.ee_error_initial,
            if s.limits_enforced { " within its limits" } else { " in one sample, unlimited" }
        ));
    }
    let obstructed = s.statuses.get("obstructed").copied().unwrap_or(0);
    if obstructed > 0 {
        warnings.push(format!(
            "{label}: at {obstructed} samples the arm was inside an obstacle's margin and the solve could not converge (status obstructed)"
        ));
    }
    let lagging = s.statuses.get("lagging").copied().unwrap_or(0);
    let unreachable = s.statuses.get("unreachable").copied().unwrap_or(0);
    if lagging + unreachable > 0 {
        warnings.push(format!(
            "{label}: the tip lagged behind the path at {lagging} samples and the target was out of reach at {unreachable} (largest error while limited {:.3e} m)",
            s.task_lag_max
        ));
    }
    if let Some(c) = s.clearance_initial
        && c < 0.0
    {
        warnings
            .push(format!("{label}: the arm already overlaps an obstacle at the start (clearance {c:.4} m)"));
    }
    Ok(Done { summary: output.summary, warnings })
}

fn opt(v: Option<f64>, prec: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.prec$}"))
}

/// What the columns of [`print_table`] mean, one `(heading, explanation)` per column after `variant`.
const COLUMNS: &[(&str, &str)] = &[
    ("samples", "solved path samples"),
    ("it.max", "largest number of corrections at one sample"),
    ("it.mean", "mean number of corrections per sample"),
    ("N_max", "samples that stopped at the iteration limit n_max"),
    ("ee_err_max", "largest end-effector position error [m]"),
    ("clear_min", "smallest exact clearance [m] between the arm and the obstacles (negative: collision)"),
    (
        "gap_max",
        "largest shortfall [m] of the exact clearance below what the satisfied constraints promise \
         (positive: the pseudo-distance over-promised)",
    ),
    ("us/sample", "median wall time of a sample's solve [us]"),
    ("repeat_rad", "closed paths: largest joint difference between the last two laps [rad]"),
    ("qd/v_max", "largest joint speed over its velocity limit (! above 1: a limit was broken)"),
    ("limited", "samples where a joint limit acted (held a joint or scaled the task)"),
];

/// Prints one row per run, then what each column means ("-": does not apply to the run).
fn print_table(rows: &[Summary]) {
    let widths = [7, 6, 7, 6, 11, 10, 10, 9, 11, 8, 7];
    let mut header = format!("{:<32} {:<15}", "scenario", "variant");
    for ((heading, _), w) in COLUMNS.iter().zip(widths) {
        header.push_str(&format!(" {heading:>w$}"));
    }
    out!("{header}");
    for s in rows {
        out!(
            "{:<32} {:<15} {:>7} {:>6} {:>7.3} {:>6} {:>11.3e} {:>10} {:>10} {:>9.2} {:>11} {:>8} {:>7}",
            s.scenario,
            s.variant,
            s.samples,
            s.iterations_max,
            s.iterations_mean,
            s.nmax_hits,
            s.ee_error_max,
            opt(s.clearance_min, 4),
            opt(s.promise_gap_max, 4),
            s.time_per_sample_median_us,
            s.repeatability_rad.map_or("-".into(), |r| format!("{r:.2e}")),
            format!("{:.2}{}", s.qdot_ratio_max, if s.qdot_ratio_max > 1.0 { "!" } else { "" }),
            s.limited_samples.any,
        );
    }
    out!("\ncolumns (-: does not apply to the run):");
    for (heading, meaning) in COLUMNS {
        out!("  {heading:<11} {meaning}");
    }
}

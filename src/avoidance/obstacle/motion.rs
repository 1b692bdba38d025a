//! Obstacle poses over time (paper section 5: the obstacle's rotation and translation are updated at
//! every sample).
//!
//! A [`Pose`] places an obstacle frame in the base frame: `x_base = R·x_obstacle + t`. A [`Motion`]
//! gives the pose at time `t` \[s\]; built-in motions are [`Static`], [`CosineBlend`] (the reference
//! scenarios' moving rectangle), piecewise-linear [`Waypoints`] and [`SampledMotion`] (sensed poses
//! replayed as a sensor reports them: zero-order hold, optional report rate and seeded Gaussian
//! noise; loaded from CSV or built from samples in memory). Time-varying motions interpolate
//! [`PoseParams`] — translation `xyz` \[m\] and URDF roll-pitch-yaw angles `rpy` \[rad\],
//! `R = Rz(yaw)·Ry(pitch)·Rx(roll)` — component by component. For planar poses (roll = pitch = 0)
//! this is exactly the interpolation of `(x, y, angle)` used by the paper notes; in 3-D it is a smooth
//! path between the end orientations but not the shortest (geodesic) one.

use std::path::{Path as FsPath, PathBuf};

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

use crate::error::{Error, Result};
use crate::scalar::{Vec3, rpy_matrix};

pub use crate::kinematics::pose::Pose;

impl Pose {
    /// The pose of the parameters `xyz` \[m\], `rpy` \[rad\] (`R = Rz(yaw)·Ry(pitch)·Rx(roll)`).
    pub fn from_params(p: &PoseParams) -> Pose {
        Pose { rotation: rpy_matrix(p.rpy), translation: p.xyz }
    }
}

/// Interpolable pose parameters: translation `xyz` \[m\] and URDF roll-pitch-yaw `rpy` \[rad\]
/// (`R = Rz(yaw)·Ry(pitch)·Rx(roll)`). A planar pose `(x, y, angle)` is `xyz = (x, y, 0)`,
/// `rpy = (0, 0, angle)`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseParams {
    /// Translation \[m\].
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw \[rad\].
    #[serde(default)]
    pub rpy: [f64; 3],
}

impl PoseParams {
    /// The planar parameters: centre `(x, y)` \[m\], angle about z \[rad\].
    pub fn planar(x: f64, y: f64, angle: f64) -> PoseParams {
        PoseParams { xyz: [x, y, 0.0], rpy: [0.0, 0.0, angle] }
    }

    /// `self + s (other − self)`, component by component.
    pub fn lerp(&self, other: &PoseParams, s: f64) -> PoseParams {
        PoseParams {
            xyz: std::array::from_fn(|i| self.xyz[i] + s * (other.xyz[i] - self.xyz[i])),
            rpy: std::array::from_fn(|i| self.rpy[i] + s * (other.rpy[i] - self.rpy[i])),
        }
    }

    /// The pose of these parameters ([`Pose::from_params`]).
    pub fn pose(&self) -> Pose {
        Pose::from_params(self)
    }

    fn check(&self, name: &str) -> Result<()> {
        crate::error::check_finite(&format!("{name}.xyz"), &self.xyz)?;
        crate::error::check_finite(&format!("{name}.rpy"), &self.rpy)
    }
}

/// The pose of an obstacle over time.
///
/// Object-safe (use `Box<dyn Motion>` / `Arc<dyn Motion>`); `t` is the time in seconds, the sample
/// `k` being evaluated at `t_k = k·dt`.
pub trait Motion: Send + Sync + std::fmt::Debug {
    /// The obstacle frame's pose in the base frame at time `t` \[s\].
    fn pose(&self, t: f64) -> Pose;
}

/// A fixed obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Static(pub Pose);

impl Motion for Static {
    fn pose(&self, _t: f64) -> Pose {
        self.0
    }
}

/// The reference scenarios' moving obstacle: `p(t) = p₀ + s(t)(p₁ − p₀)` on the [`PoseParams`], with
/// `s(t) = ½ − ½ cos(π (t − t₀)/(t₁ − t₀))` clamped to `[0, 1]` (so the pose is `p₀` before `t₀`, `p₁`
/// after `t₁`, with zero velocity at both ends). The moving rectangle goes from centre (2.0, 2.1),
/// angle 0.6 rad to centre (1.1, 1.0), angle −0.5 rad between `t₀ = 0.2 s` and `t₁ = 2.2 s`
/// ([`CosineBlend::paper_rectangle`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CosineBlend {
    from: PoseParams,
    to: PoseParams,
    t0: f64,
    t1: f64,
}

impl CosineBlend {
    /// A blend from `from` at `t0` to `to` at `t1` \[s\]; needs finite parameters and `t1 > t0`.
    pub fn new(from: PoseParams, to: PoseParams, t0: f64, t1: f64) -> Result<CosineBlend> {
        from.check("from")?;
        to.check("to")?;
        crate::error::check_finite("t0", &[t0])?;
        crate::error::check_finite("t1", &[t1])?;
        if t1 <= t0 {
            return Err(Error::parameter("t1", t1, format!("a time [s] after t0 = {t0}")));
        }
        Ok(CosineBlend { from, to, t0, t1 })
    }

    /// The paper notes' moving rectangle pose: (2.0, 2.1), 0.6 rad → (1.1, 1.0), −0.5 rad over
    /// `t ∈ [0.2, 2.2]` s.
    pub fn paper_rectangle() -> CosineBlend {
        CosineBlend {
            from: PoseParams::planar(2.0, 2.1, 0.6),
            to: PoseParams::planar(1.1, 1.0, -0.5),
            t0: 0.2,
            t1: 2.2,
        }
    }

    /// The blending factor `s(t) = ½ − ½ cos(π (t − t₀)/(t₁ − t₀))`, clamped to `[0, 1]`.
    pub fn blend(&self, t: f64) -> f64 {
        let u = ((t - self.t0) / (self.t1 - self.t0)).clamp(0.0, 1.0);
        0.5 - 0.5 * (std::f64::consts::PI * u).cos()
    }

    /// The interpolated parameters at `t` \[s\].
    pub fn params(&self, t: f64) -> PoseParams {
        self.from.lerp(&self.to, self.blend(t))
    }

    /// Start parameters.
    pub fn from(&self) -> &PoseParams {
        &self.from
    }

    /// End parameters.
    pub fn to(&self) -> &PoseParams {
        &self.to
    }

    /// Start and end times `(t0, t1)` \[s\].
    pub fn times(&self) -> (f64, f64) {
        (self.t0, self.t1)
    }
}

impl Motion for CosineBlend {
    fn pose(&self, t: f64) -> Pose {
        self.params(t).pose()
    }
}

/// Piecewise-linear interpolation of [`PoseParams`] between waypoints at strictly increasing times
/// \[s\]; the first (last) pose is held before the first (after the last) time.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoints {
    times: Vec<f64>,
    poses: Vec<PoseParams>,
}

impl Waypoints {
    /// Waypoints `poses[i]` at `times[i]`: at least one, equal lengths, finite values, times strictly
    /// increasing.
    pub fn new(times: Vec<f64>, poses: Vec<PoseParams>) -> Result<Waypoints> {
        if times.is_empty() {
            return Err(Error::parameter("waypoints.times", "[]", "at least one waypoint"));
        }
        if poses.len() != times.len() {
            return Err(Error::Dimension {
                what: "waypoints.poses",
                expected: times.len(),
                got: poses.len(),
            });
        }
        crate::error::check_finite("waypoints.times", &times)?;
        for (i, p) in poses.iter().enumerate() {
            p.check(&format!("waypoints.poses[{i}]"))?;
        }
        if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
            return Err(Error::parameter(
                format!("waypoints.times[{}]", i + 1),
                times[i + 1],
                format!("times strictly increasing: a value > times[{i}] = {}", times[i]),
            ));
        }
        Ok(Waypoints { times, poses })
    }

    /// The interpolated parameters at `t` \[s\].
    pub fn params(&self, t: f64) -> PoseParams {
        let n = self.times.len();
        if n == 1 || t <= self.times[0] {
            return self.poses[0];
        }
        if t >= self.times[n - 1] {
            return self.poses[n - 1];
        }
        // first index with times[k] > t; 1 ≤ k ≤ n − 1 here
        let k = self.times.partition_point(|&ti| ti <= t);
        let (ta, tb) = (self.times[k - 1], self.times[k]);
        self.poses[k - 1].lerp(&self.poses[k], (t - ta) / (tb - ta))
    }

    /// The waypoint times \[s\].
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The waypoint poses.
    pub fn poses(&self) -> &[PoseParams] {
        &self.poses
    }
}

impl Motion for Waypoints {
    fn pose(&self, t: f64) -> Pose {
        self.params(t).pose()
    }
}

/// A motion as stated in a scenario file (TOML/JSON), tagged by `kind`; [`MotionSpec::build`] checks
/// it and returns the [`Motion`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MotionSpec {
    /// A fixed pose ([`Static`]).
    Static {
        /// The pose parameters.
        pose: PoseParams,
    },
    /// A [`CosineBlend`].
    CosineBlend {
        /// Pose at and before `t0`.
        from: PoseParams,
        /// Pose at and after `t1`.
        to: PoseParams,
        /// Start time \[s\].
        t0: f64,
        /// End time \[s\], `> t0`.
        t1: f64,
    },
    /// [`Waypoints`].
    Waypoints {
        /// Strictly increasing times \[s\].
        times: Vec<f64>,
        /// One pose per time.
        poses: Vec<PoseParams>,
    },
    /// Sensed poses replayed from a CSV file ([`SampledMotion`]).
    Samples {
        /// The CSV file (header `t,x,y,z,roll,pitch,yaw`). In a scenario, a relative path is relative
        /// to the scenario file's folder ([`MotionSpec::resolve_files`]); otherwise to the current
        /// directory.
        file: PathBuf,
        /// Sensor report rate \[Hz\] (default: a report at every CSV sample).
        rate_hz: Option<f64>,
        /// Standard deviation \[m\] of the Gaussian noise on each translation coordinate (default 0).
        #[serde(default)]
        noise: f64,
        /// Seed of the noise (default 0).
        #[serde(default)]
        seed: u64,
    },
}

impl MotionSpec {
    /// Checks the specification and builds the motion (reading the CSV file of `samples`).
    pub fn build(&self) -> Result<Box<dyn Motion>> {
        Ok(match self {
            MotionSpec::Static { pose } => {
                pose.check("pose")?;
                Box::new(Static(pose.pose()))
            }
            MotionSpec::CosineBlend { from, to, t0, t1 } => Box::new(CosineBlend::new(*from, *to, *t0, *t1)?),
            MotionSpec::Waypoints { times, poses } => Box::new(Waypoints::new(times.clone(), poses.clone())?),
            MotionSpec::Samples { file, rate_hz, noise, seed } => {
                let mut m = SampledMotion::load_csv(file)?;
                if let Some(r) = rate_hz {
                    m = m.with_rate(*r)?;
                }
                Box::new(m.with_noise(*noise, *seed)?)
            }
        })
    }

    /// The motion as it really happens, for measuring clearances: a sensed motion (`samples`) without
    /// its report rate and noise (the recorded poses themselves); every other kind unchanged.
    pub fn truth(&self) -> MotionSpec {
        match self {
            MotionSpec::Samples { file, .. } => {
                MotionSpec::Samples { file: file.clone(), rate_hz: None, noise: 0.0, seed: 0 }
            }
            other => other.clone(),
        }
    }

    /// Makes the relative file paths of this motion (the CSV of `samples`) relative to `dir`, e.g. the
    /// folder of the scenario file that names them; absolute paths and file-less kinds are unchanged.
    pub fn resolve_files(&mut self, dir: &FsPath) {
        if let MotionSpec::Samples { file, .. } = self {
            if file.is_relative() {
                *file = dir.join(&*file);
            }
        }
    }
}

/// Times closer than this \[s\] (or report indices closer than this fraction of a report period) count
/// as equal, so that `t = k·dt` computed in floating point does not miss the sample or report it
/// lands on.
const TIME_TOLERANCE: f64 = 1e-9;

/// The CSV header of [`SampledMotion::parse_csv`].
pub const SAMPLES_HEADER: &str = "t,x,y,z,roll,pitch,yaw";

/// Sensed obstacle poses replayed as a sensor reports them.
///
/// * **Zero-order hold:** the pose at `t` is sample `i`, the last one with `tᵢ ≤ t` (the first sample
///   before the first time): the pose is piecewise constant and jumps at the sample times.
/// * **Report rate** ([`SampledMotion::with_rate`], `rate_hz` = `f`): the sensor reports only at
///   `τⱼ = j / f`, `j = 0, 1, …`; the pose at `t` is the zero-order hold of the samples at the last
///   report time `τ = ⌊t f⌋ / f`, held until the next report.
/// * **Noise** ([`SampledMotion::with_noise`], σ \[m\], seed): each report `j` (the sample index `i`
///   without a rate) is offset in translation by `n ~ N(0, σ² I₃)`, independent per report. The offset
///   is a pure function of `(seed, j)` — ChaCha8 seeded with `seed`, stream `j`, Box–Muller on its
///   uniforms — so that `pose(t)` takes `&self`, repeats exactly, and every evaluation within one
///   report sees the same pose. The rotation is not perturbed.
///
/// A time within 1 ns (or 1e-9 report periods) after a sample or report counts as
/// on it. Samples are stored as [`Pose`]s (rotation from roll, pitch, yaw computed once).
#[derive(Debug, Clone, PartialEq)]
pub struct SampledMotion {
    times: Vec<f64>,
    poses: Vec<Pose>,
    rate_hz: Option<f64>,
    noise: f64,
    seed: u64,
}

impl SampledMotion {
    /// Samples `poses[i]` at `times[i]` \[s\]: at least one, equal lengths, finite values, times strictly
    /// increasing. No report rate, no noise.
    pub fn new(times: Vec<f64>, poses: Vec<PoseParams>) -> Result<SampledMotion> {
        if times.is_empty() {
            return Err(Error::parameter("samples.times", "[]", "at least one sample"));
        }
        if poses.len() != times.len() {
            return Err(Error::Dimension { what: "samples.poses", expected: times.len(), got: poses.len() });
        }
        crate::error::check_finite("samples.times", &times)?;
        for (i, p) in poses.iter().enumerate() {
            p.check(&format!("samples.poses[{i}]"))?;
        }
        if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
            return Err(Error::parameter(
                format!("samples.times[{}]", i + 1),
                times[i + 1],
                format!("times strictly increasing: a value > times[{i}] = {}", times[i]),
            ));
        }
        let poses = poses.iter().map(PoseParams::pose).collect();
        Ok(SampledMotion { times, poses, rate_hz: None, noise: 0.0, seed: 0 })
    }

    /// Parses CSV text: the header [`SAMPLES_HEADER`] (`t,x,y,z,roll,pitch,yaw`, spaces around the
    /// commas allowed), then one sample per line — `t` \[s\] strictly increasing, `x, y, z` \[m\],
    /// `roll, pitch, yaw` \[rad\] — with blank lines and `#` comments (whole lines or line ends) allowed.
    /// `source` names the text in errors (the file name); errors give the 1-based line number.
    pub fn parse_csv(text: &str, source: &str) -> Result<SampledMotion> {
        let mut header = false;
        let mut times: Vec<f64> = vec![];
        let mut poses = vec![];
        let mut last_line = 0;
        for (no, raw) in text.lines().enumerate() {
            let no = no + 1;
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if !header {
                if fields.join(",") != SAMPLES_HEADER {
                    return Err(Error::parameter(
                        format!("{source} line {no} (header)"),
                        format!("'{line}'"),
                        format!("the header {SAMPLES_HEADER}"),
                    ));
                }
                header = true;
                continue;
            }
            if fields.len() != 7 {
                return Err(Error::parameter(
                    format!("{source} line {no}"),
                    format!("'{line}'"),
                    format!("7 comma-separated numbers {SAMPLES_HEADER} (got {} columns)", fields.len()),
                ));
            }
            let mut v = [0.0; 7];
            for (j, f) in fields.iter().enumerate() {
                v[j] = match f.parse::<f64>() {
                    Ok(x) if x.is_finite() => x,
                    _ => {
                        let column = SAMPLES_HEADER.split(',').nth(j).unwrap_or("?");
                        return Err(Error::parameter(
                            format!("{source} line {no} ({column})"),
                            format!("'{f}'"),
                            "a finite number",
                        ));
                    }
                };
            }
            if let Some(&prev) = times.last() {
                if v[0] <= prev {
                    return Err(Error::parameter(
                        format!("{source} line {no} (t)"),
                        v[0],
                        format!("times strictly increasing: a time [s] > {prev} (line {last_line})"),
                    ));
                }
            }
            last_line = no;
            times.push(v[0]);
            poses.push(PoseParams { xyz: [v[1], v[2], v[3]], rpy: [v[4], v[5], v[6]] });
        }
        if times.is_empty() {
            let what = if header { "a header and no sample" } else { "no header and no sample" };
            return Err(Error::parameter(
                source,
                what,
                format!("the header {SAMPLES_HEADER} and at least one sample line"),
            ));
        }
        SampledMotion::new(times, poses)
    }

    /// Reads and parses a CSV file ([`SampledMotion::parse_csv`]); errors name the path.
    pub fn load_csv(path: &FsPath) -> Result<SampledMotion> {
        let text = std::fs::read_to_string(path).map_err(|error| Error::Io { path: path.into(), error })?;
        SampledMotion::parse_csv(&text, &path.display().to_string())
    }

    /// The sensor reports at `rate_hz` \[Hz\] (finite, > 0) only.
    pub fn with_rate(mut self, rate_hz: f64) -> Result<SampledMotion> {
        if !(rate_hz > 0.0 && rate_hz.is_finite()) {
            return Err(Error::parameter("rate_hz", rate_hz, "a finite report rate > 0 [Hz]"));
        }
        self.rate_hz = Some(rate_hz);
        Ok(self)
    }

    /// Each report gets a Gaussian translation offset of standard deviation `std_dev` \[m\] per
    /// coordinate (finite, ≥ 0; 0: none), drawn from `seed`.
    pub fn with_noise(mut self, std_dev: f64, seed: u64) -> Result<SampledMotion> {
        if !(std_dev >= 0.0 && std_dev.is_finite()) {
            return Err(Error::parameter("noise", std_dev, "a finite standard deviation >= 0 [m]"));
        }
        self.noise = std_dev;
        self.seed = seed;
        Ok(self)
    }

    /// The sample times \[s\].
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The sampled poses (without noise).
    pub fn poses(&self) -> &[Pose] {
        &self.poses
    }

    /// The report rate \[Hz\], if any.
    pub fn rate_hz(&self) -> Option<f64> {
        self.rate_hz
    }

    /// The index of the sample held at time `t` \[s\]: the last with `tᵢ ≤ t`, or 0.
    pub fn sample_index(&self, t: f64) -> usize {
        self.times.partition_point(|&ti| ti <= t + TIME_TOLERANCE).saturating_sub(1)
    }

    /// The report seen at time `t` \[s\]: its index `j` and time \[s\] (with a rate, `j = ⌊t f⌋ ≥ 0` at
    /// `j / f`; without, the held sample `i` at `tᵢ`).
    pub fn report(&self, t: f64) -> (u64, f64) {
        match self.rate_hz {
            Some(f) => {
                let j = (t * f + TIME_TOLERANCE).floor().max(0.0);
                (j as u64, j / f)
            }
            None => {
                let i = self.sample_index(t);
                (i as u64, self.times[i])
            }
        }
    }

    /// The noise offset \[m\] of report `j`: `N(0, σ² I₃)` from ChaCha8 (seed, stream `j`), Box–Muller.
    pub fn noise_offset(&self, report: u64) -> Vec3<f64> {
        if self.noise == 0.0 {
            return [0.0; 3];
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(report);
        // uniforms in (0, 1] and [0, 1) from the top 53 bits
        let mut uniform = || (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        let mut normals = [0.0; 4];
        for pair in normals.chunks_mut(2) {
            let (u1, u2) = (1.0 - uniform(), uniform());
            let r = (-2.0 * u1.ln()).sqrt();
            let (s, co) = (2.0 * std::f64::consts::PI * u2).sin_cos();
            pair[0] = r * co;
            pair[1] = r * s;
        }
        [self.noise * normals[0], self.noise * normals[1], self.noise * normals[2]]
    }
}

impl Motion for SampledMotion {
    fn pose(&self, t: f64) -> Pose {
        let (j, tau) = self.report(t);
        let i = match self.rate_hz {
            Some(_) => self.sample_index(tau),
            None => j as usize,
        };
        let mut pose = self.poses[i];
        if self.noise > 0.0 {
            let n = self.noise_offset(j);
            for a in 0..3 {
                pose.translation[a] += n[a];
            }
        }
        pose
    }
}

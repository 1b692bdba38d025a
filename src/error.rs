//! The one error type of the library.
//!
//! Every message says what was wrong and, where there is a closed set of valid choices, names them.
//! Non-convergence of the solver is **not** an error: it is a [`crate::inverse::solver::Status`].
//!
//! A message includes its cause (the I/O error, the wrapped error), so `source()` does not return it
//! again: printing the chain (`anyhow`'s `{:#}`) shows every cause once.

use std::path::PathBuf;

/// Everything that can go wrong when building a robot, a problem or a scenario.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A URDF document could not be parsed or does not describe a valid chain.
    #[error("{file}: {element}: {message}")]
    Urdf {
        /// The file (or `<string>` for in-memory text).
        file: String,
        /// The element concerned (`joint 'x'`, `link 'y'`, `robot`…).
        element: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// A kinematic chain built in code is inconsistent.
    #[error("invalid chain: {0}")]
    Chain(String),
    /// A vector or matrix has the wrong size.
    #[error("{what}: expected length {expected}, got {got}")]
    Dimension {
        /// What was passed.
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// The length received.
        got: usize,
    },
    /// A numeric parameter is out of its valid range (or not finite).
    #[error("{name} = {value}: {valid}")]
    Parameter {
        /// The parameter's name.
        name: String,
        /// The offending value, as text.
        value: String,
        /// What would be valid.
        valid: String,
    },
    /// A scenario file is malformed or inconsistent.
    #[error("scenario {scenario}: {message}")]
    Scenario {
        /// The scenario's name or file.
        scenario: String,
        /// What is wrong, naming the field, the bad value and the valid choices.
        message: String,
    },
    /// A name was not found among the valid ones.
    #[error("{kind} '{name}' not found; valid: {valid}")]
    NotFound {
        /// What was looked up (`variant`, `scenario`, `robot`, `link`…).
        kind: &'static str,
        /// The name asked for.
        name: String,
        /// The valid names, comma separated.
        valid: String,
    },
    /// An error with the place it happened (`obstacles[0] (circle).shape`). The message includes the
    /// inner error's, so it is not also given as [`std::error::Error::source`] (printers that follow
    /// the source chain, such as anyhow's `{:#}`, would repeat it).
    #[error("{context}: {error}")]
    Context {
        /// Where.
        context: String,
        /// What.
        error: Box<Error>,
    },
    /// A scene has obstacles but some links of the robot have no collision radius (their collision
    /// geometry is absent, a mesh or a box) and no default radius was given.
    #[error(
        "no collision radius for link(s) {}: their collision geometry is absent or not a cylinder, capsule \
         or sphere (meshes and boxes are not read), so the obstacles would be kept away from their axis \
         only; set [robot] link_radius = <radius in m> in the scenario",
        .links.join(", ")
    )]
    LinkRadius {
        /// The links without a radius, one entry per body (`a+b` when a body holds several links).
        links: Vec<String>,
    },
    /// A `<mesh>` file was found in none of the places its filename can name.
    #[error(
        "link '{link}': <mesh filename=\"{uri}\"> not found; tried: {}{}",
        if .tried.is_empty() { "nothing (no package root given: `--package-path DIR` for `elude inspect` and `elude self-pairs`, `[robot] package_path = [\"DIR\"]` in a scenario, `Robot.from_urdf(..., package_path=...)` in Python)".to_string() }
        else { .tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ") },
        if .uri.starts_with("package://") { "; package:// URIs resolve to <package root>/NAME/rest for each package root" } else { "" }
    )]
    MeshNotFound {
        /// The filename as written in the URDF.
        uri: String,
        /// The link whose `<collision>` names it.
        link: String,
        /// Every path tried, in order.
        tried: Vec<PathBuf>,
    },
    /// A file could not be read. The message includes the operating system's, so it is not also
    /// given as [`std::error::Error::source`].
    #[error("cannot read {}: {error}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        error: std::io::Error,
    },
}

impl Error {
    /// Wraps the error with the place it happened.
    pub fn within(self, context: impl Into<String>) -> Self {
        Error::Context { context: context.into(), error: Box::new(self) }
    }
}

/// Shorthand for `Result<T, elude::Error>`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// A [`Error::Parameter`] error.
    pub fn parameter(
        name: impl Into<String>,
        value: impl std::fmt::Display,
        valid: impl Into<String>,
    ) -> Self {
        Error::Parameter { name: name.into(), value: value.to_string(), valid: valid.into() }
    }
}

/// Checks that every value is finite.
pub(crate) fn check_finite(name: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::parameter(format!("{name}[{i}]"), values[i], "a finite number")),
    }
}

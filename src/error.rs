//! The one error type of the library.
//!
//! Every message says what was wrong and, where there is a closed set of valid choices, names them.
//! Non-convergence of the solver is **not** an error: it is a [`crate::solver::Status`].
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
    /// An error with the place it happened (`obstacles[0] (circle).shape`).
    #[error("{context}: {cause}")]
    Context {
        /// Where.
        context: String,
        /// What (part of the message, not returned by `source()`).
        cause: Box<Error>,
    },
    /// A file could not be read.
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error (part of the message, not returned by `source()`).
        cause: std::io::Error,
    },
}

impl Error {
    /// Wraps the error with the place it happened.
    pub fn within(self, context: impl Into<String>) -> Self {
        Error::Context { context: context.into(), cause: Box::new(self) }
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

use thiserror::Error;

/// Everything that can go wrong in a theory evaluation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TheoryError {
    /// A parameter outside its physical range; the message names it, its value and the range.
    #[error("{name} = {value} is outside the allowed range {range}")]
    OutOfRange {
        name: &'static str,
        value: f64,
        range: &'static str,
    },
    /// A root finder found no sign change of its function.
    #[error("no root of {equation} bracketed in [{low}, {high}] ({context})")]
    NoBracket {
        equation: &'static str,
        low: f64,
        high: f64,
        context: String,
    },
    /// A root finder did not converge.
    #[error("root of {equation} did not converge ({context})")]
    NoConvergence { equation: &'static str, context: String },
}

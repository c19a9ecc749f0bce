use thiserror::Error;

/// Everything that can go wrong in a theory evaluation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TheoryError {
    /// A parameter outside its physical range; the message names it, its value and the range.
    #[error("{name} = {} is outside the allowed range {range}", number_text(*.value))]
    OutOfRange {
        name: &'static str,
        value: f64,
        range: &'static str,
    },
    /// A root finder found no sign change of its function.
    #[error("no root of {equation} bracketed in [{}, {}] ({context})", number_text(*.low), number_text(*.high))]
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

impl TheoryError {
    /// The allowed range of a parameter out of range ("" for the other errors).
    pub fn allowed(&self) -> &'static str {
        match self {
            TheoryError::OutOfRange { range, .. } => range,
            _ => "",
        }
    }
}

/// The shortest text that reads back as `x`: plain decimals in [1e-5, 1e9) (and 0), exponent
/// form beyond (`1e200`, not two hundred digits), for messages and CSV.
pub fn number_text(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-5..1e9).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_exactly_and_stay_short() {
        for (x, text) in [
            (0.9, "0.9"),
            (2.0, "2"),
            (1e200, "1e200"),
            (-2.5e-7, "-2.5e-7"),
            (123456789.0, "123456789"),
            (1e12, "1e12"),
            (f64::INFINITY, "inf"),
            (0.0, "0"),
        ] {
            assert_eq!(number_text(x), text);
            assert_eq!(number_text(x).parse::<f64>().unwrap(), x);
        }
        let e = TheoryError::OutOfRange {
            name: "omega",
            value: 1e300,
            range: "(0, inf)",
        };
        assert_eq!(e.to_string(), "omega = 1e300 is outside the allowed range (0, inf)");
    }
}

//! Command-line parameter values: one number `0.9`, a list `0.5,1,2`, or an inclusive
//! linear range `start:end:count`. Every value is checked against its physical range
//! while parsing, so that a bad value is a usage error naming the parameter.

use granseg_theory::mechanics_check::{check_positive, check_restitution};

/// Parse a list of values and check each with `check`.
fn parse_with(name: &str, text: &str, check: impl Fn(f64) -> Result<f64, String>) -> Result<Vec<f64>, String> {
    let mut values = Vec::new();
    for item in text.split(',') {
        let item = item.trim();
        if granseg_core::grid::is_range(item) {
            values.extend(parse_range(name, item)?);
        } else {
            values.push(parse_number(name, item)?);
        }
    }
    values.into_iter().map(check).collect()
}

fn parse_number(name: &str, text: &str) -> Result<f64, String> {
    text.parse::<f64>().map_err(|_| {
        format!("{name} = '{text}' is not a number (give a value, a list a,b,c or a range start:end:count)")
    })
}

pub use granseg_core::grid::MOST_VALUES;

/// A parser of a whole-number option in [1, `most`] (`--threads`, `--jobs`): `-1`, `0` or
/// `2.5` are out of range or not whole, said so with the range.
pub fn count_in(most: usize) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync + 'static {
    move |text| match text.trim().parse::<i128>() {
        Ok(n) if (1..=most as i128).contains(&n) => Ok(n as usize),
        Ok(_) => Err(format!("outside the allowed range [1, {most}]")),
        Err(_) => Err(format!("not a whole number (allowed: [1, {most}])")),
    }
}

fn parse_range(name: &str, text: &str) -> Result<Vec<f64>, String> {
    granseg_core::grid::parse_range(text).map_err(|why| format!("{name} range '{text}': {why}"))
}

/// The values one parameter takes on the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct Values(pub Vec<f64>);

impl std::ops::Deref for Values {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.0
    }
}

macro_rules! parser {
    ($fn_name:ident, $name:literal, $check:ident) => {
        #[doc = concat!("Values of `--", $name, "`.")]
        pub fn $fn_name(text: &str) -> Result<Values, String> {
            parse_with($name, text, |v| $check($name, v).map_err(|e| e.to_string())).map(Values)
        }
    };
}

parser!(alpha, "alpha", check_restitution);
parser!(alpha0, "alpha0", check_restitution);
parser!(mu, "mu", check_positive);
parser!(omega, "omega", check_positive);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms() {
        assert_eq!(*alpha("0.9").unwrap(), [0.9]);
        assert_eq!(*mu("0.5,1,2").unwrap(), [0.5, 1.0, 2.0]);
        assert_eq!(*alpha("0.5:1:3").unwrap(), [0.5, 0.75, 1.0]);
        assert_eq!(*alpha("0.5:1:1").unwrap(), [0.5]);
        assert_eq!(*mu("0.5,1:2:2").unwrap(), [0.5, 1.0, 2.0]);
    }

    #[test]
    fn errors_name_parameter_value_and_range() {
        assert_eq!(
            alpha("1.5").unwrap_err(),
            "alpha = 1.5 is outside the allowed range (0, 1]"
        );
        assert!(alpha("0.5:1:0")
            .unwrap_err()
            .contains("count = 0 is outside the allowed range [1, 1000000]"));
        assert!(mu("abc").unwrap_err().starts_with("mu = 'abc' is not a number"));
        assert!(omega("-1").unwrap_err().starts_with("omega = -1 is outside"));
        assert!(mu("1:2").unwrap_err().contains("start:end:count"));
    }
}

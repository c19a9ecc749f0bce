//! Grids of values: linear and logarithmic ranges, and the `start:end:count` text that the
//! command line and sweep files write them as.

/// The most values a `start:end:count` range may hold.
pub const MOST_VALUES: usize = 1_000_000;

/// `count` equally spaced values from `start` to `end` inclusive (just `start` if count = 1).
pub fn linspace(start: f64, end: f64, count: usize) -> Vec<f64> {
    if count == 1 {
        return vec![start];
    }
    (0..count)
        .map(|i| start + (end - start) * i as f64 / (count - 1) as f64)
        .collect()
}

/// `count` log-spaced values from `start` to `end` inclusive (both positive).
pub fn logspace(start: f64, end: f64, count: usize) -> Vec<f64> {
    linspace(start.ln(), end.ln(), count)
        .into_iter()
        .map(f64::exp)
        .collect()
}

/// Whether `text` is written as a range (it holds a ':').
pub fn is_range(text: &str) -> bool {
    text.contains(':')
}

/// The values of a range `start:end:count` (count in [1, `MOST_VALUES`]). The error says
/// what is wrong, to follow "<name> range '<text>': ".
pub fn parse_range(text: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = text.split(':').map(str::trim).collect();
    let [start, end, count] = parts[..] else {
        return Err("a range is written start:end:count".into());
    };
    let number = |part: &str| {
        part.parse::<f64>()
            .map_err(|_| format!("'{part}' is not a number (a range is start:end:count)"))
    };
    let (start, end) = (number(start)?, number(end)?);
    let count: i64 = count
        .parse()
        .map_err(|_| format!("count '{count}' is not a whole number"))?;
    if !(1..=MOST_VALUES as i64).contains(&count) {
        return Err(format!(
            "count = {count} is outside the allowed range [1, {MOST_VALUES}]"
        ));
    }
    Ok(linspace(start, end, count as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_their_errors() {
        assert_eq!(parse_range("0.5:1:3").unwrap(), [0.5, 0.75, 1.0]);
        assert_eq!(parse_range(" 2 : 3 : 1 ").unwrap(), [2.0]);
        assert!(parse_range("1:2").unwrap_err().contains("start:end:count"));
        assert!(parse_range("a:2:3").unwrap_err().starts_with("'a' is not a number"));
        assert!(parse_range("1:2:1.5").unwrap_err().contains("not a whole number"));
        assert_eq!(
            parse_range("1:2:0").unwrap_err(),
            "count = 0 is outside the allowed range [1, 1000000]"
        );
    }

    #[test]
    fn logspace_ends() {
        let v = logspace(0.1, 10.0, 3);
        assert!((v[0] - 0.1).abs() < 1e-15 && (v[1] - 1.0).abs() < 1e-15 && (v[2] - 10.0).abs() < 1e-13);
    }
}

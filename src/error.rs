//! Parameter errors shared by every model.
//!
//! Each model's `Params::validate` reports a bad value through [`ParamError`], which
//! names the key, the value and what is allowed. The scene loader adds the file name.

use thiserror::Error;

/// A parameter that is out of its allowed range or otherwise unusable.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// A value outside its allowed range (NaN is always outside).
    #[error("`{key}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        /// The parameter's key as a user writes it (scene key or CLI flag).
        key: String,
        /// The offending value, formatted.
        value: String,
        /// A description of the allowed values, e.g. `"0 <= e < 1"`.
        allowed: String,
    },
    /// A run that would allocate more memory than [`MEMORY_LIMIT`].
    #[error(
        "{what} would take about {} GiB of memory, above the limit of {} GiB; {fix}",
        short_gib(*.bytes),
        short_gib(MEMORY_LIMIT)
    )]
    TooLarge {
        /// What would hold the memory.
        what: String,
        /// The estimate in bytes.
        bytes: f64,
        /// What to lower.
        fix: String,
    },
    /// A combination of parameters that cannot work together.
    #[error("{0}")]
    Inconsistent(String),
}

/// Largest allocation a run may plan, in bytes (4 GiB): runs estimate what they
/// will hold before allocating it, and refuse above this with the estimate.
pub const MEMORY_LIMIT: f64 = 4.0 * GIB;

const GIB: f64 = (1u64 << 30) as f64;

/// A number as messages show it: plainly when it is of ordinary size (`3.5`,
/// `0.001`, `250000`), in exponent form otherwise (`1e300`, `2.5e-9`), so a huge
/// or tiny value never prints as hundreds of digits.
pub fn short(value: f64) -> String {
    let a = value.abs();
    if value == 0.0 || !value.is_finite() || (1e-4..1e7).contains(&a) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// Checks one scalar parameter: `ok` is the caller's range test. NaN fails whatever
/// `ok` says, so callers may write plain comparisons.
pub fn require(key: &str, value: f64, allowed: &str, ok: bool) -> Result<(), ParamError> {
    if ok && !value.is_nan() {
        Ok(())
    } else {
        Err(ParamError::OutOfRange {
            key: key.to_string(),
            value: short(value),
            allowed: allowed.to_string(),
        })
    }
}

/// Checks `lo <= value <= hi`; `why` (may be empty) follows the range in the
/// message, e.g. `" (an expansion about onset)"`.
pub fn require_within(
    key: &str,
    value: f64,
    lo: f64,
    hi: f64,
    why: &str,
) -> Result<(), ParamError> {
    require(
        key,
        value,
        &format!("{} <= {key} <= {}{why}", short(lo), short(hi)),
        (lo..=hi).contains(&value),
    )
}

/// Checks an integer count against an inclusive range.
pub fn require_count(
    key: &str,
    value: u64,
    min: u64,
    max: u64,
    why: &str,
) -> Result<(), ParamError> {
    if (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(ParamError::OutOfRange {
            key: key.to_string(),
            value: value.to_string(),
            allowed: format!("{min} <= {key} <= {max}{why}"),
        })
    }
}

/// Refuses a run whose planned memory, `bytes` by the caller's estimate, is
/// above [`MEMORY_LIMIT`]; `what` says what holds it (e.g. "the trajectory of
/// 1000000000 cycles") and `fix` what to lower.
pub fn require_memory(what: &str, bytes: f64, fix: &str) -> Result<(), ParamError> {
    if bytes <= MEMORY_LIMIT {
        Ok(())
    } else {
        Err(ParamError::TooLarge {
            what: what.to_string(),
            bytes,
            fix: fix.to_string(),
        })
    }
}

fn short_gib(bytes: f64) -> String {
    let g = bytes / GIB;
    if g < 10.0 {
        format!("{g:.1}")
    } else if g < 1e4 {
        format!("{g:.0}")
    } else {
        format!("{g:.1e}")
    }
}

/// Checks an integer count against an inclusive minimum.
pub fn require_at_least(key: &str, value: u64, min: u64) -> Result<(), ParamError> {
    if value >= min {
        Ok(())
    } else {
        Err(ParamError::OutOfRange {
            key: key.to_string(),
            value: value.to_string(),
            allowed: format!(">= {min}"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_is_never_allowed() {
        let err = require("gamma", f64::NAN, "gamma > 1", true).unwrap_err();
        assert!(err.to_string().contains("`gamma` = NaN"));
    }

    #[test]
    fn huge_and_tiny_values_print_short() {
        let err = require("gamma", 1e300, "gamma <= 100", false).unwrap_err();
        assert!(err.to_string().contains("`gamma` = 1e300 is"), "{err}");
        assert_eq!(short(3.5), "3.5");
        assert_eq!(short(2.5e-9), "2.5e-9");
        assert_eq!(short(-1e308), "-1e308");
        let err = require_within("gamma", 1e9, 0.0, 100.0, "").unwrap_err();
        assert!(err.to_string().contains("0 <= gamma <= 100"), "{err}");
        let err = require_memory("the trajectory", 24.0 * GIB, "draw fewer cycles").unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("about 24 GiB") && text.contains("limit of 4.0 GiB"),
            "{text}"
        );
        assert!(require_memory("a table", 1e6, "").is_ok());
        assert!(require_count("cycles", 0, 1, 10, "").is_err());
    }

    #[test]
    fn message_names_key_value_and_range() {
        let err = require("restitution", 1.5, "0 <= e < 1", 1.5 < 1.0).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("restitution") && text.contains("1.5") && text.contains("0 <= e < 1")
        );
        assert!(require_at_least("steps", 1, 2).is_err());
        assert!(require_at_least("steps", 2, 2).is_ok());
    }
}

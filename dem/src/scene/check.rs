//! The range checks every spec's `validate` uses; each error names the key.

use crate::error::{invalid, Result};

/// `v` finite and > 0.
pub(crate) fn positive(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "a finite number > 0"))
    }
}

/// `v` finite and >= 0.
pub(crate) fn non_negative(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "a finite number >= 0"))
    }
}

/// `lo <= v <= hi`, finite; `allowed` says the range in words.
pub(crate) fn in_range(key: &str, v: f64, lo: f64, hi: f64, allowed: &str) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(invalid(key, v, allowed))
    }
}

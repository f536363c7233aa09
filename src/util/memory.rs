//! The memory a request needs against what the machine has, so that a mesh too large for the
//! machine is an error status with the numbers, not an aborted process.

#[cfg(doc)]
use crate::util::error::ErrorKind;
use crate::util::error::{Error, Result};

/// Bytes the system can still give, from `MemAvailable` of `/proc/meminfo` (Linux); `None`
/// where that is not known (the checks then pass).
pub fn available_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// `bytes` in GB with two decimals, for messages.
pub fn gigabytes(bytes: f64) -> String {
    format!("{:.2} GB", bytes / 1e9)
}

/// `Ok` if `bytes` fit in `available` (bytes, `None`: unknown), else a size error ([`ErrorKind::Size`]) saying
/// that `what` needs about that much and what the machine has, with `fix`.
pub fn check_fits(what: &str, bytes: f64, available: Option<u64>, fix: &str) -> Result<()> {
    match available {
        Some(have) if bytes > have as f64 => Err(Error::size(format!(
            "{what} needs about {} but this machine has {} available: {fix}",
            gigabytes(bytes),
            gigabytes(have as f64)
        ))),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_beyond_the_available_memory_is_a_size_error_with_the_numbers() {
        let e = check_fits(
            "locating 2e9 cells",
            4.0e11,
            Some(8_000_000_000),
            "use fewer",
        )
        .unwrap_err();
        assert_eq!(e.kind(), crate::util::error::ErrorKind::Size);
        assert_eq!(
            e.to_string(),
            "locating 2e9 cells needs about 400.00 GB but this machine has 8.00 GB available: use fewer"
        );
        assert!(check_fits("small", 1e3, Some(8_000_000_000), "").is_ok());
        assert!(check_fits("unknown", 1e30, None, "").is_ok());
        // This machine (Linux) reports what it has.
        assert!(available_bytes().is_some_and(|b| b > 0));
    }
}

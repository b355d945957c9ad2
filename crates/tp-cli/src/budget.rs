//! `--max-memory`: the memory budget of a command, and its default (three
//! quarters of the machine's memory, or of its container's limit).

use anyhow::{bail, Result};
use clap::Args;
use tp_field::exec::{Exec, MemoryExceeded};
use tp_field::memory::{format_size, machine_bytes, parse_size, BadSize};

/// The memory option of every command that may grow large.
#[derive(Args, Clone, Copy, Debug, Default)]
pub struct MemoryArgs {
    /// Stop with an error, before the process grows past it, instead of
    /// using more memory than SIZE (bytes, or K, M, G, T in powers of 1024,
    /// such as 500M or 1.5G; `none` for no budget). Default: three quarters
    /// of the machine's memory (or of its container's limit).
    #[arg(long, value_name = "SIZE", value_parser = parse_budget)]
    pub max_memory: Option<Budget>,
}

/// A `--max-memory` value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Budget {
    /// At most this many bytes.
    Bytes(u64),
    /// `none`.
    Unlimited,
}

fn parse_budget(s: &str) -> Result<Budget, BadSize> {
    if s.trim().eq_ignore_ascii_case("none") {
        return Ok(Budget::Unlimited);
    }
    parse_size(s).map(Budget::Bytes)
}

impl MemoryArgs {
    /// The budget in bytes, `None` for none (or when the machine's memory
    /// is unknown and none was given).
    #[must_use]
    pub fn bytes(&self) -> Option<u64> {
        match self.max_memory {
            Some(Budget::Bytes(b)) => Some(b),
            Some(Budget::Unlimited) => None,
            None => machine_bytes().map(|m| m / 4 * 3),
        }
    }

    /// `exec` with this budget.
    #[must_use]
    pub fn apply(&self, exec: Exec) -> Exec {
        match self.bytes() {
            Some(b) => exec.with_memory_budget(b),
            None => exec,
        }
    }
}

/// The error for a job that went past its budget.
pub fn exceeded(what: &str, m: MemoryExceeded) -> anyhow::Error {
    anyhow::anyhow!("{what}: {m}; raise --max-memory (or --eps, or lower --max-depth)")
}

/// Refuses to allocate `bytes` for `what` when the budget of `exec` would
/// be passed.
pub fn check(exec: &Exec, what: &str, bytes: u64) -> Result<()> {
    if let Err(m) = exec.check_memory(bytes) {
        bail!(
            "{what}: needs about {} more, which would pass the memory budget of {}; raise --max-memory or lower the resolution",
            format_size(bytes),
            format_size(m.budget)
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budgets_parse() {
        assert_eq!(parse_budget("None"), Ok(Budget::Unlimited));
        assert_eq!(parse_budget("2G"), Ok(Budget::Bytes(2 << 30)));
        assert!(parse_budget("much").is_err());
        let given = MemoryArgs {
            max_memory: Some(Budget::Bytes(123)),
        };
        assert_eq!(given.bytes(), Some(123));
        let none = MemoryArgs {
            max_memory: Some(Budget::Unlimited),
        };
        assert_eq!(none.bytes(), None);
        if let Some(m) = machine_bytes() {
            assert_eq!(MemoryArgs::default().bytes(), Some(m / 4 * 3));
        }
    }
}

//! Numbers as tp prints them to people: seven significant digits at any
//! scale, so a part at 1e-9 does not read `0.000000` and one at 1e308 does
//! not print three hundred digits.

use std::fmt;

/// `x` with seven significant digits: positional for magnitudes from 1e-4
/// to below 1e7, scientific otherwise; zero and non-finite values as Rust
/// prints them.
///
/// ```
/// use tp_mesh::Sig;
///
/// assert_eq!(Sig(-1.0).to_string(), "-1.000000");
/// assert_eq!(Sig(0.0123).to_string(), "0.01230000");
/// assert_eq!(Sig(2.5e-9).to_string(), "2.500000e-9");
/// assert_eq!(Sig(1e308).to_string(), "1.000000e308");
/// assert_eq!(Sig(1234.5).to_string(), "1234.500");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sig(pub f64);

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() {
            return write!(f, "{x}");
        }
        let e = x.abs().log10().floor() as i32;
        if (-4..7).contains(&e) {
            let decimals = (6 - e).max(0) as usize;
            write!(f, "{x:.decimals$}")
        } else {
            write!(f, "{x:.6e}")
        }
    }
}

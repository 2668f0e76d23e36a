//! The interpolation cycle as an integer number of nanoseconds, so that setpoint k is at exactly
//! t = k·Δt: computed from the index, never accumulated, and printed without rounding noise.

use std::fmt;

/// Nanoseconds per second.
const NS_PER_S: u64 = 1_000_000_000;
/// The shortest cycle accepted [ns] (10 µs): below this a run would emit absurd volumes.
pub const MIN_CYCLE_NS: u64 = 10_000;
/// The longest cycle accepted [ns] (1 s).
pub const MAX_CYCLE_NS: u64 = NS_PER_S;

/// A validated interpolation cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cycle {
    ns: u64,
}

/// Why a cycle text was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CycleError {
    /// Not a decimal number of seconds.
    #[error("cycle `{0}` is not a number of seconds (write it like 0.004)")]
    NotANumber(String),
    /// Finer than 1 ns.
    #[error("cycle `{0}` is not a whole number of nanoseconds")]
    Fractional(String),
    /// Outside [MIN, MAX].
    #[error("cycle `{0}` s is outside the accepted range 0.00001 … 1 s")]
    OutOfRange(String),
}

impl Cycle {
    /// Parses a decimal number of seconds such as `0.004` exactly (no float rounding).
    pub fn parse(text: &str) -> Result<Cycle, CycleError> {
        let t = text.trim();
        let (int, frac) = t.split_once('.').unwrap_or((t, ""));
        let digits_ok = |s: &str| s.bytes().all(|b| b.is_ascii_digit());
        if (int.is_empty() && frac.is_empty()) || !digits_ok(int) || !digits_ok(frac) {
            return Err(CycleError::NotANumber(text.to_string()));
        }
        let frac_trim = frac.trim_end_matches('0');
        if frac_trim.len() > 9 {
            return Err(CycleError::Fractional(text.to_string()));
        }
        let int_v: u64 = if int.is_empty() {
            0
        } else {
            int.parse()
                .map_err(|_| CycleError::OutOfRange(text.to_string()))?
        };
        let mut frac_v: u64 = 0;
        for i in 0..9 {
            let d = frac_trim
                .as_bytes()
                .get(i)
                .map_or(0, |b| u64::from(b - b'0'));
            frac_v = frac_v * 10 + d;
        }
        let ns = int_v
            .checked_mul(NS_PER_S)
            .and_then(|x| x.checked_add(frac_v))
            .ok_or_else(|| CycleError::OutOfRange(text.to_string()))?;
        Self::from_ns(ns).ok_or_else(|| CycleError::OutOfRange(text.to_string()))
    }

    /// A cycle of `ns` nanoseconds, if inside the accepted range.
    pub fn from_ns(ns: u64) -> Option<Cycle> {
        (MIN_CYCLE_NS..=MAX_CYCLE_NS)
            .contains(&ns)
            .then_some(Cycle { ns })
    }

    /// The cycle [ns].
    pub fn ns(self) -> u64 {
        self.ns
    }

    /// The cycle [s].
    pub fn seconds(self) -> f64 {
        self.ns as f64 / NS_PER_S as f64
    }

    /// Time of setpoint `k` [s], computed from the index.
    pub fn time(self, k: u64) -> f64 {
        (k as f64 * self.ns as f64) / NS_PER_S as f64
    }

    /// The first index whose time is at or after `t` [s] (with a 1 ns tolerance, so a
    /// duration that is a whole number of cycles up to rounding does not gain a cycle).
    pub fn first_index_at_or_after(self, t: f64) -> u64 {
        let ns = t * NS_PER_S as f64;
        ((ns - 1.0) / self.ns as f64).ceil().max(0.0) as u64
    }

    /// Decimal text of setpoint k's time, exact: `k·Δt` in seconds with no trailing zeros.
    pub fn time_text(self, k: u64) -> TimeText {
        TimeText(u128::from(k) * u128::from(self.ns))
    }
}

/// An exact time in nanoseconds, displayed as decimal seconds.
#[derive(Debug, Clone, Copy)]
pub struct TimeText(u128);

impl TimeText {
    /// Appends the text (as [`fmt::Display`] writes it) to a byte buffer.
    pub fn push_to(self, out: &mut Vec<u8>) {
        // k·Δt / 1 s fits in u64 (k is a u64 and Δt ≤ 1 s); the split is done in u64 whenever
        // the product itself fits, which avoids the slower u128 division.
        let (s, frac) = match u64::try_from(self.0) {
            Ok(t) => (t / NS_PER_S, t % NS_PER_S),
            Err(_) => {
                let ns = u128::from(NS_PER_S);
                ((self.0 / ns) as u64, (self.0 % ns) as u64)
            }
        };
        crate::num::push_u64_bytes(out, s);
        if frac == 0 {
            return;
        }
        let mut digits = [b'0'; 10];
        digits[0] = b'.';
        let mut rest = frac;
        for d in digits[1..].iter_mut().rev() {
            *d = b'0' + (rest % 10) as u8;
            rest /= 10;
        }
        let zeros = decimal_trailing_zeros(frac);
        out.extend_from_slice(&digits[..10 - zeros]);
    }
}

/// Trailing decimal zeros of a non-zero number below 10⁹ (at most 8).
fn decimal_trailing_zeros(mut n: u64) -> usize {
    let mut z = 0;
    while n % 10 == 0 && z < 9 {
        n /= 10;
        z += 1;
    }
    z
}

impl fmt::Display for TimeText {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut out = Vec::with_capacity(32);
        self.push_to(&mut out);
        // Only ASCII digits and a point were written.
        f.write_str(std::str::from_utf8(&out).map_err(|_| fmt::Error)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_exactly() {
        assert_eq!(Cycle::parse("0.004").unwrap().ns(), 4_000_000);
        assert_eq!(Cycle::parse(".012").unwrap().ns(), 12_000_000);
        assert_eq!(Cycle::parse("1").unwrap().ns(), 1_000_000_000);
        assert!(matches!(Cycle::parse("0"), Err(CycleError::OutOfRange(_))));
        assert!(matches!(Cycle::parse("2"), Err(CycleError::OutOfRange(_))));
        assert!(matches!(
            Cycle::parse("-0.004"),
            Err(CycleError::NotANumber(_))
        ));
        assert!(matches!(
            Cycle::parse("0.0040000001"),
            Err(CycleError::Fractional(_))
        ));
        assert!(matches!(
            Cycle::parse("abc"),
            Err(CycleError::NotANumber(_))
        ));
        assert!(matches!(Cycle::parse("."), Err(CycleError::NotANumber(_))));
    }

    #[test]
    fn time_text_is_exact() {
        let c = Cycle::parse("0.004").unwrap();
        assert_eq!(c.time_text(0).to_string(), "0");
        assert_eq!(c.time_text(3).to_string(), "0.012");
        assert_eq!(c.time_text(250).to_string(), "1");
        assert_eq!(c.time_text(1_000_001).to_string(), "4000.004");
        let fine = Cycle::parse("0.000123457").unwrap();
        assert_eq!(fine.time_text(1).to_string(), "0.000123457");
        assert_eq!(fine.time_text(10).to_string(), "0.00123457");
        // Past u64 nanoseconds: the u128 path.
        let slow = Cycle::parse("1").unwrap();
        assert_eq!(slow.time_text(u64::MAX).to_string(), u64::MAX.to_string());
        let odd = Cycle::parse("0.999999999").unwrap();
        let want = u128::from(u64::MAX) * 999_999_999;
        let (s, f) = (want / 1_000_000_000, want % 1_000_000_000);
        let frac = format!("{f:09}");
        assert_eq!(
            odd.time_text(u64::MAX).to_string(),
            format!("{s}.{}", frac.trim_end_matches('0'))
        );
    }

    #[test]
    fn first_index_covers_the_end() {
        let c = Cycle::parse("0.004").unwrap();
        assert_eq!(c.first_index_at_or_after(0.0), 0);
        assert_eq!(c.first_index_at_or_after(0.012), 3);
        assert_eq!(c.first_index_at_or_after(0.012 + 1e-6), 4);
        assert_eq!(c.first_index_at_or_after(0.0119), 3);
    }
}

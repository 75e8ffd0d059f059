//! The parameter vocabulary: one table gives every model-file key, its section, unit, default,
//! allowed range and meaning. The command line (`--set NAME=VALUE`), the FMU variables and the
//! JSON output all use these names unchanged.

/// What kind of value a parameter holds in the model file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A real number.
    Real,
    /// A whole number (stored as f64, validated integral).
    Integer,
    /// `true` / `false` (stored as 1.0 / 0.0).
    Bool,
}

/// Allowed range of a parameter: `lo` and `hi` with open or closed ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub lo: f64,
    pub lo_open: bool,
    pub hi: f64,
    pub hi_open: bool,
}

impl Range {
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Range {
            lo,
            lo_open: false,
            hi,
            hi_open: false,
        }
    }
    pub const fn positive() -> Self {
        Range {
            lo: 0.0,
            lo_open: true,
            hi: f64::INFINITY,
            hi_open: true,
        }
    }
    pub const fn non_negative() -> Self {
        Range {
            lo: 0.0,
            lo_open: false,
            hi: f64::INFINITY,
            hi_open: true,
        }
    }
    pub const fn right_open(lo: f64, hi: f64) -> Self {
        Range {
            lo,
            lo_open: false,
            hi,
            hi_open: true,
        }
    }
    pub const fn open(lo: f64, hi: f64) -> Self {
        Range {
            lo,
            lo_open: true,
            hi,
            hi_open: true,
        }
    }

    /// True when `v` is finite and inside the range.
    pub fn contains(&self, v: f64) -> bool {
        if !v.is_finite() {
            return false;
        }
        let above = if self.lo_open { v > self.lo } else { v >= self.lo };
        let below = if self.hi_open { v < self.hi } else { v <= self.hi };
        above && below
    }

    /// Human-readable description, e.g. `0 <= value < 0.5`.
    pub fn describe(&self) -> String {
        let lo = if self.lo_open { "<" } else { "<=" };
        let hi = if self.hi_open { "<" } else { "<=" };
        if self.hi.is_infinite() {
            let op = if self.lo_open { ">" } else { ">=" };
            format!("a finite number {op} {}", self.lo)
        } else {
            format!("a finite number with {} {lo} value {hi} {}", self.lo, self.hi)
        }
    }
}

/// One entry of the vocabulary.
#[derive(Clone, Copy, Debug)]
pub struct ParamSpec {
    pub name: &'static str,
    pub section: &'static str,
    pub kind: Kind,
    pub default: f64,
    pub unit: &'static str,
    pub range: Range,
    pub doc: &'static str,
}

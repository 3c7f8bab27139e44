//! The language's values and where they are in a text: spans, the three types, a value of one,
//! and how a boolean is held in a machine slot.

use std::fmt;

/// A half-open byte range `start..end` into the source text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Span {
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Span {
        Span {
            start: start as u32,
            end: end as u32,
        }
    }
    /// The smallest span that covers both.
    pub fn to(self, other: Span) -> Span {
        Span {
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }
    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// The three value types of the language.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Type {
    Real,
    Vec2,
    Bool,
}

impl fmt::Display for Type {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Type::Real => "real",
            Type::Vec2 => "vec2",
            Type::Bool => "bool",
        })
    }
}

/// A value of one of the three types; in JSON a number, `[x, y]` or `true`/`false`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum Value {
    Real(f64),
    Vec2([f64; 2]),
    Bool(bool),
}

impl Value {
    pub fn ty(&self) -> Type {
        match self {
            Value::Real(_) => Type::Real,
            Value::Vec2(_) => Type::Vec2,
            Value::Bool(_) => Type::Bool,
        }
    }

    /// The value as the machine holds it: one slot (a boolean is 0 or 1), or two for a vec2.
    pub fn slots(&self) -> ([f64; 2], usize) {
        match *self {
            Value::Real(x) => ([x, 0.0], 1),
            Value::Bool(b) => ([boolean(b), 0.0], 1),
            Value::Vec2(v) => (v, 2),
        }
    }

    /// The value of type `ty` in the machine's slots.
    pub fn from_slots(ty: Type, s: [f64; 2]) -> Value {
        match ty {
            Type::Real => Value::Real(s[0]),
            Type::Bool => Value::Bool(truth(s[0])),
            Type::Vec2 => Value::Vec2(s),
        }
    }
}

/// A boolean slot's truth: 0 is false, anything else (NaN included) true. Comparisons write only
/// 0 and 1, and a NaN never reaches a boolean slot (it traps at the comparison).
#[inline(always)]
pub fn truth(x: f64) -> bool {
    x != 0.0
}

/// A boolean as a slot value.
#[inline(always)]
pub fn boolean(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

//! The run options a caller sets by name: `hexa run`'s flags, a scenario's `[detectors]` table,
//! a study file's. One row each: the key (`max_jumps`), what it takes, and the field of
//! [`Options`] it sets. Defaults are [`Options::default`]'s and ranges [`Options::check`]'s: a
//! value read here is only of the right kind.

use super::{DetectorAction, OptionField, Options};

/// What the chattering detector does: a detector's action, or slide (Filippov) where a switch
/// reaches a surface both flows push into ([`super::ChatterOptions::slide`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChatterMode {
    Warn,
    Stop,
    Slide,
}

/// An option a run sets by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Key {
    MaxJumps,
    EventTol,
    OnChatter,
    ChatterCount,
    ChatterWindow,
    OnZeno,
    OnStall,
    StallWindow,
    StallSwitches,
    StallTol,
}

/// An option and its value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Named {
    MaxJumps(u32),
    /// s.
    EventTol(f64),
    OnChatter(ChatterMode),
    ChatterCount(u32),
    /// s; `None`: the run's step `dt` (the default, which no place can give).
    ChatterWindow(Option<f64>),
    OnZeno(DetectorAction),
    OnStall(DetectorAction),
    /// s.
    StallWindow(f64),
    StallSwitches(u32),
    /// Relative to a value's magnitude (absolute below 1).
    StallTol(f64),
}

/// A value as a text format gives it (a TOML value, say), for [`Key::read`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Raw<'a> {
    Integer(i64),
    Float(f64),
    String(&'a str),
    /// Another kind of value: its kind in words (`a boolean`).
    Other(&'static str),
}

/// A value of the wrong kind for its key: what the key takes, in words (`a whole number`), and
/// what it was given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("must be {expected}, not {found}")]
pub struct KindError {
    pub expected: &'static str,
    pub found: String,
}

const WARN_STOP: &[&str] = &["warn", "stop"];
const WARN_STOP_SLIDE: &[&str] = &["warn", "stop", "slide"];

impl Key {
    pub const ALL: [Key; 10] = [
        Key::MaxJumps,
        Key::EventTol,
        Key::OnChatter,
        Key::ChatterCount,
        Key::ChatterWindow,
        Key::OnZeno,
        Key::OnStall,
        Key::StallWindow,
        Key::StallSwitches,
        Key::StallTol,
    ];

    /// The key in a file (`max_jumps`); with dashes, the command line's flag.
    pub fn name(self) -> &'static str {
        match self {
            Key::MaxJumps => "max_jumps",
            Key::EventTol => "event_tol",
            Key::OnChatter => "on_chatter",
            Key::ChatterCount => "chatter_count",
            Key::ChatterWindow => "chatter_window",
            Key::OnZeno => "on_zeno",
            Key::OnStall => "on_stall",
            Key::StallWindow => "stall_window",
            Key::StallSwitches => "stall_switches",
            Key::StallTol => "stall_tol",
        }
    }

    /// The command line's flag: `--max-jumps`.
    pub fn flag(self) -> String {
        format!("--{}", self.name().replace('_', "-"))
    }

    pub fn from_name(name: &str) -> Option<Key> {
        Key::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The field [`Options::check`] names when this option is out of its range (the actions
    /// have no range).
    pub fn field(self) -> Option<OptionField> {
        Some(match self {
            Key::MaxJumps => OptionField::MaxJumps,
            Key::EventTol => OptionField::EventTol,
            Key::ChatterCount => OptionField::ChatterCount,
            Key::ChatterWindow => OptionField::ChatterWindow,
            Key::StallWindow => OptionField::StallWindow,
            Key::StallSwitches => OptionField::StallSwitches,
            Key::StallTol => OptionField::StallTol,
            Key::OnChatter | Key::OnZeno | Key::OnStall => return None,
        })
    }

    /// The key whose range [`Options::check`] found `field` out of, if a caller can set it.
    pub fn of_field(field: OptionField) -> Option<Key> {
        Key::ALL.into_iter().find(|k| k.field() == Some(field))
    }

    /// What the key takes, in words.
    pub fn expected(self) -> &'static str {
        match self {
            Key::MaxJumps | Key::ChatterCount | Key::StallSwitches => "a whole number",
            Key::EventTol | Key::ChatterWindow | Key::StallWindow => "a number of seconds",
            Key::StallTol => "a number",
            Key::OnChatter => "\"warn\", \"stop\" or \"slide\"",
            Key::OnZeno | Key::OnStall => "\"warn\" or \"stop\"",
        }
    }

    /// The key's value as `options` have it.
    pub fn of(self, options: &Options) -> Named {
        let (c, s) = (&options.chatter, &options.stall);
        match self {
            Key::MaxJumps => Named::MaxJumps(options.max_jumps),
            Key::EventTol => Named::EventTol(options.event_tol_s),
            Key::OnChatter => Named::OnChatter(match (c.slide, c.action) {
                (true, _) => ChatterMode::Slide,
                (false, DetectorAction::Warn) => ChatterMode::Warn,
                (false, DetectorAction::Stop) => ChatterMode::Stop,
            }),
            Key::ChatterCount => Named::ChatterCount(c.count),
            Key::ChatterWindow => Named::ChatterWindow(c.window_s),
            Key::OnZeno => Named::OnZeno(options.zeno.action),
            Key::OnStall => Named::OnStall(s.action),
            Key::StallWindow => Named::StallWindow(s.window_s),
            Key::StallSwitches => Named::StallSwitches(s.switches),
            Key::StallTol => Named::StallTol(s.tol),
        }
    }

    /// Reads the key's value: of its kind, in no range yet ([`Options::check`] has them).
    pub fn read(self, raw: Raw<'_>) -> Result<Named, KindError> {
        let wrong = || KindError {
            expected: self.expected(),
            found: match raw {
                Raw::Integer(i) => i.to_string(),
                Raw::Float(x) => super::fmt_real(x),
                Raw::String(s) => format!("{s:?}"),
                Raw::Other(kind) => kind.to_string(),
            },
        };
        let whole = || match raw {
            Raw::Integer(i) => u32::try_from(i).map_err(|_| wrong()),
            _ => Err(wrong()),
        };
        let number = || match raw {
            Raw::Integer(i) => Ok(i as f64),
            Raw::Float(x) => Ok(x),
            _ => Err(wrong()),
        };
        let choice = |names: &[&str]| match raw {
            Raw::String(s) => names.iter().position(|n| *n == s).ok_or_else(wrong),
            _ => Err(wrong()),
        };
        let action = |i: usize| [DetectorAction::Warn, DetectorAction::Stop][i];
        Ok(match self {
            Key::MaxJumps => Named::MaxJumps(whole()?),
            Key::EventTol => Named::EventTol(number()?),
            Key::OnChatter => Named::OnChatter(
                [ChatterMode::Warn, ChatterMode::Stop, ChatterMode::Slide]
                    [choice(WARN_STOP_SLIDE)?],
            ),
            Key::ChatterCount => Named::ChatterCount(whole()?),
            Key::ChatterWindow => Named::ChatterWindow(Some(number()?)),
            Key::OnZeno => Named::OnZeno(action(choice(WARN_STOP)?)),
            Key::OnStall => Named::OnStall(action(choice(WARN_STOP)?)),
            Key::StallWindow => Named::StallWindow(number()?),
            Key::StallSwitches => Named::StallSwitches(whole()?),
            Key::StallTol => Named::StallTol(number()?),
        })
    }
}

impl ChatterMode {
    pub fn name(self) -> &'static str {
        WARN_STOP_SLIDE[self as usize]
    }
}

/// `warn` or `stop`.
pub fn action_name(a: DetectorAction) -> &'static str {
    match a {
        DetectorAction::Warn => "warn",
        DetectorAction::Stop => "stop",
    }
}

impl Named {
    pub fn key(self) -> Key {
        match self {
            Named::MaxJumps(_) => Key::MaxJumps,
            Named::EventTol(_) => Key::EventTol,
            Named::OnChatter(_) => Key::OnChatter,
            Named::ChatterCount(_) => Key::ChatterCount,
            Named::ChatterWindow(_) => Key::ChatterWindow,
            Named::OnZeno(_) => Key::OnZeno,
            Named::OnStall(_) => Key::OnStall,
            Named::StallWindow(_) => Key::StallWindow,
            Named::StallSwitches(_) => Key::StallSwitches,
            Named::StallTol(_) => Key::StallTol,
        }
    }

    /// Sets the option in `options`.
    pub fn apply(self, options: &mut Options) {
        let (c, s) = (&mut options.chatter, &mut options.stall);
        match self {
            Named::MaxJumps(n) => options.max_jumps = n,
            Named::EventTol(t) => options.event_tol_s = t,
            Named::OnChatter(m) => {
                (c.action, c.slide) = match m {
                    ChatterMode::Warn => (DetectorAction::Warn, false),
                    ChatterMode::Stop => (DetectorAction::Stop, false),
                    ChatterMode::Slide => (DetectorAction::Stop, true),
                }
            }
            Named::ChatterCount(n) => c.count = n,
            Named::ChatterWindow(w) => c.window_s = w,
            Named::OnZeno(a) => options.zeno.action = a,
            Named::OnStall(a) => s.action = a,
            Named::StallWindow(w) => s.window_s = w,
            Named::StallSwitches(n) => s.switches = n,
            Named::StallTol(t) => s.tol = t,
        }
    }

    /// The value as a file writes it; `None` for the chattering window's default (the step,
    /// which no file gives).
    pub fn plain(self) -> Option<Plain> {
        Some(match self {
            Named::MaxJumps(n) | Named::ChatterCount(n) | Named::StallSwitches(n) => {
                Plain::Whole(n)
            }
            Named::EventTol(x) | Named::StallWindow(x) | Named::StallTol(x) => Plain::Number(x),
            Named::ChatterWindow(w) => Plain::Number(w?),
            Named::OnChatter(m) => Plain::Name(m.name()),
            Named::OnZeno(a) | Named::OnStall(a) => Plain::Name(action_name(a)),
        })
    }
}

/// A value as a file writes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Plain {
    Whole(u32),
    Number(f64),
    Name(&'static str),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_reads_back_what_it_sets_and_its_default_is_the_options_default() {
        for key in Key::ALL {
            assert_eq!(Key::from_name(key.name()), Some(key));
            assert_eq!(key.of(&Options::default()).key(), key);
            if let Some(field) = key.field() {
                assert_eq!(field.name(), key.name());
                assert_eq!(Key::of_field(field), Some(key));
            }
        }
        let given = [
            Named::MaxJumps(7),
            Named::EventTol(1e-6),
            Named::OnChatter(ChatterMode::Slide),
            Named::ChatterCount(3),
            Named::ChatterWindow(Some(0.5)),
            Named::OnZeno(DetectorAction::Warn),
            Named::OnStall(DetectorAction::Warn),
            Named::StallWindow(2.0),
            Named::StallSwitches(4),
            Named::StallTol(0.25),
        ];
        let mut options = Options::default();
        for n in given {
            assert_ne!(n.key().of(&options), n, "{n:?} is not the default");
            n.apply(&mut options);
            assert_eq!(n.key().of(&options), n);
        }
        assert!(options.chatter.slide && options.chatter.action == DetectorAction::Stop);
    }

    #[test]
    fn a_value_of_the_wrong_kind_says_what_the_key_takes() {
        assert_eq!(Key::MaxJumps.read(Raw::Integer(3)), Ok(Named::MaxJumps(3)));
        assert_eq!(
            Key::EventTol.read(Raw::Integer(1)),
            Ok(Named::EventTol(1.0))
        );
        assert_eq!(
            Key::OnChatter.read(Raw::String("slide")),
            Ok(Named::OnChatter(ChatterMode::Slide))
        );
        let e = Key::MaxJumps.read(Raw::Integer(-1)).unwrap_err();
        assert_eq!(e.to_string(), "must be a whole number, not -1");
        let e = Key::MaxJumps.read(Raw::Float(2.5)).unwrap_err();
        assert_eq!(e.to_string(), "must be a whole number, not 2.5");
        let e = Key::OnZeno.read(Raw::String("slide")).unwrap_err();
        assert_eq!(e.to_string(), "must be \"warn\" or \"stop\", not \"slide\"");
        let e = Key::StallTol.read(Raw::Other("a boolean")).unwrap_err();
        assert_eq!(e.to_string(), "must be a number, not a boolean");
    }

    #[test]
    fn values_are_written_as_they_are_read() {
        for key in Key::ALL {
            let Some(plain) = key.of(&Options::default()).plain() else {
                assert_eq!(
                    key,
                    Key::ChatterWindow,
                    "only the window's default is no value"
                );
                continue;
            };
            let raw = match plain {
                Plain::Whole(n) => Raw::Integer(n.into()),
                Plain::Number(x) => Raw::Float(x),
                Plain::Name(s) => Raw::String(s),
            };
            assert_eq!(key.read(raw), Ok(key.of(&Options::default())), "{key:?}");
        }
    }
}

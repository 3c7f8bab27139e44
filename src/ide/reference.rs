//! What the language reference says of a port, a built-in function and a built-in name, for
//! hover: read from `docs/language.md` itself (its "Ports" and "Built-in functions" tables and its
//! "Built-in names" list, embedded at compile time), so that the editor shows the one definition
//! and cannot drift from it. Unit tests hold every port, function and name to a row.

use hexa_core::ops::Func;
use hexa_core::sema::model::Port;

/// The language reference, as the repository has it.
const LANGUAGE_MD: &str = include_str!("../../docs/language.md");

/// The lines of the section that starts with the heading `heading`, to the next heading of the
/// same or a higher level.
fn section(heading: &str) -> impl Iterator<Item = &'static str> {
    let level = heading.chars().take_while(|c| *c == '#').count();
    let mut lines = LANGUAGE_MD.lines();
    let found = lines.by_ref().any(|l| l.trim_end() == heading);
    lines.take_while(move |l| {
        let hashes = l.chars().take_while(|c| *c == '#').count();
        found && !(hashes > 0 && hashes <= level && l[hashes..].starts_with(' '))
    })
}

/// The cells of a table row (`| a | b |`), trimmed, with `\|` read as `|`.
fn cells(row: &str) -> Vec<String> {
    let inner = row.trim().trim_start_matches('|');
    let mut out = vec![String::new()];
    let mut chars = inner.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                out.last_mut().unwrap().push('|');
                chars.next();
            }
            '|' => out.push(String::new()),
            c => out.last_mut().unwrap().push(c),
        }
    }
    if out.last().is_some_and(|c| c.trim().is_empty()) {
        out.pop();
    }
    out.into_iter().map(|c| c.trim().to_string()).collect()
}

/// The code spans of a cell: "`exp(x)`, `ln(x)`" gives `exp(x)` and `ln(x)`.
fn code_spans(cell: &str) -> impl Iterator<Item = &str> {
    cell.split('`').skip(1).step_by(2)
}

/// A port's row of the "Ports" table: type, direction, unit and frame, meaning.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PortDoc {
    pub ty: String,
    pub direction: String,
    pub unit: String,
    pub meaning: String,
}

/// What `docs/language.md` says of `port`.
pub fn port(port: Port) -> Option<PortDoc> {
    section("## Ports").find_map(|line| {
        let c = cells(line);
        let named = c
            .first()
            .is_some_and(|n| *n == format!("`{}`", port.name()));
        (named && c.len() == 5).then(|| PortDoc {
            ty: c[1].clone(),
            direction: c[2].clone(),
            unit: c[3].clone(),
            meaning: c[4].clone(),
        })
    })
}

/// A built-in function's row of the "Built-in functions" table: how it is written (`atan2(y,
/// x)`), its argument types and result as the table gives them (with units), its meaning.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FuncDoc {
    pub written: String,
    pub arguments: String,
    pub result: String,
    pub meaning: String,
}

/// What `docs/language.md` says of `func`.
pub fn function(func: Func) -> Option<FuncDoc> {
    section("### Built-in functions").find_map(|line| {
        let c = cells(line);
        if c.len() != 4 {
            return None;
        }
        let written = code_spans(&c[0])
            .find(|w| w.split('(').next() == Some(func.name()) && w.contains('('))?;
        Some(FuncDoc {
            written: written.to_string(),
            arguments: c[1].clone(),
            result: c[2].clone(),
            meaning: c[3].clone(),
        })
    })
}

/// What `docs/language.md` says of a built-in name (`t`, `dwell`, `pi`, `entry`): its item of
/// the "Built-in names" list (`- `t`: …`, `- `entry(EXPR)`: …`), continuation lines joined.
pub fn builtin_name(name: &str) -> Option<String> {
    let (plain, call) = (format!("- `{name}`"), format!("- `{name}("));
    let mut text: Option<String> = None;
    for line in section("### Built-in names") {
        match &mut text {
            None if line.starts_with(&plain) || line.starts_with(&call) => {
                let rest = line[plain.len()..].trim_start_matches(|c| c != ':');
                text = Some(rest.trim_start_matches(':').trim().to_string());
            }
            Some(t) if line.starts_with("  ") && !line.trim().is_empty() => {
                t.push(' ');
                t.push_str(line.trim());
            }
            Some(_) => break,
            None => {}
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_port_has_its_row_with_the_ports_type_and_direction() {
        for p in Port::ALL {
            let doc = port(p).unwrap_or_else(|| panic!("no row for {}", p.name()));
            assert_eq!(doc.ty, p.ty().to_string(), "{}", p.name());
            let dir = match p.direction() {
                hexa_core::sema::model::Direction::In => "in",
                hexa_core::sema::model::Direction::Out => "out",
            };
            assert_eq!(doc.direction, dir, "{}", p.name());
            assert!(!doc.meaning.is_empty());
        }
        assert_eq!(port(Port::SensorGoalClearance).unwrap().unit, "m");
        assert!(port(Port::SensorRepulsion)
            .unwrap()
            .meaning
            .contains("|X̃ − pᵢ|"));
    }

    #[test]
    fn every_function_and_built_in_name_has_its_entry() {
        for &f in Func::ALL {
            let doc = function(f).unwrap_or_else(|| panic!("no row for {}", f.name()));
            assert!(doc.written.starts_with(&format!("{}(", f.name())));
            assert!(!doc.meaning.is_empty());
        }
        assert_eq!(function(Func::Ln).unwrap().written, "ln(x)");
        assert_eq!(function(Func::Atan2).unwrap().result, "real (rad)");
        for name in hexa_core::sema::BUILTIN_NAMES {
            assert!(builtin_name(name).is_some(), "{name}");
        }
        assert_eq!(
            builtin_name("t").unwrap(),
            "the time since the run began, s."
        );
        let entry = builtin_name("entry").unwrap();
        assert!(entry.ends_with("(`context`)."), "{entry}");
    }
}

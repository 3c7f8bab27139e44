//! What the language reference says of a built-in function and a built-in name, for hover: read
//! from `docs/language.md` itself (its "Built-in functions" table and its "Built-in names" list,
//! embedded at compile time), so that the editor shows the one definition and cannot drift from
//! it. Its "Ports" table documents the hexapod's ports; hover shows a port as its plant's table
//! declares it (any plant's), and a unit test holds every row to the hexapod's table. Unit
//! tests hold every function and name to an entry.

use hexa_core::ops::Func;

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

/// A port's row of the "Ports" table: type, direction, unit and frame, motion along a flow,
/// meaning.
#[cfg(test)]
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PortDoc {
    pub ty: String,
    pub direction: String,
    pub unit: String,
    pub motion: String,
    pub meaning: String,
}

/// What `docs/language.md` says of the port called `name`.
#[cfg(test)]
pub fn port(name: &str) -> Option<PortDoc> {
    section("## Ports").find_map(|line| {
        let c = cells(line);
        let named = c.first().is_some_and(|n| *n == format!("`{name}`"));
        (named && c.len() == 6).then(|| PortDoc {
            ty: c[1].clone(),
            direction: c[2].clone(),
            unit: c[3].clone(),
            motion: c[4].clone(),
            meaning: c[5].clone(),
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

    /// The reference documents the hexapod's table: every port has its row, which says what
    /// the table declares (type, direction, unit, motion, meaning), and every row is a port's.
    #[test]
    fn every_hexapod_port_has_its_row_as_the_table_declares_it() {
        use hexa_core::ports::{Direction, Motion};
        let table = hexa_sim::ports::hexapod();
        for (_, p) in table.iter() {
            let doc = port(&p.name).unwrap_or_else(|| panic!("no row for {}", p.name));
            assert_eq!(doc.ty, p.ty.to_string(), "{}", p.name);
            assert_eq!(doc.direction, p.direction.as_str(), "{}", p.name);
            assert_eq!(doc.unit, p.unit, "{}", p.name);
            assert_eq!(doc.meaning, p.meaning, "{}", p.name);
            let motion = match (&p.motion, p.direction) {
                (_, Direction::Out) => String::new(),
                (Motion::Held, _) => "held".into(),
                (Motion::Integral(of), _) => format!("the integral of `{of}`"),
                (Motion::Undeclared, _) => "not declared".into(),
            };
            assert_eq!(doc.motion, motion, "{}", p.name);
        }
        let rows = section("## Ports").filter(|l| l.starts_with("| `")).count();
        assert_eq!(rows, table.len());
        assert_eq!(port("sensor.goal_clearance").unwrap().unit, "m");
        assert!(port("sensor.repulsion")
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

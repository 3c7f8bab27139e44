//! `ports`: what a plant declares of its ports, the table an automaton is checked against.
//!
//! A plant (a walking robot, a differential drive, the checker's point mass) has ports: values it
//! gives the automaton (`input x: T from PORT`) and values it takes from it (`output u: T to
//! PORT`). Its [`PortTable`] names each one with its type, direction, unit and meaning, the
//! values a real input can take (its domain) and where the checker samples witnesses of it, and,
//! for an input, how it moves while the automaton's state flows ([`Motion`]): held, the
//! integral of an output port, or not declared. `sema` resolves an automaton's ports against a
//! table once, to [`PortId`]s, and the model keeps the table: the executor runs it only with a
//! plant of the same table, and the checker reads the motions from it.
//!
//! **Invariant:** a table that [`PortTable::new`] accepts is valid: names of the language's port
//! form and unique, every integral of an output port of its own of the same type, ranges
//! ordered, at most [`MAX_INTEGRAL_SLOTS`] slots that integrate.

use hexa_syntax::ast::Type;
use std::sync::{Arc, LazyLock};

/// The most slots (a `vec2` is two) of the input ports of one table whose motion is an
/// integral: the checker's point mass keeps them in a state of this fixed size.
pub const MAX_INTEGRAL_SLOTS: usize = 8;

/// A port of a table, by its place in the table (from 0, in declaration order). An id means
/// something only with its table: a plant resolves the names it needs once
/// ([`PortTable::id`]), or names its own table's ids as constants (`PortId::new(0)`, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PortId(u32);

impl PortId {
    /// The id of the port at `index` in its table's declaration order.
    pub const fn new(index: u32) -> PortId {
        PortId(index)
    }

    pub const fn index(self) -> usize {
        self.0 as usize
    }
}

/// Whether the automaton reads or writes a port.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    In,
    Out,
}

impl Direction {
    /// `in` or `out`, as the reference's port tables write it.
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::In => "in",
            Direction::Out => "out",
        }
    }
}

/// How an input port moves while the automaton's state flows (between two jumps), as the
/// plant declares it: what the checker takes its rate to be.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Motion {
    /// Constant along a flow: the checker takes its rate to be zero (a goal; a sensed point
    /// that only jumps, from one obstacle to another).
    Held,
    /// The integral of the named output port of the same table: its rate is the value the
    /// automaton sends there (a point that follows a commanded velocity). A plant that declares
    /// it moves the port so, and holds it while the automaton sends nothing to that output.
    Integral(String),
    /// Not declared: its rate is unknown (a position that wheel speeds move through the
    /// heading). A proof then holds for every rate, and no witness rests on one.
    Undeclared,
}

/// One port as a plant declares it. Built by [`PortDecl::input`] or [`PortDecl::output`] and
/// the methods that set the rest; checked when the table is made ([`PortTable::new`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PortDecl {
    /// As written in a `.ha` file: identifiers joined by dots, `drive.position`.
    pub name: String,
    pub ty: Type,
    pub direction: Direction,
    /// The unit and frame of its value (`m, global`), for the editor; empty for a `bool`.
    pub unit: String,
    /// What it is, in one line, for the editor.
    pub meaning: String,
    /// The values a real input can take in any run, per component `[lo, hi]`, where the plant
    /// bounds them (a distance is at least 0): the domain the checker proves over for an input
    /// that declares no range. `None`: every finite number.
    pub domain: Option<[f64; 2]>,
    /// Where the checker samples witnesses of an input that declares no range, per component;
    /// `None`: the checker's defaults for the type (met with the domain).
    pub sample: Option<[f64; 2]>,
    /// How an input moves along a flow ([`Motion::Undeclared`] unless set; an output has none).
    pub motion: Motion,
}

impl PortDecl {
    /// An input port (the plant gives it, the automaton reads it), its motion not declared.
    pub fn input(name: impl Into<String>, ty: Type) -> PortDecl {
        PortDecl::new(name.into(), ty, Direction::In)
    }

    /// An output port (the automaton sends it, the plant takes it).
    pub fn output(name: impl Into<String>, ty: Type) -> PortDecl {
        PortDecl::new(name.into(), ty, Direction::Out)
    }

    fn new(name: String, ty: Type, direction: Direction) -> PortDecl {
        PortDecl {
            name,
            ty,
            direction,
            unit: String::new(),
            meaning: String::new(),
            domain: None,
            sample: None,
            motion: Motion::Undeclared,
        }
    }

    pub fn unit(mut self, unit: impl Into<String>) -> PortDecl {
        self.unit = unit.into();
        self
    }

    pub fn meaning(mut self, meaning: impl Into<String>) -> PortDecl {
        self.meaning = meaning.into();
        self
    }

    pub fn domain(mut self, lo: f64, hi: f64) -> PortDecl {
        self.domain = Some([lo, hi]);
        self
    }

    pub fn sample(mut self, lo: f64, hi: f64) -> PortDecl {
        self.sample = Some([lo, hi]);
        self
    }

    /// Held along a flow ([`Motion::Held`]).
    pub fn held(mut self) -> PortDecl {
        self.motion = Motion::Held;
        self
    }

    /// The integral of the output port `output` ([`Motion::Integral`]).
    pub fn integral_of(mut self, output: impl Into<String>) -> PortDecl {
        self.motion = Motion::Integral(output.into());
        self
    }
}

/// An input's rate along a flow, resolved in its table ([`PortTable::rate`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rate {
    /// Held: zero.
    Zero,
    /// The value sent to this output port of the table.
    Output(PortId),
    /// Unknown: not declared.
    Unknown,
}

/// Why a table cannot be made: the first declaration at fault, by name.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PortTableError {
    #[error("the port name `{name}` is not identifiers joined by dots (`drive.position`): a `.ha` file could not bind it")]
    Name { name: String },
    #[error("the port `{name}` is declared twice")]
    Duplicate { name: String },
    #[error("the port `{name}` is an output: only an input moves along a flow")]
    OutputMotion { name: String },
    #[error(
        "the port `{name}` is the integral of `{of}`, which is not an output port of the table"
    )]
    NoSuchOutput { name: String, of: String },
    #[error("the port `{name}` is a {ty}, the integral of `{of}`, a {of_ty}: an integral has its rate's type, a real or a vec2")]
    IntegralType {
        name: String,
        ty: Type,
        of: String,
        of_ty: Type,
    },
    #[error("the {what} of the port `{name}` is not an ordered pair of numbers [lo, hi] (a sample range is finite)")]
    Range { name: String, what: &'static str },
    #[error("the port `{name}` is a bool: it has no domain or sample range")]
    BoolRange { name: String },
    #[error("the table integrates {slots} slots (a vec2 is two); at most {max} can be", max = MAX_INTEGRAL_SLOTS)]
    TooManyIntegrals { slots: usize },
}

/// The ports a plant declares, checked ([`PortTable::new`]). Two tables are the same when they
/// declare the same ports in the same order under the same name.
#[derive(Debug, Clone, PartialEq)]
pub struct PortTable {
    plant: String,
    ports: Vec<PortDecl>,
    rates: Vec<Rate>,
}

/// The table of no ports: a closed automaton's plant's.
static NONE: LazyLock<Arc<PortTable>> = LazyLock::new(|| {
    Arc::new(PortTable::new("the plant of a closed automaton", Vec::new()).expect("an empty table"))
});

impl PortTable {
    /// The table of `plant` (what it is called in messages: "the differential drive") with
    /// `ports`, in order: their ids are their places.
    pub fn new(
        plant: impl Into<String>,
        ports: Vec<PortDecl>,
    ) -> Result<PortTable, PortTableError> {
        let mut integral_slots = 0;
        for (i, p) in ports.iter().enumerate() {
            let name = || p.name.clone();
            if !is_port_name(&p.name) {
                return Err(PortTableError::Name { name: name() });
            }
            if ports[..i].iter().any(|q| q.name == p.name) {
                return Err(PortTableError::Duplicate { name: name() });
            }
            for (what, range, finite) in [
                ("domain", p.domain, false),
                ("sample range", p.sample, true),
            ] {
                let Some([lo, hi]) = range else { continue };
                if p.ty == Type::Bool {
                    return Err(PortTableError::BoolRange { name: name() });
                }
                let ordered = lo <= hi && !(finite && !(lo.is_finite() && hi.is_finite()));
                if !ordered {
                    return Err(PortTableError::Range { name: name(), what });
                }
            }
            match &p.motion {
                Motion::Held | Motion::Integral(_) if p.direction == Direction::Out => {
                    return Err(PortTableError::OutputMotion { name: name() });
                }
                Motion::Integral(of) => {
                    let Some(q) = ports
                        .iter()
                        .find(|q| q.name == *of && q.direction == Direction::Out)
                    else {
                        return Err(PortTableError::NoSuchOutput {
                            name: name(),
                            of: of.clone(),
                        });
                    };
                    if q.ty != p.ty || p.ty == Type::Bool {
                        return Err(PortTableError::IntegralType {
                            name: name(),
                            ty: p.ty,
                            of: of.clone(),
                            of_ty: q.ty,
                        });
                    }
                    integral_slots += if p.ty == Type::Vec2 { 2 } else { 1 };
                }
                Motion::Held | Motion::Undeclared => {}
            }
        }
        if integral_slots > MAX_INTEGRAL_SLOTS {
            return Err(PortTableError::TooManyIntegrals {
                slots: integral_slots,
            });
        }
        let id = |name: &str| {
            ports
                .iter()
                .position(|q| q.name == name)
                .map(|i| PortId(i as u32))
        };
        let rates = ports
            .iter()
            .map(|p| match &p.motion {
                Motion::Held => Rate::Zero,
                Motion::Integral(of) => Rate::Output(id(of).expect("checked above")),
                Motion::Undeclared => Rate::Unknown,
            })
            .collect();
        Ok(PortTable {
            plant: plant.into(),
            ports,
            rates,
        })
    }

    /// The table of no ports: the plant of a closed automaton has it.
    pub fn none() -> &'static Arc<PortTable> {
        &NONE
    }

    /// What the plant is called in messages.
    pub fn plant(&self) -> &str {
        &self.plant
    }

    /// The port called `name`.
    pub fn id(&self, name: &str) -> Option<PortId> {
        self.ports
            .iter()
            .position(|p| p.name == name)
            .map(|i| PortId(i as u32))
    }

    /// The declaration of `port`; `None` for an id of another, longer table.
    pub fn get(&self, port: PortId) -> Option<&PortDecl> {
        self.ports.get(port.index())
    }

    /// The declaration of `port`, an id of this table.
    ///
    /// # Panics
    /// On an id past the table's end (an id of another table).
    pub fn decl(&self, port: PortId) -> &PortDecl {
        &self.ports[port.index()]
    }

    /// How `port`, an id of this table, moves along a flow.
    pub fn rate(&self, port: PortId) -> Rate {
        self.rates[port.index()]
    }

    /// Every port with its id, in declaration order.
    pub fn iter(&self) -> impl Iterator<Item = (PortId, &PortDecl)> + '_ {
        self.ports
            .iter()
            .enumerate()
            .map(|(i, p)| (PortId(i as u32), p))
    }

    pub fn len(&self) -> usize {
        self.ports.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ports.is_empty()
    }
}

/// Whether `name` is of the language's port form: identifiers (not keywords) joined by at
/// least one dot.
pub fn is_port_name(name: &str) -> bool {
    let ident = |s: &str| {
        s.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
            && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && !hexa_syntax::KEYWORDS.contains(&s)
    };
    name.contains('.') && name.split('.').all(ident)
}

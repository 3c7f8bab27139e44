//! `graph`: the behaviour graph of a `Model` in petgraph, reachability from `initial`, the
//! structural `unreachable-behaviour` finding, and the DOT and JSON exports of `hexa graph`.
//!
//! Nodes are behaviours; an edge of the file becomes one graph edge, and an `any` edge one graph
//! edge per behaviour other than its target.

use crate::sema::model::{BehaviourId, EdgeId, Model, Source};
use hexa_diag::{Code, Diagnostic};
use petgraph::graph::{DiGraph, NodeIndex};
use petgraph::visit::{Bfs, EdgeRef};
use std::fmt::Write;

/// The behaviour graph: node weights are behaviours, edge weights the file's edges.
#[derive(Debug, Clone)]
pub struct BehaviourGraph {
    pub graph: DiGraph<BehaviourId, EdgeId>,
    /// `reachable[b]`: some path leads from `initial` to behaviour `b`.
    pub reachable: Vec<bool>,
}

impl BehaviourGraph {
    pub fn new(model: &Model) -> BehaviourGraph {
        let n = model.behaviours.len();
        let mut graph = DiGraph::with_capacity(n, model.edges.len());
        for i in 0..n {
            graph.add_node(BehaviourId(i as u32));
        }
        for (i, e) in model.edges.iter().enumerate() {
            let id = EdgeId(i as u32);
            let to = NodeIndex::new(e.target.index());
            match e.source {
                Source::Behaviour(b) => {
                    graph.add_edge(NodeIndex::new(b.index()), to, id);
                }
                Source::Any => {
                    for b in (0..n).filter(|&b| b != e.target.index()) {
                        graph.add_edge(NodeIndex::new(b), to, id);
                    }
                }
            }
        }
        let mut reachable = vec![false; n];
        if model.initial.index() < n {
            let mut bfs = Bfs::new(&graph, NodeIndex::new(model.initial.index()));
            while let Some(v) = bfs.next(&graph) {
                reachable[v.index()] = true;
            }
        }
        BehaviourGraph { graph, reachable }
    }

    /// The behaviours no run from `initial` can reach, in file order.
    pub fn unreachable(&self) -> impl Iterator<Item = BehaviourId> + '_ {
        self.reachable
            .iter()
            .enumerate()
            .filter(|(_, r)| !**r)
            .map(|(i, _)| BehaviourId(i as u32))
    }

    /// The structural findings: `unreachable-behaviour` (no path from `initial`).
    pub fn findings(&self, model: &Model) -> Vec<Diagnostic> {
        self.unreachable()
            .map(|b| {
                let info = &model.behaviours[b.index()];
                let init = &model.behaviours[model.initial.index()];
                Diagnostic::warning(
                    Code::UnreachableBehaviour,
                    info.name_span,
                    format!(
                        "no run from `initial {}` can reach the behaviour `{}`",
                        init.name, info.name
                    ),
                )
                .with_label("no path of edges leads here")
                .with_secondary(init.name_span, "the initial behaviour")
                .with_help(format!("add an edge into `{}`, or remove it", info.name))
            })
            .collect()
    }

    /// The graph in Graphviz DOT: the initial behaviour marked (double border and an arrow from a
    /// start point), each edge labelled by its guard, named guards by name.
    pub fn to_dot(&self, model: &Model) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "digraph {} {{", dot_id(&model.name));
        let _ = writeln!(out, "    rankdir=LR;");
        let _ = writeln!(out, "    node [shape=box, style=rounded];");
        let _ = writeln!(out, "    __start [shape=point, label=\"\"];");
        for (i, b) in model.behaviours.iter().enumerate() {
            let mut attrs = format!("label={}", dot_string(&b.name));
            if i == model.initial.index() {
                attrs.push_str(", peripheries=2");
            }
            if !self.reachable[i] {
                attrs.push_str(", style=\"rounded,dashed\", color=gray50");
            }
            let _ = writeln!(out, "    b{i} [{attrs}];");
        }
        let _ = writeln!(
            out,
            "    __start -> b{} [label=\"initial\"];",
            model.initial.index()
        );
        for e in self.graph.edge_references() {
            let id = *e.weight();
            let edge = &model.edges[id.index()];
            let mut label = model.expr_text(&edge.guard);
            if edge.source == Source::Any {
                label = format!("any: {label}");
            }
            if !edge.resets.is_empty() {
                let r: Vec<String> = edge
                    .resets
                    .iter()
                    .map(|r| {
                        format!(
                            "{} := {}",
                            model.vars[r.var.index()].name,
                            model.expr_text(&r.value)
                        )
                    })
                    .collect();
                label = format!("{label}\ndo {}", r.join(", "));
            }
            let _ = writeln!(
                out,
                "    b{} -> b{} [label={}];",
                e.source().index(),
                e.target().index(),
                dot_string(&label)
            );
        }
        out.push_str("}\n");
        out
    }

    /// The graph as data: behaviours, the file's edges, and the transitions they make between
    /// behaviours (an `any` edge makes several).
    pub fn document(&self, model: &Model) -> GraphDocument {
        let name = |b: usize| model.behaviours[b].name.clone();
        let behaviours = (0..model.behaviours.len())
            .map(|i| GraphBehaviour {
                id: i,
                name: name(i),
                initial: i == model.initial.index(),
                reachable: self.reachable[i],
            })
            .collect();
        let edges = (model.edges.iter().enumerate())
            .map(|(i, e)| GraphEdge {
                id: i,
                source: match e.source {
                    Source::Any => "any".to_string(),
                    Source::Behaviour(b) => name(b.index()),
                },
                target: name(e.target.index()),
                guard: model.expr_text(&e.guard),
                resets: (e.resets.iter())
                    .map(|r| GraphReset {
                        var: model.vars[r.var.index()].name.clone(),
                        value: model.expr_text(&r.value),
                    })
                    .collect(),
            })
            .collect();
        let transitions = (self.graph.edge_references())
            .map(|e| GraphTransition {
                edge: e.weight().index(),
                from: name(e.source().index()),
                to: name(e.target().index()),
            })
            .collect();
        GraphDocument {
            automaton: model.name.clone(),
            initial: name(model.initial.index()),
            behaviours,
            edges,
            transitions,
        }
    }

    /// The graph as one JSON document (`hexa graph --format json`): [`BehaviourGraph::document`],
    /// indented, its keys in alphabetical order.
    pub fn to_json(&self, model: &Model) -> String {
        let doc = serde_json::to_value(self.document(model))
            .expect("a graph document serialises: it has no map");
        let mut s = serde_json::to_string_pretty(&doc).expect("JSON values always serialize");
        s.push('\n');
        s
    }
}

/// The behaviour graph as `hexa graph --format json` writes it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GraphDocument {
    pub automaton: String,
    /// The initial behaviour's name.
    pub initial: String,
    pub behaviours: Vec<GraphBehaviour>,
    /// The file's edges, in file order.
    pub edges: Vec<GraphEdge>,
    /// The graph's transitions: one per edge between two behaviours, and one per behaviour an
    /// `any` edge leaves.
    pub transitions: Vec<GraphTransition>,
}

/// A behaviour: its index, name, whether it is the initial one and whether a path from the
/// initial one reaches it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GraphBehaviour {
    pub id: usize,
    pub name: String,
    pub initial: bool,
    pub reachable: bool,
}

/// An edge of the file: its index, its ends (`any` for an `any` edge), its guard's and its
/// resets' text.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GraphEdge {
    pub id: usize,
    pub source: String,
    pub target: String,
    pub guard: String,
    pub resets: Vec<GraphReset>,
}

/// A reset `var := value`, as text.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GraphReset {
    pub var: String,
    pub value: String,
}

/// A transition between two behaviours, by the file's edge that makes it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GraphTransition {
    pub edge: usize,
    pub from: String,
    pub to: String,
}

fn dot_id(name: &str) -> String {
    if name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !name.starts_with(|c: char| c.is_ascii_digit())
    {
        name.to_string()
    } else {
        dot_string(name)
    }
}

fn dot_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

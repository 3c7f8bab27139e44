//! The evaluation order of definitions and named guards taken together.
//!
//! `Model::lets` and `Model::guards` are each in dependency order, but a definition may name a
//! guard and a guard a definition; `definition_order` interleaves the two lists so that every
//! entry comes after everything it names.

use super::model::{GuardId, LetId, Model, TExprKind};
use std::collections::VecDeque;

/// A `let` or a named `guard`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Definition {
    Let(LetId),
    Guard(GuardId),
}

impl Model {
    /// Every definition and named guard, each after all the definitions and guards it names.
    pub fn definition_order(&self) -> Vec<Definition> {
        let nl = self.lets.len();
        let n = nl + self.guards.len();
        let values = self
            .lets
            .iter()
            .map(|l| &l.value)
            .chain(self.guards.iter().map(|g| &g.value));
        let mut users: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut indegree = vec![0usize; n];
        for (i, v) in values.enumerate() {
            v.walk(&mut |e| {
                let dep = match e.kind {
                    TExprKind::Let(l) => l.index(),
                    TExprKind::Guard(g) => nl + g.index(),
                    _ => return,
                };
                users[dep].push(i);
                indegree[i] += 1;
            });
        }
        let mut queue: VecDeque<usize> = (0..n).filter(|&i| indegree[i] == 0).collect();
        let mut out = Vec::with_capacity(n);
        while let Some(i) = queue.pop_front() {
            out.push(if i < nl {
                Definition::Let(LetId(i as u32))
            } else {
                Definition::Guard(GuardId((i - nl) as u32))
            });
            for &u in &users[i] {
                indegree[u] -= 1;
                if indegree[u] == 0 {
                    queue.push_back(u);
                }
            }
        }
        out
    }
}

//! The evaluation order of definitions and named guards taken together.
//!
//! `Model::lets` and `Model::guards` are each in dependency order, but a definition may name a
//! guard and a guard a definition; `definition_order` interleaves the two lists so that every
//! entry comes after everything it names. `topological` is the one topological sort of the
//! front end: the checker orders parameters and definitions with it too.

use super::model::{GuardId, LetId, Model, TExprKind};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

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
        let mut deps: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, v) in values.enumerate() {
            v.walk(&mut |e| match e.kind {
                TExprKind::Let(l) => deps[i].push(l.index()),
                TExprKind::Guard(g) => deps[i].push(nl + g.index()),
                _ => {}
            });
        }
        topological(&deps)
            .into_iter()
            .map(|i| {
                if i < nl {
                    Definition::Let(LetId(i as u32))
                } else {
                    Definition::Guard(GuardId((i - nl) as u32))
                }
            })
            .collect()
    }
}

/// Orders nodes `0..deps.len()` so that each comes after the nodes `deps[i]` it depends on, and
/// in index (file) order where that leaves a choice: Kahn's algorithm with a min-heap. Nodes on a
/// cycle, and those depending on one, are left out (the result is shorter than `deps`).
pub(super) fn topological(deps: &[Vec<usize>]) -> Vec<usize> {
    let n = deps.len();
    let mut indegree = vec![0usize; n];
    let mut users: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, ds) in deps.iter().enumerate() {
        for &d in ds {
            indegree[i] += 1;
            users[d].push(i);
        }
    }
    let mut heap: BinaryHeap<Reverse<usize>> =
        (0..n).filter(|&i| indegree[i] == 0).map(Reverse).collect();
    let mut out = Vec::with_capacity(n);
    while let Some(Reverse(i)) = heap.pop() {
        out.push(i);
        for &u in &users[i] {
            indegree[u] -= 1;
            if indegree[u] == 0 {
                heap.push(Reverse(u));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::topological;

    #[test]
    fn topological_puts_dependencies_first_and_keeps_file_order_otherwise() {
        // 0 uses 2, 1 is free, 2 is free, 3 uses 0 and 1 (twice).
        let deps = vec![vec![2], vec![], vec![], vec![0, 1, 1]];
        assert_eq!(topological(&deps), [1, 2, 0, 3]);
        assert_eq!(topological(&[vec![], vec![], vec![]]), [0, 1, 2]);
    }

    #[test]
    fn topological_leaves_out_cycles_and_what_depends_on_them() {
        // 0 and 1 use each other, 2 uses 0, 3 uses itself, 4 is free.
        let deps = vec![vec![1], vec![0], vec![0], vec![3], vec![]];
        assert_eq!(topological(&deps), [4]);
    }
}

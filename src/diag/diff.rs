//! The one unified diff of two texts, line by line: what `hexa fmt --check` shows a file's
//! layout would change, and what `hexa check --suggest` shows a band would change.
//!
//! The lines are matched by the `similar` crate's Myers diff (the shortest edit) when that is
//! cheap, and otherwise by anchors, so that the time stays about linear in the texts whatever
//! they are: Myers takes time (N + M)·D for N and M lines and D lines removed or added, which is
//! quadratic for two texts whose every line differs. The anchored diff (patience's) matches the
//! lines that occur once in each text, in order, then does the same between them, and runs Myers
//! on each stretch left of at most [`MYERS_STRETCH`] lines; a longer stretch with no line
//! unique to both is shown as removed and added whole. Its count of lines removed and added, E,
//! bounds D, so Myers is run on the whole when (N + M)·E is at most [`MYERS_BUDGET`]: then the
//! diff is the shortest one, as it always was.

use similar::{capture_diff, group_diff_ops, Algorithm, DiffOp};
use std::collections::HashMap;
use std::fmt::Write;
use std::ops::Range;

/// The most steps ((N + M)·E, above) the diff spends on Myers' algorithm over the whole texts.
const MYERS_BUDGET: usize = 1 << 26;
/// The longest stretch (lines of both texts) between anchors that Myers' algorithm matches.
const MYERS_STRETCH: usize = 128;
/// How many times the anchored diff looks for anchors again between the ones it found.
const MAX_ANCHOR_ROUNDS: usize = 8;
/// The lines of context around each change.
const CONTEXT: usize = 3;

/// The lines of `text`, each with its line end (LF, CRLF or a lone CR), as `similar` splits them.
fn lines(text: &str) -> Vec<&str> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut start = 0;
    let mut i = 0;
    while i < bytes.len() {
        let end = match bytes[i] {
            b'\r' if bytes.get(i + 1) == Some(&b'\n') => i + 2,
            b'\r' | b'\n' => i + 1,
            _ => {
                i += 1;
                continue;
            }
        };
        out.push(&text[start..end]);
        start = end;
        i = end;
    }
    if start < text.len() {
        out.push(&text[start..]);
    }
    out
}

/// A stretch of the anchored diff: lines equal in both, or lines that differ.
enum Stretch {
    Equal {
        old: usize,
        new: usize,
        len: usize,
    },
    Change {
        old: Range<usize>,
        new: Range<usize>,
    },
}

/// Each line of `old` and `new` as a number, the same for equal lines (from 0, in the order
/// first seen), and how many numbers there are.
fn line_ids<'a>(old: &[&'a str], new: &[&'a str]) -> (Vec<u32>, Vec<u32>, usize) {
    let mut ids: HashMap<&'a str, u32> = HashMap::with_capacity(old.len() + new.len());
    let mut number = |lines: &[&'a str]| -> Vec<u32> {
        lines
            .iter()
            .map(|&line| {
                let next = ids.len() as u32;
                *ids.entry(line).or_insert(next)
            })
            .collect()
    };
    let (old_ids, new_ids) = (number(old), number(new));
    (old_ids, new_ids, ids.len())
}

/// Per line number: its count in a region of old, its last place there, its count in the
/// region of new, its last place there. Kept zero between regions.
type Seen = Vec<(u32, u32, u32, u32)>;

/// The lines occurring once in each of `old` and `new` (given as line numbers), in the longest
/// sequence that is in order in both: the anchors, as (old index, new index).
fn anchors(
    old: &[u32],
    old_at: usize,
    new: &[u32],
    new_at: usize,
    seen: &mut Seen,
) -> Vec<(usize, usize)> {
    for (i, &id) in old.iter().enumerate() {
        let e = &mut seen[id as usize];
        (e.0, e.1) = (e.0.saturating_add(1), i as u32);
    }
    for (j, &id) in new.iter().enumerate() {
        let e = &mut seen[id as usize];
        (e.2, e.3) = (e.2.saturating_add(1), j as u32);
    }
    let pairs: Vec<(usize, usize)> = old
        .iter()
        .filter_map(|&id| match seen[id as usize] {
            (1, i, 1, j) => Some((i as usize, j as usize)),
            _ => None,
        })
        .collect();
    for &id in old.iter().chain(new) {
        seen[id as usize] = (0, 0, 0, 0);
    }
    // The longest increasing run of new indices, by patience sorting: `tops[k]` is the pair
    // ending the best run of length k + 1 so far, `back[p]` the pair before pair p in its run.
    let mut tops: Vec<usize> = Vec::new();
    let mut back: Vec<Option<usize>> = vec![None; pairs.len()];
    for (p, &(_, j)) in pairs.iter().enumerate() {
        let k = tops.partition_point(|&t| pairs[t].1 < j);
        back[p] = k.checked_sub(1).map(|k| tops[k]);
        if k == tops.len() {
            tops.push(p);
        } else {
            tops[k] = p;
        }
    }
    let mut run = Vec::with_capacity(tops.len());
    let mut at = tops.last().copied();
    while let Some(p) = at {
        run.push((old_at + pairs[p].0, new_at + pairs[p].1));
        at = back[p];
    }
    run.reverse();
    run
}

/// The anchored diff of `old` and `new` (line numbers, below `distinct`), as stretches in order.
fn anchored(old: &[u32], new: &[u32], distinct: usize) -> Vec<Stretch> {
    let mut seen: Seen = vec![(0, 0, 0, 0); distinct];
    enum Work {
        Region(Range<usize>, Range<usize>, usize),
        Equal(usize, usize, usize),
    }
    let mut out = Vec::new();
    // Popped last first: a region's parts are pushed in reverse.
    let mut work = vec![Work::Region(0..old.len(), 0..new.len(), 0)];
    while let Some(w) = work.pop() {
        let (mut o, mut n, round) = match w {
            Work::Equal(old, new, len) => {
                out.push(Stretch::Equal { old, new, len });
                continue;
            }
            Work::Region(o, n, round) => (o, n, round),
        };
        let prefix = old[o.clone()]
            .iter()
            .zip(&new[n.clone()])
            .take_while(|(a, b)| a == b)
            .count();
        if prefix > 0 {
            out.push(Stretch::Equal {
                old: o.start,
                new: n.start,
                len: prefix,
            });
            o.start += prefix;
            n.start += prefix;
        }
        let suffix = old[o.clone()]
            .iter()
            .rev()
            .zip(new[n.clone()].iter().rev())
            .take_while(|(a, b)| a == b)
            .count();
        if suffix > 0 {
            work.push(Work::Equal(o.end - suffix, n.end - suffix, suffix));
            o.end -= suffix;
            n.end -= suffix;
        }
        if o.is_empty() && n.is_empty() {
            continue;
        }
        let small = o.len() + n.len() <= MYERS_STRETCH;
        let found = if o.is_empty() || n.is_empty() || small || round >= MAX_ANCHOR_ROUNDS {
            Vec::new()
        } else {
            anchors(
                &old[o.clone()],
                o.start,
                &new[n.clone()],
                n.start,
                &mut seen,
            )
        };
        if found.is_empty() {
            out.push(Stretch::Change { old: o, new: n });
            continue;
        }
        let mut parts = Vec::with_capacity(2 * found.len() + 1);
        let (mut i, mut j) = (o.start, n.start);
        for &(a, b) in &found {
            parts.push(Work::Region(i..a, j..b, round + 1));
            parts.push(Work::Equal(a, b, 1));
            (i, j) = (a + 1, b + 1);
        }
        parts.push(Work::Region(i..o.end, j..n.end, round + 1));
        work.extend(parts.into_iter().rev());
    }
    out
}

/// The edit from `old` to `new` (line numbers, below `distinct`) as `similar`'s operations,
/// equal lines merged; Myers' algorithm on the whole within `budget` steps.
fn line_ops(old: &[u32], new: &[u32], distinct: usize, budget: usize) -> Vec<DiffOp> {
    let stretches = anchored(old, new, distinct);
    let changed: usize = stretches
        .iter()
        .map(|s| match s {
            Stretch::Change { old, new } => old.len() + new.len(),
            Stretch::Equal { .. } => 0,
        })
        .sum();
    // Myers' algorithm skips the lines the texts begin and end with in common itself.
    let prefix = old.iter().zip(new).take_while(|(a, b)| a == b).count();
    let suffix = old[prefix..]
        .iter()
        .rev()
        .zip(new[prefix..].iter().rev())
        .take_while(|(a, b)| a == b)
        .count();
    let rest = old.len() + new.len() - 2 * (prefix + suffix);
    if rest.saturating_mul(changed) <= budget {
        return capture_diff(Algorithm::Myers, old, 0..old.len(), new, 0..new.len());
    }
    let mut ops: Vec<DiffOp> = Vec::new();
    let mut push = |op: DiffOp| match (ops.last_mut(), op) {
        (Some(DiffOp::Equal { len, .. }), DiffOp::Equal { len: more, .. }) => *len += more,
        (_, op) => ops.push(op),
    };
    for s in stretches {
        match s {
            Stretch::Equal { old, new, len } => push(DiffOp::Equal {
                old_index: old,
                new_index: new,
                len,
            }),
            Stretch::Change { old: o, new: n } if o.len() + n.len() <= MYERS_STRETCH => {
                capture_diff(Algorithm::Myers, old, o, new, n)
                    .into_iter()
                    .for_each(&mut push);
            }
            Stretch::Change { old: o, new: n } => push(match (o.is_empty(), n.is_empty()) {
                (false, true) => DiffOp::Delete {
                    old_index: o.start,
                    old_len: o.len(),
                    new_index: n.start,
                },
                (true, false) => DiffOp::Insert {
                    old_index: o.start,
                    new_index: n.start,
                    new_len: n.len(),
                },
                _ => DiffOp::Replace {
                    old_index: o.start,
                    old_len: o.len(),
                    new_index: n.start,
                    new_len: n.len(),
                },
            }),
        }
    }
    ops
}

/// A hunk's range in one text, as unified diffs write it: `start,len`, `start` alone for one
/// line, and the line before for none.
fn hunk_range(r: Range<usize>) -> String {
    match r.len() {
        1 => format!("{}", r.start + 1),
        0 => format!("{},0", r.start),
        n => format!("{},{n}", r.start + 1),
    }
}

/// The unified diff from `old` to `new`, both the file `name`: `--- a/NAME`, `+++ b/NAME`, then
/// hunks with three lines of context (`@@ -l,n +l,n @@`; lines added or removed are counted, so
/// a hunk may grow or shrink the file). A last line without a line end is marked
/// (`\ No newline at end of file`). Empty when the texts are equal.
pub fn unified_diff(name: &str, old: &str, new: &str) -> String {
    diff_within(name, old, new, MYERS_BUDGET)
}

/// [`unified_diff`], with Myers' algorithm on the whole within `budget` steps.
fn diff_within(name: &str, old: &str, new: &str, budget: usize) -> String {
    let (old, new) = (lines(old), lines(new));
    let (old_ids, new_ids, distinct) = line_ids(&old, &new);
    let ops = line_ops(&old_ids, &new_ids, distinct, budget);
    let mut out = String::new();
    let line = |out: &mut String, tag: char, text: &str| {
        out.push(tag);
        out.push_str(text);
        if !text.ends_with(['\r', '\n']) {
            out.push_str("\n\\ No newline at end of file\n");
        }
    };
    for group in group_diff_ops(ops, CONTEXT) {
        if out.is_empty() {
            let _ = write!(out, "--- a/{name}\n+++ b/{name}\n");
        }
        let (first, last) = (&group[0], &group[group.len() - 1]);
        let _ = writeln!(
            out,
            "@@ -{} +{} @@",
            hunk_range(first.old_range().start..last.old_range().end),
            hunk_range(first.new_range().start..last.new_range().end)
        );
        for op in &group {
            if let DiffOp::Equal { old_index, len, .. } = *op {
                for text in &old[old_index..old_index + len] {
                    line(&mut out, ' ', text);
                }
                continue;
            }
            for text in &old[op.old_range()] {
                line(&mut out, '-', text);
            }
            for text in &new[op.new_range()] {
                line(&mut out, '+', text);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::unified_diff;
    use proptest::prelude::*;

    #[test]
    fn a_changed_line_shows_with_three_lines_of_context() {
        let old = "a\nb\nc\nd\ne\nf\ng\nh\ni\nj\n";
        let new = "a\nb\nc\nd\nE\nf\ng\nh\ni\nj\n";
        assert_eq!(
            unified_diff("x.ha", old, new),
            "--- a/x.ha\n+++ b/x.ha\n@@ -2,7 +2,7 @@\n b\n c\n d\n-e\n+E\n f\n g\n h\n"
        );
    }

    #[test]
    fn lines_added_and_removed_shift_the_hunks_that_follow() {
        // One line removed near the top, two added after line 15: the second hunk, three lines
        // of context on each side, is old lines 13 to 18 and new lines 12 to 19.
        let old: String = (1..=20).map(|i| format!("{i}\n")).collect();
        let new: String = (1..=20)
            .filter(|&i| i != 2)
            .map(|i| match i {
                15 => "15\nfifteen and a half\nsixteen minus\n".to_string(),
                i => format!("{i}\n"),
            })
            .collect();
        let d = unified_diff("f.ha", &old, &new);
        assert_eq!(
            d,
            "--- a/f.ha\n+++ b/f.ha\n\
             @@ -1,5 +1,4 @@\n 1\n-2\n 3\n 4\n 5\n\
             @@ -13,6 +12,8 @@\n 13\n 14\n 15\n+fifteen and a half\n+sixteen minus\n 16\n 17\n 18\n"
        );
    }

    #[test]
    fn equal_texts_have_no_diff_and_a_missing_line_end_is_marked() {
        assert_eq!(unified_diff("f.ha", "a\nb\n", "a\nb\n"), "");
        let d = unified_diff("f.ha", "a\nb", "a\nb\n");
        assert_eq!(
            d,
            "--- a/f.ha\n+++ b/f.ha\n@@ -1,2 +1,2 @@\n a\n-b\n\\ No newline at end of file\n+b\n"
        );
    }

    /// `old` with the unified diff `diff` applied (its hunks in order).
    fn apply(old: &str, diff: &str) -> String {
        let old = super::lines(old);
        let mut out = String::new();
        let mut at = 0;
        let mut body = diff.split_inclusive('\n').skip(2).peekable();
        while let Some(header) = body.next() {
            // `@@ -START,LEN +…`: START is the line before the hunk when LEN is 0.
            let range = header[4..].split(' ').next().unwrap();
            let (start, len) = range.split_once(',').unwrap_or((range, "1"));
            let start: usize = start.parse().unwrap();
            let start = if len == "0" { start } else { start - 1 };
            old[at..start].iter().for_each(|l| out.push_str(l));
            at = start;
            while let Some(l) = body.next_if(|l| !l.starts_with("@@")) {
                let missing = body.next_if(|n| n.starts_with("\\ No newline")).is_some();
                let text = if missing { &l[1..l.len() - 1] } else { &l[1..] };
                match &l[..1] {
                    " " => {
                        out.push_str(text);
                        at += 1;
                    }
                    "-" => at += 1,
                    _ => out.push_str(text),
                }
            }
        }
        old[at..].iter().for_each(|l| out.push_str(l));
        out
    }

    #[test]
    fn a_long_text_whose_every_line_changes_is_one_hunk_that_applies() {
        // 5 MB, 350,000 lines, each changed: Myers would take (N + M)·D = 4.9e11 steps.
        let old: String = (0..350_000).map(|i| format!("param p{i}=1\n")).collect();
        let new: String = (0..350_000).map(|i| format!("param p{i} = 1\n")).collect();
        assert!(old.len() > 5_000_000);
        let d = unified_diff("big.ha", &old, &new);
        assert!(
            d.starts_with("--- a/big.ha\n+++ b/big.ha\n@@ -1,350000 +1,350000 @@\n-param p0=1\n")
        );
        assert_eq!(apply(&old, &d), new);
        // Most lines kept, one line in ten changed: the anchors keep the others.
        let new: String = (0..350_000)
            .map(|i| {
                if i % 10 == 3 {
                    format!("param p{i} = 2\n")
                } else {
                    format!("param p{i}=1\n")
                }
            })
            .collect();
        let d = unified_diff("big.ha", &old, &new);
        assert_eq!(apply(&old, &d), new);
        assert_eq!(d.lines().filter(|l| l.starts_with('-')).count(), 35_000 + 1);
    }

    proptest! {
        /// The diff turns the old text into the new, and where Myers' algorithm is cheap it is
        /// `similar`'s own unified diff, byte for byte.
        #[test]
        fn the_diff_applies_and_is_similars_where_it_is_small(
            old in proptest::collection::vec(0u8..6, 0..60),
            new in proptest::collection::vec(0u8..6, 0..60),
            end_old in any::<bool>(),
            end_new in any::<bool>(),
        ) {
            let text = |v: &[u8], end: bool| {
                let mut s: String = v.iter().map(|b| format!("line {b}\n")).collect();
                if !end && !s.is_empty() {
                    s.pop();
                }
                s
            };
            let (old, new) = (text(&old, end_old), text(&new, end_new));
            let d = unified_diff("f.ha", &old, &new);
            let theirs = similar::TextDiff::from_lines(&old, &new)
                .unified_diff()
                .context_radius(3)
                .header("a/f.ha", "b/f.ha")
                .to_string();
            prop_assert_eq!(&d, &theirs);
            prop_assert_eq!(apply(&old, &d), new);
        }

        /// The anchored diff (no budget for Myers on the whole) turns the old text into the
        /// new too, over stretches longer and shorter than Myers is run on.
        #[test]
        fn the_anchored_diff_applies(
            old in proptest::collection::vec(0u16..400, 0..400),
            edits in proptest::collection::vec((0usize..400, 0u16..400, 0u8..3), 0..80),
        ) {
            let mut new = old.clone();
            for (at, value, kind) in edits {
                let at = at.min(new.len());
                match kind {
                    0 => new.insert(at, value),
                    1 if at < new.len() => { new.remove(at); }
                    _ if at < new.len() => new[at] = value,
                    _ => new.push(value),
                }
            }
            let text = |v: &[u16]| v.iter().map(|b| format!("{b}\n")).collect::<String>();
            let (old, new) = (text(&old), text(&new));
            let d = super::diff_within("f.ha", &old, &new, 0);
            prop_assert_eq!(apply(&old, &d), new);
        }
    }
}

//! The "did you mean" of every message: the closest name by edit distance.

/// The most edits a suggestion may be away from the name written, however long the name: a
/// third of its length up to this.
const MAX_SUGGESTION_EDITS: usize = 8;

/// The closest of `candidates` to `name` by edit distance, when it is close enough to suggest:
/// within a third of the name's length, and at most `MAX_SUGGESTION_EDITS` edits. Each
/// comparison is bounded by that distance, so it costs the name's length times the bound, and
/// a candidate whose length differs by more is skipped at once.
pub fn closest<'c>(name: &str, candidates: impl Iterator<Item = &'c str>) -> Option<&'c str> {
    let name_chars: Vec<char> = name.chars().collect();
    let limit = (name_chars.len() / 3).clamp(1, MAX_SUGGESTION_EDITS);
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        if c == name {
            continue;
        }
        // The best so far bounds the search: only a strictly closer or equally close
        // candidate that sorts first can replace it.
        let bound = best.map_or(limit, |(d, _)| d);
        let Some(d) = edit_distance_within(&name_chars, c, bound) else {
            continue;
        };
        if best.is_none_or(|b| (d, c) < b) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

/// The edit distance between `a` and `b` when it is at most `bound` (`None` beyond): the
/// dynamic programme kept to the diagonal band of width `2 * bound + 1`.
fn edit_distance_within(a: &[char], b: &str, bound: usize) -> Option<usize> {
    // The length difference is a lower bound: count `b` no further than it can matter.
    let b: Vec<char> = b.chars().take(a.len() + bound + 1).collect();
    let (n, m) = (a.len(), b.len());
    if n.abs_diff(m) > bound {
        return None;
    }
    const FAR: usize = usize::MAX / 2;
    // prev[j] and cur[j]: the distance between a[..i] and b[..j], FAR outside the band.
    let mut prev: Vec<usize> = (0..=m).map(|j| if j <= bound { j } else { FAR }).collect();
    let mut cur = vec![FAR; m + 1];
    for i in 1..=n {
        let lo = i.saturating_sub(bound);
        let hi = (i + bound).min(m);
        if lo > 0 {
            cur[lo - 1] = FAR;
        }
        cur[0] = if lo == 0 { i } else { FAR };
        let mut row_min = cur[0];
        for j in lo.max(1)..=hi {
            let substitute = prev[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            let v = substitute.min(prev[j] + 1).min(cur[j - 1] + 1);
            cur[j] = v;
            row_min = row_min.min(v);
        }
        if hi < m {
            cur[hi + 1] = FAR;
        }
        if row_min > bound {
            return None;
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    Some(prev[m]).filter(|&d| d <= bound)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The full dynamic programme, as the reference.
    fn edit_distance(a: &str, b: &str) -> usize {
        let b: Vec<char> = b.chars().collect();
        let mut prev: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.chars().enumerate() {
            let mut cur = vec![i + 1; b.len() + 1];
            for (j, cb) in b.iter().enumerate() {
                cur[j + 1] = (prev[j] + usize::from(ca != *cb))
                    .min(prev[j + 1] + 1)
                    .min(cur[j] + 1);
            }
            prev = cur;
        }
        prev[b.len()]
    }

    #[test]
    fn the_banded_distance_agrees_with_the_full_one_within_its_bound() {
        // Every pair of strings over {a, b, c} up to length 5, every bound up to 4.
        let mut words = vec![String::new()];
        for len in 1..=5 {
            let prev: Vec<String> = words
                .iter()
                .filter(|w| w.len() == len - 1)
                .cloned()
                .collect();
            for w in prev {
                for c in ['a', 'b', 'c'] {
                    words.push(format!("{w}{c}"));
                }
            }
        }
        for a in words.iter().step_by(7) {
            let ac: Vec<char> = a.chars().collect();
            for b in &words {
                let full = edit_distance(a, b);
                for bound in 0..=4 {
                    let want = (full <= bound).then_some(full);
                    assert_eq!(
                        edit_distance_within(&ac, b, bound),
                        want,
                        "{a:?} {b:?} {bound}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_suggestion_is_the_closest_name_within_a_third_of_the_length() {
        let names = ["velocity", "goal", "heading", "gain"];
        assert_eq!(closest("velocty", names.into_iter()), Some("velocity"));
        assert_eq!(closest("goat", names.into_iter()), Some("goal"));
        assert_eq!(closest("speed", names.into_iter()), None);
        // A long name with one typo still finds its declaration, within the edit cap.
        let long = "x".repeat(5_000);
        let typo = format!("{}y", "x".repeat(4_999));
        assert_eq!(
            closest(&typo, [long.as_str()].into_iter()),
            Some(long.as_str())
        );
    }
}

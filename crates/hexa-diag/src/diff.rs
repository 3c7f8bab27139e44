//! The one unified diff of two texts, line by line (the `similar` crate's Myers diff): what
//! `hexa fmt --check` shows a file's layout would change, and what `hexa check --suggest` shows a
//! band would change.

/// The unified diff from `old` to `new`, both the file `name`: `--- a/NAME`, `+++ b/NAME`, then
/// hunks with three lines of context (`@@ -l,n +l,n @@`; lines added or removed are counted, so
/// a hunk may grow or shrink the file). A last line without a line end is marked
/// (`\ No newline at end of file`). Empty when the texts are equal.
pub fn unified_diff(name: &str, old: &str, new: &str) -> String {
    similar::TextDiff::from_lines(old, new)
        .unified_diff()
        .context_radius(3)
        .header(&format!("a/{name}"), &format!("b/{name}"))
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::unified_diff;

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
}

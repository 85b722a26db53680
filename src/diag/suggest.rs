//! "Did you mean" suggestions by edit distance.

/// The candidate closest to `name` by Damerau-Levenshtein distance (case differences count
/// half), if it is close enough to be a plausible typo: at most one edit for short names and
/// a third of the length for long ones.
pub fn closest<'a, I>(name: &str, candidates: I) -> Option<&'a str>
where
    I: IntoIterator<Item = &'a str>,
{
    let budget = (name.chars().count() / 3).max(1) * 2;
    candidates
        .into_iter()
        .filter(|c| *c != name)
        .map(|c| (distance_x2(name, c), c))
        .filter(|(d, _)| *d <= budget)
        .min_by_key(|(d, c)| (*d, c.len()))
        .map(|(_, c)| c)
}

/// `did you mean `X`?` as a help line, when a close candidate exists.
pub fn did_you_mean<'a, I>(name: &str, candidates: I) -> Option<String>
where
    I: IntoIterator<Item = &'a str>,
{
    closest(name, candidates).map(|c| format!("did you mean `{c}`?"))
}

/// Twice the optimal-string-alignment distance, where a change of letter case costs 1 (half
/// an edit) so that `bottom` is closer to `Bottom` than to `button`.
fn distance_x2(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let (n, m) = (a.len(), b.len());
    let mut d = vec![vec![0usize; m + 1]; n + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = 2 * i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = 2 * j;
    }
    for i in 1..=n {
        for j in 1..=m {
            let sub = if a[i - 1] == b[j - 1] {
                0
            } else if a[i - 1].eq_ignore_ascii_case(&b[j - 1]) {
                1
            } else {
                2
            };
            let mut best = (d[i - 1][j] + 2).min(d[i][j - 1] + 2).min(d[i - 1][j - 1] + sub);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[i - 2][j - 2] + 2);
            }
            d[i][j] = best;
        }
    }
    d[n][m]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_close_names_only() {
        let planes = ["Bottom", "Back", "Top", "Front"];
        assert_eq!(closest("bottom", planes), Some("Bottom"));
        assert_eq!(closest("Bak", planes), Some("Back"));
        assert_eq!(closest("Tpo", planes), Some("Top"));
        assert_eq!(closest("speaker_slto", ["speaker_slot", "top_slot"]), Some("speaker_slot"));
        assert_eq!(closest("Left", planes), None);
        assert_eq!(closest("Back", planes), None);
    }
}

//! Name look-ups for messages: the edit distance behind every "did you
//! mean …?" and the severity scale of pre-flight findings, shared by the
//! scaling checks and the study checks.

/// How serious a pre-flight finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// Worth knowing; results are still sound.
    Info,
    /// Results may be wrong; look at it.
    Warning,
    /// The stage would give wrong numbers or fail; fix before running.
    Error,
}

impl Severity {
    /// The word a message starts with: `note`, `warning` or `error`.
    pub fn label(self) -> &'static str {
        match self {
            Severity::Info => "note",
            Severity::Warning => "warning",
            Severity::Error => "error",
        }
    }
}

/// Levenshtein distance between two names, case-insensitive, counted in
/// characters (Levenshtein, "Binary codes capable of correcting deletions,
/// insertions and reversals", 1966), by the two-row dynamic programme.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.to_lowercase().chars().collect();
    let b: Vec<char> = b.to_lowercase().chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for i in 1..=a.len() {
        cur[0] = i;
        for j in 1..=b.len() {
            let sub = prev[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            cur[j] = sub.min(prev[j] + 1).min(cur[j - 1] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The candidate closest to `name`, if close enough to be a likely typo:
/// at most a third of the name's characters edited (at least 2).
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(2);
    candidates.into_iter().map(|c| (edit_distance(name, c), c)).filter(|(d, _)| *d <= limit).min_by_key(|(d, _)| *d).map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("R.ASIS", "r.asis"), 0);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("flaw", "lawn"), 2);
    }

    #[test]
    fn closest_names() {
        assert_eq!(closest("R.Asis", ["L.ASIS", "R.ASIS", "V.Sacral"]), Some("R.ASIS"));
        assert_eq!(closest("femur_R", ["femur_r", "tibia_r"]), Some("femur_r"));
        assert_eq!(closest("patella_r", ["femur_r", "tibia_r", "pelvis"]), None);
        assert_eq!(closest("Completely", ["R.ASIS"]), None);
    }
}

//! Counts with their nouns for the report's prose: "1 episode", "2 episodes", never
//! "1 episodes" or "2 obstacle(s)".
//!
//! What it is not: no number formatting beyond the count (see `tables`).

/// `n` followed by `one` when `n` is 1, else by `many`: `count(2, "episode", "episodes")`
/// is "2 episodes".
pub fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", noun(n, one, many))
}

/// `one` when `n` is 1, else `many` (for "of 2 episodes" and the like).
pub fn noun<'a>(n: usize, one: &'a str, many: &'a str) -> &'a str {
    if n == 1 {
        one
    } else {
        many
    }
}

/// [`count`] with the plural formed by an `s`: `counted(1, "episode")` is "1 episode".
pub fn counted(n: usize, one: &str) -> String {
    count(n, one, &format!("{one}s"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_is_singular_and_every_other_count_plural() {
        // The report once said "touches 2 obstacle(s)" and "1 episodes".
        assert_eq!(counted(1, "episode"), "1 episode");
        assert_eq!(counted(2, "episode"), "2 episodes");
        assert_eq!(counted(0, "episode"), "0 episodes");
        assert_eq!(counted(15294, "obstacle"), "15294 obstacles");
        assert_eq!(count(1, "switch", "switches"), "1 switch");
        assert_eq!(count(3, "switch", "switches"), "3 switches");
        assert_eq!(noun(1, "is", "are"), "is");
        assert_eq!(noun(4, "is", "are"), "are");
    }
}

//! Identifiers of the generated programs: model names made legal and unique in each language.

use std::collections::HashSet;

/// Makes `name` an identifier `prefix` + letters, digits and `_`: a prime becomes `_d`
/// (`q'` → `q_d`) and any other character `_`. Names that collide (case-insensitively, for
/// Fortran's sake) get a numeric suffix.
pub(crate) fn unique_identifiers(prefix: &str, names: &[String]) -> Vec<String> {
    let mut seen: HashSet<String> = HashSet::new();
    names
        .iter()
        .map(|n| {
            let mut id = String::from(prefix);
            for c in n.chars() {
                match c {
                    '\'' => id.push_str("_d"),
                    c if c.is_ascii_alphanumeric() || c == '_' => id.push(c),
                    _ => id.push('_'),
                }
            }
            // Fortran names are at most 63 characters.
            id.truncate(56);
            let base = id.clone();
            let mut k = 2;
            while !seen.insert(id.to_ascii_lowercase()) {
                id = format!("{base}_{k}");
                k += 1;
            }
            id
        })
        .collect()
}

/// `text` as the body of a double-quoted string literal of C, Rust or Python: backslashes,
/// quotes and control characters escaped, non-ASCII characters kept only where `ascii` is
/// false.
pub(crate) fn quoted(text: &str, ascii: bool) -> String {
    let mut s = String::new();
    for c in text.chars() {
        match c {
            '\\' => s.push_str("\\\\"),
            '"' => s.push_str("\\\""),
            '\n' => s.push_str("\\n"),
            c if (c as u32) < 0x20 || (ascii && !c.is_ascii()) => s.push('?'),
            c => s.push(c),
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primes_and_collisions() {
        let names: Vec<String> = ["q1", "q1'", "M", "m", "a b"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(
            unique_identifiers("p_", &names),
            ["p_q1", "p_q1_d", "p_M", "p_m_2", "p_a_b"]
        );
    }

    #[test]
    fn quoting() {
        assert_eq!(quoted("a \"b\" \\ é", true), "a \\\"b\\\" \\\\ ?");
        assert_eq!(quoted("é", false), "é");
    }
}

//! "Did you mean": the closest of the names a message could have meant.

/// The candidate closest to `name`, if one is close enough to be a slip of the keyboard (at
/// most a third of its characters edited or swapped, and at most three; a name shorter than
/// three only by case) or differs only in case.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).min(3);
    candidates
        .into_iter()
        .filter(|c| *c != name)
        .map(|c| {
            let distance = if c.eq_ignore_ascii_case(name) {
                0
            } else {
                strsim::osa_distance(name, c)
            };
            (distance, c)
        })
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// " (did you mean \"x\"?)" for the closest candidate, or "".
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    closest(name, candidates)
        .map(|c| format!(" (did you mean \"{c}\"?)"))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slip_of_the_keyboard_is_matched_and_a_different_name_is_not() {
        let names = ["phistart_H", "phistart_V", "theta_R", "k_FR", "U_R"];
        assert_eq!(closest("phistart_h", names), Some("phistart_H"));
        assert_eq!(closest("phistrat_H", names), Some("phistart_H"));
        assert_eq!(closest("theta_r", names), Some("theta_R"));
        assert_eq!(closest("m_G", names), None);
        assert_eq!(closest("omega", names), None);
        assert_eq!(closest("c", ["a", "b"]), None);
        assert_eq!(closest("A", ["a", "b"]), Some("a"));
        assert_eq!(did_you_mean("k_fr", names), " (did you mean \"k_FR\"?)");
        assert_eq!(did_you_mean("U_R", names), "");
    }
}

//! Text for the HTML pages the crate writes (`report::html` for runs, `synthesis::page` for
//! `grasp-unknown --report`): one escaper, so that no page lets a name from a trace or a file
//! close an attribute or open a tag.

/// `text` safe in HTML text and in attribute values, quoted with `"` or `'`.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::escape;

    #[test]
    fn every_markup_character_is_escaped() {
        assert_eq!(
            escape("<a href='x' title=\"y\">&amp;</a>"),
            "&lt;a href=&#39;x&#39; title=&quot;y&quot;&gt;&amp;amp;&lt;/a&gt;"
        );
        assert_eq!(escape("plain text, ünïcode 日本"), "plain text, ünïcode 日本");
        assert_eq!(escape(""), "");
    }
}

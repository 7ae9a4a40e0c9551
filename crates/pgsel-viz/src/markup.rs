//! Escaping user data (grasp ids, messages, paths) for XML and HTML, the one rule the SVG
//! and the HTML page share.

/// `s` as XML/HTML text or as a (double- or single-quoted) attribute value: `&`, `<`,
/// `>`, `"` and `'` become character references (`&#39;` is valid in both languages).
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

//! Escaping user data (grasp ids, messages, paths) for the page, and preparing the
//! embedded JSON and SVG.

/// `s` as HTML text or as a (double- or single-quoted) attribute value: `&`, `<`, `>`,
/// `"` and `'` become character references.
pub(crate) fn text(s: &str) -> String {
    crate::markup::escape(s)
}

/// A JSON text made safe to sit inside `<script type="application/json">`: `<`, `>`
/// and `&` become `\u003c`, `\u003e`, `\u0026` (so neither `</script>` nor `<!--` can
/// appear), and U+2028/U+2029 become `\u2028`/`\u2029`. Those characters occur only
/// inside JSON strings, where the escapes mean the same characters, so `JSON.parse`
/// gives back the same value.
pub(crate) fn json_for_script(json: &str) -> String {
    let mut out = String::with_capacity(json.len() + 64);
    for c in json.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            c => out.push(c),
        }
    }
    out
}

/// A complete SVG document ready to inline in HTML: a leading byte order mark, XML
/// declaration (`<?xml ...?>`), comments before the root and a `<!DOCTYPE ...>` are
/// dropped.
pub(crate) fn svg_inline(svg: &str) -> &str {
    let mut s = svg.trim_start_matches('\u{feff}').trim_start();
    loop {
        let next = if s.starts_with("<?") {
            s.find("?>").map(|i| &s[i + 2..])
        } else if s.starts_with("<!--") {
            s.find("-->").map(|i| &s[i + 3..])
        } else if s.len() >= 9 && s[..9].eq_ignore_ascii_case("<!doctype") {
            s.find('>').map(|i| &s[i + 1..])
        } else {
            None
        };
        match next {
            Some(rest) => s = rest.trim_start(),
            None => return s.trim_end(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_escapes_markup_and_quotes() {
        assert_eq!(text(r#"<b>&"'x"#), "&lt;b&gt;&amp;&quot;&#39;x");
        assert_eq!(text("plain é"), "plain é");
    }

    #[test]
    fn json_cannot_close_the_script_and_round_trips() {
        let v = serde_json::json!({"id": "</script><!--x-->&\u{2028}", "n": 1});
        let raw = serde_json::to_string(&v).expect("json");
        let safe = json_for_script(&raw);
        assert!(!safe.contains('<') && !safe.contains('>') && !safe.contains('&'));
        assert!(!safe.contains('\u{2028}'));
        let back: serde_json::Value = serde_json::from_str(&safe).expect("still JSON");
        assert_eq!(back, v);
    }

    #[test]
    fn svg_prologue_is_stripped() {
        let svg = "\u{feff}<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- made -->\n\
                   <!DOCTYPE svg PUBLIC \"-//W3C//DTD SVG 1.1//EN\" \"x.dtd\">\n<svg/>\n";
        assert_eq!(svg_inline(svg), "<svg/>");
        assert_eq!(svg_inline("<svg></svg>"), "<svg></svg>");
    }
}

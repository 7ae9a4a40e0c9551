//! A linear scan of a URDF's XML before it is parsed (`urdf/xml.rs`), in one pass over
//! its bytes, so that limits and bad numbers are reported by line and element before
//! any tree is built:
//!
//! - nesting deeper than the `xml_depth` limit, more `<link>` or `<joint>` elements
//!   than the `links` / `joints` limits: [`Error::Limit`] naming the file and the line;
//! - an entity declaration (`<!ENTITY`, the "billion laughs"): refused;
//! - a numeric attribute (`xyz`, `rpy`, `value`, `lower`, ...) of a link, joint or
//!   material element that does not hold its count of numbers: [`Error::Urdf`] naming
//!   the element, the attribute and the word that is not a number.
//!
//! Comments, CDATA sections, processing instructions and the document type declaration
//! are skipped; quoted attribute values may hold `>` and `/`. A malformed tag is an
//! [`Error::UrdfParse`] naming its line.

use crate::error::{Error, Result};

/// The attributes checked as numbers: element, attribute, how many numbers.
const NUMERIC: &[(&str, &str, usize)] = &[
    ("origin", "xyz", 3),
    ("origin", "rpy", 3),
    ("origin", "quat_xyzw", 4),
    ("axis", "xyz", 3),
    ("limit", "lower", 1),
    ("limit", "upper", 1),
    ("limit", "effort", 1),
    ("limit", "velocity", 1),
    ("limit", "acceleration", 1),
    ("limit", "deceleration", 1),
    ("limit", "jerk", 1),
    ("mass", "value", 1),
    ("inertia", "ixx", 1),
    ("inertia", "ixy", 1),
    ("inertia", "ixz", 1),
    ("inertia", "iyy", 1),
    ("inertia", "iyz", 1),
    ("inertia", "izz", 1),
    ("box", "size", 3),
    ("cylinder", "radius", 1),
    ("cylinder", "length", 1),
    ("capsule", "radius", 1),
    ("capsule", "length", 1),
    ("sphere", "radius", 1),
    ("mesh", "scale", 3),
    ("dynamics", "damping", 1),
    ("dynamics", "friction", 1),
    ("mimic", "multiplier", 1),
    ("mimic", "offset", 1),
    ("safety_controller", "soft_lower_limit", 1),
    ("safety_controller", "soft_upper_limit", 1),
    ("safety_controller", "k_position", 1),
    ("safety_controller", "k_velocity", 1),
    ("calibration", "rising", 1),
    ("calibration", "falling", 1),
    ("color", "rgba", 4),
];

/// An open element: its name and, for the robot's children, its `name` attribute.
struct Open<'a> {
    name: &'a str,
    id: Option<&'a str>,
}

struct Scanner<'a> {
    text: &'a str,
    b: &'a [u8],
    i: usize,
    line: usize,
    origin: &'a str,
}

impl<'a> Scanner<'a> {
    fn parse_error(&self, line: usize, message: impl std::fmt::Display) -> Error {
        Error::UrdfParse {
            origin: self.origin.to_string(),
            message: format!("line {line}: {message}"),
        }
    }

    /// Move to `to`, counting the lines passed.
    fn advance_to(&mut self, to: usize) {
        let to = to.min(self.b.len());
        self.line += self.b[self.i..to].iter().filter(|&&c| c == b'\n').count();
        self.i = to;
    }

    /// Skip past the next `end` (from the current position); `what` names the construct
    /// for the error when it is not closed.
    fn skip_past(&mut self, end: &[u8], what: &str) -> Result<()> {
        let line = self.line;
        match find(self.b, self.i, end) {
            Some(at) => {
                self.advance_to(at + end.len());
                Ok(())
            }
            None => Err(self.parse_error(line, format!("{what} is not closed"))),
        }
    }

    /// Skip a `<!...>` declaration (the current position at `<!`), its internal subset
    /// and quoted strings included, refusing entity declarations.
    fn skip_declaration(&mut self) -> Result<()> {
        let line = self.line;
        let mut j = self.i + 2;
        let mut brackets = 0usize;
        let mut quote: Option<u8> = None;
        while j < self.b.len() {
            let c = self.b[j];
            match quote {
                Some(q) if c == q => quote = None,
                Some(_) => {}
                None => match c {
                    b'"' | b'\'' => quote = Some(c),
                    b'[' => brackets += 1,
                    b']' => brackets = brackets.saturating_sub(1),
                    b'<' if self.b[j..].starts_with(b"<!ENTITY") => {
                        self.advance_to(j);
                        return Err(self.parse_error(
                            self.line,
                            "entity declarations (<!ENTITY) are not allowed in a URDF: \
                             entity expansion could make the file arbitrarily large",
                        ));
                    }
                    b'<' if self.b[j..].starts_with(b"<!--") => {
                        self.advance_to(j + 4);
                        self.skip_past(b"-->", "a comment")?;
                        j = self.i;
                        continue;
                    }
                    b'>' if brackets == 0 => {
                        self.advance_to(j + 1);
                        return Ok(());
                    }
                    _ => {}
                },
            }
            j += 1;
        }
        Err(self.parse_error(line, "a <! declaration is not closed"))
    }

    fn skip_whitespace(&mut self) {
        while self.i < self.b.len() && self.b[self.i].is_ascii_whitespace() {
            if self.b[self.i] == b'\n' {
                self.line += 1;
            }
            self.i += 1;
        }
    }

    /// A name (element or attribute) from the current position.
    fn name(&mut self) -> &'a str {
        let start = self.i;
        while self.i < self.b.len() {
            let c = self.b[self.i];
            if c.is_ascii_whitespace() || matches!(c, b'/' | b'>' | b'=' | b'<' | b'"' | b'\'') {
                break;
            }
            self.i += 1;
        }
        // The bounds sit at ASCII bytes (or the ends), so they are character boundaries.
        self.text.get(start..self.i).unwrap_or("")
    }
}

/// The first position of `pat` in `b` at or after `from`.
fn find(b: &[u8], from: usize, pat: &[u8]) -> Option<usize> {
    let first = *pat.first()?;
    let mut j = from;
    while j + pat.len() <= b.len() {
        if b[j] == first && b[j..].starts_with(pat) {
            return Some(j);
        }
        j += 1;
    }
    None
}

/// The element as errors name it: `joint 'j1' <origin>`, `link 'l' <collision> <origin>`.
fn element_name(stack: &[Open], name: &str) -> String {
    let mut out = String::new();
    if let Some(top) = stack.get(1) {
        out.push_str(top.name);
        if let Some(id) = top.id {
            out.push_str(&format!(" '{id}'"));
        }
        for o in &stack[2..] {
            out.push_str(&format!(" <{}>", o.name));
        }
        out.push(' ');
    }
    out.push_str(&format!("<{name}>"));
    out
}

/// Check a numeric attribute's value: `count` numbers separated by whitespace, as
/// urdf-rs reads them.
fn check_number(
    origin: &str,
    line: usize,
    element: impl FnOnce() -> String,
    attribute: &str,
    value: &str,
    count: usize,
) -> Result<()> {
    if value.contains('&') {
        return Ok(()); // a character reference: the parser reads it
    }
    let words: Vec<&str> = value.split_whitespace().collect();
    let message = if let Some(bad) = words.iter().find(|w| w.parse::<f64>().is_err()) {
        format!("'{bad}' is not a number")
    } else if words.len() != count {
        let numbers = if count == 1 { "number" } else { "numbers" };
        format!("expected {count} {numbers}, found {}", words.len())
    } else {
        return Ok(());
    };
    Err(Error::Urdf {
        origin: origin.to_string(),
        element: element(),
        message: format!("line {line}: attribute {attribute}=\"{value}\": {message}"),
    })
}

/// Scan `text` (the URDF named `origin`) before it is parsed: nesting depth, link and
/// joint counts against [`crate::limits`], entity declarations, numeric attributes.
///
/// Returns the deepest nesting found.
///
/// # Errors
/// [`Error::Limit`] naming the file and line, [`Error::UrdfParse`] for an entity
/// declaration or a malformed tag, [`Error::Urdf`] for a numeric attribute that is not.
pub(super) fn scan(text: &str, origin: &str) -> Result<u64> {
    let limits = crate::limits::current();
    let mut s = Scanner {
        text,
        b: text.as_bytes(),
        i: 0,
        line: 1,
        origin,
    };
    let mut stack: Vec<Open> = Vec::new();
    let (mut links, mut joints) = (0u64, 0u64);
    let mut deepest = 0u64;
    while let Some(at) = find(s.b, s.i, b"<") {
        s.advance_to(at);
        let rest = &s.b[s.i..];
        if rest.starts_with(b"<!--") {
            s.advance_to(s.i + 4);
            s.skip_past(b"-->", "a comment")?;
        } else if rest.starts_with(b"<![CDATA[") {
            s.advance_to(s.i + 9);
            s.skip_past(b"]]>", "a CDATA section")?;
        } else if rest.starts_with(b"<?") {
            s.advance_to(s.i + 2);
            s.skip_past(b"?>", "a processing instruction")?;
        } else if rest.starts_with(b"<!") {
            s.skip_declaration()?;
        } else if rest.starts_with(b"</") {
            s.advance_to(s.i + 2);
            s.skip_past(b">", "an end tag")?;
            stack.pop();
        } else {
            let line = s.line;
            s.i += 1;
            let name = s.name();
            if name.is_empty() {
                return Err(s.parse_error(line, "'<' does not start a tag"));
            }
            let depth = stack.len() as u64 + 1;
            if depth > limits.xml_depth {
                return Err(crate::limits::exceeded(
                    "xml_depth",
                    format!("{origin}: line {line}: nesting of XML elements"),
                    depth,
                    limits.xml_depth,
                ));
            }
            deepest = deepest.max(depth);
            if depth == 2 {
                match name {
                    "link" => links += 1,
                    "joint" => joints += 1,
                    _ => {}
                }
            }
            let checked = stack
                .get(1)
                .is_some_and(|t| matches!(t.name, "link" | "joint" | "material"));
            let mut id = None;
            let closed = loop {
                s.skip_whitespace();
                match s.b.get(s.i) {
                    None => {
                        return Err(s.parse_error(line, format!("the tag <{name}> is not closed")))
                    }
                    Some(b'>') => {
                        s.i += 1;
                        break false;
                    }
                    Some(b'/') if s.b.get(s.i + 1) == Some(&b'>') => {
                        s.i += 2;
                        break true;
                    }
                    Some(_) => {}
                }
                let attr_line = s.line;
                let attr = s.name();
                s.skip_whitespace();
                if attr.is_empty() || s.b.get(s.i) != Some(&b'=') {
                    return Err(s.parse_error(
                        attr_line,
                        format!("malformed attribute in the tag <{name}>: expected NAME=\"VALUE\""),
                    ));
                }
                s.i += 1;
                s.skip_whitespace();
                let quote = match s.b.get(s.i) {
                    Some(&q @ (b'"' | b'\'')) => q,
                    _ => {
                        return Err(s.parse_error(
                            attr_line,
                            format!("the value of attribute {attr} of <{name}> is not quoted"),
                        ))
                    }
                };
                let start = s.i + 1;
                let Some(end) = find(s.b, start, &[quote]) else {
                    return Err(s.parse_error(
                        attr_line,
                        format!("the value of attribute {attr} of <{name}> is not closed"),
                    ));
                };
                let value = text.get(start..end).unwrap_or("");
                s.advance_to(end + 1);
                if attr == "name" && depth <= 2 {
                    id = Some(value);
                }
                if checked {
                    if let Some(&(_, _, count)) =
                        NUMERIC.iter().find(|(e, a, _)| *e == name && *a == attr)
                    {
                        check_number(
                            origin,
                            attr_line,
                            || element_name(&stack, name),
                            attr,
                            value,
                            count,
                        )?;
                    }
                }
            };
            if !closed {
                stack.push(Open { name, id });
            }
        }
    }
    crate::limits::check("links", format!("{origin}: <link> elements"), links)?;
    crate::limits::check("joints", format!("{origin}: <joint> elements"), joints)?;
    Ok(deepest)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        scan(text, "t.urdf").unwrap_err().to_string()
    }

    #[test]
    fn valid_xml_passes_whatever_it_holds() {
        let text = r#"<?xml version="1.0"?>
<!DOCTYPE robot [ <!ELEMENT robot ANY> ]>
<!-- a comment with <tags> and "quotes -->
<robot name="r">
  <link name="a"><visual><geometry><box size="1 2 3"/></geometry></visual></link>
  <joint name="j" type="fixed"><origin xyz="0 0 0.1" rpy='0 0 1e-3'/>
    <parent link="a"/><child link="b"/></joint>
  <link name="b"/>
  <gazebo><x y="not a number > still inside"/><![CDATA[ <a><b><c> ]]></gazebo>
</robot>"#;
        scan(text, "t.urdf").unwrap();
    }

    #[test]
    fn depth_is_refused_at_its_line() {
        let deep = format!("<robot>\n{}", "<a>".repeat(100));
        let e = err(&deep);
        assert!(e.contains("t.urdf: line 2: nesting of XML elements"), "{e}");
        assert!(e.contains("65 levels exceeds the limit of 64"), "{e}");
        // Self-closing and closed elements do not add up.
        let flat = format!("<robot>{}</robot>", "<a><b/></a>".repeat(1000));
        scan(&flat, "t.urdf").unwrap();
    }

    #[test]
    fn entities_are_refused() {
        let e = err(r#"<?xml version="1.0"?>
<!DOCTYPE lolz [
 <!ENTITY lol "lol">
 <!ENTITY lol2 "&lol;&lol;&lol;">
]>
<robot name="&lol2;"/>"#);
        assert!(e.contains("line 3"), "{e}");
        assert!(e.contains("<!ENTITY"), "{e}");
    }

    #[test]
    fn a_word_in_a_number_names_element_and_attribute() {
        let e = err(r#"<robot name="r">
<joint name="j1" type="fixed">
  <origin xyz="0 zero 0.3"/>
</joint></robot>"#);
        assert!(e.contains("joint 'j1' <origin>"), "{e}");
        assert!(e.contains("line 3"), "{e}");
        assert!(
            e.contains("attribute xyz=\"0 zero 0.3\": 'zero' is not a number"),
            "{e}"
        );
        let e =
            err(r#"<robot><link name="l"><inertial><mass value="1 2"/></inertial></link></robot>"#);
        assert!(e.contains("link 'l' <inertial> <mass>"), "{e}");
        assert!(e.contains("expected 1 number, found 2"), "{e}");
        let e = err(
            r#"<robot><link name="l"><collision><geometry><box size="1 2"/></geometry></collision></link></robot>"#,
        );
        assert!(e.contains("expected 3 numbers, found 2"), "{e}");
    }

    #[test]
    fn malformed_tags_name_their_line() {
        assert!(err("<robot>\n<link name=a/>").contains("line 2"));
        assert!(err("<robot>\n<link name=\"a/>").contains("not closed"));
        assert!(err("<robot>\n<!-- open").contains("comment is not closed"));
        assert!(err("<robot>< link/>").contains("does not start a tag"));
    }
}

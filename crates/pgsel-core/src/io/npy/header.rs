//! The `.npy` preamble: magic, format version, header length, and the header itself, a
//! Python dict literal `{'descr': '<f4', 'fortran_order': False, 'shape': (17, 3), }`
//! parsed by a small literal parser (strings, ints, bools, None, tuples, lists, dicts;
//! nesting bounded).
use super::array::{ArrayError, Dtype};
use super::error::NpyError;

/// A parsed `.npy` header.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// The format version.
    pub version: (u8, u8),
    /// The dtype.
    pub dtype: Dtype,
    /// Whether the data is in Fortran order.
    pub fortran: bool,
    /// The shape.
    pub shape: Vec<usize>,
    /// Offset of the first data byte.
    pub data_start: usize,
}

const MAGIC: &[u8] = b"\x93NUMPY";
const MAX_NESTING: usize = 16;

/// Parse the preamble and header of an `.npy` file.
///
/// # Errors
/// [`NpyError::NotNpy`], [`NpyError::Version`], [`NpyError::Header`], and
/// [`NpyError::Array`] for an unsupported dtype.
pub fn parse(bytes: &[u8]) -> Result<Header, NpyError> {
    if !bytes.starts_with(MAGIC) {
        let n = bytes.len().min(MAGIC.len());
        return Err(NpyError::NotNpy(format!(
            "it starts with {:?}, not b'\\x93NUMPY'",
            String::from_utf8_lossy(&bytes[..n])
        )));
    }
    let (major, minor) = match bytes.get(6..8) {
        Some(&[major, minor]) => (major, minor),
        _ => return Err(NpyError::NotNpy("it ends inside the magic string".into())),
    };
    let len_bytes = match (major, minor) {
        (1, 0) => 2,
        (2, 0) | (3, 0) => 4,
        _ => return Err(NpyError::Version { major, minor }),
    };
    let Some(len_field) = bytes.get(8..8 + len_bytes) else {
        return Err(NpyError::Header(
            "the file ends inside the header length".into(),
        ));
    };
    let header_len = len_field
        .iter()
        .rev()
        .fold(0usize, |acc, &b| (acc << 8) | usize::from(b));
    let start = 8 + len_bytes;
    let present = bytes.len() - start;
    if header_len > present {
        return Err(NpyError::Header(format!(
            "header length {header_len} but only {present} bytes follow"
        )));
    }
    let raw = &bytes[start..start + header_len];
    // Versions 1.0 and 2.0 are latin-1, 3.0 is UTF-8.
    let text: String = if major == 3 {
        std::str::from_utf8(raw)
            .map_err(|_| NpyError::Header("version 3.0 header is not UTF-8".into()))?
            .to_string()
    } else {
        raw.iter().map(|&b| char::from(b)).collect()
    };
    let (dtype, fortran, shape) = fields(&text)?;
    Ok(Header {
        version: (major, minor),
        dtype,
        fortran,
        shape,
        data_start: start + header_len,
    })
}

/// The three keys numpy requires, exactly.
fn fields(text: &str) -> Result<(Dtype, bool, Vec<usize>), NpyError> {
    let mut p = Parser {
        s: text.as_bytes(),
        i: 0,
    };
    let lit = p.value(0).map_err(NpyError::Header)?;
    p.ws();
    if p.i != p.s.len() {
        return Err(NpyError::Header(format!(
            "unexpected text after the dict at character {}",
            p.i
        )));
    }
    let Lit::Dict(items) = lit else {
        return Err(NpyError::Header("the header is not a dict".into()));
    };
    let get = |key: &str| {
        items
            .iter()
            .find(|(k, _)| matches!(k, Lit::Str(s) if s == key))
            .map(|(_, v)| v)
            .ok_or_else(|| NpyError::Header(format!("the header has no '{key}'")))
    };
    if items.len() != 3 {
        return Err(NpyError::Header(format!(
            "the header must have exactly 'descr', 'fortran_order' and 'shape', it has {} keys",
            items.len()
        )));
    }
    let dtype = match get("descr")? {
        Lit::Str(d) => Dtype::from_descr(d)?,
        Lit::List(_) => {
            return Err(ArrayError::UnsupportedDtype("structured (a list of fields)".into()).into())
        }
        _ => return Err(NpyError::Header("'descr' is not a string".into())),
    };
    let fortran = match get("fortran_order")? {
        Lit::Bool(b) => *b,
        _ => {
            return Err(NpyError::Header(
                "'fortran_order' is not True or False".into(),
            ))
        }
    };
    let Lit::Tuple(dims) = get("shape")? else {
        return Err(NpyError::Header("'shape' is not a tuple".into()));
    };
    let shape = dims
        .iter()
        .map(|d| match d {
            Lit::Int(i) => usize::try_from(*i)
                .map_err(|_| NpyError::Header(format!("shape dimension {i} is not a size"))),
            _ => Err(NpyError::Header("shape dimension is not an int".into())),
        })
        .collect::<Result<Vec<usize>, NpyError>>()?;
    Ok((dtype, fortran, shape))
}

/// A Python literal, as far as npy headers go.
#[derive(Debug, Clone, PartialEq)]
enum Lit {
    Str(String),
    Int(i128),
    Bool(bool),
    None,
    Tuple(Vec<Lit>),
    List(Vec<Lit>),
    Dict(Vec<(Lit, Lit)>),
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.s.get(self.i).is_some_and(u8::is_ascii_whitespace) {
            self.i += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.ws();
        self.s.get(self.i).copied()
    }

    fn value(&mut self, depth: usize) -> Result<Lit, String> {
        if depth > MAX_NESTING {
            return Err(format!("nested deeper than {MAX_NESTING} levels"));
        }
        let at = self.i;
        match self.peek() {
            Some(b'{') => {
                self.i += 1;
                let mut items = Vec::new();
                while self.peek() != Some(b'}') {
                    let k = self.value(depth + 1)?;
                    if self.peek() != Some(b':') {
                        return Err(format!("expected ':' at character {}", self.i));
                    }
                    self.i += 1;
                    let v = self.value(depth + 1)?;
                    items.push((k, v));
                    if !self.comma(b'}')? {
                        break;
                    }
                }
                self.i += 1;
                Ok(Lit::Dict(items))
            }
            Some(open @ (b'(' | b'[')) => {
                self.i += 1;
                let close = if open == b'(' { b')' } else { b']' };
                let mut items = Vec::new();
                let mut trailing_comma = false;
                while self.peek() != Some(close) {
                    items.push(self.value(depth + 1)?);
                    trailing_comma = self.comma(close)?;
                    if !trailing_comma {
                        break;
                    }
                }
                self.i += 1;
                if open == b'[' {
                    Ok(Lit::List(items))
                } else if items.len() == 1 && !trailing_comma {
                    // `(x)` is x itself, `(x,)` a 1-tuple.
                    Ok(items.remove(0))
                } else {
                    Ok(Lit::Tuple(items))
                }
            }
            Some(q @ (b'\'' | b'"')) => self.string(q),
            Some(b'-' | b'+' | b'0'..=b'9') => {
                let start = self.i;
                self.i += 1;
                while self.s.get(self.i).is_some_and(u8::is_ascii_digit) {
                    self.i += 1;
                }
                let digits = String::from_utf8_lossy(&self.s[start..self.i]).into_owned();
                // Python 2 wrote longs as `17L`.
                if matches!(self.s.get(self.i), Some(b'L' | b'l')) {
                    self.i += 1;
                }
                digits
                    .parse()
                    .map(Lit::Int)
                    .map_err(|_| format!("'{digits}' is not an int of at most 38 digits"))
            }
            Some(b'a'..=b'z' | b'A'..=b'Z') => {
                let start = self.i;
                while self.s.get(self.i).is_some_and(u8::is_ascii_alphanumeric) {
                    self.i += 1;
                }
                match &self.s[start..self.i] {
                    b"True" => Ok(Lit::Bool(true)),
                    b"False" => Ok(Lit::Bool(false)),
                    b"None" => Ok(Lit::None),
                    other => Err(format!(
                        "unexpected name '{}' at character {start}",
                        String::from_utf8_lossy(other)
                    )),
                }
            }
            Some(c) => Err(format!(
                "unexpected '{}' at character {at}",
                char::from(c).escape_default()
            )),
            None => Err("the header ends inside a value".into()),
        }
    }

    /// After an item: `true` past a comma, `false` at the closing bracket.
    fn comma(&mut self, close: u8) -> Result<bool, String> {
        match self.peek() {
            Some(b',') => {
                self.i += 1;
                Ok(true)
            }
            Some(c) if c == close => Ok(false),
            _ => Err(format!(
                "expected ',' or '{}' at character {}",
                char::from(close),
                self.i
            )),
        }
    }

    fn string(&mut self, quote: u8) -> Result<Lit, String> {
        let start = self.i;
        self.i += 1;
        let mut out = Vec::new();
        loop {
            let Some(&c) = self.s.get(self.i) else {
                return Err(format!("unterminated string at character {start}"));
            };
            self.i += 1;
            match c {
                c if c == quote => break,
                b'\\' => {
                    let Some(&e) = self.s.get(self.i) else {
                        return Err(format!("unterminated string at character {start}"));
                    };
                    self.i += 1;
                    out.push(match e {
                        b'n' => b'\n',
                        b't' => b'\t',
                        b'\\' | b'\'' | b'"' => e,
                        _ => return Err(format!("unsupported escape '\\{}'", char::from(e))),
                    });
                }
                _ => out.push(c),
            }
        }
        String::from_utf8(out)
            .map(Lit::Str)
            .map_err(|_| "string is not UTF-8".to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn npy(header: &str) -> Vec<u8> {
        let mut v = b"\x93NUMPY\x01\x00".to_vec();
        v.extend_from_slice(&(header.len() as u16).to_le_bytes());
        v.extend_from_slice(header.as_bytes());
        v
    }

    fn err(header: &str) -> String {
        match parse(&npy(header)) {
            Ok(h) => panic!("accepted {header}: {h:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn numpy_headers_parse() {
        let text = "{'descr': '<f4', 'fortran_order': False, 'shape': (17, 3), }  \n";
        let h = parse(&npy(text)).expect("header");
        assert_eq!(
            (h.fortran, h.shape.clone(), h.dtype.name()),
            (false, vec![17, 3], "float32".to_string())
        );
        assert_eq!(h.data_start, 10 + text.len());
        let h = parse(&npy(
            "{\"shape\": (5L,), \"fortran_order\": True, \"descr\": \">i8\"}",
        ))
        .expect("py2 header");
        assert_eq!(
            (h.fortran, h.shape, h.dtype.big_endian),
            (true, vec![5], true)
        );
        let h = parse(&npy(
            "{'descr': '|b1', 'fortran_order': False, 'shape': ()}",
        ))
        .expect("0-d");
        assert!(h.shape.is_empty());
    }

    #[test]
    fn bad_headers_are_named() {
        let cases = [
            ("{'descr': '<f4', 'fortran_order': False}", "exactly 'descr', 'fortran_order' and 'shape'"),
            ("{'descr': '<f4', 'fortran_order': False, 'shape': (-1,)}", "shape dimension -1 is not a size"),
            ("{'descr': '<f4', 'fortran_order': 0, 'shape': ()}", "'fortran_order' is not True or False"),
            ("{'descr': '<c16', 'fortran_order': False, 'shape': ()}", "unsupported dtype '<c16'"),
            ("{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': ()}", "structured"),
            ("{'descr': '<f4', 'fortran_order': False, 'shape': [3]}", "'shape' is not a tuple"),
            ("{'descr': '<f4', 'fortran_order': False, 'shape': (3,)} x", "unexpected text"),
            ("{'descr': '<f4', 'fortran_order': False, 'shape': (3,)", "expected ',' or '}'"),
            ("{'descr': '<f4', 'fortran_order': False, 'shape': ", "ends inside a value"),
            ("{'descr': '<f4', 'fortran_order': Nope, 'shape': (3,)}", "unexpected name 'Nope'"),
            ("{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999999999999999999999999999999999,)}", "not an int"),
            ("['descr']", "not a dict"),
            ("{'descr: 1}", "unterminated string"),
        ];
        for (header, want) in cases {
            let got = err(header);
            assert!(got.contains(want), "{header}: {got}");
        }
        let deep = format!("{}{}", "(".repeat(40), ")".repeat(40));
        assert!(err(&deep).contains("nested deeper than 16"));
    }

    #[test]
    fn preamble_errors() {
        let e = |b: &[u8]| parse(b).expect_err("bad preamble").to_string();
        assert!(e(b"PK\x03\x04").starts_with("not an npy file"));
        assert!(e(b"\x93NUMPY").contains("inside the magic"));
        assert_eq!(
            e(b"\x93NUMPY\x04\x00"),
            "unsupported npy format version 4.0 (1.0, 2.0 and 3.0 are)"
        );
        assert!(e(b"\x93NUMPY\x02\x00\x10").contains("inside the header length"));
        assert!(e(b"\x93NUMPY\x02\x00\xff\xff\xff\xff{}")
            .contains("header length 4294967295 but only 2 bytes follow"));
        assert!(e(b"\x93NUMPY\x03\x00\x02\x00\x00\x00\xff\xfe").contains("not UTF-8"));
    }
}

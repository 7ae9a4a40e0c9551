//! Decoders for opcode arguments: LONG1/LONG4 integers, Python 2 `repr` strings
//! (STRING), `raw-unicode-escape` text (UNICODE), and the opcodes' `pickletools` names.

/// A little-endian two's complement integer (LONG1 / LONG4) as `i64`, if it fits.
pub fn long_le(bytes: &[u8]) -> Option<i64> {
    let Some(&last) = bytes.last() else {
        return Some(0);
    };
    let negative = last & 0x80 != 0;
    let pad = if negative { 0xff } else { 0x00 };
    let (low, high) = bytes.split_at(bytes.len().min(8));
    if high.iter().any(|&b| b != pad) {
        return None;
    }
    let mut buf = [pad; 8];
    buf[..low.len()].copy_from_slice(low);
    let v = i64::from_le_bytes(buf);
    // The sign of the 8-byte value must be the sign of the whole number.
    ((v < 0) == negative).then_some(v)
}

/// The bytes of a Python 2 `repr()` of a str: quoted with ' or ", with backslash escapes.
pub fn unquote(text: &str) -> Option<Vec<u8>> {
    let b = text.as_bytes();
    let quote = *b.first()?;
    if b.len() < 2 || !(quote == b'\'' || quote == b'"') || b[b.len() - 1] != quote {
        return None;
    }
    let inner = &b[1..b.len() - 1];
    let mut out = Vec::with_capacity(inner.len());
    let mut i = 0;
    while i < inner.len() {
        let c = inner[i];
        i += 1;
        if c != b'\\' {
            out.push(c);
            continue;
        }
        let e = *inner.get(i)?;
        i += 1;
        match e {
            b'n' => out.push(b'\n'),
            b't' => out.push(b'\t'),
            b'r' => out.push(b'\r'),
            b'0'..=b'7' => {
                let mut v = u32::from(e - b'0');
                for _ in 0..2 {
                    match inner.get(i) {
                        Some(&d @ b'0'..=b'7') => {
                            v = v * 8 + u32::from(d - b'0');
                            i += 1;
                        }
                        _ => break,
                    }
                }
                out.push(u8::try_from(v).ok()?);
            }
            b'x' => {
                let hex = std::str::from_utf8(inner.get(i..i + 2)?).ok()?;
                out.push(u8::from_str_radix(hex, 16).ok()?);
                i += 2;
            }
            b'\\' | b'\'' | b'"' => out.push(e),
            _ => {
                out.push(b'\\');
                out.push(e);
            }
        }
    }
    Some(out)
}

/// Python's `raw-unicode-escape` decoding: `\uXXXX` and `\UXXXXXXXX`, the rest as is.
pub fn raw_unicode_unescape(text: &str) -> Option<String> {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find('\\') {
        out.push_str(&rest[..i]);
        let after = &rest[i + 1..];
        let width = match after.chars().next() {
            Some('u') => 4,
            Some('U') => 8,
            _ => {
                out.push('\\');
                rest = after;
                continue;
            }
        };
        let hex = after.get(1..1 + width)?;
        out.push(char::from_u32(u32::from_str_radix(hex, 16).ok()?)?);
        rest = &after[1 + width..];
    }
    out.push_str(rest);
    Some(out)
}

/// The `pickletools` name of an opcode byte.
pub fn opcode_name(code: u8) -> &'static str {
    const NAMES: &[(u8, &str)] = &[
        (b'(', "MARK"),
        (b'.', "STOP"),
        (b'0', "POP"),
        (b'1', "POP_MARK"),
        (b'2', "DUP"),
        (b'F', "FLOAT"),
        (b'I', "INT"),
        (b'J', "BININT"),
        (b'K', "BININT1"),
        (b'L', "LONG"),
        (b'M', "BININT2"),
        (b'N', "NONE"),
        (b'P', "PERSID"),
        (b'Q', "BINPERSID"),
        (b'R', "REDUCE"),
        (b'S', "STRING"),
        (b'T', "BINSTRING"),
        (b'U', "SHORT_BINSTRING"),
        (b'V', "UNICODE"),
        (b'X', "BINUNICODE"),
        (b'a', "APPEND"),
        (b'b', "BUILD"),
        (b'c', "GLOBAL"),
        (b'd', "DICT"),
        (b'}', "EMPTY_DICT"),
        (b'e', "APPENDS"),
        (b'g', "GET"),
        (b'h', "BINGET"),
        (b'i', "INST"),
        (b'j', "LONG_BINGET"),
        (b'l', "LIST"),
        (b']', "EMPTY_LIST"),
        (b'o', "OBJ"),
        (b'p', "PUT"),
        (b'q', "BINPUT"),
        (b'r', "LONG_BINPUT"),
        (b's', "SETITEM"),
        (b't', "TUPLE"),
        (b')', "EMPTY_TUPLE"),
        (b'u', "SETITEMS"),
        (b'G', "BINFLOAT"),
        (0x80, "PROTO"),
        (0x81, "NEWOBJ"),
        (0x82, "EXT1"),
        (0x83, "EXT2"),
        (0x84, "EXT4"),
        (0x85, "TUPLE1"),
        (0x86, "TUPLE2"),
        (0x87, "TUPLE3"),
        (0x88, "NEWTRUE"),
        (0x89, "NEWFALSE"),
        (0x8a, "LONG1"),
        (0x8b, "LONG4"),
        (b'B', "BINBYTES"),
        (b'C', "SHORT_BINBYTES"),
        (0x8c, "SHORT_BINUNICODE"),
        (0x8d, "BINUNICODE8"),
        (0x8e, "BINBYTES8"),
        (0x8f, "EMPTY_SET"),
        (0x90, "ADDITEMS"),
        (0x91, "FROZENSET"),
        (0x92, "NEWOBJ_EX"),
        (0x93, "STACK_GLOBAL"),
        (0x94, "MEMOIZE"),
        (0x95, "FRAME"),
        (0x96, "BYTEARRAY8"),
        (0x97, "NEXT_BUFFER"),
        (0x98, "READONLY_BUFFER"),
    ];
    NAMES
        .iter()
        .find(|(c, _)| *c == code)
        .map_or("unknown opcode", |(_, n)| n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn longs_decode_as_python_does() {
        assert_eq!(long_le(&[]), Some(0));
        assert_eq!(long_le(&[0xff]), Some(-1));
        assert_eq!(long_le(&[0x80, 0x00]), Some(128));
        assert_eq!(long_le(&[0, 0, 0, 0, 0, 0, 0, 0x80]), Some(i64::MIN));
        assert_eq!(long_le(&[0, 0, 0, 0, 0, 0, 0, 0x80, 0x00]), None); // 2^63
        assert_eq!(
            long_le(&[0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff]),
            Some(-1)
        );
        assert_eq!(long_le(&[1, 0, 0, 0, 0, 0, 0, 0, 1]), None);
    }

    #[test]
    fn text_escapes() {
        assert_eq!(unquote(r"'a\'b\x41\n\101'"), Some(b"a'bA\nA".to_vec()));
        assert_eq!(unquote("'unterminated"), None);
        assert_eq!(
            raw_unicode_unescape(r"x\u00e9\U0001F600\z"),
            Some("xé😀\\z".to_string())
        );
        assert_eq!(raw_unicode_unescape(r"\u12"), None);
        assert_eq!(raw_unicode_unescape(r"\ud800"), None);
    }

    #[test]
    fn every_opcode_has_its_name() {
        assert_eq!(opcode_name(0x93), "STACK_GLOBAL");
        assert_eq!(opcode_name(b'R'), "REDUCE");
        assert_eq!(opcode_name(0xff), "unknown opcode");
    }
}

//! The pickle stack machine: one pass over the opcodes (protocols 0–5, as
//! `pickletools` documents them), building nodes in the [`Arena`]. Nothing is looked up
//! or called: GLOBAL names are checked against the allow-list, REDUCE and BUILD go to
//! [`super::numpy`], and every opcode that could reach other code is refused.
use std::collections::HashMap;

use super::codec::{long_le, opcode_name, raw_unicode_unescape, unquote};
use super::node::{shorten, Arena, Global, Node, H};
use super::numpy;
use super::value::PickleError;

/// Most memo entries a pickle may define.
pub const MAX_MEMO: usize = 1 << 20;

/// Run the pickle in `input` to its STOP; the arena and the handle of the result.
///
/// # Errors
/// Any [`PickleError`]; the first one stops the run.
pub fn run(input: &[u8], budget: usize) -> Result<(Arena, H), PickleError> {
    let mut m = Machine {
        input,
        pos: 0,
        at: 0,
        op: "",
        arena: Arena::new(budget),
        stack: Vec::new(),
        marks: Vec::new(),
        memo: HashMap::new(),
    };
    let root = m.run()?;
    Ok((m.arena, root))
}

struct Machine<'a> {
    input: &'a [u8],
    /// Next byte to read.
    pos: usize,
    /// Offset of the opcode being executed.
    at: usize,
    /// Its name.
    op: &'static str,
    arena: Arena,
    stack: Vec<H>,
    /// Stack lengths at each open MARK.
    marks: Vec<usize>,
    memo: HashMap<u64, H>,
}

type R<T> = Result<T, PickleError>;

impl<'a> Machine<'a> {
    fn bad<T>(&self, message: impl Into<String>) -> R<T> {
        Err(PickleError::Malformed {
            opcode: self.op,
            at: self.at,
            message: message.into(),
        })
    }

    fn forbid<T>(&self, why: impl Into<String>) -> R<T> {
        Err(PickleError::ForbiddenOpcode {
            opcode: self.op,
            at: self.at,
            why: why.into(),
        })
    }

    fn take(&mut self, n: usize) -> R<&'a [u8]> {
        let rest = self.input.len() - self.pos;
        if n > rest {
            return Err(PickleError::Truncated {
                at: self.pos,
                what: format!("{} needs {n} bytes, {rest} present", self.op),
            });
        }
        let bytes = &self.input[self.pos..self.pos + n];
        self.pos += n;
        Ok(bytes)
    }

    fn uint(&mut self, n: usize) -> R<u64> {
        let b = self.take(n)?;
        Ok(b.iter()
            .rev()
            .fold(0u64, |acc, &x| (acc << 8) | u64::from(x)))
    }

    /// A length read as `n` little-endian bytes, checked against what is left to read.
    fn len(&mut self, n: usize) -> R<usize> {
        let v = self.uint(n)?;
        usize::try_from(v).map_err(|_| PickleError::Truncated {
            at: self.pos,
            what: format!("{} claims {v} bytes", self.op),
        })
    }

    fn line_bytes(&mut self) -> R<&'a [u8]> {
        let rest = &self.input[self.pos..];
        let Some(end) = rest.iter().position(|&b| b == b'\n') else {
            return Err(PickleError::Truncated {
                at: self.pos,
                what: format!("{} needs a line ending in a newline", self.op),
            });
        };
        self.pos += end + 1;
        Ok(&rest[..end])
    }

    fn line(&mut self) -> R<&'a str> {
        let bytes = self.line_bytes()?;
        match std::str::from_utf8(bytes) {
            Ok(s) => Ok(s),
            Err(_) => self.bad("its text argument is not UTF-8"),
        }
    }

    fn push(&mut self, node: Node) -> R<()> {
        let h = self.arena.push(node)?;
        self.stack.push(h);
        Ok(())
    }

    fn floor(&self) -> usize {
        self.marks.last().copied().unwrap_or(0)
    }

    fn pop(&mut self) -> R<H> {
        if self.stack.len() <= self.floor() {
            return self.bad("stack underflow");
        }
        self.stack
            .pop()
            .map_or_else(|| self.bad("stack underflow"), Ok)
    }

    fn top(&self) -> R<H> {
        if self.stack.len() <= self.floor() {
            return self.bad("stack underflow");
        }
        self.stack
            .last()
            .copied()
            .map_or_else(|| self.bad("stack underflow"), Ok)
    }

    fn pop_mark(&mut self) -> R<Vec<H>> {
        match self.marks.pop() {
            Some(mark) => Ok(self.stack.split_off(mark)),
            None => self.bad("no MARK to pop to"),
        }
    }

    fn memo_put(&mut self, key: u64) -> R<()> {
        let top = self.top()?;
        if self.memo.len() >= MAX_MEMO && !self.memo.contains_key(&key) {
            return Err(PickleError::Limit(format!(
                "more than {MAX_MEMO} memo entries"
            )));
        }
        self.memo.insert(key, top);
        Ok(())
    }

    fn memo_get(&mut self, key: u64) -> R<()> {
        match self.memo.get(&key) {
            Some(&h) => {
                self.stack.push(h);
                Ok(())
            }
            None => self.bad(format!("memo key {key} was never stored")),
        }
    }

    fn int(&self, v: Option<i64>, text: &str) -> R<Node> {
        match v {
            Some(i) => Ok(Node::Int(i)),
            None => self.bad(format!("integer {} does not fit in 64 bits", shorten(text))),
        }
    }

    /// INT / LONG text: decimal digits with an optional sign.
    fn int_text(&self, digits: &str, text: &str) -> R<Node> {
        use std::num::IntErrorKind::{NegOverflow, PosOverflow};
        match digits.trim().parse::<i64>() {
            Ok(i) => Ok(Node::Int(i)),
            Err(e) if matches!(e.kind(), PosOverflow | NegOverflow) => self.int(None, text),
            Err(_) => self.bad(format!("'{}' is not an integer", shorten(text))),
        }
    }

    fn global(&mut self, module: &str, name: &str) -> R<()> {
        let g = Global::lookup(module, name)?;
        self.push(Node::Global(g))
    }

    fn class_name(&self, h: Option<H>) -> String {
        match h.map(|h| self.arena.get(h)) {
            Some(Node::Global(g)) => format!("it would instantiate '{}'", g.name()),
            _ => "it would instantiate a class".to_string(),
        }
    }

    /// Items popped to the MARK (or given) as a list node, appended to the list below.
    fn extend_list(&mut self, items: Vec<H>) -> R<()> {
        let list = self.top()?;
        match self.arena.get_mut(list) {
            Some(Node::List(v)) => {
                v.extend(items);
                Ok(())
            }
            _ => {
                let kind = self.arena.get(list).kind();
                self.bad(format!("appending to a {kind}, not a list"))
            }
        }
    }

    fn set_items(&mut self, items: Vec<H>) -> R<()> {
        if !items.len().is_multiple_of(2) {
            return self.bad("an odd number of keys and values");
        }
        let dict = self.top()?;
        match self.arena.get_mut(dict) {
            Some(Node::Dict(d)) => {
                d.extend(items.chunks_exact(2).map(|kv| (kv[0], kv[1])));
                Ok(())
            }
            _ => {
                let kind = self.arena.get(dict).kind();
                self.bad(format!("setting items of a {kind}, not a dict"))
            }
        }
    }

    fn pairs(&self, items: &[H]) -> R<Vec<(H, H)>> {
        if !items.len().is_multiple_of(2) {
            return self.bad("an odd number of keys and values");
        }
        Ok(items.chunks_exact(2).map(|kv| (kv[0], kv[1])).collect())
    }

    fn str_node(&self, bytes: &[u8]) -> R<Node> {
        match std::str::from_utf8(bytes) {
            Ok(s) => Ok(Node::Str(s.to_string())),
            Err(_) => self.bad("string is not valid UTF-8"),
        }
    }

    /// A Python 2 `str` (STRING, BINSTRING, SHORT_BINSTRING): read as Python 3 does by
    /// default, as ASCII text.
    fn ascii_node(&self, bytes: &[u8]) -> R<Node> {
        if bytes.is_ascii() {
            self.str_node(bytes)
        } else {
            self.bad("Python 2 str is not ASCII")
        }
    }

    fn run(&mut self) -> R<H> {
        loop {
            self.at = self.pos;
            let Some(&code) = self.input.get(self.pos) else {
                return Err(PickleError::Truncated {
                    at: self.pos,
                    what: "the stream ends before its STOP opcode".into(),
                });
            };
            self.pos += 1;
            self.op = opcode_name(code);
            match code {
                b'(' => self.marks.push(self.stack.len()),
                b'.' => return self.pop(),
                b'0' => {
                    if self.stack.len() > self.floor() {
                        self.pop()?;
                    } else {
                        self.pop_mark()?;
                    }
                }
                b'1' => {
                    self.pop_mark()?;
                }
                b'2' => {
                    let top = self.top()?;
                    self.stack.push(top);
                }
                b'F' => {
                    let text = self.line()?;
                    match text.trim().parse::<f64>() {
                        Ok(f) => self.push(Node::Float(f))?,
                        Err(_) => return self.bad(format!("'{}' is not a float", shorten(text))),
                    }
                }
                b'I' => {
                    let text = self.line()?;
                    let node = match text {
                        "00" => Node::Bool(false),
                        "01" => Node::Bool(true),
                        _ => self.int_text(text, text)?,
                    };
                    self.push(node)?;
                }
                b'L' => {
                    let text = self.line()?;
                    let digits = text.trim().trim_end_matches('L');
                    let node = self.int_text(digits, text)?;
                    self.push(node)?;
                }
                b'J' => {
                    let v = self.uint(4)? as u32 as i32;
                    self.push(Node::Int(i64::from(v)))?;
                }
                b'K' => {
                    let v = self.uint(1)?;
                    self.push(Node::Int(v as i64))?;
                }
                b'M' => {
                    let v = self.uint(2)?;
                    self.push(Node::Int(v as i64))?;
                }
                0x8a | 0x8b => {
                    let n = if code == 0x8a {
                        self.len(1)?
                    } else {
                        self.signed_len()?
                    };
                    let bytes = self.take(n)?;
                    let node = self.int(long_le(bytes), &format!("of {n} bytes"))?;
                    self.push(node)?;
                }
                b'G' => {
                    let v = self.uint(8)?;
                    // BINFLOAT is big-endian; `uint` read little-endian.
                    self.push(Node::Float(f64::from_bits(v.swap_bytes())))?;
                }
                b'N' => self.push(Node::None)?,
                0x88 => self.push(Node::Bool(true))?,
                0x89 => self.push(Node::Bool(false))?,
                b'S' => {
                    let text = self.line()?;
                    let bytes = unquote(text.trim_end())
                        .map_or_else(|| self.bad("STRING argument is not a quoted string"), Ok)?;
                    let node = self.ascii_node(&bytes)?;
                    self.push(node)?;
                }
                b'T' | b'U' => {
                    let n = if code == b'U' {
                        self.len(1)?
                    } else {
                        self.signed_len()?
                    };
                    let bytes = self.take(n)?;
                    let node = self.ascii_node(bytes)?;
                    self.push(node)?;
                }
                b'V' => {
                    // raw-unicode-escape: latin-1 bytes, `\uXXXX` above U+00FF.
                    let text: String = self.line_bytes()?.iter().map(|&b| char::from(b)).collect();
                    let s = raw_unicode_unescape(&text)
                        .map_or_else(|| self.bad("UNICODE argument has a bad \\u escape"), Ok)?;
                    self.push(Node::Str(s))?;
                }
                b'X' | 0x8c | 0x8d => {
                    let n = match code {
                        b'X' => self.len(4)?,
                        0x8c => self.len(1)?,
                        _ => self.len(8)?,
                    };
                    let bytes = self.take(n)?;
                    let node = self.str_node(bytes)?;
                    self.push(node)?;
                }
                b'B' | b'C' | 0x8e | 0x96 => {
                    let n = match code {
                        b'B' => self.len(4)?,
                        b'C' => self.len(1)?,
                        _ => self.len(8)?,
                    };
                    let bytes = self.take(n)?;
                    self.push(Node::Bytes(bytes.to_vec()))?;
                }
                b']' => self.push(Node::List(Vec::new()))?,
                b'l' => {
                    let items = self.pop_mark()?;
                    self.push(Node::List(items))?;
                }
                b'a' => {
                    let v = self.pop()?;
                    self.extend_list(vec![v])?;
                }
                b'e' => {
                    let items = self.pop_mark()?;
                    self.extend_list(items)?;
                }
                b')' => self.push(Node::Tuple(Vec::new()))?,
                b't' => {
                    let items = self.pop_mark()?;
                    self.push(Node::Tuple(items))?;
                }
                0x85..=0x87 => {
                    let n = usize::from(code - 0x84);
                    let mut items = Vec::with_capacity(n);
                    for _ in 0..n {
                        items.push(self.pop()?);
                    }
                    items.reverse();
                    self.push(Node::Tuple(items))?;
                }
                b'}' => self.push(Node::Dict(Vec::new()))?,
                b'd' => {
                    let items = self.pop_mark()?;
                    let pairs = self.pairs(&items)?;
                    self.push(Node::Dict(pairs))?;
                }
                b's' => {
                    let v = self.pop()?;
                    let k = self.pop()?;
                    self.set_items(vec![k, v])?;
                }
                b'u' => {
                    let items = self.pop_mark()?;
                    self.set_items(items)?;
                }
                0x8f..=0x91 => return self.bad("sets have no value form here"),
                b'g' => {
                    let text = self.line()?;
                    let key = self.memo_key(text)?;
                    self.memo_get(key)?;
                }
                b'h' | b'j' => {
                    let key = self.uint(if code == b'h' { 1 } else { 4 })?;
                    self.memo_get(key)?;
                }
                b'p' => {
                    let text = self.line()?;
                    let key = self.memo_key(text)?;
                    self.memo_put(key)?;
                }
                b'q' | b'r' => {
                    let key = self.uint(if code == b'q' { 1 } else { 4 })?;
                    self.memo_put(key)?;
                }
                0x94 => {
                    let key = self.memo.len() as u64;
                    self.memo_put(key)?;
                }
                b'c' => {
                    let module = self.line()?;
                    let name = self.line()?;
                    self.global(module, name)?;
                }
                0x93 => {
                    let name = self.pop()?;
                    let module = self.pop()?;
                    match (self.arena.get(module).clone(), self.arena.get(name).clone()) {
                        (Node::Str(m), Node::Str(n)) => self.global(&m, &n)?,
                        _ => return self.bad("module and name must be str"),
                    }
                }
                b'R' => {
                    let args = self.pop()?;
                    let callable = self.pop()?;
                    let node = numpy::reduce(&mut self.arena, callable, args, self.at)?;
                    self.push(node)?;
                }
                b'b' => {
                    let state = self.pop()?;
                    let obj = self.top()?;
                    numpy::build(&mut self.arena, obj, state, self.at)?;
                }
                b'i' => {
                    let module = self.line()?;
                    let name = self.line()?;
                    let what = shorten(&format!("{module}.{name}"));
                    return self.forbid(format!("it would instantiate '{what}'"));
                }
                b'o' => {
                    let class = self.marks.last().and_then(|&m| self.stack.get(m).copied());
                    return self.forbid(self.class_name(class));
                }
                0x81 | 0x92 => {
                    let back = if code == 0x81 { 2 } else { 3 };
                    let class = self
                        .stack
                        .len()
                        .checked_sub(back)
                        .and_then(|i| self.stack.get(i).copied());
                    return self.forbid(self.class_name(class));
                }
                b'P' | b'Q' => {
                    return self.forbid("persistent ids are resolved by the pickler's own code")
                }
                0x82..=0x84 => {
                    return self
                        .forbid("it would look a class up in the copyreg extension registry")
                }
                0x97 => return self.forbid("out-of-band buffers are not available"),
                0x98 => {
                    self.top()?;
                }
                0x80 => {
                    let v = self.uint(1)?;
                    if v > 5 {
                        return self.bad(format!("pickle protocol {v} (0 to 5 are known)"));
                    }
                }
                0x95 => {
                    let n = self.len(8)?;
                    if n > self.input.len() - self.pos {
                        return Err(PickleError::Truncated {
                            at: self.pos,
                            what: format!(
                                "FRAME of {n} bytes, {} present",
                                self.input.len() - self.pos
                            ),
                        });
                    }
                }
                byte => return Err(PickleError::UnknownOpcode { byte, at: self.at }),
            }
        }
    }

    fn signed_len(&mut self) -> R<usize> {
        let v = self.uint(4)? as u32 as i32;
        match usize::try_from(v) {
            Ok(n) => Ok(n),
            Err(_) => self.bad(format!("negative length {v}")),
        }
    }

    fn memo_key(&self, text: &str) -> R<u64> {
        match text.trim().parse() {
            Ok(k) => Ok(k),
            Err(_) => self.bad(format!("'{}' is not a memo key", shorten(text))),
        }
    }
}

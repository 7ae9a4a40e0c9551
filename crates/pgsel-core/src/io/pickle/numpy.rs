//! REDUCE and BUILD on the allow-listed globals, in exactly the shapes numpy's
//! `__reduce__` produces; nothing is called, each shape is decoded by hand:
//!
//! - `_codecs.encode(text, 'latin1')` → bytes (each character one byte);
//! - `numpy.dtype(code, align, copy)` → a dtype, BUILD `(3|4, order, None, None, None,
//!   elsize, alignment, flags[, metadata])` sets its byte order;
//! - `_reconstruct(numpy.ndarray, (0,), b'b')` → an array, BUILD `([1,] shape, dtype,
//!   fortran, data)` fills it: raw bytes for a numeric dtype, a list of items in C order
//!   for an object dtype;
//! - `scalar(dtype, bytes)` → an int, float or bool;
//! - `_frombuffer(bytes, dtype, shape, order)` → an array (protocol 5).
use super::node::{Arena, Global, Node, H};
use super::value::PickleError;
use crate::io::npy::array::{byte_count, decode, ArrayError, Dtype, Kind};

fn bad(opcode: &'static str, at: usize, message: String) -> PickleError {
    PickleError::Malformed {
        opcode,
        at,
        message,
    }
}

/// The result of REDUCE `callable(*args)`.
///
/// # Errors
/// [`PickleError::Malformed`] for any call numpy does not make, [`PickleError::Array`]
/// for an unsupported dtype or a data size that does not match the shape.
pub fn reduce(arena: &mut Arena, callable: H, args: H, at: usize) -> Result<Node, PickleError> {
    let err = |m: String| bad("REDUCE", at, m);
    let g = match arena.get(callable) {
        Node::Global(g) => *g,
        other => return Err(err(format!("calling a {} is not allowed", other.kind()))),
    };
    let args: Vec<H> = match arena.get(args) {
        Node::Tuple(a) => a.clone(),
        other => {
            return Err(err(format!(
                "{} called with a {}, not a tuple",
                g.name(),
                other.kind()
            )))
        }
    };
    let arg = |i: usize| args.get(i).map_or(&Node::None, |&h| arena.get(h));
    let count = |n: usize| {
        if args.len() == n {
            Ok(())
        } else {
            Err(err(format!(
                "{} takes {n} arguments here, not {}",
                g.name(),
                args.len()
            )))
        }
    };
    let wrong = |what: &str, i: usize| {
        err(format!(
            "{} argument {} must be {what}, not {}",
            g.name(),
            i + 1,
            arg(i).kind()
        ))
    };
    match g {
        Global::Encode => {
            count(2)?;
            let (Node::Str(text), Node::Str(codec)) = (arg(0), arg(1)) else {
                return Err(err("_codecs.encode must get (str, 'latin1')".into()));
            };
            if codec != "latin1" && codec != "latin-1" {
                return Err(err(format!(
                    "_codecs.encode with codec '{codec}' (only 'latin1' is allowed)"
                )));
            }
            let bytes: Option<Vec<u8>> = text.chars().map(|c| u8::try_from(c).ok()).collect();
            let bytes = bytes.ok_or_else(|| err("_codecs.encode text is not latin-1".into()))?;
            arena.charge(bytes.len())?;
            Ok(Node::Bytes(bytes))
        }
        Global::Dtype => {
            count(3)?;
            let Node::Str(code) = arg(0) else {
                return Err(wrong("a str", 0));
            };
            let dtype = Dtype::from_code('=', code)
                .ok_or_else(|| ArrayError::UnsupportedDtype(code.clone()))?;
            Ok(Node::Dtype {
                code: code.clone(),
                dtype,
                built: false,
            })
        }
        Global::Reconstruct => {
            count(3)?;
            if !matches!(arg(0), Node::Global(Global::Ndarray)) {
                return Err(err(format!(
                    "_reconstruct of {} (only numpy.ndarray is allowed)",
                    arg(0).kind()
                )));
            }
            if !matches!(arg(1), Node::Tuple(_)) {
                return Err(wrong("a shape tuple", 1));
            }
            if !matches!(arg(2), Node::Bytes(_) | Node::Str(_)) {
                return Err(wrong("a type code", 2));
            }
            Ok(Node::NewArray)
        }
        Global::Scalar => {
            count(2)?;
            let Node::Dtype { dtype, .. } = arg(0) else {
                return Err(wrong("a numpy.dtype", 0));
            };
            let Node::Bytes(b) = arg(1) else {
                return Err(wrong("bytes", 1));
            };
            if b.len() != dtype.size {
                return Err(err(format!(
                    "a {} scalar needs {} bytes, not {}",
                    dtype.name(),
                    dtype.size,
                    b.len()
                )));
            }
            match dtype.kind {
                Kind::Bool => Ok(Node::Bool(b.iter().any(|&x| x != 0))),
                Kind::Float => Ok(Node::Float(dtype.to_f64(b))),
                Kind::Int | Kind::UInt => dtype.to_i64(b).map(Node::Int).ok_or_else(|| {
                    err(format!(
                        "{} scalar {} does not fit in a 64-bit signed integer",
                        dtype.name(),
                        dtype.to_f64(b)
                    ))
                }),
                Kind::Object => Err(err("object scalars are not allowed".into())),
            }
        }
        Global::FromBuffer => {
            count(4)?;
            let Node::Bytes(buf) = arg(0) else {
                return Err(wrong("bytes", 0));
            };
            let Node::Dtype { dtype, .. } = arg(1) else {
                return Err(wrong("a numpy.dtype", 1));
            };
            let shape =
                shape_of(arena, arg(2)).map_err(|m| err(format!("_frombuffer shape: {m}")))?;
            let fortran = match arg(3) {
                Node::Str(o) if o == "C" => false,
                Node::Str(o) if o == "F" => true,
                _ => return Err(wrong("'C' or 'F'", 3)),
            };
            let array = decode(dtype, &shape, fortran, buf, "pickle state")?;
            arena.charge(array.data.len())?;
            Ok(Node::Array(array))
        }
        Global::Ndarray => Err(err(
            "calling numpy.ndarray is not allowed (numpy pickles arrays through _reconstruct)"
                .into(),
        )),
    }
}

/// BUILD: set the state of the object at `obj` (a dtype or an array awaiting it).
///
/// # Errors
/// [`PickleError::Malformed`] for any other object or a state numpy does not produce,
/// [`PickleError::Array`] for data that does not match its shape and dtype.
pub fn build(arena: &mut Arena, obj: H, state: H, at: usize) -> Result<(), PickleError> {
    let err = |m: String| bad("BUILD", at, m);
    let refuse = |node: &Node| {
        err(format!(
            "BUILD on a {} is not allowed (only numpy.dtype and numpy.ndarray states are)",
            node.kind()
        ))
    };
    if !matches!(
        arena.get(obj),
        Node::Dtype { built: false, .. } | Node::NewArray
    ) {
        return Err(refuse(arena.get(obj)));
    }
    let items: Vec<H> = match arena.get(state) {
        Node::Tuple(items) => items.clone(),
        other => {
            return Err(err(format!(
                "state of a {} must be a tuple, not {}",
                arena.get(obj).kind(),
                other.kind()
            )))
        }
    };
    let item = |i: usize| items.get(i).map_or(&Node::None, |&h| arena.get(h));
    let node = match arena.get(obj) {
        Node::Dtype {
            code, built: false, ..
        } => {
            if !(items.len() == 8 || items.len() == 9) || !matches!(item(0), Node::Int(3 | 4)) {
                return Err(err("numpy.dtype state must be (3 or 4, byteorder, None, None, None, elsize, alignment, flags[, metadata])".into()));
            }
            let order = match item(1) {
                Node::Str(s) if s.chars().count() == 1 => s.chars().next().unwrap_or(' '),
                _ => return Err(err("numpy.dtype byte order must be one character".into())),
            };
            if (2..5).any(|i| !matches!(item(i), Node::None)) {
                return Err(ArrayError::UnsupportedDtype(format!(
                    "{order}{code} with subarray or fields (structured)"
                ))
                .into());
            }
            if !matches!(item(8), Node::None) && !matches!(item(8), Node::Dict(d) if d.is_empty()) {
                return Err(
                    ArrayError::UnsupportedDtype(format!("{order}{code} with metadata")).into(),
                );
            }
            let dtype = Dtype::from_code(order, code)
                .ok_or_else(|| ArrayError::UnsupportedDtype(format!("{order}{code}")))?;
            Node::Dtype {
                code: code.clone(),
                dtype,
                built: true,
            }
        }
        Node::NewArray => {
            // numpy writes (version, shape, dtype, is_fortran, data); it also reads the
            // 4-tuple without the version.
            let skip = match items.len() {
                5 if matches!(item(0), Node::Int(1)) => 1,
                4 => 0,
                _ => {
                    return Err(err(
                        "numpy.ndarray state must be (1, shape, dtype, is_fortran, data)".into(),
                    ))
                }
            };
            let shape =
                shape_of(arena, item(skip)).map_err(|m| err(format!("ndarray shape: {m}")))?;
            let Node::Dtype { dtype, .. } = item(skip + 1) else {
                return Err(err(format!(
                    "ndarray dtype must be a numpy.dtype, not {}",
                    item(skip + 1).kind()
                )));
            };
            let fortran = match item(skip + 2) {
                Node::Bool(b) => *b,
                Node::Int(i @ (0 | 1)) => *i == 1,
                other => {
                    return Err(err(format!(
                        "ndarray is_fortran must be a bool, not {}",
                        other.kind()
                    )))
                }
            };
            match (dtype.kind, item(skip + 3)) {
                (Kind::Object, Node::List(list)) => {
                    let (n, _) = byte_count(&shape, dtype)?;
                    if list.len() != n {
                        return Err(err(format!(
                            "object ndarray of shape {:?} needs {n} items, the state has {}",
                            shape,
                            list.len()
                        )));
                    }
                    // Items are listed in C order whatever the memory layout.
                    let items = list.clone();
                    arena.charge(n)?;
                    Node::ObjArray { shape, items }
                }
                (Kind::Object, other) => {
                    return Err(err(format!(
                        "object ndarray data must be a list, not {}",
                        other.kind()
                    )))
                }
                (_, Node::Bytes(data)) => {
                    let array = decode(dtype, &shape, fortran, data, "pickle state")?;
                    arena.charge(array.data.len())?;
                    Node::Array(array)
                }
                (_, other) => {
                    return Err(err(format!(
                        "{} ndarray data must be bytes, not {}",
                        dtype.name(),
                        other.kind()
                    )))
                }
            }
        }
        other => return Err(refuse(other)),
    };
    if let Some(slot) = arena.get_mut(obj) {
        *slot = node;
    }
    Ok(())
}

/// A shape tuple of non-negative ints.
fn shape_of(arena: &Arena, node: &Node) -> Result<Vec<usize>, String> {
    let Node::Tuple(dims) = node else {
        return Err(format!("must be a tuple, not {}", node.kind()));
    };
    dims.iter()
        .map(|&d| match arena.get(d) {
            Node::Int(i) => usize::try_from(*i).map_err(|_| format!("dimension {i} is negative")),
            other => Err(format!("dimension must be an int, not {}", other.kind())),
        })
        .collect()
}

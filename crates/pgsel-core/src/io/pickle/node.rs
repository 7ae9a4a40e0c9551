//! The unpickler's object graph: an arena of nodes addressed by index (the stack and the
//! memo hold indices, so a list appended to after it was memoized is seen whole through
//! every reference, as in Python), the allow-listed globals, and the conversion of the
//! finished graph into a [`PyValue`] tree under a depth limit and a size budget.
use super::value::{PickleError, PyValue};
use crate::io::npy::array::{Dtype, NdArray};

/// An index into the [`Arena`].
pub type H = usize;

/// Deepest nesting of containers the result may have (a cyclic pickle hits it too).
pub const MAX_DEPTH: usize = 100;

/// The only callables a pickle may name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Global {
    /// `numpy(._core|.core).multiarray._reconstruct`: an empty ndarray awaiting BUILD.
    Reconstruct,
    /// `numpy(._core|.core).multiarray.scalar`: a numpy scalar from dtype and bytes.
    Scalar,
    /// `numpy(._core|.core).numeric._frombuffer`: an ndarray from bytes (protocol 5).
    FromBuffer,
    /// `numpy.ndarray`: only as `_reconstruct`'s first argument.
    Ndarray,
    /// `numpy.dtype`: a dtype from its type code, its byte order set by BUILD.
    Dtype,
    /// `_codecs.encode`: protocol ≤ 2's spelling of bytes, `encode(text, 'latin1')`.
    Encode,
}

impl Global {
    /// The allow-listed global `module.name`, or the error naming it.
    ///
    /// # Errors
    /// [`PickleError::ForbiddenGlobal`] for anything else.
    pub fn lookup(module: &str, name: &str) -> Result<Global, PickleError> {
        let numpy_core = |sub: &str| {
            module
                .strip_prefix("numpy.")
                .and_then(|m| m.strip_prefix("_core.").or_else(|| m.strip_prefix("core.")))
                == Some(sub)
        };
        Ok(match (module, name) {
            (_, "_reconstruct") if numpy_core("multiarray") => Global::Reconstruct,
            (_, "scalar") if numpy_core("multiarray") => Global::Scalar,
            (_, "_frombuffer") if numpy_core("numeric") => Global::FromBuffer,
            ("numpy", "ndarray") => Global::Ndarray,
            ("numpy", "dtype") => Global::Dtype,
            ("_codecs", "encode") => Global::Encode,
            _ => {
                return Err(PickleError::ForbiddenGlobal(shorten(&format!(
                    "{module}.{name}"
                ))))
            }
        })
    }

    /// Its name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Global::Reconstruct => "numpy multiarray._reconstruct",
            Global::Scalar => "numpy multiarray.scalar",
            Global::FromBuffer => "numpy numeric._frombuffer",
            Global::Ndarray => "numpy.ndarray",
            Global::Dtype => "numpy.dtype",
            Global::Encode => "_codecs.encode",
        }
    }
}

/// Text from the input for a message: control characters escaped, at most 80 characters.
pub fn shorten(s: &str) -> String {
    let escaped: String = s.chars().flat_map(char::escape_debug).collect();
    if escaped.chars().count() > 80 {
        let head: String = escaped.chars().take(80).collect();
        format!("{head}…")
    } else {
        escaped
    }
}

/// A Python object under construction.
#[derive(Debug, Clone)]
pub enum Node {
    /// `None`.
    None,
    /// `bool`.
    Bool(bool),
    /// `int`.
    Int(i64),
    /// `float`.
    Float(f64),
    /// `str`.
    Str(String),
    /// `bytes` / `bytearray`.
    Bytes(Vec<u8>),
    /// `tuple`.
    Tuple(Vec<H>),
    /// `list`.
    List(Vec<H>),
    /// `dict`.
    Dict(Vec<(H, H)>),
    /// An allow-listed callable.
    Global(Global),
    /// `numpy.dtype(code, ...)`; `built` once its BUILD set the byte order.
    Dtype {
        /// The type code, e.g. `f4`.
        code: String,
        /// The dtype (native byte order until built).
        dtype: Dtype,
        /// Whether BUILD ran.
        built: bool,
    },
    /// `_reconstruct(ndarray, (0,), b'b')`, awaiting its BUILD.
    NewArray,
    /// A numeric ndarray.
    Array(NdArray),
    /// An object ndarray: its items in C order.
    ObjArray {
        /// Its shape.
        shape: Vec<usize>,
        /// Its items.
        items: Vec<H>,
    },
}

impl Node {
    /// What the node is, for messages: `int`, `tuple`, `numpy.dtype`, ….
    pub fn kind(&self) -> String {
        match self {
            Node::None => "None".into(),
            Node::Bool(_) => "bool".into(),
            Node::Int(_) => "int".into(),
            Node::Float(_) => "float".into(),
            Node::Str(_) => "str".into(),
            Node::Bytes(_) => "bytes".into(),
            Node::Tuple(_) => "tuple".into(),
            Node::List(_) => "list".into(),
            Node::Dict(_) => "dict".into(),
            Node::Global(g) => format!("'{}'", g.name()),
            Node::Dtype { .. } => "numpy.dtype".into(),
            Node::NewArray => "numpy.ndarray without state".into(),
            Node::Array(_) | Node::ObjArray { .. } => "numpy.ndarray".into(),
        }
    }
}

/// All nodes of one unpickling, and the size budget they draw on.
#[derive(Debug)]
pub struct Arena {
    nodes: Vec<Node>,
    budget: usize,
}

impl Arena {
    /// An empty arena that may hold `budget` units (a node, an array element or a
    /// decoded byte is one unit).
    pub fn new(budget: usize) -> Arena {
        Arena {
            nodes: Vec::new(),
            budget,
        }
    }

    /// Take `units` from the budget.
    ///
    /// # Errors
    /// [`PickleError::Limit`] when the budget is spent.
    pub fn charge(&mut self, units: usize) -> Result<(), PickleError> {
        spend(&mut self.budget, units)
    }

    /// Add a node.
    ///
    /// # Errors
    /// [`PickleError::Limit`] when the budget is spent.
    pub fn push(&mut self, node: Node) -> Result<H, PickleError> {
        self.charge(1)?;
        self.nodes.push(node);
        Ok(self.nodes.len() - 1)
    }

    /// The node at `h` (a handle from [`Arena::push`]; `None` otherwise).
    pub fn get(&self, h: H) -> &Node {
        self.nodes.get(h).unwrap_or(&Node::None)
    }

    /// The node at `h`, mutable (`None` for an unknown handle).
    pub fn get_mut(&mut self, h: H) -> Option<&mut Node> {
        self.nodes.get_mut(h)
    }

    /// Convert the graph under `h` into a value tree.
    ///
    /// # Errors
    /// [`PickleError::Limit`] past [`MAX_DEPTH`] or the budget (shared references are
    /// copied, so a small pickle cannot expand into a huge tree),
    /// [`PickleError::Unrepresentable`] for a class, dtype or state-less array.
    pub fn materialize(&mut self, h: H) -> Result<PyValue, PickleError> {
        let mut budget = self.budget;
        let value = self.tree(h, 0, &mut budget);
        self.budget = budget;
        value
    }

    fn tree(&self, h: H, depth: usize, budget: &mut usize) -> Result<PyValue, PickleError> {
        if depth > MAX_DEPTH {
            return Err(PickleError::Limit(format!(
                "containers nested deeper than {MAX_DEPTH} levels"
            )));
        }
        spend(budget, 1)?;
        let all = |hs: &[H], budget: &mut usize| -> Result<Vec<PyValue>, PickleError> {
            hs.iter()
                .map(|&c| self.tree(c, depth + 1, budget))
                .collect()
        };
        Ok(match self.get(h) {
            Node::None => PyValue::None,
            Node::Bool(b) => PyValue::Bool(*b),
            Node::Int(i) => PyValue::Int(*i),
            Node::Float(f) => PyValue::Float(*f),
            Node::Str(s) => {
                spend(budget, s.len())?;
                PyValue::Str(s.clone())
            }
            Node::Bytes(b) => {
                spend(budget, b.len())?;
                PyValue::Bytes(b.clone())
            }
            Node::Tuple(hs) => PyValue::Tuple(all(hs, budget)?),
            Node::List(hs) => PyValue::List(all(hs, budget)?),
            Node::Dict(pairs) => {
                let mut items = Vec::with_capacity(pairs.len());
                for &(k, v) in pairs {
                    items.push((
                        self.tree(k, depth + 1, budget)?,
                        self.tree(v, depth + 1, budget)?,
                    ));
                }
                PyValue::Dict(items)
            }
            Node::Array(a) => {
                spend(budget, a.data.len())?;
                PyValue::Array(a.clone())
            }
            Node::ObjArray { shape, items } => {
                if shape.is_empty() && items.len() == 1 {
                    self.tree(items[0], depth + 1, budget)?
                } else {
                    PyValue::List(all(items, budget)?)
                }
            }
            other @ (Node::Global(_) | Node::Dtype { .. } | Node::NewArray) => {
                return Err(PickleError::Unrepresentable(other.kind()))
            }
        })
    }
}

fn spend(budget: &mut usize, units: usize) -> Result<(), PickleError> {
    *budget = budget.checked_sub(units).ok_or_else(|| {
        PickleError::Limit("more objects and array elements than the input's size allows".into())
    })?;
    Ok(())
}

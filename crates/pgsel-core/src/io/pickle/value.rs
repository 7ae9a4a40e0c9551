//! What the restricted unpickler yields ([`PyValue`]) and how it refuses ([`PickleError`]).
use crate::io::npy::array::{ArrayError, NdArray};

/// A Python value from a pickle, as far as numpy's pickles of arrays, dicts and scalars
/// need.
///
/// A numpy scalar becomes [`PyValue::Int`], [`PyValue::Float`] or [`PyValue::Bool`] per
/// its dtype; a numeric ndarray becomes [`PyValue::Array`]; an object ndarray becomes its
/// single item when 0-d and a [`PyValue::List`] of its items in C order otherwise.
/// `bytearray` reads as [`PyValue::Bytes`]. A dict keeps its items in pickle order.
#[derive(Debug, Clone, PartialEq)]
pub enum PyValue {
    /// `None`.
    None,
    /// `bool` or `numpy.bool_`.
    Bool(bool),
    /// `int` or a numpy integer scalar (values outside `i64` are an error).
    Int(i64),
    /// `float` or a numpy float scalar.
    Float(f64),
    /// `str`.
    Str(String),
    /// `bytes` or `bytearray`.
    Bytes(Vec<u8>),
    /// `tuple`.
    Tuple(Vec<PyValue>),
    /// `list`, or an n-d object array's items in C order.
    List(Vec<PyValue>),
    /// `dict`, items in insertion order.
    Dict(Vec<(PyValue, PyValue)>),
    /// A numeric `numpy.ndarray`.
    Array(NdArray),
}

impl PyValue {
    /// The items of a dict, or `None` for any other value.
    pub fn as_dict(&self) -> Option<&[(PyValue, PyValue)]> {
        match self {
            PyValue::Dict(items) => Some(items),
            _ => None,
        }
    }

    /// The value stored under `key` in a dict (keys compared as numbers when both are
    /// numeric, as Python's `1 == 1.0` does), or `None`.
    pub fn get(&self, key: &PyValue) -> Option<&PyValue> {
        let k = key.as_f64();
        self.as_dict()?
            .iter()
            .find(|(candidate, _)| match (candidate.as_f64(), k) {
                (Some(a), Some(b)) => a == b,
                _ => candidate == key,
            })
            .map(|(_, value)| value)
    }

    /// The numeric array, or `None`.
    pub fn as_array(&self) -> Option<&NdArray> {
        match self {
            PyValue::Array(a) => Some(a),
            _ => None,
        }
    }

    /// A bool, int or float as `f64`, or `None`.
    pub fn as_f64(&self) -> Option<f64> {
        match *self {
            PyValue::Bool(b) => Some(f64::from(u8::from(b))),
            PyValue::Int(i) => Some(i as f64),
            PyValue::Float(f) => Some(f),
            _ => None,
        }
    }
}

/// Why a pickle was refused. Offsets are byte positions in the pickle stream.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PickleError {
    /// A GLOBAL / STACK_GLOBAL outside the allow-list.
    #[error("pickle global '{0}' is not allowed (only numpy array and scalar reconstruction is)")]
    ForbiddenGlobal(String),
    /// An opcode that could run or look up code (PERSID, EXT*, INST, OBJ, NEWOBJ, …).
    #[error("pickle opcode {opcode} at byte {at} is not allowed ({why})")]
    ForbiddenOpcode {
        /// The opcode's name as in `pickletools`.
        opcode: &'static str,
        /// Its offset.
        at: usize,
        /// What it would have done.
        why: String,
    },
    /// A byte that is no pickle opcode.
    #[error("pickle byte {at}: 0x{byte:02x} is not a pickle opcode")]
    UnknownOpcode {
        /// The byte.
        byte: u8,
        /// Its offset.
        at: usize,
    },
    /// The stream ended inside an opcode or before STOP.
    #[error("pickle truncated at byte {at}: {what}")]
    Truncated {
        /// Where.
        at: usize,
        /// What was being read.
        what: String,
    },
    /// A well-formed opcode applied to the wrong operands (stack underflow, a REDUCE or
    /// BUILD numpy never produces, a bad argument).
    #[error("pickle byte {at} ({opcode}): {message}")]
    Malformed {
        /// The opcode's name.
        opcode: &'static str,
        /// Its offset.
        at: usize,
        /// What is wrong.
        message: String,
    },
    /// The result holds an object with no [`PyValue`] form (a bare class or dtype, an
    /// array whose state was never set).
    #[error("pickle result holds {0}, which has no value form")]
    Unrepresentable(String),
    /// A resource bound was hit (nesting depth, memo size, total size).
    #[error("pickle exceeds a limit: {0}")]
    Limit(String),
    /// A numpy array in the pickle has an unsupported dtype or a wrong data size.
    #[error("pickled array: {0}")]
    Array(#[from] ArrayError),
}

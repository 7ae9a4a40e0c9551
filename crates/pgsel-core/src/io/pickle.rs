//! A restricted unpickler for the pickles numpy writes: object arrays (`np.save` /
//! `np.savez` of dicts, lists, arrays), numeric arrays and numpy scalars, in protocols 0
//! to 5, from numpy 1.x (`numpy.core`) and 2.x (`numpy._core`).
//!
//! It never executes anything. It is a stack machine over the opcodes (`machine`) that
//! accepts GLOBAL / STACK_GLOBAL only for the allow-list
//! (`numpy(._core|.core).multiarray._reconstruct`, `…multiarray.scalar`,
//! `numpy(._core|.core).numeric._frombuffer` (protocol 5's array form), `numpy.ndarray`,
//! `numpy.dtype`, `_codecs.encode`) and decodes REDUCE and BUILD on those objects in the
//! shapes numpy produces, by hand (`numpy`); any other global, INST / OBJ / NEWOBJ,
//! persistent ids, the extension registry and out-of-band buffers are refused with an
//! error naming them.
//!
//! Resources are bounded by the input: the result holds at most about four units (a node,
//! an array element, a byte) per input byte, containers nest at most
//! [`MAX_DEPTH`](crate::io::pickle::MAX_DEPTH) deep, the memo holds at most
//! [`MAX_MEMO`](crate::io::pickle::MAX_MEMO) entries, and every length is checked against
//! the bytes present before anything is read. A hostile stream gives a
//! [`PickleError`](crate::io::pickle::PickleError), never a panic, a hang or a huge
//! allocation.
//!
//! Python would merge equal dict keys; a pickle of a dict never repeats one, and
//! [`PyValue::Dict`](crate::io::pickle::PyValue::Dict) keeps the items as the stream sets
//! them.
mod codec;
mod machine;
mod node;
mod numpy;
mod value;

pub use machine::MAX_MEMO;
pub use node::MAX_DEPTH;
pub use value::{PickleError, PyValue};

/// Unpickle `bytes` (one pickle, up to its STOP; bytes after it are ignored, as
/// `pickle.load` does) into a [`PyValue`].
///
/// # Errors
/// [`PickleError`] naming the forbidden global or opcode, the malformed opcode and its
/// offset, the truncation, or the limit hit.
pub fn unpickle(bytes: &[u8]) -> Result<PyValue, PickleError> {
    let budget = bytes.len().saturating_mul(4).saturating_add(4096);
    let (mut arena, root) = machine::run(bytes, budget)?;
    arena.materialize(root)
}

#[cfg(test)]
mod tests;

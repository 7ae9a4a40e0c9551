//! Numeric numpy data: the dtypes pgsel reads, their bytes decoded to `f64`, and
//! Fortran-ordered data put into C (row-major) order. Shared by the `.npy` reader and the
//! unpickler (whose numpy arrays hold the same raw bytes).

/// A numeric numpy array, its elements converted to `f64`, in C (row-major) order.
///
/// `data.len()` is the product of `shape` (1 for a 0-d array). 64-bit integers beyond
/// ±2^53 are rounded to the nearest `f64`, as `numpy.asarray(a, float)` does.
#[derive(Debug, Clone, PartialEq)]
pub struct NdArray {
    /// The dimensions, outermost first (empty for a 0-d array).
    pub shape: Vec<usize>,
    /// The elements in C order.
    pub data: Vec<f64>,
}

impl NdArray {
    /// The number of dimensions.
    pub fn ndim(&self) -> usize {
        self.shape.len()
    }

    /// Row `i` of a 2-d array, or `None` when the array is not 2-d or `i` is out of range.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        match self.shape[..] {
            [rows, cols] if i < rows => self.data.get(i * cols..(i + 1) * cols),
            _ => None,
        }
    }
}

/// What a dtype's elements are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `b1`: one byte, 0 is false.
    Bool,
    /// `i1`..`i8`, two's complement.
    Int,
    /// `u1`..`u8`.
    UInt,
    /// `f4`, `f8`: IEEE 754.
    Float,
    /// `O`: Python objects (pickled, never raw bytes).
    Object,
}

/// A dtype this reader supports: kind, item size in bytes and byte order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dtype {
    /// The element kind.
    pub kind: Kind,
    /// Bytes per element (8 for objects, a pointer).
    pub size: usize,
    /// Whether multi-byte elements are big-endian.
    pub big_endian: bool,
}

/// What is wrong with an array's dtype or data.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ArrayError {
    /// A dtype other than bool, (u)int 8–64 and float 32/64.
    #[error("unsupported dtype '{0}'")]
    UnsupportedDtype(String),
    /// The shape's element or byte count does not fit in `usize`.
    #[error("shape {shape} {dtype} overflows a 64-bit byte count")]
    Overflow {
        /// The shape, e.g. `4294967296×4294967296`.
        shape: String,
        /// The dtype's numpy name.
        dtype: String,
    },
    /// Fewer data bytes than the shape needs.
    #[error("truncated: {origin} says {shape} {dtype} = {need} bytes, {have} present")]
    Truncated {
        /// Who stated the shape: `header` or `pickle state`.
        origin: &'static str,
        /// The shape, e.g. `256×17`.
        shape: String,
        /// The dtype's numpy name.
        dtype: String,
        /// Bytes the shape needs.
        need: usize,
        /// Bytes present.
        have: usize,
    },
    /// More data bytes than the shape needs.
    #[error("{origin} says {shape} {dtype} = {need} bytes, but {have} are present")]
    Excess {
        /// Who stated the shape: `header` or `pickle state`.
        origin: &'static str,
        /// The shape.
        shape: String,
        /// The dtype's numpy name.
        dtype: String,
        /// Bytes the shape needs.
        need: usize,
        /// Bytes present.
        have: usize,
    },
}

impl Dtype {
    /// Parse an npy header `descr` such as `<f4`, `|u1`, `>i8`, `|b1` or `|O`.
    ///
    /// # Errors
    /// [`ArrayError::UnsupportedDtype`] naming the descriptor.
    pub fn from_descr(descr: &str) -> Result<Dtype, ArrayError> {
        let mut chars = descr.chars();
        let order = chars.next().unwrap_or(' ');
        Dtype::from_code(order, chars.as_str())
            .ok_or_else(|| ArrayError::UnsupportedDtype(descr.to_string()))
    }

    /// A dtype from a byte-order character (`<`, `>`, `|`, `=`) and a type code such as
    /// `f4`, `u1` or `O8` (the form numpy pickles dtypes in); `None` when unsupported.
    pub fn from_code(order: char, code: &str) -> Option<Dtype> {
        let big_endian = match order {
            '<' | '|' => false,
            '>' => true,
            '=' => cfg!(target_endian = "big"),
            _ => return None,
        };
        let (kind, size) = match code {
            "b1" | "?" => (Kind::Bool, 1),
            "i1" => (Kind::Int, 1),
            "i2" => (Kind::Int, 2),
            "i4" => (Kind::Int, 4),
            "i8" => (Kind::Int, 8),
            "u1" => (Kind::UInt, 1),
            "u2" => (Kind::UInt, 2),
            "u4" => (Kind::UInt, 4),
            "u8" => (Kind::UInt, 8),
            "f4" => (Kind::Float, 4),
            "f8" => (Kind::Float, 8),
            "O" | "O8" => (Kind::Object, 8),
            _ => return None,
        };
        Some(Dtype {
            kind,
            size,
            big_endian,
        })
    }

    /// numpy's name for the dtype: `float32`, `int64`, `uint8`, `bool`, `object`.
    pub fn name(&self) -> String {
        let bits = self.size * 8;
        match self.kind {
            Kind::Bool => "bool".to_string(),
            Kind::Int => format!("int{bits}"),
            Kind::UInt => format!("uint{bits}"),
            Kind::Float => format!("float{bits}"),
            Kind::Object => "object".to_string(),
        }
    }

    /// The element in `b` (exactly `self.size` bytes) as an `i64` when integral
    /// (`None` for floats, objects, and `uint64` values above `i64::MAX`).
    pub fn to_i64(&self, b: &[u8]) -> Option<i64> {
        let raw = self.raw_u64(b);
        let bits = self.size * 8;
        match self.kind {
            Kind::Bool => Some(i64::from(raw != 0)),
            Kind::UInt => i64::try_from(raw).ok(),
            // Sign-extend the `bits`-wide two's complement value.
            Kind::Int => Some(((raw << (64 - bits)) as i64) >> (64 - bits)),
            Kind::Float | Kind::Object => None,
        }
    }

    /// The element in `b` (exactly `self.size` bytes) as an `f64`.
    pub fn to_f64(&self, b: &[u8]) -> f64 {
        match (self.kind, self.size) {
            (Kind::Float, 4) => f64::from(f32::from_bits(self.raw_u64(b) as u32)),
            (Kind::Float, _) => f64::from_bits(self.raw_u64(b)),
            (Kind::UInt, _) => self.raw_u64(b) as f64,
            _ => self.to_i64(b).map_or(f64::NAN, |v| v as f64),
        }
    }

    fn raw_u64(&self, b: &[u8]) -> u64 {
        let fold = |acc: u64, &byte: &u8| (acc << 8) | u64::from(byte);
        if self.big_endian {
            b.iter().take(8).fold(0, fold)
        } else {
            b.iter().take(8).rev().fold(0, fold)
        }
    }
}

/// A shape as the error messages write it: `256×17`, `17` or `0-d`.
pub fn show_shape(shape: &[usize]) -> String {
    if shape.is_empty() {
        return "0-d".to_string();
    }
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    dims.join("×")
}

/// The number of elements of `shape` and their byte count, overflow-checked.
///
/// # Errors
/// [`ArrayError::Overflow`] when either does not fit in `usize`.
pub fn byte_count(shape: &[usize], dtype: &Dtype) -> Result<(usize, usize), ArrayError> {
    let overflow = || ArrayError::Overflow {
        shape: show_shape(shape),
        dtype: dtype.name(),
    };
    let n = if shape.contains(&0) {
        0
    } else {
        shape
            .iter()
            .try_fold(1usize, |acc, &d| acc.checked_mul(d))
            .ok_or_else(overflow)?
    };
    let bytes = n.checked_mul(dtype.size).ok_or_else(overflow)?;
    Ok((n, bytes))
}

/// Decode raw array bytes (exactly the shape's byte count) into an [`NdArray`] in C
/// order; `fortran` says the bytes are in Fortran (column-major) order. `origin` names
/// who stated the shape in the error messages.
///
/// # Errors
/// [`ArrayError::Truncated`] / [`ArrayError::Excess`] when the byte count is wrong,
/// [`ArrayError::Overflow`] for an impossible shape, [`ArrayError::UnsupportedDtype`]
/// for an object dtype (objects are never raw bytes).
pub fn decode(
    dtype: &Dtype,
    shape: &[usize],
    fortran: bool,
    bytes: &[u8],
    origin: &'static str,
) -> Result<NdArray, ArrayError> {
    if dtype.kind == Kind::Object {
        return Err(ArrayError::UnsupportedDtype(
            "object (as raw bytes)".to_string(),
        ));
    }
    let (_, need) = byte_count(shape, dtype)?;
    let have = bytes.len();
    if have != need {
        let (shape, dtype) = (show_shape(shape), dtype.name());
        return Err(if have < need {
            ArrayError::Truncated {
                origin,
                shape,
                dtype,
                need,
                have,
            }
        } else {
            ArrayError::Excess {
                origin,
                shape,
                dtype,
                need,
                have,
            }
        });
    }
    let data: Vec<f64> = bytes
        .chunks_exact(dtype.size)
        .map(|b| dtype.to_f64(b))
        .collect();
    let data = if fortran && shape.len() > 1 {
        fortran_to_c(shape, &data)
    } else {
        data
    };
    Ok(NdArray {
        shape: shape.to_vec(),
        data,
    })
}

/// Reorder elements stored in Fortran order (first index fastest) into C order (last
/// index fastest). `data.len()` must be the shape's element count.
pub fn fortran_to_c<T: Copy>(shape: &[usize], data: &[T]) -> Vec<T> {
    let nd = shape.len();
    // Fortran strides, in elements.
    let mut strides = vec![1usize; nd];
    for k in 1..nd {
        strides[k] = strides[k - 1] * shape[k - 1];
    }
    let mut out = Vec::with_capacity(data.len());
    let mut index = vec![0usize; nd];
    let mut offset = 0usize;
    for _ in 0..data.len() {
        if let Some(&v) = data.get(offset) {
            out.push(v);
        }
        // Advance the C-order multi-index (last axis fastest), keeping `offset` in step.
        for k in (0..nd).rev() {
            index[k] += 1;
            offset += strides[k];
            if index[k] < shape[k] {
                break;
            }
            offset -= strides[k] * shape[k];
            index[k] = 0;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dtypes_parse_and_decode() {
        let d = Dtype::from_descr(">i2").expect("i2");
        assert_eq!((d.kind, d.size, d.big_endian), (Kind::Int, 2, true));
        assert_eq!(d.to_i64(&[0xff, 0xfe]), Some(-2));
        assert_eq!(d.to_f64(&[0x01, 0x00]), 256.0);
        let u = Dtype::from_descr("<u8").expect("u8");
        assert_eq!(u.to_i64(&[0xff; 8]), None);
        assert_eq!(u.to_f64(&[0xff; 8]), u64::MAX as f64);
        let i1 = Dtype::from_descr("|i1").expect("i1");
        assert_eq!(i1.to_i64(&[0x80]), Some(-128));
        let b = Dtype::from_descr("|b1").expect("b1");
        assert_eq!(b.to_f64(&[7]), 1.0);
        let f = Dtype::from_descr(">f4").expect("f4");
        assert_eq!(f.to_f64(&1.5f32.to_be_bytes()), 1.5);
        assert_eq!(f.name(), "float32");
        for bad in ["<c16", "<f2", "", "<U3", "f4", "<V8", "|S4", "<M8[s]"] {
            assert_eq!(
                Dtype::from_descr(bad),
                Err(ArrayError::UnsupportedDtype(bad.to_string()))
            );
        }
    }

    #[test]
    fn fortran_order_becomes_c_order() {
        // a = [[0, 1, 2], [3, 4, 5]] stored column by column.
        assert_eq!(
            fortran_to_c(&[2, 3], &[0, 3, 1, 4, 2, 5]),
            vec![0, 1, 2, 3, 4, 5]
        );
        // 2×3×2: element (i, j, k) = 100 i + 10 j + k.
        let shape = [2, 3, 2];
        let mut f = vec![0; 12];
        for i in 0..2 {
            for j in 0..3 {
                for k in 0..2 {
                    f[i + 2 * j + 6 * k] = 100 * i + 10 * j + k;
                }
            }
        }
        let c = fortran_to_c(&shape, &f);
        let want: Vec<usize> = (0..12)
            .map(|n| 100 * (n / 6) + 10 * (n / 2 % 3) + n % 2)
            .collect();
        assert_eq!(c, want);
    }

    #[test]
    fn byte_counts_are_checked() {
        let f4 = Dtype::from_descr("<f4").expect("f4");
        assert_eq!(byte_count(&[17, 3], &f4), Ok((51, 204)));
        assert_eq!(byte_count(&[], &f4), Ok((1, 4)));
        assert_eq!(byte_count(&[usize::MAX, usize::MAX, 0], &f4), Ok((0, 0)));
        let e = byte_count(&[1 << 40, 1 << 40], &f4).expect_err("overflow");
        assert_eq!(
            e.to_string(),
            "shape 1099511627776×1099511627776 float32 overflows a 64-bit byte count"
        );
        let e = decode(&f4, &[64, 17], false, &[0; 4000], "header").expect_err("short");
        assert_eq!(
            e.to_string(),
            "truncated: header says 64×17 float32 = 4352 bytes, 4000 present"
        );
        let e = decode(&f4, &[1], false, &[0; 8], "pickle state").expect_err("long");
        assert_eq!(
            e.to_string(),
            "pickle state says 1 float32 = 4 bytes, but 8 are present"
        );
    }
}

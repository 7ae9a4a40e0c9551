//! numpy in, numpy out: argument extraction with shape checks, and float64 C-contiguous
//! outputs.
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pgsel_core::math::{Mat3, Mat4, Real, Vec3};
use pgsel_core::spatial::Se3;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

use crate::errors::{new_err, Kind};

static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `obj` as float64 data in C (row-major) order and its shape (lists, tuples, int arrays
/// and non-contiguous views are accepted). `expected` describes the wanted shape in errors.
fn read_any(
    obj: &Bound<'_, PyAny>,
    name: &str,
    expected: &str,
) -> PyResult<(Vec<Real>, Vec<usize>)> {
    let py = obj.py();
    let owned;
    let arr: &Bound<'_, PyArrayDyn<f64>> = match obj.cast::<PyArrayDyn<f64>>() {
        Ok(a) => a,
        Err(_) => {
            let asarray = ASARRAY.get_or_try_init(py, || -> PyResult<Py<PyAny>> {
                Ok(py.import("numpy")?.getattr("asarray")?.unbind())
            })?;
            let converted = asarray.bind(py).call1((obj, "float64")).map_err(|e| {
                new_err(
                    Kind::Argument,
                    format!("{name}: expected an array of numbers of shape {expected}: {e}"),
                )
            })?;
            owned = converted.cast_into::<PyArrayDyn<f64>>().map_err(|_| {
                new_err(
                    Kind::Argument,
                    format!("{name}: could not be converted to a float64 array"),
                )
            })?;
            &owned
        }
    };
    let shape = arr.shape().to_vec();
    // Only a C-contiguous buffer is in row-major order (`as_slice` also accepts Fortran
    // order, which would transpose every matrix); anything else is read in logical order.
    let c_order = if arr.is_c_contiguous() {
        arr.to_vec().ok()
    } else {
        None
    };
    let out: Vec<Real> = match c_order {
        Some(v) => v,
        None => arr
            .try_readonly()
            .map_err(|e| new_err(Kind::Argument, format!("{name}: cannot be read: {e}")))?
            .as_array()
            .iter()
            .copied()
            .collect(),
    };
    if !out.iter().all(|x| x.is_finite()) {
        return Err(new_err(
            Kind::Argument,
            format!("{name}: contains a non-finite number"),
        ));
    }
    Ok((out, shape))
}

/// `obj` as a float64 array of exactly `shape`, in C order.
pub fn read_array(obj: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<Real>> {
    let expected = shape_text(shape);
    let (v, got) = read_any(obj, name, &expected)?;
    if got != shape {
        return Err(new_err(
            Kind::Argument,
            format!(
                "{name}: expected shape {expected}, got {}",
                shape_text(&got)
            ),
        ));
    }
    Ok(v)
}

/// A joint-space argument of shape `(n,)` (batch `None`) or `(N, n)` (batch `Some(N)`),
/// row-major.
pub fn read_batch(
    obj: &Bound<'_, PyAny>,
    name: &str,
    n: usize,
) -> PyResult<(Vec<Real>, Option<usize>)> {
    let expected = format!("({n},) or (N, {n})");
    let (v, got) = read_any(obj, name, &expected)?;
    match got.as_slice() {
        [m] if *m == n => Ok((v, None)),
        [b, m] if *m == n => Ok((v, Some(*b))),
        _ => Err(new_err(
            Kind::Argument,
            format!(
                "{name}: expected shape {expected}, got {}",
                shape_text(&got)
            ),
        )),
    }
}

/// A C-contiguous float64 array of any shape from row-major data.
pub fn nd_out<'py>(
    py: Python<'py>,
    shape: &[usize],
    data: Vec<Real>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let a = numpy::ndarray::ArrayD::from_shape_vec(numpy::ndarray::IxDyn(shape), data)
        .map_err(|e| new_err(Kind::Internal, format!("internal error: array shape: {e}")))?;
    Ok(a.into_pyarray(py))
}

/// A length-`n` vector argument.
pub fn read_vec(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<Real>> {
    read_array(obj, name, &[n])
}

/// A 3-vector argument.
pub fn read_vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec3> {
    let v = read_array(obj, name, &[3])?;
    Ok(Vec3::new(v[0], v[1], v[2]))
}

/// A 3×3 matrix argument.
pub fn read_mat3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Mat3> {
    let v = read_array(obj, name, &[3, 3])?;
    Ok(Mat3::from_row_slice(&v))
}

/// A 4×4 homogeneous rigid transform: the rotation block must be orthonormal with
/// determinant +1 (to 1e-6) and the last row `[0, 0, 0, 1]`.
pub fn read_pose(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Se3> {
    let v = read_array(obj, name, &[4, 4])?;
    let m = Mat4::from_row_slice(&v);
    let last = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)]];
    if (last[0].abs() + last[1].abs() + last[2].abs() + (last[3] - 1.0).abs()) > 1e-9 {
        return Err(new_err(
            Kind::Argument,
            format!("{name}: the last row of a homogeneous transform must be [0, 0, 0, 1], got {last:?}"),
        ));
    }
    let se3 = Se3::from_homogeneous(&m);
    let r = se3.rot;
    let err = (r.transpose() * r - Mat3::identity()).abs().max();
    if err > 1e-6 || r.determinant() < 0.0 {
        return Err(new_err(
            Kind::Argument,
            format!(
                "{name}: the rotation block is not a rotation (|RᵀR - I| = {err:.2e}, det = {:.6})",
                r.determinant()
            ),
        ));
    }
    Ok(se3)
}

/// A 1-D float64 array.
pub fn vec_out<'py>(py: Python<'py>, v: &[Real]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A C-contiguous 2-D float64 array from row-major data.
pub fn mat_out<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    row_major: Vec<Real>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = Array2::from_shape_vec((rows, cols), row_major)
        .map_err(|e| new_err(Kind::Internal, format!("internal error: array shape: {e}")))?;
    Ok(a.into_pyarray(py))
}

/// A 4×4 homogeneous matrix as a numpy array.
pub fn pose_out<'py>(py: Python<'py>, t: &Se3) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = t.to_homogeneous();
    let mut v = Vec::with_capacity(16);
    for r in 0..4 {
        for c in 0..4 {
            v.push(m[(r, c)]);
        }
    }
    mat_out(py, 4, 4, v)
}

/// A 3×3 matrix as a numpy array.
pub fn mat3_out<'py>(py: Python<'py>, m: &Mat3) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut v = Vec::with_capacity(9);
    for r in 0..3 {
        for c in 0..3 {
            v.push(m[(r, c)]);
        }
    }
    mat_out(py, 3, 3, v)
}

/// A string as Python's `repr` writes it (single quotes).
pub fn py_str(s: &str) -> String {
    format!("'{}'", s.replace('\\', "\\\\").replace('\'', "\\'"))
}

/// The rows of a row-major batch (safe for `n == 0`).
pub fn rows_of(v: &[Real], n: usize, rows: usize) -> impl Iterator<Item = &[Real]> {
    (0..rows).map(move |i| &v[i * n..(i + 1) * n])
}

/// `shape`, with the batch dimension in front when there is one.
pub fn batched(batch: Option<usize>, shape: &[usize]) -> Vec<usize> {
    batch.into_iter().chain(shape.iter().copied()).collect()
}

pub fn same_batch(name: &str, want: Option<usize>, got: Option<usize>, n: usize) -> PyResult<()> {
    if want == got {
        return Ok(());
    }
    let text = |b: Option<usize>| b.map_or(format!("({n},)"), |b| format!("({b}, {n})"));
    Err(new_err(
        Kind::Argument,
        format!(
            "{name}: expected shape {} like q, got {}",
            text(want),
            text(got)
        ),
    ))
}

/// Append a matrix in row-major order.
pub fn push_row_major<R, C, S>(out: &mut Vec<Real>, m: &nalgebra::Matrix<Real, R, C, S>)
where
    R: nalgebra::Dim,
    C: nalgebra::Dim,
    S: nalgebra::RawStorage<Real, R, C>,
{
    let (rows, cols) = m.shape();
    for r in 0..rows {
        for c in 0..cols {
            out.push(m[(r, c)]);
        }
    }
}

pub fn type_name(o: &Bound<'_, PyAny>) -> String {
    o.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// `p` as an absolute path (against the current directory), so that a pickled object
/// finds its files from another working directory.
pub fn absolute(p: &std::path::Path) -> std::path::PathBuf {
    if p.is_absolute() {
        return p.to_path_buf();
    }
    std::env::current_dir()
        .map(|d| d.join(p))
        .unwrap_or_else(|_| p.to_path_buf())
}

//! The four objectives (`docs/method.md#objectives`), from a sampled joint
//! trajectory.
//!
//! The per-sample quantities (`τ_k`, `m_k`, `a_k`, the collision field) are computed by
//! the pipeline with one [`crate::Data`] per thread; these functions turn them into costs
//! and compute the manipulability index of one configuration.
use super::scene::ManipulabilityJacobian;
use crate::ik::Tcp;
use crate::math::{Jacobian, Mat3, Matrix6, Real};
use crate::model::{Data, Model};

/// Eq. (3): `J_T = 1/(N-1) · Σ_{k=0}^{N-2} ‖½ (τ_k + τ_{k+1}) dt‖²`.
///
/// ```
/// use pgsel_core::grasp::objectives::torque_cost;
/// // Constant τ = (3, 4): every term is (5 dt)².
/// let tau = vec![vec![3.0, 4.0]; 5];
/// assert!((torque_cost(&tau, 0.1) - 0.25).abs() < 1e-15);
/// ```
pub fn torque_cost(tau: &[Vec<Real>], dt: Real) -> Real {
    let n = tau.len();
    if n < 2 {
        return 0.0;
    }
    let mut sum = 0.0;
    for k in 0..n - 1 {
        let mut s2 = 0.0;
        for (a, b) in tau[k].iter().zip(&tau[k + 1]) {
            let x = 0.5 * (a + b) * dt;
            s2 += x * x;
        }
        sum += s2;
    }
    sum / (n - 1) as Real
}

/// Eq. (7): `J_M = Σ_{k=0}^{N-2} ½ (1/a_k² + 1/a_{k+1}²) dt`.
pub fn manipulability_cost(a: &[Real], dt: Real) -> Real {
    a.windows(2)
        .map(|w| 0.5 * (1.0 / (w[0] * w[0]) + 1.0 / (w[1] * w[1])) * dt)
        .sum()
}

/// Eq. (5)'s mean: `J_S` = mean of the effective masses of the samples that were not
/// skipped (`None`), 0 when all were.
pub fn safety_cost(m: &[Option<Real>]) -> Real {
    let (s, c) = m
        .iter()
        .flatten()
        .fold((0.0, 0usize), |(s, c), x| (s + x, c + 1));
    if c == 0 {
        0.0
    } else {
        s / c as Real
    }
}

/// Eq. (6): `a_k`, the mean of the `min(3, n)` (`linear`) or `min(6, n)` (`full`) singular
/// values of the TCP (`G`) Jacobian at the configuration whose joint Jacobians are in
/// `data` (run [`crate::algorithm::compute_joint_jacobians`] first). `jac` is 6×n
/// scratch. The singular values are the square roots of the eigenvalues of `J Jᵀ`
/// (fixed-size, no allocation).
///
/// # Errors
/// As [`crate::algorithm::point_jacobian`].
pub fn manipulability_index(
    model: &Model,
    data: &Data,
    tcp: &Tcp,
    kind: ManipulabilityJacobian,
    jac: &mut Jacobian,
) -> crate::Result<Real> {
    crate::algorithm::point_jacobian(model, data, tcp.frame, &tcp.offset.trans, jac)?;
    let n = model.nq();
    Ok(match kind {
        ManipulabilityJacobian::Linear => {
            let mut g = Mat3::zeros();
            for c in 0..n {
                let v = jac.fixed_view::<3, 1>(0, c);
                g += v * v.transpose();
            }
            mean_top_singular(g.symmetric_eigenvalues().as_slice(), n.min(3))
        }
        ManipulabilityJacobian::Full => {
            let mut g = Matrix6::zeros();
            for c in 0..n {
                let v = jac.column(c);
                g += v * v.transpose();
            }
            mean_top_singular(g.symmetric_eigenvalues().as_slice(), n.min(6))
        }
    })
}

fn mean_top_singular(eig: &[Real], count: usize) -> Real {
    if count == 0 {
        return 0.0;
    }
    let mut s = [0.0; 6];
    for (i, e) in eig.iter().enumerate() {
        s[i] = e.max(0.0).sqrt();
    }
    let s = &mut s[..eig.len()];
    s.sort_by(|a, b| b.total_cmp(a));
    s[..count].iter().sum::<Real>() / count as Real
}

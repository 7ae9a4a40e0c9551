//! Per-sample series of one grasp (`docs/output.md#series`): where along the motion a
//! grasp gets tight. Kept with `--trajectories` ([`super::RankOptions::trajectories`]).
use serde::{Deserialize, Serialize};

use crate::math::Real;
use crate::model::Model;

/// The nearest arm body and obstacle at one sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SampleClearance {
    /// Signed distance (m): negative when they overlap.
    pub distance: Real,
    /// The arm link.
    pub link: String,
    /// The obstacle id.
    pub obstacle: String,
}

/// One value per sample of the trajectory (index `k` is sample `k`), `null` where the
/// stage that computes it was not reached (the grasp failed an earlier check) or does not
/// apply (no obstacles; a sample whose object speed is below 1e-6 m/s has no effective
/// mass).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SampleSeries {
    /// The nearest (link, obstacle) pair and its distance.
    pub clearance: Vec<Option<SampleClearance>>,
    /// `‖τ_k‖` (N·m, N), the payload included.
    pub torque_norm: Vec<Option<Real>>,
    /// `max_j |τ_kj| / effort_limit_j`: 1 is at the limit.
    pub effort_ratio: Vec<Option<Real>>,
    /// The effective mass `m_k` along the object's velocity (kg).
    pub effective_mass: Vec<Option<Real>>,
    /// The manipulability index `a_k`.
    pub manipulability: Vec<Option<Real>>,
}

impl SampleSeries {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.torque_norm.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.torque_norm.is_empty()
    }
}

/// How far each per-sample stage got for the grasp last evaluated.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Filled {
    /// Samples with `τ_k`.
    pub tau: usize,
    /// Samples with `a_k`.
    pub a: usize,
    /// Samples with `m_k` (or a skip).
    pub m: usize,
}

/// The series from the pipeline's per-sample buffers, the first `filled` samples of each.
pub(super) fn collect(
    model: &Model,
    n: usize,
    clearance: &[Option<SampleClearance>],
    tau: &[Vec<Real>],
    a: &[Real],
    m: &[Option<Real>],
    filled: Filled,
) -> SampleSeries {
    let pad = |v: Vec<Option<Real>>| {
        let mut v = v;
        v.resize(n, None);
        v
    };
    let tau = &tau[..filled.tau.min(n)];
    let torque_norm = tau
        .iter()
        .map(|t| Some(t.iter().map(|x| x * x).sum::<Real>().sqrt()))
        .collect();
    let effort_ratio = tau
        .iter()
        .map(|t| {
            t.iter()
                .zip(&model.joints)
                .filter(|(_, j)| j.effort_limit.is_finite() && j.effort_limit > 0.0)
                .map(|(x, j)| x.abs() / j.effort_limit)
                .fold(None, |acc: Option<Real>, r| {
                    Some(acc.map_or(r, |a| a.max(r)))
                })
        })
        .collect();
    let mut clearance = clearance.to_vec();
    clearance.resize(n, None);
    SampleSeries {
        clearance,
        torque_norm: pad(torque_norm),
        effort_ratio: pad(effort_ratio),
        effective_mass: pad(m[..filled.m.min(n)].to_vec()),
        manipulability: pad(a[..filled.a.min(n)].iter().map(|&x| Some(x)).collect()),
    }
}

//! The four post-grasp objectives as a type: [`Objective`] names one, [`PerObjective`]
//! holds one value per objective with named fields (costs, z-scores, weights, winners).
//! Their order, names and symbols are written here once; every output reads them from
//! here.
use serde::{Deserialize, Serialize};

use crate::math::Real;

/// One of the four objectives (`docs/method.md#objectives`). Lower is better.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// `J_C`: the collision potential, eq. (2).
    Collision,
    /// `J_T`: the torque effort, eq. (3).
    Torque,
    /// `J_S`: the safety cost (effective mass), eqs. (4)-(5).
    Safety,
    /// `J_M`: the manipulability cost, eqs. (6)-(7).
    Manipulability,
}

impl Objective {
    /// Every objective, in output order (collision, torque, safety, manipulability).
    pub const ALL: [Objective; 4] = [
        Objective::Collision,
        Objective::Torque,
        Objective::Safety,
        Objective::Manipulability,
    ];

    /// The snake_case name used as a key in files and outputs (`"collision"`, ...).
    ///
    /// ```
    /// use pgsel_core::grasp::Objective;
    /// assert_eq!(Objective::Manipulability.name(), "manipulability");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Objective::Collision => "collision",
            Objective::Torque => "torque",
            Objective::Safety => "safety",
            Objective::Manipulability => "manipulability",
        }
    }

    /// The one-letter symbol of the paper (`C`, `T`, `S`, `M`), as in `J_C`.
    pub fn symbol(self) -> &'static str {
        match self {
            Objective::Collision => "C",
            Objective::Torque => "T",
            Objective::Safety => "S",
            Objective::Manipulability => "M",
        }
    }

    /// The objective whose [`name`](Self::name) is `name`.
    pub fn from_name(name: &str) -> Option<Objective> {
        Objective::ALL.into_iter().find(|o| o.name() == name)
    }

    /// The position in [`Objective::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One value per objective, with named fields (serialised as
/// `{collision, torque, safety, manipulability}`).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "PerObjective_{T}")]
pub struct PerObjective<T> {
    /// The collision value.
    pub collision: T,
    /// The torque value.
    pub torque: T,
    /// The safety value.
    pub safety: T,
    /// The manipulability value.
    pub manipulability: T,
}

/// Raw costs `[J_C, J_T, J_S, J_M]` of one grasp (units in `docs/method.md`).
pub type Costs = PerObjective<Real>;

/// Objective weights `w_i` of the score `S = Σ_i w_i z_i`.
pub type Weights = PerObjective<Real>;

impl<T> PerObjective<T> {
    /// A value per objective from a function of the objective.
    pub fn from_fn(mut f: impl FnMut(Objective) -> T) -> Self {
        Self {
            collision: f(Objective::Collision),
            torque: f(Objective::Torque),
            safety: f(Objective::Safety),
            manipulability: f(Objective::Manipulability),
        }
    }

    /// The same function applied to every value.
    pub fn map<U>(self, mut f: impl FnMut(T) -> U) -> PerObjective<U> {
        PerObjective {
            collision: f(self.collision),
            torque: f(self.torque),
            safety: f(self.safety),
            manipulability: f(self.manipulability),
        }
    }

    /// `(objective, value)` pairs in output order.
    pub fn iter(&self) -> impl Iterator<Item = (Objective, &T)> {
        Objective::ALL.into_iter().map(move |o| (o, &self[o]))
    }
}

impl<T: Copy> PerObjective<T> {
    /// The same value for every objective.
    pub fn splat(x: T) -> Self {
        Self::from_fn(|_| x)
    }

    /// The values in output order.
    pub fn to_array(&self) -> [T; 4] {
        Objective::ALL.map(|o| self[o])
    }

    /// From values in output order.
    pub fn from_array(a: [T; 4]) -> Self {
        Self::from_fn(|o| a[o.index()])
    }
}

impl<T> std::ops::Index<Objective> for PerObjective<T> {
    type Output = T;
    fn index(&self, o: Objective) -> &T {
        match o {
            Objective::Collision => &self.collision,
            Objective::Torque => &self.torque,
            Objective::Safety => &self.safety,
            Objective::Manipulability => &self.manipulability,
        }
    }
}

impl<T> std::ops::IndexMut<Objective> for PerObjective<T> {
    fn index_mut(&mut self, o: Objective) -> &mut T {
        match o {
            Objective::Collision => &mut self.collision,
            Objective::Torque => &mut self.torque,
            Objective::Safety => &mut self.safety,
            Objective::Manipulability => &mut self.manipulability,
        }
    }
}

/// The largest weight (`docs/scene-format.md#bounds`): four weights up to it sum to a
/// finite number, so the normalisation never overflows.
pub const MAX_WEIGHT: Real = 1e12;

/// What is wrong with a set of weights (see [`Weights::check`]).
#[derive(Clone, Debug, PartialEq)]
pub enum WeightIssue {
    /// One weight is negative, not finite, or above [`MAX_WEIGHT`].
    Invalid {
        /// Which.
        objective: Objective,
        /// Its value.
        value: Real,
    },
    /// Every weight is 0.
    AllZero,
}

impl std::fmt::Display for WeightIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WeightIssue::Invalid { value, .. } => {
                write!(
                    f,
                    "must be finite, >= 0 and <= {MAX_WEIGHT:e}, got {}",
                    crate::math::Shown(*value)
                )
            }
            WeightIssue::AllZero => f.write_str("must not all be 0"),
        }
    }
}

impl PerObjective<Real> {
    /// The rule for weights, wherever they come from (scene, `--weights`, Python): each
    /// finite, `>= 0` and `<= MAX_WEIGHT` (so their sum, the normalisation, is finite),
    /// not all 0. Returns every problem, in output order.
    ///
    /// ```
    /// use pgsel_core::grasp::{Weights, WeightIssue};
    /// assert!(Weights::splat(1.0).check().is_empty());
    /// assert_eq!(Weights::splat(0.0).check(), vec![WeightIssue::AllZero]);
    /// ```
    pub fn check(&self) -> Vec<WeightIssue> {
        let mut out: Vec<WeightIssue> = self
            .iter()
            .filter(|(_, w)| !(w.is_finite() && (0.0..=MAX_WEIGHT).contains(*w)))
            .map(|(objective, value)| WeightIssue::Invalid {
                objective,
                value: *value,
            })
            .collect();
        if self.iter().all(|(_, w)| *w == 0.0) {
            out.push(WeightIssue::AllZero);
        }
        out
    }

    /// [`check`](Self::check) as a [`crate::Error::InvalidArgument`] for weights given
    /// outside a scene file (`what` names where they came from, e.g. `--weights`).
    ///
    /// # Errors
    /// The first problem, naming the weight.
    pub fn validate(&self, what: &str) -> crate::Result<()> {
        match self.check().into_iter().next() {
            None => Ok(()),
            Some(issue) => Err(crate::Error::InvalidArgument {
                what: match &issue {
                    WeightIssue::Invalid { objective, .. } => {
                        format!("{what}: weight '{objective}'")
                    }
                    WeightIssue::AllZero => what.to_string(),
                },
                message: issue.to_string(),
            }),
        }
    }
}

//! A bounded Nelder–Mead simplex search (Nelder and Mead 1965, with the acceptance
//! rules of Lagarias, Reeds, Wright and Wright 1998), deterministic: no random draws,
//! ties broken by the order the vertices were made (`docs/refine.md#the-search`).
//!
//! Bounds are kept by clamping every trial point into the box; a point the objective
//! rejects (infeasible, off the manifold) has the value `+∞` and is never accepted over
//! a finite one. After the simplex collapses the search restarts from its best vertex
//! with the initial steps, until a restart improves nothing or the budget is spent.
use crate::math::Real;

/// Reflection, expansion, contraction and shrink coefficients (the standard 1, 2, ½, ½).
pub const REFLECT: Real = 1.0;
/// Expansion coefficient.
pub const EXPAND: Real = 2.0;
/// Contraction coefficient.
pub const CONTRACT: Real = 0.5;
/// Shrink coefficient.
pub const SHRINK: Real = 0.5;
/// The simplex has collapsed when every vertex is within this many initial steps of
/// the best in every coordinate.
pub const X_TOLERANCE: Real = 1e-4;
/// At most this many restarts.
pub const MAX_RESTARTS: usize = 8;

/// The bounded problem.
pub struct Problem<'a> {
    /// The start.
    pub x0: &'a [Real],
    /// The objective at the start, already known (it costs no evaluation).
    pub f0: Real,
    /// Lower and upper bounds.
    pub lower: &'a [Real],
    /// Upper bounds.
    pub upper: &'a [Real],
    /// The initial simplex's steps, one per coordinate (> 0).
    pub steps: &'a [Real],
    /// Objective evaluations allowed (the start's not counted).
    pub budget: usize,
}

/// What the search found.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The best point and its value.
    pub x: Vec<Real>,
    /// Its value.
    pub f: Real,
    /// Evaluations made.
    pub evaluations: usize,
    /// Restarts made.
    pub restarts: usize,
    /// True when the search stopped because a restart improved nothing, false when the
    /// budget ran out first.
    pub converged: bool,
}

struct Search<'a, E, F: FnMut(&[Real]) -> Result<Real, E>> {
    p: &'a Problem<'a>,
    f: F,
    evaluations: usize,
}

/// The budget is spent.
struct Spent;

enum Stop<E> {
    Spent,
    Error(E),
}

impl<E> From<Spent> for Stop<E> {
    fn from(_: Spent) -> Self {
        Stop::Spent
    }
}

impl<E, F: FnMut(&[Real]) -> Result<Real, E>> Search<'_, E, F> {
    fn clamp(&self, x: &mut [Real]) {
        for (i, v) in x.iter_mut().enumerate() {
            *v = v.clamp(self.p.lower[i], self.p.upper[i]);
        }
    }

    fn eval(&mut self, x: &[Real]) -> Result<Real, Stop<E>> {
        if self.evaluations >= self.p.budget {
            return Err(Spent.into());
        }
        self.evaluations += 1;
        let v = (self.f)(x).map_err(Stop::Error)?;
        Ok(if v.is_nan() { Real::INFINITY } else { v })
    }

    /// One simplex search from `best` (value `fb`) until it collapses. The simplex is
    /// kept sorted by value, ties by age (older first). `sx`/`sf` hold the best seen.
    fn run(
        &mut self,
        best: &[Real],
        fb: Real,
        sx: &mut Vec<Real>,
        sf: &mut Real,
    ) -> Result<(), Stop<E>> {
        let n = best.len();
        let mut simplex: Vec<(Vec<Real>, Real, usize)> = vec![(best.to_vec(), fb, 0)];
        let mut age = 1;
        let keep = |x: &[Real], v: Real, sx: &mut Vec<Real>, sf: &mut Real| {
            if v < *sf {
                *sf = v;
                sx.clear();
                sx.extend_from_slice(x);
            }
        };
        for (i, (&b, (&step, &upper))) in best
            .iter()
            .zip(self.p.steps.iter().zip(self.p.upper))
            .enumerate()
        {
            let mut x = best.to_vec();
            // Step up, or down when the upper bound is too close.
            x[i] = if b + step <= upper {
                b + step
            } else {
                b - step
            };
            self.clamp(&mut x);
            let v = self.eval(&x)?;
            keep(&x, v, sx, sf);
            simplex.push((x, v, age));
            age += 1;
        }
        loop {
            simplex.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.2.cmp(&b.2)));
            let collapsed = simplex.iter().all(|(x, _, _)| {
                (0..n).all(|j| (x[j] - simplex[0].0[j]).abs() <= X_TOLERANCE * self.p.steps[j])
            });
            if collapsed {
                return Ok(());
            }
            let mut c = vec![0.0; n];
            for (x, _, _) in &simplex[..n] {
                for (cj, xj) in c.iter_mut().zip(x) {
                    *cj += xj;
                }
            }
            for v in &mut c {
                *v /= n as Real;
            }
            let worst = simplex[n].clone();
            let along = |t: Real, from: &[Real]| -> Vec<Real> {
                (0..n).map(|j| c[j] + t * (from[j] - c[j])).collect()
            };
            let mut xr = along(-REFLECT, &worst.0);
            self.clamp(&mut xr);
            let fr = self.eval(&xr)?;
            keep(&xr, fr, sx, sf);
            let (f_best, f_second) = (simplex[0].1, simplex[n - 1].1);
            let accepted = if fr < f_best {
                let mut xe = along(EXPAND, &xr);
                self.clamp(&mut xe);
                let fe = self.eval(&xe)?;
                keep(&xe, fe, sx, sf);
                Some(if fe < fr { (xe, fe) } else { (xr, fr) })
            } else if fr < f_second {
                Some((xr, fr))
            } else if fr < worst.1 {
                let mut xc = along(CONTRACT, &xr);
                self.clamp(&mut xc);
                let fc = self.eval(&xc)?;
                keep(&xc, fc, sx, sf);
                (fc <= fr).then_some((xc, fc))
            } else {
                let mut xc = along(CONTRACT, &worst.0);
                self.clamp(&mut xc);
                let fc = self.eval(&xc)?;
                keep(&xc, fc, sx, sf);
                (fc < worst.1).then_some((xc, fc))
            };
            match accepted {
                Some((x, v)) => {
                    simplex[n] = (x, v, age);
                    age += 1;
                }
                None => {
                    let b = simplex[0].0.clone();
                    for vertex in simplex.iter_mut().skip(1) {
                        let mut x: Vec<Real> = (0..n)
                            .map(|j| b[j] + SHRINK * (vertex.0[j] - b[j]))
                            .collect();
                        self.clamp(&mut x);
                        let v = self.eval(&x)?;
                        keep(&x, v, sx, sf);
                        *vertex = (x, v, age);
                        age += 1;
                    }
                }
            }
        }
    }
}

/// Minimise `f` over the box from `problem.x0` (`docs/refine.md#the-search`). The
/// returned point is the best evaluated (the start when nothing beat it strictly).
///
/// # Errors
/// The first error `f` returns (the search stops there).
pub fn minimize<E>(
    problem: &Problem,
    f: impl FnMut(&[Real]) -> Result<Real, E>,
) -> Result<Outcome, E> {
    let mut s = Search {
        p: problem,
        f,
        evaluations: 0,
    };
    let mut sx = problem.x0.to_vec();
    let mut sf = problem.f0;
    let mut restarts = 0;
    let mut converged = false;
    loop {
        let before = sf;
        let from = sx.clone();
        match s.run(&from, before, &mut sx, &mut sf) {
            Ok(()) => {}
            Err(Stop::Spent) => break,
            Err(Stop::Error(e)) => return Err(e),
        }
        // A restart that improved nothing ends the search.
        if (restarts > 0 && sf >= before) || restarts >= MAX_RESTARTS {
            converged = true;
            break;
        }
        restarts += 1;
    }
    Ok(Outcome {
        x: sx,
        f: sf,
        evaluations: s.evaluations,
        restarts,
        converged,
    })
}

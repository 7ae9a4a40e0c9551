//! The IK step: a box-constrained convex QP
//! `min ½ dqᵀ H dq − gᵀ dq  s.t.  lb ≤ dq ≤ ub`, solved in closed form when the
//! unconstrained minimiser already satisfies every bound (then it *is* the QP's
//! solution) and by Clarabel otherwise.
//!
//! For the IK, `H = Jᵀ W J + λ I` and `g = Jᵀ W e + λ z` (the damped least-squares
//! step toward the pose error `e`, regularised toward a null-space preference `z`), and
//! the bounds are the joint limits and the per-iteration step bound. The Clarabel solver
//! is built once with the fixed sparsity pattern (dense upper-triangular `P`,
//! `A = [I; −I]`, `K = ℝ₊^{2n}`) and only its values are overwritten per QP.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};

use crate::math::{DMat, DVec, Real};

/// How a step was solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepKind {
    /// The unconstrained minimiser satisfied every bound.
    ClosedForm,
    /// The active-set iteration reached a point satisfying the KKT conditions.
    ActiveSet,
    /// Clarabel, then an exact re-solve on its active set.
    Qp,
    /// Clarabel's interior-point solution (the active-set re-solve did not verify),
    /// clamped into the bounds.
    QpUnpolished,
}

/// Preallocated workspace for the box QP of size `n` (see the module docs).
pub struct BoxQp {
    n: usize,
    /// Cholesky factor scratch: an `m×m` block stored row-major with stride `m`
    /// (`m = n` for the full step, the number of free variables in the active set),
    /// so that every inner product of the factorisation and of the forward solve
    /// walks two contiguous rows.
    l: Vec<Real>,
    /// Right-hand side scratch.
    rhs: DVec,
    /// Free-variable index scratch for the active-set re-solve.
    free: Vec<usize>,
    /// Candidate solution scratch for the active-set re-solve.
    trial: DVec,
    /// Active set: −1 at the lower bound, +1 at the upper bound, 0 free.
    state: Vec<i8>,
    clarabel: Option<ClarabelQp>,
    /// Number of steps solved in closed form.
    pub closed_form_count: u64,
    /// Number of steps solved by the active-set iteration.
    pub active_set_count: u64,
    /// Number of steps that needed Clarabel.
    pub qp_count: u64,
}

struct ClarabelQp {
    solver: DefaultSolver<Real>,
    p_vals: Vec<Real>,
    q_vec: Vec<Real>,
    b_vec: Vec<Real>,
}

impl std::fmt::Debug for BoxQp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BoxQp")
            .field("n", &self.n)
            .field("closed_form_count", &self.closed_form_count)
            .field("active_set_count", &self.active_set_count)
            .field("qp_count", &self.qp_count)
            .finish_non_exhaustive()
    }
}

fn clarabel_settings() -> DefaultSettings<Real> {
    DefaultSettings {
        verbose: false,
        // Data updates need the problem structure untouched: no presolve, keep the
        // structural zeros of the dense P.
        presolve_enable: false,
        input_sparse_dropzeros: false,
        // One fixed scaling for every QP (none), so the same data always gives the same
        // iterates. Clarabel's default tolerances: its active set is re-solved exactly.
        equilibrate_enable: false,
        max_iter: 100,
        ..DefaultSettings::default()
    }
}

impl BoxQp {
    /// A workspace for `n` variables. Clarabel's solver is built here, once.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            l: vec![0.0; n * n],
            rhs: DVec::zeros(n),
            free: Vec::with_capacity(n),
            trial: DVec::zeros(n),
            state: vec![0; n],
            clarabel: ClarabelQp::new(n),
            closed_form_count: 0,
            active_set_count: 0,
            qp_count: 0,
        }
    }

    /// Number of variables.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The unconstrained minimiser `H⁻¹ g` into `x`; `false` when `H` is not positive
    /// definite (or the sizes are wrong).
    pub fn solve_unconstrained(&mut self, h: &DMat, g: &DVec, x: &mut DVec) -> bool {
        let n = self.n;
        if h.nrows() != n || h.ncols() != n || g.len() != n || x.len() != n {
            return false;
        }
        if n == 0 {
            return true;
        }
        // The lower triangle of `h` (all the factorisation reads), row-major.
        let hs = h.as_slice();
        let copied = match n {
            6 => copy_lower_fixed::<6>(hs, &mut self.l),
            7 => copy_lower_fixed::<7>(hs, &mut self.l),
            _ => false,
        };
        if !copied {
            for (i, row) in self.l.chunks_exact_mut(n).enumerate() {
                for (j, l) in row[..=i].iter_mut().enumerate() {
                    *l = hs[j * n + i];
                }
            }
        }
        if !cholesky_in_place(&mut self.l, n) {
            return false;
        }
        x.copy_from(g);
        cholesky_solve(&self.l, n, x.as_mut_slice());
        true
    }

    /// Solve the box QP into `x`: the closed form when its result satisfies every
    /// bound; else a primal active-set iteration (fix the violated bounds, solve the
    /// free block exactly, release bounds whose multiplier has the wrong sign) whose
    /// result is accepted only when it satisfies the KKT conditions, which for this
    /// convex QP makes it the solution; else Clarabel (then an exact re-solve on
    /// Clarabel's active set). `force_qp` skips the first two, for tests and
    /// measurements. Bounds must satisfy `lb ≤ 0 ≤ ub` and be finite. Returns `None`
    /// when `H` is not positive definite or the sizes are wrong.
    pub fn solve(
        &mut self,
        h: &DMat,
        g: &DVec,
        lb: &[Real],
        ub: &[Real],
        x: &mut DVec,
        force_qp: bool,
    ) -> Option<StepKind> {
        let n = self.n;
        if lb.len() != n || ub.len() != n {
            return None;
        }
        if !self.solve_unconstrained(h, g, x) {
            return None;
        }
        if !force_qp {
            if (0..n).all(|i| x[i] >= lb[i] && x[i] <= ub[i]) {
                self.closed_form_count += 1;
                return Some(StepKind::ClosedForm);
            }
            for i in 0..n {
                self.state[i] = if x[i] < lb[i] {
                    -1
                } else if x[i] > ub[i] {
                    1
                } else {
                    0
                };
            }
            for _ in 0..(2 * n + 2) {
                match self.active_set_round(h, g, lb, ub) {
                    Round::Optimal => {
                        x.copy_from(&self.trial);
                        self.active_set_count += 1;
                        return Some(StepKind::ActiveSet);
                    }
                    Round::Changed => {}
                    Round::Failed => break,
                }
            }
        }
        self.qp_count += 1;
        let ok = match self.clarabel.as_mut() {
            Some(c) => c.solve(h, g, lb, ub, x),
            None => false,
        };
        if !ok {
            // Clarabel could not run: fall back to the clamped unconstrained step,
            // still feasible.
            self.solve_unconstrained(h, g, x);
        }
        let tol = 1e-7;
        for i in 0..n {
            x[i] = x[i].clamp(lb[i], ub[i]);
            let at_lb = x[i] - lb[i] <= tol * (1.0 + lb[i].abs());
            let at_ub = ub[i] - x[i] <= tol * (1.0 + ub[i].abs());
            self.state[i] = match (at_lb, at_ub) {
                (true, false) => -1,
                (false, true) => 1,
                (true, true) if lb[i].abs() < ub[i].abs() => -1,
                (true, true) => 1,
                _ => 0,
            };
        }
        if matches!(self.active_set_round(h, g, lb, ub), Round::Optimal) {
            x.copy_from(&self.trial);
            Some(StepKind::Qp)
        } else {
            Some(StepKind::QpUnpolished)
        }
    }

    /// One round of the active-set method on `self.state` (−1 at `lb`, +1 at `ub`, 0
    /// free): solve the free block of the KKT system exactly into `self.trial`, then
    /// check primal feasibility of the free variables and the signs of the multipliers
    /// `∇ = H x − g` of the fixed ones (≥ 0 at a lower bound, ≤ 0 at an upper bound).
    /// On a violation, fixes the free variables that leave their box (or, if none,
    /// releases the fixed one with the worst multiplier) and reports `Changed`.
    fn active_set_round(&mut self, h: &DMat, g: &DVec, lb: &[Real], ub: &[Real]) -> Round {
        let n = self.n;
        self.free.clear();
        for i in 0..n {
            match self.state[i] {
                -1 => self.trial[i] = lb[i],
                1 => self.trial[i] = ub[i],
                _ => self.free.push(i),
            }
        }
        // rhs_F = g_F − H_FA x_A, and the free block of H (its lower triangle, row-major
        // with stride nf).
        let nf = self.free.len();
        for (a, &i) in self.free.iter().enumerate() {
            let mut r = g[i];
            for j in 0..n {
                if self.state[j] != 0 {
                    r -= h[(i, j)] * self.trial[j];
                }
            }
            self.rhs[a] = r;
            for (b, &j) in self.free[..=a].iter().enumerate() {
                self.l[a * nf + b] = h[(i, j)];
            }
        }
        if nf > 0 {
            if !cholesky_in_place(&mut self.l, nf) {
                return Round::Failed;
            }
            cholesky_solve(&self.l, nf, self.rhs.as_mut_slice());
            for (a, &i) in self.free.iter().enumerate() {
                self.trial[i] = self.rhs[a];
            }
        }
        let mut changed = false;
        for &i in &self.free {
            let v = self.trial[i];
            if v < lb[i] {
                self.state[i] = -1;
                changed = true;
            } else if v > ub[i] {
                self.state[i] = 1;
                changed = true;
            }
        }
        if changed {
            return Round::Changed;
        }
        let mut worst = (0.0, usize::MAX);
        for i in 0..n {
            if self.state[i] == 0 {
                continue;
            }
            let mut grad = -g[i];
            for j in 0..n {
                grad += h[(i, j)] * self.trial[j];
            }
            // Wrong-sign multiplier: the objective would decrease moving inward.
            let wrong = -(self.state[i] as Real) * grad;
            let scale = 1e-12 * (1.0 + g[i].abs());
            if wrong < -scale && wrong < worst.0 {
                worst = (wrong, i);
            }
        }
        if worst.1 != usize::MAX {
            self.state[worst.1] = 0;
            return Round::Changed;
        }
        Round::Optimal
    }
}

/// Outcome of one active-set round.
enum Round {
    Optimal,
    Changed,
    Failed,
}

impl ClarabelQp {
    fn new(n: usize) -> Option<Self> {
        // P: dense upper triangle, column-major (column j holds rows 0..=j).
        let mut colptr = Vec::with_capacity(n + 1);
        let mut rowval = Vec::with_capacity(n * (n + 1) / 2);
        let mut p_vals = Vec::with_capacity(n * (n + 1) / 2);
        colptr.push(0);
        for j in 0..n {
            for i in 0..=j {
                rowval.push(i);
                p_vals.push(if i == j { 1.0 } else { 0.0 });
            }
            colptr.push(rowval.len());
        }
        let p = CscMatrix::new(n, n, colptr, rowval, p_vals.clone());
        // A = [I; −I]: column j holds rows j (+1) and n + j (−1).
        let mut acol = Vec::with_capacity(n + 1);
        let mut arow = Vec::with_capacity(2 * n);
        let mut aval = Vec::with_capacity(2 * n);
        acol.push(0);
        for j in 0..n {
            arow.push(j);
            aval.push(1.0);
            arow.push(n + j);
            aval.push(-1.0);
            acol.push(arow.len());
        }
        let a = CscMatrix::new(2 * n, n, acol, arow, aval);
        let q_vec = vec![0.0; n];
        let b_vec = vec![1.0; 2 * n];
        let cones: [SupportedConeT<Real>; 1] = [NonnegativeConeT(2 * n)];
        let solver =
            DefaultSolver::new(&p, &q_vec, &a, &b_vec, &cones, clarabel_settings()).ok()?;
        Some(Self {
            solver,
            p_vals,
            q_vec,
            b_vec,
        })
    }

    fn solve(&mut self, h: &DMat, g: &DVec, lb: &[Real], ub: &[Real], x: &mut DVec) -> bool {
        let n = g.len();
        let mut k = 0;
        for j in 0..n {
            for i in 0..=j {
                self.p_vals[k] = h[(i, j)];
                k += 1;
            }
        }
        for i in 0..n {
            self.q_vec[i] = -g[i];
            self.b_vec[i] = ub[i];
            self.b_vec[n + i] = -lb[i];
        }
        if self.solver.update_P(&self.p_vals).is_err()
            || self.solver.update_q(&self.q_vec).is_err()
            || self.solver.update_b(&self.b_vec).is_err()
        {
            return false;
        }
        self.solver.solve();
        let sol = &self.solver.solution;
        if !matches!(
            sol.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return false;
        }
        for i in 0..n {
            x[i] = sol.x[i];
        }
        x.iter().all(|v| v.is_finite())
    }
}

/// In-place Cholesky `A = L Lᵀ` of the `m×m` matrix stored row-major with stride `m` in
/// `a[..m * m]`: only the lower triangle is read, and it is overwritten by `L`
/// (row by row; each entry is computed with the same operations, in the same order, as
/// the column-by-column form). `false` when not positive definite.
pub(crate) fn cholesky_in_place(a: &mut [Real], m: usize) -> bool {
    // Fixed sizes (the usual arms) unroll completely and need no index checks.
    match m {
        6 => return fixed_rows::<6>(a).is_some_and(cholesky_fixed),
        7 => return fixed_rows::<7>(a).is_some_and(cholesky_fixed),
        _ => {}
    }
    cholesky_rows(a, m)
}

/// [`cholesky_in_place`] for any size.
fn cholesky_rows(a: &mut [Real], m: usize) -> bool {
    for i in 0..m {
        let (done, rest) = a.split_at_mut(i * m);
        let row_i = &mut rest[..m];
        for (j, row_j) in done.chunks_exact(m).enumerate() {
            // L_ij = (A_ij − Σ_{k<j} L_ik L_jk) / L_jj
            let mut s = row_i[j];
            for (x, y) in row_i[..j].iter().zip(&row_j[..j]) {
                s -= x * y;
            }
            row_i[j] = s / row_j[j];
        }
        let mut d = row_i[i];
        for x in &row_i[..i] {
            d -= x * x;
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        row_i[i] = d.sqrt();
    }
    true
}

/// Solve `L Lᵀ x = b` in place on `x[..m]` (the factor from [`cholesky_in_place`],
/// stride `m`).
fn cholesky_solve(l: &[Real], m: usize, x: &mut [Real]) {
    match m {
        0 => return,
        6 => {
            if let (Some(l), Some(x)) = (fixed_rows_ref::<6>(l), x.first_chunk_mut::<6>()) {
                return cholesky_solve_fixed(l, x);
            }
        }
        7 => {
            if let (Some(l), Some(x)) = (fixed_rows_ref::<7>(l), x.first_chunk_mut::<7>()) {
                return cholesky_solve_fixed(l, x);
            }
        }
        _ => {}
    }
    cholesky_solve_rows(l, m, x);
}

/// [`cholesky_solve`] for any size `m > 0`.
fn cholesky_solve_rows(l: &[Real], m: usize, x: &mut [Real]) {
    let x = &mut x[..m];
    for (i, row) in l.chunks_exact(m).take(m).enumerate() {
        let (before, rest) = x.split_at_mut(i);
        let mut s = rest[0];
        for (a, b) in row[..i].iter().zip(before.iter()) {
            s -= a * b;
        }
        rest[0] = s / row[i];
    }
    for i in (0..m).rev() {
        let (head, after) = x.split_at_mut(i + 1);
        let mut s = head[i];
        // Column i of L below the diagonal: L_ki at k m + i for k > i.
        if let Some(col) = l.get((i + 1) * m + i..) {
            for (a, b) in col.iter().step_by(m).zip(after.iter()) {
                s -= a * b;
            }
        }
        head[i] = s / l[i * m + i];
    }
}

/// The leading `M×M` block of a row-major buffer with stride `M`, as fixed-size rows.
fn fixed_rows<const M: usize>(a: &mut [Real]) -> Option<&mut [[Real; M]; M]> {
    let (rows, _) = a.as_chunks_mut::<M>();
    rows.get_mut(..M)?.try_into().ok()
}

/// The lower triangle of the column-major `M×M` matrix `h` into the row-major `l`
/// (`false`, nothing written, for mis-sized buffers).
fn copy_lower_fixed<const M: usize>(h: &[Real], l: &mut [Real]) -> bool {
    let cols: Option<&[[Real; M]; M]> = h.as_chunks::<M>().0.try_into().ok();
    let (Some(cols), Some(rows)) = (cols, fixed_rows::<M>(l)) else {
        return false;
    };
    for i in 0..M {
        for j in 0..=i {
            rows[i][j] = cols[j][i];
        }
    }
    true
}

/// As [`fixed_rows`], shared.
fn fixed_rows_ref<const M: usize>(a: &[Real]) -> Option<&[[Real; M]; M]> {
    let (rows, _) = a.as_chunks::<M>();
    rows.get(..M)?.try_into().ok()
}

/// [`cholesky_in_place`] for a fixed size (the same operations in the same order).
#[inline]
fn cholesky_fixed<const M: usize>(a: &mut [[Real; M]; M]) -> bool {
    for i in 0..M {
        for j in 0..i {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / a[j][j];
        }
        let mut d = a[i][i];
        for k in 0..i {
            d -= a[i][k] * a[i][k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        a[i][i] = d.sqrt();
    }
    true
}

/// [`cholesky_solve`] for a fixed size (the same operations in the same order).
#[inline]
fn cholesky_solve_fixed<const M: usize>(l: &[[Real; M]; M], x: &mut [Real; M]) {
    for i in 0..M {
        let mut s = x[i];
        for k in 0..i {
            s -= l[i][k] * x[k];
        }
        x[i] = s / l[i][i];
    }
    for i in (0..M).rev() {
        let mut s = x[i];
        for k in (i + 1)..M {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fixed-size factorisation and solve give the same bits as the general ones.
    #[test]
    fn fixed_sizes_match_the_general_cholesky_bit_for_bit() {
        for m in [6usize, 7] {
            // A = B Bᵀ + I with an irregular B.
            let b: Vec<Real> = (0..m * m)
                .map(|k| ((k * 7919 % 101) as Real / 37.0).sin())
                .collect();
            let mut a = vec![0.0; m * m];
            for i in 0..m {
                for j in 0..m {
                    let mut s = if i == j { 1.0 } else { 0.0 };
                    for k in 0..m {
                        s += b[i * m + k] * b[j * m + k];
                    }
                    a[i * m + j] = s;
                }
            }
            let (mut fast, mut slow) = (a.clone(), a.clone());
            assert!(cholesky_in_place(&mut fast, m));
            assert!(cholesky_rows(&mut slow, m));
            let bits = |v: &[Real]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&fast), bits(&slow), "factor, m = {m}");
            let rhs: Vec<Real> = (0..m).map(|i| (i as Real * 1.3).cos()).collect();
            let (mut x_fast, mut x_slow) = (rhs.clone(), rhs.clone());
            cholesky_solve(&fast, m, &mut x_fast);
            cholesky_solve_rows(&slow, m, &mut x_slow);
            assert_eq!(bits(&x_fast), bits(&x_slow), "solve, m = {m}");
            // And it solves the system.
            for i in 0..m {
                let ax: Real = (0..m).map(|j| a[i * m + j] * x_fast[j]).sum();
                assert!((ax - rhs[i]).abs() < 1e-12, "m = {m}: {ax} vs {}", rhs[i]);
            }
            // Not positive definite: both refuse.
            let mut bad = a.clone();
            bad[(m - 1) * m + m - 1] = -1.0;
            assert!(!cholesky_in_place(&mut bad.clone(), m));
            assert!(!cholesky_rows(&mut bad, m));
        }
    }
}

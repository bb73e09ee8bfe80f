//! The model: variables, constraints and objective, and its translation to Clarabel's
//! standard form `min qᵀx  s.t.  A x + s = b, s ∈ K`.

use crate::affine::{Affine, Herm, Scalar};
use crate::error::ConvexError;
use crate::{C64, CMat};
use clarabel::algebra::CscMatrix;
use clarabel::solver::SupportedConeT;
use std::time::Duration;

/// Solver settings (a subset of Clarabel's, with its defaults unless stated).
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct SolverSettings {
    /// Maximum interior-point iterations. Default 200.
    pub max_iter: u32,
    /// Absolute duality-gap tolerance. Default 1e-8.
    pub tol_gap_abs: f64,
    /// Relative duality-gap tolerance. Default 1e-8.
    pub tol_gap_rel: f64,
    /// Feasibility tolerance. Default 1e-8.
    pub tol_feas: f64,
    /// Time limit. Default none.
    pub time_limit: Option<Duration>,
    /// Clarabel's own progress output. Default off (quiet); note that Clarabel's verbose
    /// printing panics on a closed pipe.
    pub verbose: bool,
    /// Accept Clarabel's `AlmostSolved` (reduced accuracy) as a solution, flagged in
    /// [`Solution::status`]. Default true.
    pub accept_almost_solved: bool,
    /// Clarabel's chordal decomposition of sparse PSD constraints. Default true
    /// (Clarabel's). Models whose PSD blocks are dense gain nothing from it but its
    /// analysis on every setup, and a decomposed problem cannot be updated in place by a
    /// [`Resolver`](crate::Resolver).
    pub chordal_decomposition: bool,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            max_iter: 200,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            tol_feas: 1e-8,
            time_limit: None,
            verbose: false,
            accept_almost_solved: true,
            chordal_decomposition: true,
        }
    }
}

/// How well a returned solution was solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Clarabel's `Solved`.
    Solved,
    /// Clarabel's `AlmostSolved`: reduced accuracy.
    AlmostSolved,
}

/// A solved model: variable values, objective and solver statistics.
#[derive(Clone, Debug)]
pub struct Solution {
    x: Vec<f64>,
    /// Objective value in the model's sense (maximized or minimized), constant included.
    pub objective: f64,
    /// Accuracy of the solution.
    pub status: Status,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Wall time of the interior-point solve (setup excluded).
    pub solve_time: Duration,
}

impl Solution {
    /// Value of a scalar variable.
    pub fn value(&self, v: Scalar) -> f64 {
        self.x[v.0]
    }

    /// Value of an affine expression.
    pub fn eval(&self, e: &Affine) -> f64 {
        e.eval(&self.x)
    }

    /// Value of a Hermitian variable, as an exactly Hermitian matrix.
    pub fn herm(&self, h: &Herm) -> CMat {
        let n = h.n;
        let mut m = CMat::zeros(n, n);
        for j in 0..n {
            m[(j, j)] = C64::new(self.x[h.a(j, j)], 0.0);
            for i in 0..j {
                let z = C64::new(self.x[h.a(i, j)], self.x[h.b(i, j)]);
                m[(i, j)] = z;
                m[(j, i)] = z.conj();
            }
        }
        m
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sense {
    Minimize,
    Maximize,
}

/// A convex model. Constraints are checked when added (sizes, finiteness); the solve
/// builds Clarabel's sparse data directly from the expressions' terms.
#[derive(Clone, Debug, Default)]
pub struct Model {
    n_vars: usize,
    herms: Vec<Herm>,
    nonneg: Vec<usize>,
    eq: Vec<Affine>,
    ge: Vec<Affine>,
    exp: Vec<(Affine, Affine)>,
    objective: Option<(Sense, Affine)>,
}

/// Rows of one cone block as triplets, with b.
#[derive(Default)]
struct Rows {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Rows {
    /// Appends the row `s = e(x)`, i.e. `−aᵀx + s = c`.
    fn push(&mut self, e: &Affine) {
        let r = self.b.len();
        for (j, c) in e.compact() {
            self.i.push(r);
            self.j.push(j);
            self.v.push(-c);
        }
        self.b.push(e.constant);
    }
}

impl Model {
    /// An empty model.
    pub fn new() -> Self {
        Model::default()
    }

    /// A free real scalar.
    pub fn scalar(&mut self) -> Scalar {
        self.n_vars += 1;
        Scalar(self.n_vars - 1)
    }

    /// A real scalar constrained ≥ 0.
    pub fn nonneg(&mut self) -> Scalar {
        let s = self.scalar();
        self.nonneg.push(s.0);
        s
    }

    /// A complex Hermitian n×n variable constrained PSD.
    pub fn hermitian_psd(&mut self, n: usize) -> Herm {
        let h = Herm {
            n,
            offset: self.n_vars,
        };
        self.n_vars += n * n;
        self.herms.push(h);
        h
    }

    /// Number of real variables.
    pub fn num_vars(&self) -> usize {
        self.n_vars
    }

    fn checked(&self, e: &Affine, what: &str) -> Result<(), ConvexError> {
        e.check(what)?;
        if let Some(&(j, _)) = e.terms.iter().find(|&&(j, _)| j >= self.n_vars) {
            return Err(ConvexError::InvalidModel(format!(
                "{what}: variable {j} does not belong to this model"
            )));
        }
        Ok(())
    }

    /// lhs ≤ rhs.
    pub fn constrain_le(
        &mut self,
        lhs: impl Into<Affine>,
        rhs: impl Into<Affine>,
    ) -> Result<(), ConvexError> {
        self.constrain_ge(rhs, lhs)
    }

    /// lhs ≥ rhs.
    pub fn constrain_ge(
        &mut self,
        lhs: impl Into<Affine>,
        rhs: impl Into<Affine>,
    ) -> Result<(), ConvexError> {
        let e = lhs.into() - rhs.into();
        self.checked(&e, &format!("inequality {}", self.ge.len()))?;
        self.ge.push(e);
        Ok(())
    }

    /// lhs = rhs.
    pub fn constrain_eq(
        &mut self,
        lhs: impl Into<Affine>,
        rhs: impl Into<Affine>,
    ) -> Result<(), ConvexError> {
        let e = lhs.into() - rhs.into();
        self.checked(&e, &format!("equality {}", self.eq.len()))?;
        self.eq.push(e);
        Ok(())
    }

    /// t ≤ ln(u) (implies u > 0), as (t, 1, u) in the exponential cone.
    pub fn constrain_log(
        &mut self,
        t: impl Into<Affine>,
        u: impl Into<Affine>,
    ) -> Result<(), ConvexError> {
        let (t, u) = (t.into(), u.into());
        let what = format!("log constraint {}", self.exp.len());
        self.checked(&t, &what)?;
        self.checked(&u, &what)?;
        self.exp.push((t, u));
        Ok(())
    }

    /// t ≤ log2(u), i.e. t ln 2 ≤ ln u.
    pub fn constrain_log2(
        &mut self,
        t: impl Into<Affine>,
        u: impl Into<Affine>,
    ) -> Result<(), ConvexError> {
        self.constrain_log(t.into() * std::f64::consts::LN_2, u)
    }

    /// Maximize e.
    pub fn maximize(&mut self, e: impl Into<Affine>) -> Result<(), ConvexError> {
        let e = e.into();
        self.checked(&e, "objective")?;
        self.objective = Some((Sense::Maximize, e));
        Ok(())
    }

    /// Minimize e.
    pub fn minimize(&mut self, e: impl Into<Affine>) -> Result<(), ConvexError> {
        let e = e.into();
        self.checked(&e, "objective")?;
        self.objective = Some((Sense::Minimize, e));
        Ok(())
    }

    /// Solves with Clarabel. Infeasible, unbounded and unsolved outcomes are errors that
    /// carry Clarabel's status; nothing panics.
    ///
    /// The first call pins OpenBLAS to one thread (see [`single_threaded_blas`]). To solve
    /// a sequence of models of one structure (SCA), [`Resolver`](crate::Resolver) keeps
    /// Clarabel's setup between them.
    pub fn solve(&self, settings: &SolverSettings) -> Result<Solution, ConvexError> {
        crate::solver::Resolver::new(settings.clone()).solve(self)
    }

    /// Clarabel's standard form of the model: `min qᵀx s.t. A x + s = b, s ∈ K`.
    pub(crate) fn assemble(&self) -> Result<Assembled, ConvexError> {
        let (sense, obj) = self
            .objective
            .as_ref()
            .ok_or_else(|| ConvexError::InvalidModel("no objective set".into()))?;
        let n = self.n_vars;
        if n == 0 {
            return Err(ConvexError::InvalidModel(
                "the model has no variables".into(),
            ));
        }
        let sign = if *sense == Sense::Maximize { -1.0 } else { 1.0 };
        let mut q = vec![0.0; n];
        for (j, c) in obj.compact() {
            q[j] = sign * c;
        }

        // Cone blocks in order: zero, nonnegative, exponential, PSD.
        let mut zero = Rows::default();
        self.eq.iter().for_each(|e| zero.push(e));
        let mut nonneg = Rows::default();
        for &j in &self.nonneg {
            nonneg.push(&Affine {
                terms: vec![(j, 1.0)],
                ..Affine::default()
            });
        }
        self.ge.iter().for_each(|e| nonneg.push(e));
        let mut exp = Rows::default();
        for (t, u) in &self.exp {
            exp.push(t);
            exp.push(&Affine::constant(1.0));
            exp.push(u);
        }
        let mut psd = Rows::default();
        for h in &self.herms {
            push_psd_embedding(&mut psd, h);
        }

        let mut cones = Vec::new();
        if !zero.b.is_empty() {
            cones.push(SupportedConeT::ZeroConeT(zero.b.len()));
        }
        if !nonneg.b.is_empty() {
            cones.push(SupportedConeT::NonnegativeConeT(nonneg.b.len()));
        }
        cones.extend(self.exp.iter().map(|_| SupportedConeT::ExponentialConeT()));
        cones.extend(
            self.herms
                .iter()
                .map(|h| SupportedConeT::PSDTriangleConeT(2 * h.n)),
        );

        let (mut ii, mut jj, mut vv, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for rows in [zero, nonneg, exp, psd] {
            let off = b.len();
            ii.extend(rows.i.iter().map(|r| r + off));
            jj.extend(rows.j);
            vv.extend(rows.v);
            b.extend(rows.b);
        }
        let m = b.len();
        Ok(Assembled {
            q,
            a: CscMatrix::new_from_triplets(m, n, ii, jj, vv),
            b,
            cones,
            objective: obj.clone(),
        })
    }
}

/// A model in Clarabel's standard form, with the objective to report in the model's sense.
pub(crate) struct Assembled {
    pub(crate) q: Vec<f64>,
    pub(crate) a: CscMatrix<f64>,
    pub(crate) b: Vec<f64>,
    pub(crate) cones: Vec<SupportedConeT<f64>>,
    pub(crate) objective: Affine,
}

impl Solution {
    pub(crate) fn new(
        x: Vec<f64>,
        objective: f64,
        status: Status,
        iterations: u32,
        solve_time: Duration,
    ) -> Self {
        Solution {
            x,
            objective,
            status,
            iterations,
            solve_time,
        }
    }
}

/// Rows `s = svec(R)` for R = [A, −B; B, A] (2n × 2n), upper triangle column by column,
/// off-diagonals scaled by √2 (Clarabel's `PSDTriangleConeT`).
fn push_psd_embedding(rows: &mut Rows, h: &Herm) {
    let n = h.n;
    let s2 = std::f64::consts::SQRT_2;
    for jc in 0..2 * n {
        for ir in 0..=jc {
            let scale = if ir == jc { 1.0 } else { s2 };
            // (variable, coefficient) of R[ir, jc].
            let entry: Option<(usize, f64)> = match (ir < n, jc < n) {
                (true, true) => Some((h.a(ir, jc), 1.0)),
                (false, false) => Some((h.a(ir - n, jc - n), 1.0)),
                (true, false) => {
                    // R[i, n + j] = −B_ij with B_ij = b_ij (i < j), −b_ji (i > j), 0 (i = j).
                    let (i, j) = (ir, jc - n);
                    match i.cmp(&j) {
                        std::cmp::Ordering::Less => Some((h.b(i, j), -1.0)),
                        std::cmp::Ordering::Greater => Some((h.b(j, i), 1.0)),
                        std::cmp::Ordering::Equal => None,
                    }
                }
                (false, true) => unreachable!("ir ≤ jc"),
            };
            let e = match entry {
                Some((var, c)) => Affine {
                    terms: vec![(var, scale * c)],
                    ..Affine::default()
                },
                None => Affine::zero(),
            };
            rows.push(&e);
        }
    }
}

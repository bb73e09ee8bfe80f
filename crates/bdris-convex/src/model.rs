//! The model: variables, constraints and objective, and its translation to Clarabel's
//! standard form `min qᵀx  s.t.  A x + s = b, s ∈ K`. Solving it is in `solver.rs`, its
//! settings and results in `settings.rs` and `solution.rs`.

use crate::affine::{Affine, Herm, HermExpr, Scalar};
use crate::error::ConvexError;
use crate::vector::CVar;
use clarabel::algebra::CscMatrix;
use clarabel::solver::SupportedConeT;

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
    /// Second-order cones (t, x): ‖x‖ ≤ t.
    socs: Vec<(Affine, Vec<Affine>)>,
    lmis: Vec<HermExpr>,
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

    /// A free complex vector variable of length n (2n real coordinates).
    pub fn complex_vector(&mut self, n: usize) -> CVar {
        let x = CVar {
            n,
            offset: self.n_vars,
        };
        self.n_vars += 2 * n;
        x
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

    /// The second-order cone ‖x‖₂ ≤ t (Clarabel's `SecondOrderConeT`). An empty `x`
    /// is t ≥ 0.
    pub fn constrain_soc(
        &mut self,
        t: impl Into<Affine>,
        x: Vec<Affine>,
    ) -> Result<(), ConvexError> {
        let t = t.into();
        let what = format!("second-order cone {}", self.socs.len());
        self.checked(&t, &what)?;
        for e in &x {
            self.checked(e, &what)?;
        }
        if x.is_empty() {
            self.ge.push(t);
        } else {
            self.socs.push((t, x));
        }
        Ok(())
    }

    /// ‖x‖₂² ≤ u (implies u ≥ 0), as the rotated cone in second-order form
    /// ‖(x, (u − 1)/2)‖ ≤ (u + 1)/2.
    ///
    /// ```
    /// use bdris_convex::{Affine, Model, SolverSettings};
    ///
    /// // max a + b s.t. a² + b² ≤ 2: a = b = 1.
    /// let mut m = Model::new();
    /// let (a, b) = (m.scalar(), m.scalar());
    /// m.constrain_sum_squares_le(vec![a.into(), b.into()], 2.0).unwrap();
    /// m.maximize(Affine::from(a) + b).unwrap();
    /// let sol = m.solve(&SolverSettings::default()).unwrap();
    /// assert!((sol.value(a) - 1.0).abs() < 1e-6 && (sol.objective - 2.0).abs() < 1e-6);
    /// ```
    pub fn constrain_sum_squares_le(
        &mut self,
        x: Vec<Affine>,
        u: impl Into<Affine>,
    ) -> Result<(), ConvexError> {
        self.constrain_sum_squares_le_near(x, u, 1.0)
    }

    /// [`Model::constrain_sum_squares_le`] for a u expected near `u_hint` > 0: the cone
    /// ‖(x, (u/c − c)/2)‖ ≤ (u/c + c)/2 with c = √u_hint, whose two sides are then of one
    /// size. With c = 1 and a large u they agree in most of their digits, which leaves
    /// the interior-point method little room near the cone's boundary. A `u_hint` that
    /// is not finite and positive is taken as 1.
    pub fn constrain_sum_squares_le_near(
        &mut self,
        mut x: Vec<Affine>,
        u: impl Into<Affine>,
        u_hint: f64,
    ) -> Result<(), ConvexError> {
        let c = if u_hint.is_finite() && u_hint > 0.0 {
            u_hint.sqrt()
        } else {
            1.0
        };
        let u = u.into() * (1.0 / c);
        x.push((u.clone() - c) * 0.5);
        self.constrain_soc((u + c) * 0.5, x)
    }

    /// The linear matrix inequality M ⪰ 0 for a Hermitian matrix of affine entries, in the
    /// same real embedding as the PSD variables ([`Model::hermitian_psd`]).
    pub fn constrain_psd(&mut self, m: HermExpr) -> Result<(), ConvexError> {
        let what = format!("matrix inequality {}", self.lmis.len());
        if m.n == 0 {
            return Err(ConvexError::InvalidModel(format!("{what}: a 0×0 matrix")));
        }
        for (re, im) in &m.entries {
            self.checked(re, &what)?;
            self.checked(im, &what)?;
        }
        self.lmis.push(m);
        Ok(())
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

        // Cone blocks in order: zero, nonnegative, exponential, second-order, PSD.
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
        let mut soc = Rows::default();
        for (t, x) in &self.socs {
            soc.push(t);
            x.iter().for_each(|e| soc.push(e));
        }
        let mut psd = Rows::default();
        for h in &self.herms {
            push_psd_embedding(&mut psd, h);
        }
        for m in &self.lmis {
            push_lmi_embedding(&mut psd, m);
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
            self.socs
                .iter()
                .map(|(_, x)| SupportedConeT::SecondOrderConeT(1 + x.len())),
        );
        cones.extend(
            self.herms
                .iter()
                .map(|h| SupportedConeT::PSDTriangleConeT(2 * h.n)),
        );
        cones.extend(
            self.lmis
                .iter()
                .map(|m| SupportedConeT::PSDTriangleConeT(2 * m.n)),
        );

        let (mut ii, mut jj, mut vv, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for rows in [zero, nonneg, exp, soc, psd] {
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

/// Rows `s = svec(R)` for the embedding R = [A, −B; B, A] of M = A + iB, as
/// [`push_psd_embedding`] does for a variable.
fn push_lmi_embedding(rows: &mut Rows, m: &HermExpr) {
    let n = m.n;
    let s2 = std::f64::consts::SQRT_2;
    for jc in 0..2 * n {
        for ir in 0..=jc {
            let scale = if ir == jc { 1.0 } else { s2 };
            let e = match (ir < n, jc < n) {
                (true, true) => m.get(ir, jc).0,
                (false, false) => m.get(ir - n, jc - n).0,
                // R[i, n + j] = −B_ij.
                (true, false) => -m.get(ir, jc - n).1,
                (false, true) => unreachable!("ir ≤ jc"),
            };
            rows.push(&(e * scale));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SolverSettings;

    /// Each variable adds its real coordinates: 1 per scalar, 2n per complex vector, n²
    /// per n × n Hermitian matrix.
    #[test]
    fn variables_count_their_real_coordinates() {
        let mut m = Model::new();
        assert_eq!(m.num_vars(), 0);
        m.scalar();
        m.nonneg();
        m.complex_vector(3);
        m.hermitian_psd(2);
        assert_eq!(m.num_vars(), 1 + 1 + 6 + 4);
    }

    /// The scale of the cone is free (any c > 0 gives ‖x‖² ≤ u): max a + b s.t.
    /// a² + b² ≤ 2 is 2 for hints within a factor 50 of u (far from u a hint costs
    /// digits: at 1e-6 the optimum is 2 − 2e-6), and a hint that is not finite and
    /// positive is taken as 1, not an error.
    #[test]
    fn the_hint_scales_the_cone_without_changing_it() {
        for hint in [4.0, 100.0, 0.25, 1.0, 0.0, -1.0, f64::INFINITY, f64::NAN] {
            let mut m = Model::new();
            let (a, b) = (m.scalar(), m.scalar());
            m.constrain_sum_squares_le_near(vec![a.into(), b.into()], 2.0, hint)
                .unwrap();
            m.maximize(Affine::from(a) + b).unwrap();
            let sol = m.solve(&SolverSettings::default()).unwrap();
            assert!(
                (sol.objective - 2.0).abs() <= 1e-6,
                "hint {hint}: {}",
                sol.objective
            );
        }
    }
}

//! Variables and affine expressions.

use crate::CMat;
use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A real scalar variable of a [`crate::Model`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Scalar(pub(crate) usize);

/// A complex Hermitian n×n PSD variable of a [`crate::Model`]; its n² real parameters
/// start at `offset` (layout in the crate docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Herm {
    pub(crate) n: usize,
    pub(crate) offset: usize,
}

impl Herm {
    /// Size n.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Index of `a_ij` (i ≤ j): the real part of X_ij.
    pub(crate) fn a(&self, i: usize, j: usize) -> usize {
        debug_assert!(i <= j);
        self.offset + j * (j + 1) / 2 + i
    }

    /// Index of `b_ij` (i < j): the imaginary part of X_ij.
    pub(crate) fn b(&self, i: usize, j: usize) -> usize {
        debug_assert!(i < j);
        self.offset + self.n * (self.n + 1) / 2 + j * (j - 1) / 2 + i
    }

    /// The affine expression Re tr(C X). For Hermitian X, Re tr(C X) = Re tr(herm(C) X),
    /// so any square C of size n is accepted; a wrong size is reported when the
    /// expression is used in a constraint or objective.
    pub fn trace(&self, c: &CMat) -> Affine {
        let mut e = Affine::zero();
        self.add_trace_to(&mut e, c, 1.0);
        e
    }

    /// e += w · Re tr(C X), without temporaries.
    pub fn add_trace_to(&self, e: &mut Affine, c: &CMat, w: f64) {
        let n = self.n;
        if c.shape() != (n, n) {
            e.invalid.get_or_insert(format!(
                "trace coefficient is {}×{} for a {n}×{n} Hermitian variable",
                c.nrows(),
                c.ncols()
            ));
            return;
        }
        // Re tr(C X) = Σ_i Re C_ii a_ii + Σ_{i<j} (Re C_ij + Re C_ji) a_ij + (Im C_ij − Im C_ji) b_ij
        for j in 0..n {
            e.terms.push((self.a(j, j), w * c[(j, j)].re));
            for i in 0..j {
                let (cij, cji) = (c[(i, j)], c[(j, i)]);
                e.terms.push((self.a(i, j), w * (cij.re + cji.re)));
                e.terms.push((self.b(i, j), w * (cij.im - cji.im)));
            }
        }
    }

    /// The entry X_ij as (Re, Im) affine expressions, for any i, j < n
    /// (X_ji = conj X_ij, real diagonal).
    pub fn entry(&self, i: usize, j: usize) -> (Affine, Affine) {
        use std::cmp::Ordering;
        let var = |k: usize, c: f64| Affine {
            terms: vec![(k, c)],
            ..Affine::default()
        };
        match i.cmp(&j) {
            Ordering::Equal => (var(self.a(i, i), 1.0), Affine::zero()),
            Ordering::Less => (var(self.a(i, j), 1.0), var(self.b(i, j), 1.0)),
            Ordering::Greater => (var(self.a(j, i), 1.0), var(self.b(j, i), -1.0)),
        }
    }

    /// The vector X h as (Re, Im) affine expressions per entry.
    pub fn times_vector(&self, h: &crate::CVec) -> Vec<(Affine, Affine)> {
        (0..self.n)
            .map(|i| {
                let (mut re, mut im) = (Affine::zero(), Affine::zero());
                for (j, hj) in h.iter().enumerate() {
                    let (xr, xi) = self.entry(i, j);
                    // (xr + i xi)(hr + i hi) = (xr hr − xi hi) + i (xr hi + xi hr).
                    re += &(xr.clone() * hj.re);
                    re += &(xi.clone() * -hj.im);
                    im += &(xr * hj.im);
                    im += &(xi * hj.re);
                }
                (re, im)
            })
            .collect()
    }

    /// tr X (real for Hermitian X).
    pub fn trace_identity(&self) -> Affine {
        let mut e = Affine::zero();
        for j in 0..self.n {
            e.terms.push((self.a(j, j), 1.0));
        }
        e
    }
}

/// A Hermitian n×n matrix whose entries are affine expressions, for a linear matrix
/// inequality [`crate::Model::constrain_psd`]. Only the upper triangle is stored
/// (M_ji = conj M_ij); the diagonal's imaginary parts are ignored.
#[derive(Clone, Debug, PartialEq)]
pub struct HermExpr {
    pub(crate) n: usize,
    /// (Re, Im) of M_ij for i ≤ j, at j·n + i.
    pub(crate) entries: Vec<(Affine, Affine)>,
}

impl HermExpr {
    /// The n×n zero matrix.
    pub fn zeros(n: usize) -> Self {
        HermExpr {
            n,
            entries: vec![(Affine::zero(), Affine::zero()); n * n],
        }
    }

    /// Size n.
    pub fn n(&self) -> usize {
        self.n
    }

    /// M_ij += re + i·im (and so M_ji += re − i·im), for i ≤ j. On the diagonal only
    /// `re` counts. Panics if i > j or j ≥ n (a programming error, not data).
    pub fn add(&mut self, i: usize, j: usize, re: &Affine, im: &Affine) {
        assert!(
            i <= j && j < self.n,
            "HermExpr::add({i}, {j}) on a {0}×{0} matrix",
            self.n
        );
        let slot = &mut self.entries[j * self.n + i];
        slot.0 += re;
        if i < j {
            slot.1 += im;
        }
    }

    /// (Re, Im) of M_ij for any i, j.
    pub(crate) fn get(&self, i: usize, j: usize) -> (Affine, Affine) {
        if i <= j {
            let (re, im) = &self.entries[j * self.n + i];
            (re.clone(), if i == j { Affine::zero() } else { im.clone() })
        } else {
            let (re, im) = &self.entries[i * self.n + j];
            (re.clone(), -im.clone())
        }
    }
}

/// Σ c_k x_k + const over the model's real variables (Hermitian variables enter through
/// their real parameters). Build with [`Affine::constant`], `From<Scalar>`,
/// [`Herm::trace`] and `+ − ×`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Affine {
    pub(crate) terms: Vec<(usize, f64)>,
    pub(crate) constant: f64,
    /// The first construction error (e.g. a coefficient of the wrong size), reported when
    /// the expression reaches the model.
    pub(crate) invalid: Option<String>,
}

impl Affine {
    /// 0.
    pub fn zero() -> Self {
        Affine::default()
    }

    /// A constant.
    pub fn constant(c: f64) -> Self {
        Affine {
            constant: c,
            ..Affine::default()
        }
    }

    /// c · x.
    pub fn term(x: Scalar, c: f64) -> Self {
        Affine {
            terms: vec![(x.0, c)],
            ..Affine::default()
        }
    }

    /// The constant part.
    pub fn constant_part(&self) -> f64 {
        self.constant
    }

    /// Merges repeated variables and drops zero coefficients.
    pub(crate) fn compact(&self) -> Vec<(usize, f64)> {
        let mut t = self.terms.clone();
        t.sort_by_key(|&(i, _)| i);
        let mut out: Vec<(usize, f64)> = Vec::with_capacity(t.len());
        for (i, c) in t {
            match out.last_mut() {
                Some(last) if last.0 == i => last.1 += c,
                _ => out.push((i, c)),
            }
        }
        out.retain(|&(_, c)| c != 0.0);
        out
    }

    /// Value at a vector of variable values.
    pub(crate) fn eval(&self, x: &[f64]) -> f64 {
        self.constant + self.terms.iter().map(|&(i, c)| c * x[i]).sum::<f64>()
    }

    pub(crate) fn check(&self, what: &str) -> Result<(), crate::ConvexError> {
        if let Some(msg) = &self.invalid {
            return Err(crate::ConvexError::InvalidModel(format!("{what}: {msg}")));
        }
        if !self.constant.is_finite() || self.terms.iter().any(|&(_, c)| !c.is_finite()) {
            return Err(crate::ConvexError::InvalidModel(format!(
                "{what}: a coefficient or constant is not finite"
            )));
        }
        Ok(())
    }
}

impl From<Scalar> for Affine {
    fn from(x: Scalar) -> Self {
        Affine::term(x, 1.0)
    }
}

impl From<f64> for Affine {
    fn from(c: f64) -> Self {
        Affine::constant(c)
    }
}

impl AddAssign<&Affine> for Affine {
    fn add_assign(&mut self, o: &Affine) {
        self.terms.extend_from_slice(&o.terms);
        self.constant += o.constant;
        if self.invalid.is_none() {
            self.invalid.clone_from(&o.invalid);
        }
    }
}

impl<T: Into<Affine>> Add<T> for Affine {
    type Output = Affine;
    fn add(mut self, o: T) -> Affine {
        self += &o.into();
        self
    }
}

impl<T: Into<Affine>> Sub<T> for Affine {
    type Output = Affine;
    fn sub(mut self, o: T) -> Affine {
        self += &(-o.into());
        self
    }
}

impl Mul<f64> for Affine {
    type Output = Affine;
    fn mul(mut self, w: f64) -> Affine {
        for t in &mut self.terms {
            t.1 *= w;
        }
        self.constant *= w;
        self
    }
}

impl Neg for Affine {
    type Output = Affine;
    fn neg(self) -> Affine {
        self * -1.0
    }
}

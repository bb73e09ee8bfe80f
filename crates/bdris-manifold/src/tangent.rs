//! Tangent vectors as the solvers carry them, and the one place that decides how: as
//! formed vectors (the manifold's n × p representation), or, where the manifold keeps
//! tangents of the low-rank form skew(C·Bᴴ) ([`FactoredTangents`]) and the problem gives
//! its gradient by factors, as the n × r factors alone, with inner products from r × r
//! Gram matrices. A factored run falls back to formed vectors, all of them at once, when
//! an inner product from factors is too inexact for what it decides (near a critical
//! point the Gram formula cancels); the factors are still kept after that, for the
//! retraction curves they build cheaply.

use crate::linesearch::{Armijo, LineSearchOutcome, SearchStart};
use crate::manifold::{FactoredTangents, Manifold};
use crate::problem::Problem;
use crate::{C64, CMat};

/// How accurate an inner product from factors must be (relative to the size of what it
/// is compared with) for CG to use it: far below what moves a CG decision (β, the
/// slope's sign, Armijo's test), far above the error of the formed vectors' product.
const GRAM_REL_TOL: f64 = 1e-8;

/// A tangent vector at the solver's current point.
pub(crate) struct Tangent {
    /// The vector in the manifold's representation: current unless the space is
    /// factored.
    vec: CMat,
    /// Its factor C (the vector is skew(C·Bᴴ)), current where `has_fac`.
    fac: CMat,
    has_fac: bool,
}

/// The tangent spaces a solver works in: the manifold, the problem's right factor B (if
/// any) and whether tangents are carried by their factors only.
pub(crate) struct TangentSpace<'m, M: ?Sized> {
    manifold: &'m M,
    /// The manifold's factored form, where both it and the problem's factors exist.
    factored_form: Option<&'m dyn FactoredTangents>,
    /// The problem's right factor B (p × r) and the buffer of the Euclidean gradient's
    /// factor A (n × r).
    factors: Option<(CMat, CMat)>,
    /// The Euclidean gradient's buffer, where the problem gives no factors.
    egrad: CMat,
    /// Vectors are not formed; inner products come from the factors.
    factored: bool,
}

impl<'m, M: Manifold + ?Sized> TangentSpace<'m, M> {
    /// The space for `problem` on `manifold`: factored if both can be.
    pub(crate) fn new<P: Problem + ?Sized>(manifold: &'m M, problem: &mut P) -> Self {
        let (n, p) = manifold.shape();
        let factors = problem
            .product_form()
            .map(|form| form.right_factor())
            .filter(|b| b.nrows() == p)
            .map(|b| (b.clone(), CMat::zeros(n, b.ncols())));
        let factored_form = factors.as_ref().and(manifold.factored_tangents());
        TangentSpace {
            manifold,
            factored_form,
            factors,
            egrad: CMat::zeros(n, p),
            factored: factored_form.is_some(),
        }
    }

    /// Whether vectors are carried by their factors only.
    pub(crate) fn factored(&self) -> bool {
        self.factored
    }

    /// A zero tangent vector's buffers.
    pub(crate) fn zero(&self) -> Tangent {
        let (n, p) = self.manifold.shape();
        let r = self.factors.as_ref().map_or(0, |(b, _)| b.ncols());
        Tangent {
            vec: CMat::zeros(n, p),
            fac: CMat::zeros(n, r),
            has_fac: false,
        }
    }

    /// The cost at `x` and its Riemannian gradient into `g`: from the factors of the
    /// Euclidean gradient where the problem gives them (from the product x·B when the
    /// line search has it), else from the full Euclidean gradient. The vector is formed
    /// unless the space is factored and the gradient has its factor; a gradient without
    /// one (the problem has no product form at this point) ends the factored run.
    pub(crate) fn gradient<P: Problem + ?Sized>(
        &mut self,
        problem: &mut P,
        x: &CMat,
        product: Option<&CMat>,
        g: &mut Tangent,
    ) -> f64 {
        g.has_fac = false;
        if let Some((b, a)) = self.factors.as_mut() {
            let cost = problem.product_form().map(|f| match product {
                Some(xb) => f.cost_and_gradient_factor_from_product(x, xb, a),
                None => f.cost_and_gradient_factor(x, a),
            });
            if let Some(cost) = cost {
                match self.factored_form {
                    Some(form) => {
                        form.gradient_factor_into(x, a, &mut g.fac);
                        g.has_fac = true;
                        if !self.factored {
                            form.form_from_factor(x, &g.fac, b, &mut g.vec);
                        }
                    }
                    None => self.manifold.factored_rgrad_into(x, a, b, &mut g.vec),
                }
                return cost;
            }
        }
        let cost = problem.cost_and_gradient(x, &mut self.egrad);
        self.manifold
            .egrad_to_rgrad_into(x, &self.egrad, &mut g.vec);
        cost
    }

    /// Ends a factored run whose first gradient came without its factor (nothing else
    /// to form: that gradient is formed).
    pub(crate) fn start(&mut self, g: &Tangent) {
        self.factored &= g.has_fac;
    }

    /// Forms `t` from its factor (a factored run's first gradient, whose norm is taken
    /// from the vector).
    pub(crate) fn form(&self, x: &CMat, t: &mut Tangent) {
        if let (true, Some(form), Some((b, _))) =
            (t.has_fac, self.factored_form, self.factors.as_ref())
        {
            form.form_from_factor(x, &t.fac, b, &mut t.vec);
        }
    }

    /// ‖d‖: √`dnorm2` (its value from the factors) in a factored run, else the formed
    /// vector's norm.
    pub(crate) fn norm_of(&self, x: &CMat, d: &Tangent, dnorm2: f64) -> f64 {
        if self.factored {
            dnorm2.sqrt()
        } else {
            self.norm(x, d)
        }
    }

    /// ⟨a, b⟩ of formed vectors.
    pub(crate) fn inner(&self, x: &CMat, a: &Tangent, b: &Tangent) -> f64 {
        self.manifold.inner(x, &a.vec, &b.vec)
    }

    /// ‖a‖ of a formed vector.
    pub(crate) fn norm(&self, x: &CMat, a: &Tangent) -> f64 {
        self.manifold.norm(x, &a.vec)
    }

    /// ⟨a, b⟩ from the factors, if both have one and the value is accurate to
    /// [`GRAM_REL_TOL`] of `scale` (‖a‖‖b‖, the size of what it is compared with);
    /// `scale = None` asks for ‖a‖² (a = b), accurate relative to itself.
    pub(crate) fn factored_inner(
        &self,
        x: &CMat,
        a: &Tangent,
        b: &Tangent,
        scale: Option<f64>,
    ) -> Option<f64> {
        let form = self.factored_form?;
        let (bf, _) = self.factors.as_ref()?;
        (a.has_fac && b.has_fac).then_some(())?;
        let f = form.inner_of_factors(x, &a.fac, &b.fac, bf);
        match scale {
            None => (f.value > 0.0 && f.error_bound <= GRAM_REL_TOL * f.value).then_some(f.value),
            Some(s) => (f.error_bound <= GRAM_REL_TOL * s).then_some(f.value),
        }
    }

    /// Leaves the factored run: forms every given tangent from its factor (one without
    /// a factor is formed already), at `x`.
    pub(crate) fn fall_back(&mut self, x: &CMat, tangents: &mut [&mut Tangent]) {
        for t in tangents.iter_mut() {
            self.form(x, t);
        }
        self.factored = false;
    }

    /// d ← −g.
    pub(crate) fn set_negative(&self, d: &mut Tangent, g: &Tangent) {
        if !self.factored {
            d.vec.copy_from(&g.vec);
            d.vec.neg_mut();
        }
        d.has_fac = g.has_fac;
        if g.has_fac {
            d.fac.copy_from(&g.fac);
            d.fac.neg_mut();
        }
    }

    /// `out` ← the transport of `d` to the tangent space at `x_new`: the manifold's
    /// transport on the vector (unless factored), the identity on the factor (the
    /// factored form's transport).
    pub(crate) fn transport(&self, x_new: &CMat, d: &Tangent, out: &mut Tangent) {
        if !self.factored {
            self.manifold.transport_into(x_new, &d.vec, &mut out.vec);
        }
        out.has_fac = d.has_fac;
        if d.has_fac {
            out.fac.copy_from(&d.fac);
        }
    }

    /// d ← β·t − g, in one pass over each representation kept.
    pub(crate) fn combine(&self, beta: f64, d: &mut Tangent, t: &Tangent, g: &Tangent) {
        let beta = C64::new(beta, 0.0);
        if !self.factored {
            d.vec
                .zip_zip_apply(&t.vec, &g.vec, |d, t, g| *d = t * beta - g);
        }
        d.has_fac = t.has_fac && g.has_fac;
        if d.has_fac {
            d.fac
                .zip_zip_apply(&t.fac, &g.fac, |d, t, g| *d = t * beta - g);
        }
    }

    /// ⟨g, T(old)⟩ of formed vectors, for the Polak–Ribière rule.
    pub(crate) fn inner_transported(&self, x_new: &CMat, g: &Tangent, old: &Tangent) -> f64 {
        self.manifold.inner_transported(x_new, &g.vec, &old.vec)
    }

    /// The Armijo search from `x` along `d`: along the curve the factored form builds from
    /// d's factor where it can, else along the manifold's curve of the formed vector
    /// (formed now if the run is factored).
    pub(crate) fn search<P: Problem + ?Sized>(
        &self,
        line_search: &Armijo,
        problem: &mut P,
        x: &CMat,
        (cost, slope): (f64, f64),
        d: &mut Tangent,
        t0: f64,
    ) -> LineSearchOutcome {
        if let (true, Some(form), Some((b, _))) =
            (d.has_fac, self.factored_form, self.factors.as_ref())
        {
            if let Some(curve) = form.curve_from_factor(x, &d.fac, b) {
                // The curve needs only the factor: an unformed vector is not read.
                let start = SearchStart {
                    x,
                    direction: &d.vec,
                    cost,
                    slope,
                };
                return line_search.search_curve(curve, problem, start, t0);
            }
        }
        if self.factored {
            self.form(x, d);
        }
        let start = SearchStart {
            x,
            direction: &d.vec,
            cost,
            slope,
        };
        line_search.search(self.manifold, problem, start, t0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ProductForm, UnitaryLie, gaussian_matrix};
    use rand::SeedableRng;

    /// f(x) = Re tr(Aᴴ x B): a cost through x·B whose gradient has the factor A.
    struct Linear {
        a: CMat,
        b: CMat,
    }

    impl Problem for Linear {
        fn cost(&mut self, x: &CMat) -> f64 {
            crate::linalg::inner(&self.a, &(x * &self.b))
        }
        fn cost_and_gradient(&mut self, x: &CMat, egrad: &mut CMat) -> f64 {
            egrad.copy_from(&(&self.a * self.b.adjoint()));
            self.cost(x)
        }
        fn product_form(&mut self) -> Option<&mut dyn ProductForm> {
            Some(self)
        }
    }

    impl ProductForm for Linear {
        fn right_factor(&self) -> &CMat {
            &self.b
        }
        fn cost_of_product(&mut self, xb: &CMat) -> f64 {
            crate::linalg::inner(&self.a, xb)
        }
        fn cost_and_gradient_factor(&mut self, x: &CMat, a: &mut CMat) -> f64 {
            a.copy_from(&self.a);
            self.cost(x)
        }
    }

    fn setup(n: usize, r: usize) -> (UnitaryLie, Linear, CMat) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let m = UnitaryLie::new(n);
        let x = m.random_point(&mut rng);
        let p = Linear {
            a: gaussian_matrix(&mut rng, n, r),
            b: gaussian_matrix(&mut rng, n, r),
        };
        (m, p, x)
    }

    /// A factored run measures ‖d‖ by its factored value, a formed one by the vector.
    #[test]
    fn norms_come_from_the_factors_then_from_the_vectors() {
        let (m, mut p, x) = setup(8, 2);
        let mut space = TangentSpace::new(&m, &mut p);
        let (mut g, mut d) = (space.zero(), space.zero());
        space.gradient(&mut p, &x, None, &mut g);
        space.start(&g);
        assert!(space.factored());
        space.set_negative(&mut d, &g);
        assert_eq!(space.norm_of(&x, &d, 4.0), 2.0);
        space.fall_back(&x, &mut [&mut g, &mut d]);
        assert!(!space.factored());
        let formed = space.norm_of(&x, &d, 4.0);
        assert_eq!(formed, m.norm(&x, &d.vec));
        // The formed vector's norm is the factored one's, to rounding.
        let dd = space.factored_inner(&x, &d, &d, None).unwrap();
        assert!((formed * formed - dd).abs() <= 1e-12 * dd, "{formed} {dd}");
    }

    /// A gradient without its factor ends a factored run before it starts.
    #[test]
    fn a_first_gradient_without_a_factor_is_a_formed_run() {
        let (m, mut p, _) = setup(6, 1);
        let mut space = TangentSpace::new(&m, &mut p);
        assert!(space.factored());
        space.start(&space.zero());
        assert!(!space.factored());
    }

    /// Inner products from factors need both factors and an error bound far below what
    /// they are compared with: a generic ‖ξ‖² passes; one where the Gram formula cancels
    /// (P = B·H + εE with H Hermitian, so skew(P Bᴴ) = ε skew(E Bᴴ)), positive but with a
    /// bound of a few percent of it, does not; nor a cross product against a scale of 0.
    #[test]
    fn factored_inner_products_are_used_only_where_accurate() {
        let (m, mut p, x) = setup(8, 2);
        let space = TangentSpace::new(&m, &mut p);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(6);
        let b = p.b.clone();
        let with_factor = |fac: CMat| Tangent {
            vec: CMat::zeros(8, 8),
            fac,
            has_fac: true,
        };
        let generic = with_factor(gaussian_matrix(&mut rng, 8, 2));
        let v = space.factored_inner(&x, &generic, &generic, None).unwrap();
        assert!(v > 0.0);
        let h = gaussian_matrix(&mut rng, 2, 2);
        let h = &h + h.adjoint();
        let near = &b * h + gaussian_matrix(&mut rng, 8, 2) * C64::new(1e-6, 0.0);
        let form = m.factored_tangents().unwrap();
        let f = form.inner_of_factors(&x, &near, &near, &b);
        assert!(
            f.value > 0.0 && f.error_bound > GRAM_REL_TOL * f.value,
            "{f:?}"
        );
        let near = with_factor(near);
        assert_eq!(space.factored_inner(&x, &near, &near, None), None);
        // Against a scale of 0 any rounding error is too much; without a factor on either
        // side there is no factored value.
        assert!(
            space
                .factored_inner(&x, &generic, &generic, Some(0.0))
                .is_none()
        );
        assert!(
            space
                .factored_inner(&x, &generic, &space.zero(), Some(1.0))
                .is_none()
        );
        assert!(
            space
                .factored_inner(&x, &generic, &generic, Some(v))
                .is_some()
        );
    }
}

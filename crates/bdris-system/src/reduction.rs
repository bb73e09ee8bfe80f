//! Stage 3 in the subspace the users see (docs/model.md, "Stage 3 in a subspace").
//!
//! Every quantity of (P1) depends on Θ only through the K × M matrix Gᴴ Θ H_r, so a
//! fully-connected or reciprocal surface of L elements acts on the users like one on a
//! subspace of small dimension:
//! - **Fully connected**: with Q₁ an orthonormal basis (L × p, p = K + M) of
//!   span(G) + span(Θ₀ H_r), padded to p columns, Θ = Θ₀ + Q₁ (Φ − I) Q₁ᴴ Θ₀ for Φ ∈ U(p)
//!   gives Gᴴ Θ H_r = G'ᴴ Φ H'_r with G' = Q₁ᴴ G and H'_r = Q₁ᴴ Θ₀ H_r. Every
//!   Gᴴ Θ H_r that some Θ ∈ U(L) gives is reached so (a K × M contraction between the
//!   two spans has a unitary dilation on p = K + M dimensions), and the Riemannian
//!   gradient of U(L) at Θ₀, Θ₀ skew(Θ₀ᴴ A H_rᴴ) with A's columns in span(G), is the
//!   lifted gradient of U(p): CG on U(p) takes the steps CG on U(L) takes, in O(p³) a
//!   step instead of O(L² M).
//! - **Reciprocal** (Θ = Θᵀ): with Θ₀ = V Vᵀ (Takagi, V unitary) and R a real
//!   orthonormal basis (L × q, q = 2(K + M)) of the real and imaginary parts of Vᴴ G and
//!   Vᵀ H_r, padded to q columns, Θ = Θ₀ + W (Φ − I) Wᵀ with W = V R, for Φ a symmetric
//!   unitary of order q (Θ₀ + W (Φ − I) Wᵀ with V Vᵀ written for Θ₀), gives
//!   Gᴴ Θ H_r = G'ᴴ Φ H'_r with G' = Rᵀ Vᴴ G, H'_r = Rᵀ Vᵀ H_r.
//!   Θ is symmetric and unitary (V (I + R (Φ − I) Rᵀ) Vᵀ, R real); every symmetric
//!   contraction between the p-dimensional span and itself is the corner of a symmetric
//!   unitary of order 2p, so nothing a symmetric Θ ∈ U(L) gives is lost.
//!
//! Where the subspace is not smaller than half of L the reduction is not used.

use crate::architecture::Architecture;
use crate::{C64, CMat, CVec, Context, Instance};

/// Stage 3's problem on the subspace, and how its points map back to L × L.
pub(crate) struct Reduction {
    /// The instance with G' and H'_r on the subspace (same direct channels and
    /// parameters).
    instance: Instance,
    /// Fully connected: Θ = Θ₀ + Q₁ (Φ − I) (Q₁ᴴ Θ₀); reciprocal: Θ = V Vᵀ + W (Φ − I) Wᵀ.
    lift: Lift,
}

enum Lift {
    Left {
        q1: CMat,
        q1h_theta0: CMat,
    },
    /// V Vᵀ (Θ₀ to [`TAKAGI_TOL`]) rather than Θ₀: the lift V (I + R (Φ − I) Rᵀ) Vᵀ is
    /// then unitary to rounding however closely V Vᵀ matches Θ₀.
    Congruence {
        w: CMat,
        vvt: CMat,
    },
}

/// Relative norm below which a column counts as in the span of the previous ones.
const SPAN_TOL: f64 = 1e-10;

/// Largest ‖Θ₀ − V Vᵀ‖_F / √L a Takagi factor may leave: how far the lift at Φ = I
/// may be from Θ₀ (the lift is unitary to rounding whatever it is).
const TAKAGI_TOL: f64 = 1e-13;

impl Reduction {
    /// The reduction of `architecture` at Θ₀ = `theta0` on `inst`, or `None` where it
    /// does not apply: an architecture other than fully-connected and reciprocal, a
    /// subspace of more than L / 2 dimensions, or (reciprocal) a Θ₀ whose Takagi factor
    /// is not found to [`TAKAGI_TOL`], or projected channels the instance checks refuse
    /// (entries beyond the supported size); Stage 3 then runs on L × L.
    pub(crate) fn new(cx: &Context, theta0: &CMat, architecture: Architecture) -> Option<Self> {
        let inst = cx.inst();
        let (l, k, m) = (inst.l(), inst.k(), inst.m());
        let (g, hr) = (inst.g(), cx.h_r());
        // An instance the checks refuse (a projected entry beyond the supported size, for
        // channels near it) runs on L × L instead.
        let build = |g2: CMat, hr2: CMat, lift: Lift| -> Option<Self> {
            let h_r: Vec<CVec> = (0..m).map(|u| hr2.column(u).into_owned()).collect();
            Instance::new(g2, h_r, inst.f().to_vec(), *inst.params())
                .ok()
                .map(|instance| Reduction { instance, lift })
        };
        match architecture {
            Architecture::FullyConnected => {
                let p = k + m;
                if 2 * p > l {
                    return None;
                }
                let th_hr = theta0 * hr;
                let cols: Vec<CVec> = (0..k)
                    .map(|j| g.column(j).into_owned())
                    .chain((0..m).map(|u| th_hr.column(u).into_owned()))
                    .collect();
                let q1 = orthonormal_basis(&cols, l, p)?;
                let q1h = q1.adjoint();
                let q1h_theta0 = &q1h * theta0;
                build(&q1h * g, &q1h * th_hr, Lift::Left { q1, q1h_theta0 })
            }
            Architecture::Reciprocal => {
                let q = 2 * (k + m);
                if 2 * q > l {
                    return None;
                }
                let (v, vvt) = takagi(theta0)?;
                let gt = v.adjoint() * g;
                let ht = v.transpose() * hr;
                let real = |z: C64| C64::new(z.re, 0.0);
                let imag = |z: C64| C64::new(z.im, 0.0);
                let mut cols = Vec::with_capacity(q);
                for x in [&gt, &ht] {
                    for j in 0..x.ncols() {
                        cols.push(x.column(j).map(real));
                        cols.push(x.column(j).map(imag));
                    }
                }
                let r = orthonormal_basis(&cols, l, q)?;
                let rt = r.transpose();
                // R is real: V R by two real products.
                let rr = r.map(|z| z.re);
                let (vre, vim) = (v.map(|z| z.re) * &rr, v.map(|z| z.im) * &rr);
                let w = CMat::from_fn(l, q, |i, j| C64::new(vre[(i, j)], vim[(i, j)]));
                build(&rt * gt, &rt * ht, Lift::Congruence { w, vvt })
            }
            _ => None,
        }
    }

    /// The instance on the subspace.
    pub(crate) fn instance(&self) -> &Instance {
        &self.instance
    }

    /// The subspace's dimension (the order of Φ).
    pub(crate) fn dim(&self) -> usize {
        self.instance.l()
    }

    /// Θ for the point Φ of the subspace's manifold (Θ₀ at Φ = I; for the reciprocal
    /// surface V Vᵀ, within [`TAKAGI_TOL`] of it).
    pub(crate) fn lift(&self, theta0: &CMat, phi: &CMat) -> CMat {
        let n = phi.nrows();
        let dphi = phi - CMat::identity(n, n);
        match &self.lift {
            Lift::Left { q1, q1h_theta0 } => theta0 + q1 * (dphi * q1h_theta0),
            Lift::Congruence { w, vvt } => {
                let t = vvt + w * (dphi * w.transpose());
                // Symmetric to rounding; made exactly so.
                (&t + t.transpose()) * C64::new(0.5, 0.0)
            }
        }
    }
}

/// An orthonormal basis (L × `dim`) of the span of `cols` (Gram–Schmidt, twice; a column
/// within [`SPAN_TOL`] of the span of the previous ones is left out), padded with unit
/// vectors e_i (each orthogonalized the same way, taken when at least half of it is
/// left) to `dim` columns. Real columns give a real basis. `None` if `dim` columns are
/// not found (only for `dim` close to L).
fn orthonormal_basis(cols: &[CVec], l: usize, dim: usize) -> Option<CMat> {
    let mut basis: Vec<CVec> = Vec::with_capacity(dim);
    let push = |mut v: CVec, keep: f64, basis: &mut Vec<CVec>| {
        // A zero column fails the test below (0 > 0), a non-finite one too (NaN or ∞ > ∞).
        let n0 = v.norm();
        for _ in 0..2 {
            for b in basis.iter() {
                let c = b.dotc(&v);
                v.axpy(-c, b, C64::new(1.0, 0.0));
            }
        }
        let n = v.norm();
        if n > keep * n0 {
            basis.push(v / C64::new(n, 0.0));
        }
    };
    for c in cols {
        if basis.len() == dim {
            break;
        }
        push(c.clone(), SPAN_TOL, &mut basis);
    }
    for i in 0..l {
        if basis.len() == dim {
            break;
        }
        let mut e = CVec::zeros(l);
        e[i] = C64::new(1.0, 0.0);
        push(e, 0.5, &mut basis);
    }
    (basis.len() == dim).then(|| CMat::from_columns(&basis))
}

/// A unitary V with V Vᵀ = Θ for a symmetric unitary Θ (Takagi), as (V, V Vᵀ), or `None`
/// when no factor is found to [`TAKAGI_TOL`] (a non-square, non-symmetric or
/// non-unitary Θ among them). Θ = A + iB with A, B real symmetric and commuting
/// (Θ Θ̄ = I), so a real orthogonal O diagonalizes both: the eigenvectors of A + cB for a
/// c that separates the eigenvalues (e^{iφ} and e^{iφ'} collide only where
/// cos φ + c sin φ = cos φ' + c sin φ'; three values of c are tried, [`takagi_at`]).
/// Then a + ib = e^{iφ} and V = O diag(e^{iφ/2}).
pub(crate) fn takagi(theta: &CMat) -> Option<(CMat, CMat)> {
    let l = theta.nrows();
    if theta.ncols() != l {
        return None;
    }
    let a = nalgebra::DMatrix::<f64>::from_fn(l, l, |i, j| theta[(i, j)].re);
    let b = nalgebra::DMatrix::<f64>::from_fn(l, l, |i, j| theta[(i, j)].im);
    for c in TAKAGI_SEPARATORS {
        let Some((o, phase, residual)) = takagi_at(&a, &b, c) else {
            continue;
        };
        if residual <= TAKAGI_TOL * (l as f64).sqrt() {
            let v = CMat::from_fn(l, l, |i, j| {
                C64::from_polar(1.0, phase[j] / 2.0) * o[(i, j)]
            });
            // V Vᵀ = O diag(e^{iφ}) Oᵀ, by two real products.
            let scaled = |f: fn(f64) -> f64| {
                let mut od = o.clone();
                for (j, p) in phase.iter().enumerate() {
                    od.column_mut(j).scale_mut(f(*p));
                }
                od * o.transpose()
            };
            let (re, im) = (scaled(f64::cos), scaled(f64::sin));
            let vvt = CMat::from_fn(l, l, |i, j| C64::new(re[(i, j)], im[(i, j)]));
            return Some((v, vvt));
        }
    }
    None
}

/// The values of c in A + cB that [`takagi`] tries, in order: irrational, so that no
/// simple pair of phases collides at all three.
const TAKAGI_SEPARATORS: [f64; 3] = [
    0.618_033_988_749_895,
    -1.324_717_957_244_746,
    2.236_067_977_499_79,
];

/// The eigenvectors O of A + cB (read from its lower triangle), the phases φ_j of
/// a_j + i b_j = o_jᵀ (A + iB) o_j, and the residual
/// (‖A O − O diag(a)‖² + ‖B O − O diag(b)‖² + Σ_j (|a_j + i b_j| − 1)²)^{1/2}, which
/// vanishes exactly when O diagonalizes a symmetric unitary A + iB; `None` when the
/// eigendecomposition fails.
fn takagi_at(
    a: &nalgebra::DMatrix<f64>,
    b: &nalgebra::DMatrix<f64>,
    c: f64,
) -> Option<(nalgebra::DMatrix<f64>, Vec<f64>, f64)> {
    let l = a.nrows();
    let s = a + b * c;
    let fs = faer::MatRef::from_column_major_slice(s.as_slice(), l, l);
    let eig = fs.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let u = eig.U();
    let o = nalgebra::DMatrix::<f64>::from_fn(l, l, |i, j| u[(i, j)]);
    let (ao, bo) = (a * &o, b * &o);
    let mut res2 = 0.0;
    let mut phase = Vec::with_capacity(l);
    for j in 0..l {
        let (oj, aj, bj) = (o.column(j), ao.column(j), bo.column(j));
        let (x, y) = (oj.dot(&aj), oj.dot(&bj));
        res2 += (aj - oj * x).norm_squared() + (bj - oj * y).norm_squared();
        let z = C64::new(x, y);
        res2 += (z.norm() - 1.0).powi(2);
        phase.push(z.arg());
    }
    Some((o, phase, res2.sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use bdris_channel::{Preset, ScenarioConfig};
    use rand::SeedableRng;

    fn preset(seed: u64, l: usize) -> Instance {
        let mut s = ScenarioConfig::preset(Preset::Default);
        s.ris_elements = l;
        s.validate().unwrap().realize(seed, 0).instance
    }

    /// Gᴴ Θ H_r of an L × L Θ.
    fn seen(inst: &Instance, theta: &CMat) -> CMat {
        inst.g().adjoint() * theta * CMat::from_columns(inst.h_r())
    }

    /// Known answer: the lift of Φ gives the users the channels the subspace's instance
    /// gives them through Φ (1e-12 relative: products of unit-norm bases), Θ₀ at Φ = I
    /// exactly, and a point of the architecture (unitary, and symmetric for the
    /// reciprocal surface, to 1e-12), for random Θ₀ and Φ on each manifold.
    #[test]
    fn the_lift_gives_the_channels_of_the_subspace() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for arch in [Architecture::FullyConnected, Architecture::Reciprocal] {
            for seed in 1..=3 {
                let inst = preset(seed, 64);
                let theta0 = arch.manifold(64).unwrap().random_point(&mut rng);
                let red = Reduction::new(&Context::new(&inst).unwrap(), &theta0, arch).unwrap();
                let n = red.dim();
                assert_eq!(
                    n,
                    if arch == Architecture::Reciprocal {
                        14
                    } else {
                        7
                    }
                );
                let at_identity = red.lift(&theta0, &CMat::identity(n, n));
                if arch == Architecture::Reciprocal {
                    assert!((&at_identity - &theta0).norm() <= TAKAGI_TOL * 8.0);
                } else {
                    assert_eq!(at_identity, theta0);
                }
                let phi = arch.manifold(n).unwrap().random_point(&mut rng);
                let theta = red.lift(&theta0, &phi);
                let (want, got) = (seen(red.instance(), &phi), seen(&inst, &theta));
                let err = (&got - &want).norm() / want.norm();
                assert!(err < 1e-12, "{arch:?} seed {seed}: {err}");
                let m = arch.manifold(64).unwrap();
                assert!(m.check_point(&theta, 1e-12).is_ok(), "{arch:?} seed {seed}");
            }
        }
    }

    /// Known answer: nothing is lost. A Haar-random Θ ∈ U(L) (or symmetric unitary) gives
    /// the users a Gᴴ Θ H_r that the subspace reaches from another Θ₀: CG on
    /// ‖G'ᴴ Φ H'_r − Gᴴ Θ H_r‖² over Φ reaches it to 1e-10 relative (an exact
    /// representation; a lost direction would leave a residual of order 1).
    #[test]
    fn the_subspace_reaches_what_the_surface_reaches() {
        use bdris_manifold::{BetaRule, ConjugateGradient, Problem, Settings};
        struct Fit {
            g: CMat,
            hr: CMat,
            target: CMat,
        }
        impl Problem for Fit {
            fn cost(&mut self, x: &CMat) -> f64 {
                (self.g.adjoint() * x * &self.hr - &self.target).norm_squared()
            }
            fn cost_and_gradient(&mut self, x: &CMat, egrad: &mut CMat) -> f64 {
                let r = self.g.adjoint() * x * &self.hr - &self.target;
                *egrad = &self.g * &r * self.hr.adjoint() * C64::new(2.0, 0.0);
                r.norm_squared()
            }
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for arch in [Architecture::FullyConnected, Architecture::Reciprocal] {
            let inst = preset(2, 64);
            let m = arch.manifold(64).unwrap();
            let target = seen(&inst, &m.random_point(&mut rng));
            let theta0 = m.random_point(&mut rng);
            let red = Reduction::new(&Context::new(&inst).unwrap(), &theta0, arch).unwrap();
            // Unit scale, so that CG's absolute gradient tolerance means the same here as
            // for any channel strength.
            let (gn, hn) = (inst.g().norm(), CMat::from_columns(inst.h_r()).norm());
            let target = target / C64::new(gn * hn, 0.0);
            let mut fit = Fit {
                g: red.instance().g() / C64::new(gn, 0.0),
                hr: CMat::from_columns(red.instance().h_r()) / C64::new(hn, 0.0),
                target: target.clone(),
            };
            let mut st = Settings::default();
            st.max_iters = 5000;
            st.grad_tol = 1e-14;
            st.rel_cost_tol = 0.0;
            let cg = ConjugateGradient::new(st, BetaRule::PolakRibierePlus);
            let n = red.dim();
            let best = (0..4)
                .map(|_| {
                    let x0 = arch.manifold(n).unwrap().random_point(&mut rng);
                    let r = cg
                        .solve(arch.manifold(n).unwrap().as_ref(), &mut fit, x0)
                        .unwrap();
                    fit.cost(&r.x).sqrt() / target.norm()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-10, "{arch:?}: {best}");
        }
    }

    /// Channels at the edge of the supported size (the largest entry of G at 0.9 of
    /// `MAX_CHANNEL_ENTRY`): the projected G' = Q₁ᴴ G has an entry ‖g₁‖ beyond it, so the
    /// instance checks refuse the subspace's instance and Stage 3 runs on L × L (no
    /// reduction, no error); the preset's own channels reduce.
    #[test]
    fn channels_the_checks_refuse_run_on_the_surface() {
        let inst = preset(1, 64);
        let theta0 = CMat::identity(64, 64);
        let cx = Context::new(&inst).unwrap();
        assert!(Reduction::new(&cx, &theta0, Architecture::FullyConnected).is_some());
        let top = inst.g().iter().map(|z| z.norm()).fold(0.0, f64::max);
        let scale = 0.9 * bdris_channel::instance::MAX_CHANNEL_ENTRY / top;
        let g = inst.g() * C64::new(scale, 0.0);
        assert!(g.column(0).norm() > bdris_channel::instance::MAX_CHANNEL_ENTRY);
        let big = Instance::new(g, inst.h_r().to_vec(), inst.f().to_vec(), *inst.params())
            .expect("every entry within the supported size");
        for arch in [Architecture::FullyConnected, Architecture::Reciprocal] {
            let cx = Context::new(&big).unwrap();
            assert!(Reduction::new(&cx, &theta0, arch).is_none(), "{arch:?}");
        }
    }

    /// Known answers of the Takagi residual: ~0 for a symmetric unitary; 0.5 √L for half
    /// of one (every |a_j + i b_j| = 1/2); large at a c where two phases collide
    /// (φ = φ_c ± 0.7, φ_c = atan c, turned by a random real orthogonal Q so that the
    /// eigenvectors of A + cB mix them), where `takagi` goes on to the next c and still
    /// finds the factor.
    #[test]
    fn the_takagi_residual_sees_what_it_must() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let l = 10;
        let parts = |t: &CMat| (t.map(|z| z.re), t.map(|z| z.im));
        let theta = Architecture::Reciprocal
            .manifold(l)
            .unwrap()
            .random_point(&mut rng);
        let (a, b) = parts(&theta);
        let c1 = TAKAGI_SEPARATORS[0];
        assert!(takagi_at(&a, &b, c1).unwrap().2 < 1e-12);
        let (a, b) = parts(&(&theta * C64::new(0.5, 0.0)));
        let half = takagi_at(&a, &b, c1).unwrap().2;
        assert!((half - 0.5 * (l as f64).sqrt()).abs() < 1e-10, "{half}");
        let fc = c1.atan();
        let mut d = CMat::identity(l, l);
        for (i, phi) in [
            fc + 0.7,
            fc - 0.7,
            0.1,
            1.3,
            -2.2,
            2.9,
            -0.8,
            0.45,
            -1.7,
            2.3,
        ]
        .into_iter()
        .enumerate()
        {
            d[(i, i)] = C64::from_polar(1.0, phi);
        }
        let q = real_orthonormal(
            &bdris_manifold::gaussian_matrix(&mut rng, l, l).map(|z| C64::new(z.re, 0.0)),
        );
        let colliding = &q * d * q.transpose();
        let (a, b) = parts(&colliding);
        let r1 = takagi_at(&a, &b, c1).unwrap().2;
        assert!(r1 > 1e-3, "the phases collide at c = {c1}: residual {r1}");
        let (v, vvt) = takagi(&colliding).unwrap();
        assert!((&v * v.transpose() - &colliding).norm() < 1e-12 * l as f64);
        assert!((&vvt - &colliding).norm() < 1e-12 * l as f64);
    }

    /// An orthonormal basis of `q`'s columns (Gram–Schmidt; real for a real `q`).
    fn real_orthonormal(q: &CMat) -> CMat {
        let cols: Vec<CVec> = (0..q.ncols()).map(|j| q.column(j).into_owned()).collect();
        orthonormal_basis(&cols, q.nrows(), q.ncols()).unwrap()
    }

    /// Known answers of the basis: columns of any scale (1e-8 and 1e8) are kept, a
    /// column within 1e-12 of the span of the previous ones (relative) and zero or
    /// non-finite columns are left out, the rest is padded with unit vectors to `dim`:
    /// orthonormal to 1e-14, and spanning every column kept.
    #[test]
    fn the_basis_keeps_independent_columns_of_any_scale() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let l = 12;
        let g = bdris_manifold::gaussian_matrix(&mut rng, l, 3);
        let tiny = g.column(0) * C64::new(1e-8, 0.0);
        let huge = g.column(1) * C64::new(1e8, 0.0);
        let near = &tiny * C64::new(2.0, 0.0) + g.column(2) * C64::new(1e-21, 0.0);
        let nan = CVec::from_element(l, C64::new(f64::NAN, 0.0));
        let inf = CVec::from_element(l, C64::new(f64::INFINITY, 0.0));
        let cols = [tiny.clone(), CVec::zeros(l), near, nan, huge.clone(), inf];
        let q = orthonormal_basis(&cols, l, 5).unwrap();
        assert_eq!(q.shape(), (l, 5));
        assert!((q.adjoint() * &q - CMat::identity(5, 5)).norm() < 1e-14);
        for (x, what) in [(&tiny, "tiny"), (&huge, "huge")] {
            let off = x - &q * (q.adjoint() * x);
            assert!(
                off.norm() < 1e-12 * x.norm(),
                "{what}: {}",
                off.norm() / x.norm()
            );
        }
        // The two kept columns come first, then three unit vectors.
        assert!((q.column(0) - &tiny / C64::new(tiny.norm(), 0.0)).norm() < 1e-14);
        assert!(
            orthonormal_basis(&cols, l, 13).is_none(),
            "13 columns in 12 dimensions"
        );
    }

    /// Known answer: the Takagi factor of a symmetric unitary (random, the identity, a
    /// diagonal with repeated phases) is unitary with V Vᵀ = Θ to 1e-12; a non-symmetric
    /// unitary has none.
    #[test]
    fn takagi_factors_symmetric_unitaries() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let l = 12;
        let sym = Architecture::Reciprocal.manifold(l).unwrap();
        let mut diag = CMat::identity(l, l);
        for i in 0..l {
            diag[(i, i)] = C64::from_polar(1.0, [0.3, -2.0, 0.3][i % 3]);
        }
        for theta in [sym.random_point(&mut rng), CMat::identity(l, l), diag] {
            let (v, vvt) = takagi(&theta).unwrap();
            assert!((&v * v.transpose() - &theta).norm() < 1e-12 * l as f64);
            assert!((&v * v.transpose() - &vvt).norm() < 1e-13 * l as f64);
            assert!((v.adjoint() * &v - CMat::identity(l, l)).norm() < 1e-12 * l as f64);
        }
        let u = Architecture::FullyConnected
            .manifold(l)
            .unwrap()
            .random_point(&mut rng);
        assert!(takagi(&u).is_none());
    }
}

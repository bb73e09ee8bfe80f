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
//! - **Reciprocal** (Θ = Θᵀ): J x = Θ₀ x̄ is an antiunitary involution (Θ₀ Θ̄₀ = I), and
//!   with W an orthonormal basis (L × q, q = 2(K + M)) of J-real vectors (J w = w:
//!   the vectors y + J y and i (y − J y) for y among the columns of G and H̄_r, padded
//!   with those of the unit vectors), Θ = Θ₀ + W (Φ − I) Wᵀ, for Φ a symmetric unitary
//!   of order q, gives Gᴴ Θ H_r = G'ᴴ Φ H'_r with G' = Wᴴ G, H'_r = Wᵀ H_r (J-real
//!   columns give Θ₀ W̄ = W, so Gᴴ Θ₀ H_r = Gᴴ W Wᵀ H_r). Θ is symmetric, and unitary
//!   as Θ₀ is (Θ Θᴴ = I + W (Φ Φᴴ − I) Wᴴ); the span of W is span[G, Θ₀ Ḡ, H̄_r, Θ₀ H_r],
//!   closed under J. With a Takagi factor Θ₀ = V Vᵀ, W = V R for the real orthonormal
//!   R = Vᴴ W: the symmetric unitaries V (I + R (Φ − I) Rᵀ) Vᵀ, and every symmetric
//!   contraction between the p-dimensional span and itself is the corner of a symmetric
//!   unitary of order 2p, so nothing a symmetric Θ ∈ U(L) gives is lost. No factor is
//!   computed: the basis needs Θ₀ times K + M vectors.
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
    /// Θ = Θ₀ + W (Φ − I) Wᵀ.
    Congruence {
        w: CMat,
    },
}

/// Relative norm below which a column counts as in the span of the previous ones.
const SPAN_TOL: f64 = 1e-10;

/// Largest ‖Θ₀ − Θ₀ᵀ‖_F / √L of a reciprocal Θ₀ the reduction takes: the lift is
/// then symmetric (made exactly so) and as unitary as Θ₀, with W's J-reality to about
/// this; a Θ₀ farther from symmetric runs on L × L.
const SYMMETRY_TOL: f64 = 1e-13;

impl Reduction {
    /// The reduction of `architecture` at Θ₀ = `theta0` on `inst`, or `None` where it
    /// does not apply: an architecture other than fully-connected and reciprocal, a
    /// subspace of more than L / 2 dimensions, (reciprocal) a Θ₀ not symmetric to
    /// [`SYMMETRY_TOL`], or projected channels the instance checks refuse (entries
    /// beyond the supported size); Stage 3 then runs on L × L.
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
                let asym = (theta0 - theta0.transpose()).norm();
                // A NaN (a non-finite Θ₀) is refused too.
                if asym.is_nan() || asym > SYMMETRY_TOL * (l as f64).sqrt() {
                    return None;
                }
                // J y = Θ₀ ȳ for y = g_k and h̄_m, by one product.
                let mut ys = CMat::zeros(l, k + m);
                ys.columns_mut(0, k).copy_from(g);
                ys.columns_mut(k, m).copy_from(&hr.map(|z| z.conj()));
                let jys = theta0 * ys.map(|z| z.conj());
                let i = C64::new(0.0, 1.0);
                let mut cols = Vec::with_capacity(q);
                for j in 0..k + m {
                    let (y, jy) = (ys.column(j), jys.column(j));
                    cols.push(y + jy);
                    cols.push((y - jy) * i);
                }
                // The unit vectors' J-real vectors: e_i + θ_i and i (e_i − θ_i), θ_i the
                // i-th column of Θ₀.
                let pads = (0..l).flat_map(|c| {
                    let mut e = theta0.column(c).into_owned();
                    e[c] += C64::new(1.0, 0.0);
                    let mut f = theta0.column(c) * C64::new(-1.0, 0.0);
                    f[c] += C64::new(1.0, 0.0);
                    [e, f * i]
                });
                let w = basis_of(&cols, pads, q, true)?;
                build(w.adjoint() * g, w.transpose() * hr, Lift::Congruence { w })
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
    /// surface Θ₀ made exactly symmetric).
    pub(crate) fn lift(&self, theta0: &CMat, phi: &CMat) -> CMat {
        let n = phi.nrows();
        let dphi = phi - CMat::identity(n, n);
        match &self.lift {
            Lift::Left { q1, q1h_theta0 } => theta0 + q1 * (dphi * q1h_theta0),
            Lift::Congruence { w } => {
                let t = theta0 + w * (dphi * w.transpose());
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
    let units = (0..l).map(|i| {
        let mut e = CVec::zeros(l);
        e[i] = C64::new(1.0, 0.0);
        e
    });
    basis_of(cols, units, dim, false)
}

/// [`orthonormal_basis`] with the padding vectors `pads` (taken when at least half of
/// one is left after orthogonalization) and, with `real`, real projection coefficients
/// (the real parts of the inner products): a real combination of J-real vectors is
/// J-real, and the inner products of J-real vectors are real, so J-real columns and pads
/// give a J-real orthonormal basis.
fn basis_of(
    cols: &[CVec],
    pads: impl Iterator<Item = CVec>,
    dim: usize,
    real: bool,
) -> Option<CMat> {
    let mut basis: Vec<CVec> = Vec::with_capacity(dim);
    let push = |mut v: CVec, keep: f64, basis: &mut Vec<CVec>| {
        // A zero column fails the test below (0 > 0), a non-finite one too (NaN or ∞ > ∞).
        let n0 = v.norm();
        for _ in 0..2 {
            for b in basis.iter() {
                let mut c = b.dotc(&v);
                if real {
                    c.im = 0.0;
                }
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
    for p in pads {
        if basis.len() == dim {
            break;
        }
        push(p, 0.5, &mut basis);
    }
    (basis.len() == dim).then(|| CMat::from_columns(&basis))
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
                // The reciprocal lift symmetrizes, which leaves a symmetric Θ₀ as it is.
                assert_eq!(at_identity, theta0);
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

    /// Known answers of the reciprocal basis W, for a random symmetric unitary, the
    /// identity (J is then plain conjugation, so W is real) and a diagonal with repeated
    /// phases: orthonormal to 1e-13, J-real (Θ₀ W̄ = W) to 1e-13, and spanning G, H̄_r,
    /// Θ₀ Ḡ and Θ₀ H_r (1e-12 relative). A Θ₀ symmetric only to 1e-9 (and a
    /// non-symmetric unitary) has no reduction.
    #[test]
    fn the_reciprocal_basis_is_j_real_and_spans_the_channels() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let l = 40;
        let inst = preset(2, l);
        let cx = Context::new(&inst).unwrap();
        let sym = Architecture::Reciprocal.manifold(l).unwrap();
        let mut diag = CMat::identity(l, l);
        for i in 0..l {
            diag[(i, i)] = C64::from_polar(1.0, [0.3, -2.0, 0.3][i % 3]);
        }
        let (g, hr) = (inst.g(), CMat::from_columns(inst.h_r()));
        for theta0 in [sym.random_point(&mut rng), CMat::identity(l, l), diag] {
            let red = Reduction::new(&cx, &theta0, Architecture::Reciprocal).unwrap();
            let Lift::Congruence { w } = &red.lift else {
                panic!("the reciprocal lift is a congruence")
            };
            let q = w.ncols();
            assert_eq!(q, 14);
            assert!((w.adjoint() * w - CMat::identity(q, q)).norm() < 1e-13);
            assert!((&theta0 * w.map(|z| z.conj()) - w).norm() < 1e-13);
            let hr_conj = hr.map(|z| z.conj());
            for x in [
                g.clone(),
                hr_conj.clone(),
                &theta0 * g.map(|z| z.conj()),
                &theta0 * &hr,
            ] {
                let off = &x - w * (w.adjoint() * &x);
                assert!(off.norm() < 1e-12 * x.norm(), "{}", off.norm() / x.norm());
            }
            assert_eq!(red.lift(&theta0, &CMat::identity(q, q)), theta0);
        }
        let theta0 = sym.random_point(&mut rng);
        let mut near = theta0.clone();
        near[(0, 1)] += C64::new(1e-9, 0.0);
        assert!(Reduction::new(&cx, &near, Architecture::Reciprocal).is_none());
        let u = Architecture::FullyConnected
            .manifold(l)
            .unwrap()
            .random_point(&mut rng);
        assert!(Reduction::new(&cx, &u, Architecture::Reciprocal).is_none());
    }
}

//! Starting points of Algorithm 1 (docs/quality.md): the initial precoders on a given Θ,
//! the scattering matrix that aligns the BS–RIS and RIS–user channels (the rescue
//! start), the per-user best Θ of the single-user bound, and the design that serves the
//! strongest user (the default efforts' start at low SNR), projected onto each
//! architecture.

use crate::architecture::Architecture;
use crate::design::Design;
use crate::error::SystemError;
use crate::eval::effective_channels;
use crate::{C64, CMat, CVec, Instance};

/// A starting design for a given Θ: the common precoder along the sum of normalized
/// equivalent channels, each private one along its user's channel, half the power on the
/// common stream.
pub fn initial_design(inst: &Instance, theta: CMat) -> Design {
    let h = effective_channels(inst, &theta);
    let p = inst.params().p_max_w;
    let m = inst.m() as f64;
    let unit = |v: CVec| {
        let n = v.norm();
        if n > 0.0 { v / C64::new(n, 0.0) } else { v }
    };
    let v0 = unit(
        h.iter()
            .fold(CVec::zeros(inst.k()), |acc, x| acc + unit(x.clone())),
    ) * C64::new((p / 2.0).sqrt(), 0.0);
    let v = h
        .iter()
        .map(|x| unit(x.clone()) * C64::new((p / (2.0 * m)).sqrt(), 0.0))
        .collect();
    Design {
        v0,
        v,
        beta: vec![1.0; inst.m()],
        theta,
    }
}

/// Eigenvectors of a Hermitian matrix as columns, by decreasing eigenvalue.
fn eigenvectors_descending(a: &CMat) -> CMat {
    let e = a.clone().symmetric_eigen();
    let mut order: Vec<usize> = (0..e.eigenvalues.len()).collect();
    order.sort_by(|&i, &j| e.eigenvalues[j].total_cmp(&e.eigenvalues[i]));
    CMat::from_fn(a.nrows(), a.ncols(), |r, c| e.eigenvectors[(r, order[c])])
}

/// The unitary Θ that maximizes Σ_m ‖Gᴴ Θ h_{r,m}‖² = tr(Θᴴ G Gᴴ Θ H Hᴴ), H = [h_{r,1} …
/// h_{r,M}]: Θ = U_A U_Bᴴ with U_A, U_B the eigenvectors of G Gᴴ and H Hᴴ by decreasing
/// eigenvalue (von Neumann's trace inequality: the maximum is Σ_i λ_i(G Gᴴ) λ_i(H Hᴴ)).
/// It steers the reflected power of every user into the BS–RIS channel's strongest modes.
pub fn aligned_theta(inst: &Instance) -> CMat {
    let l = inst.l();
    let g = inst.g();
    let a = g * g.adjoint();
    let mut b = CMat::zeros(l, l);
    for hr in inst.h_r() {
        b.gerc(C64::new(1.0, 0.0), hr, hr, C64::new(1.0, 0.0));
    }
    eigenvectors_descending(&a) * eigenvectors_descending(&b).adjoint()
}

/// [`aligned_theta`] moved to the nearest point of `architecture`'s manifold (the phases
/// of its diagonal for a single-connected RIS, the polar factor of each block for a
/// group-connected one).
pub fn aligned_start(inst: &Instance, architecture: Architecture) -> Result<CMat, SystemError> {
    let theta = aligned_theta(inst);
    Ok(architecture.manifold(inst.l())?.nearest_point(&theta))
}

/// The phase a₁/|a₁| of a vector's first entry (1 when a₁ = 0).
fn first_phase(a: &CVec) -> C64 {
    if a[0].norm() > 0.0 {
        a[0] / a[0].norm()
    } else {
        C64::new(1.0, 0.0)
    }
}

/// The Householder reflector P = I − 2uuᴴ/‖u‖² with P(ζe₁) = a for a unit vector `a`,
/// ζ = [`first_phase`] of a, so that ζe₁ᴴ a is real as a reflection needs.
fn reflector_to(a: &CVec) -> CMat {
    let n = a.len();
    let zeta = first_phase(a);
    let mut u = a.clone();
    u[0] -= zeta;
    let nu = u.norm_squared();
    let mut p = CMat::identity(n, n);
    if nu > 0.0 {
        p.gerc(C64::new(-2.0 / nu, 0.0), &u, &u, C64::new(1.0, 0.0));
    }
    p
}

/// User m's best Θ for the single-user bound ‖f_m‖ + σ₁(G)‖h_{r,m}‖ of the necessary QoS
/// condition (docs/model.md): a unitary that sends h_{r,m} along the BS–RIS channel's
/// strongest mode u₁ (G = U Σ Vᴴ), phased so that Gᴴ Θ h_{r,m} = σ₁‖h_{r,m}‖ e^{iφ} v₁ adds
/// coherently to the direct channel f_m (φ = arg v₁ᴴ f_m). Θ = P_w D P_h with P_h, P_w
/// the Householder reflectors with P(ζe₁) = a (ζ the phase of a₁) for ĥ = h_{r,m}/‖h_{r,m}‖ and w = e^{iφ}u₁, and D a
/// phase on the first coordinate so that Θĥ = w.
pub fn per_user_theta(inst: &Instance, m: usize) -> CMat {
    let l = inst.l();
    let hr = &inst.h_r()[m];
    let nh = hr.norm();
    if nh == 0.0 {
        return CMat::identity(l, l);
    }
    let h_hat = hr / C64::new(nh, 0.0);
    let svd = inst.g().clone().svd(true, true);
    let (u, v_t) = (svd.u.expect("U"), svd.v_t.expect("Vᴴ"));
    let top = (0..svd.singular_values.len())
        .max_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))
        .unwrap_or(0);
    let u1 = u.column(top).into_owned();
    // v₁ = (row `top` of Vᴴ)ᴴ.
    let v1 = v_t.row(top).adjoint();
    let c = v1.dotc(&inst.f()[m]);
    let phase = if c.norm() > 0.0 {
        c / c.norm()
    } else {
        C64::new(1.0, 0.0)
    };
    let w = u1 * phase;
    let (ph, pw) = (reflector_to(&h_hat), reflector_to(&w));
    // P_h ĥ = ζ_h e₁ and P_w e₁ = ζ̄_w w: D = diag(ζ̄_h ζ_w, 1, …) maps one to the other.
    let mut d = CMat::identity(l, l);
    d[(0, 0)] = first_phase(&h_hat).conj() * first_phase(&w);
    pw * d * ph
}

/// Of the M per-user Θ of [`per_user_theta`] on `architecture`'s manifold (nearest
/// point), the one whose weakest user has the strongest equivalent channel
/// (max_Θ min_m ‖h_m(Θ)‖²): a Θ-only proxy, since the QoS of the weakest user bounds the
/// common rate.
pub fn per_user_start(inst: &Instance, architecture: Architecture) -> Result<CMat, SystemError> {
    let manifold = architecture.manifold(inst.l())?;
    let mut best: Option<(f64, CMat)> = None;
    for m in 0..inst.m() {
        let theta = manifold.nearest_point(&per_user_theta(inst, m));
        let weakest = effective_channels(inst, &theta)
            .iter()
            .map(|h| h.norm_squared())
            .fold(f64::INFINITY, f64::min);
        if best.as_ref().is_none_or(|b| weakest > b.0) {
            best = Some((weakest, theta));
        }
    }
    Ok(best.map_or_else(|| CMat::identity(inst.l(), inst.l()), |b| b.1))
}

/// The user with the largest single-user bound ‖f_m‖ + σ₁(G)‖h_{r,m}‖ on its channel
/// gain (the first on ties).
pub fn strongest_user(inst: &Instance) -> usize {
    let sigma1 = inst
        .g()
        .clone()
        .singular_values()
        .iter()
        .copied()
        .fold(0.0, f64::max);
    (0..inst.m())
        .map(|m| inst.f()[m].norm() + sigma1 * inst.h_r()[m].norm())
        .enumerate()
        .fold(
            (0, f64::NEG_INFINITY),
            |b, (m, g)| if g > b.1 { (m, g) } else { b },
        )
        .0
}

/// A start that serves the [`strongest_user`] m*: Θ = [`per_user_theta`] of m* on
/// `architecture`'s manifold, the common precoder as in
/// [`initial_design`] with half the power, and of the private
/// half 97 % to m*, the rest shared by the others (a stream of zero power would stay
/// off under the SOCP engine's steps). At low SNR the best designs give one user all
/// its private rate and the others their QoS through the common stream; which user is a
/// choice Algorithm 1 makes early and does not undo.
pub fn strongest_user_start(
    inst: &Instance,
    architecture: Architecture,
) -> Result<crate::Design, SystemError> {
    let m_star = strongest_user(inst);
    let theta = architecture
        .manifold(inst.l())?
        .nearest_point(&per_user_theta(inst, m_star));
    let mut d = initial_design(inst, theta);
    let p = inst.params().p_max_w;
    let others = (inst.m() as f64 - 1.0).max(1.0);
    for (m, v) in d.v.iter_mut().enumerate() {
        let share = if m == m_star { 0.97 } else { 0.03 / others };
        let n = v.norm();
        if n > 0.0 {
            *v *= C64::new((share * p / 2.0).sqrt() / n, 0.0);
        }
    }
    Ok(d)
}

/// The relative residual of [`mapped_start`] below which the graph carries the
/// reciprocal design exactly (a least-squares solve of exact equations leaves about
/// 1e-13; a graph that cannot carry it misses by 1e-2 or more).
pub const MAPPED_EXACT: f64 = 1e-9;

/// The reciprocal design `from` on `architecture` when that network carries it exactly
/// ([`mapped_start`] to [`MAPPED_EXACT`]) and the copy's exact evaluation finds it
/// feasible with a non-negative split margin, with that evaluation; `None` otherwise
/// (a graph that cannot carry it, a constraint tight to within the residual, another
/// architecture, a non-symmetric Θ). The copy has the design's rates to the residual.
pub fn exact_copy(
    inst: &Instance,
    architecture: Architecture,
    from: &Design,
) -> Result<Option<(Design, crate::Evaluation)>, SystemError> {
    let Some((d, residual)) = mapped_start(inst, architecture, from)? else {
        return Ok(None);
    };
    if residual > MAPPED_EXACT {
        return Ok(None);
    }
    Ok(copy_evaluation(inst, &d)?.map(|ev| (d, ev)))
}

/// The exact evaluation of an exact copy `d` when it may stand for the design it copies
/// (feasible, with a non-negative split margin); `None` when a constraint is tight to
/// within the copy's residual and fails.
pub(crate) fn copy_evaluation(
    inst: &Instance,
    d: &Design,
) -> Result<Option<crate::Evaluation>, SystemError> {
    let ev = crate::evaluate(inst, d)?;
    Ok((ev.feasible && ev.split_margin_bps_hz >= 0.0).then_some(ev))
}

/// A reciprocal design copied onto a reciprocal group-connected or graph-connected
/// `architecture` (group-reciprocal, tree, forest, band, stem; the groups are a graph of
/// complete blocks): the same precoders and ratios with the network on the graph that acts as the
/// design's symmetric Θ_r on the channel the users see through it
/// ([`bdris_manifold::GraphConnected::mapping`]). Users see Θ only through Gᴴ Θ H_r, and
/// for a symmetric Θ, Gᴴ Θ = (Θ Ḡ)ᵀ, so the network maps the K columns of Ḡ, or the M of
/// H_r if fewer, as Θ_r does: where the graph can (2LD − 2D² + D well-placed
/// admittances, D = min(K, M): the band of half-width 2D − 1 or 2D − 1 stems, arXiv
/// 2502.16509), the copy is the reciprocal design itself,
/// with the same rates; elsewhere the least-squares network, a start for Algorithm 1.
/// Returns the design and the relative residual ‖Θ H − Θ_r H‖_F / ‖Θ_r H‖_F of the copy;
/// `None` for another architecture or when `from`'s Θ is not symmetric.
pub fn mapped_start(
    inst: &Instance,
    architecture: Architecture,
    from: &crate::Design,
) -> Result<Option<(crate::Design, f64)>, SystemError> {
    let l = inst.l();
    if !architecture.copies_reciprocal(l) {
        return Ok(None);
    }
    let graph = architecture.support(l)?;
    let theta = &from.theta;
    if theta.shape() != (l, l) || (theta - theta.transpose()).norm() > 1e-9 * (l as f64).sqrt() {
        return Ok(None);
    }
    let h = if inst.k() <= inst.m() {
        inst.g().map(|z| z.conj())
    } else {
        CMat::from_columns(inst.h_r())
    };
    let target = theta * &h;
    let mapped = bdris_manifold::GraphConnected::new(graph)
        .mapping(&h, &target)
        .map_err(|e| SystemError::invalid("architecture", e.to_string()))?;
    let design = crate::Design {
        theta: mapped.theta,
        ..from.clone()
    };
    Ok(Some((design, mapped.residual)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use bdris_channel::{Preset, ScenarioConfig};

    /// Seed `seed` of the default preset.
    fn preset(seed: u64) -> Instance {
        ScenarioConfig::preset(Preset::Default)
            .validate()
            .unwrap()
            .realize(seed, 0)
            .instance
    }

    /// Known answer: the strongest user maximizes ‖f_m‖ + σ₁(G)‖h_{r,m}‖ (computed here
    /// from a full SVD), and its start spends P_max exactly, half on the common stream,
    /// 97 % of the private half on that user, on a unitary Θ (1e-12 relative: sums of a
    /// few squares).
    #[test]
    fn the_strongest_user_start_serves_the_user_with_the_largest_bound() {
        let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
        for seed in 1..=5 {
            let inst = s.realize(seed, 0).instance;
            let sigma1 = inst.g().clone().svd(false, false).singular_values.max();
            let bound = |m: usize| inst.f()[m].norm() + sigma1 * inst.h_r()[m].norm();
            let m_star = strongest_user(&inst);
            assert!((0..inst.m()).all(|m| bound(m) <= bound(m_star)));
            let d = strongest_user_start(&inst, Architecture::FullyConnected).unwrap();
            let p = inst.params().p_max_w;
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b;
            assert!(close(d.power(), p), "seed {seed}: {} vs {p}", d.power());
            assert!(close(d.v0.norm_squared(), p / 2.0));
            assert!(close(d.v[m_star].norm_squared(), 0.97 * p / 2.0));
            let l = inst.l();
            let off = (&d.theta * d.theta.adjoint() - CMat::identity(l, l)).norm();
            assert!(off < 1e-12 * l as f64, "seed {seed}: ‖ΘΘᴴ − I‖ = {off}");
        }
    }

    /// Known answer: copied onto a band of half-width 2D − 1 = 5 (D = min(K, M) = 3), a
    /// reciprocal design gives every user the same equivalent channel (1e-9 relative:
    /// an LU solve of exact equations) and so the same evaluation; on a tree the copy is
    /// only close (residual above 1e-3) but still a symmetric point of the tree's
    /// manifold; a non-reciprocal architecture or a non-symmetric Θ gives no copy. With
    /// more antennas than users the RIS–user side is the one copied.
    #[test]
    fn a_copied_reciprocal_design_keeps_the_users_channels_where_the_graph_can() {
        use bdris_manifold::Manifold;
        let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
        for seed in 1..=3 {
            let inst = s.realize(seed, 0).instance;
            let l = inst.l();
            let theta =
                bdris_manifold::SymmetricUnitary::new(l).nearest_point(&aligned_theta(&inst));
            let from = initial_design(&inst, theta.clone());
            let (copy, residual) = mapped_start(&inst, Architecture::Band(5), &from)
                .unwrap()
                .unwrap();
            assert!(residual < 1e-9, "seed {seed}: residual {residual}");
            let (h0, h1) = (
                effective_channels(&inst, &theta),
                effective_channels(&inst, &copy.theta),
            );
            for (a, b) in h0.iter().zip(&h1) {
                assert!((a - b).norm() <= 1e-9 * a.norm(), "seed {seed}");
            }
            assert_eq!(
                (copy.v0.clone(), copy.beta.clone()),
                (from.v0.clone(), from.beta.clone())
            );
            let (tree, r) = mapped_start(&inst, Architecture::Tree, &from)
                .unwrap()
                .unwrap();
            assert!(r > 1e-3, "seed {seed}: a tree copied a rank-3 action ({r})");
            let m = Architecture::Tree.manifold(l).unwrap();
            assert!(m.offmanifold(&tree.theta) < 1e-9, "seed {seed}");
            assert_eq!(tree.theta, tree.theta.transpose());
            for other in [
                Architecture::FullyConnected,
                Architecture::Reciprocal,
                Architecture::GroupConnected(5),
            ] {
                assert!(
                    mapped_start(&inst, other, &from).unwrap().is_none(),
                    "{other:?}"
                );
            }
            let skew = initial_design(&inst, aligned_theta(&inst));
            assert!(
                mapped_start(&inst, Architecture::Band(5), &skew)
                    .unwrap()
                    .is_none()
            );
        }
        // More antennas than users (K = 6, M = 2): the copy maps the M columns of H_r, so
        // D = 2 and the band of half-width 3 carries it exactly, that of half-width 1 (the
        // tree) does not.
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.set("bs_antennas", "6").unwrap();
        cfg.set("users", "2").unwrap();
        let inst = cfg.validate().unwrap().realize(4, 0).instance;
        let theta =
            bdris_manifold::SymmetricUnitary::new(inst.l()).nearest_point(&aligned_theta(&inst));
        let from = initial_design(&inst, theta.clone());
        let (copy, residual) = mapped_start(&inst, Architecture::Band(3), &from)
            .unwrap()
            .unwrap();
        assert!(residual < 1e-9, "K > M: residual {residual}");
        let (h0, h1) = (
            effective_channels(&inst, &theta),
            effective_channels(&inst, &copy.theta),
        );
        for (a, b) in h0.iter().zip(&h1) {
            assert!((a - b).norm() <= 1e-9 * a.norm(), "K > M");
        }
        let (_, r) = mapped_start(&inst, Architecture::Tree, &from)
            .unwrap()
            .unwrap();
        assert!(r > 1e-3, "K > M: a tree copied a rank-2 action ({r})");
    }

    /// Known answer: the per-user Θ is unitary and adds the reflected path coherently to
    /// the direct one along v₁, |v₁ᴴ h_m(Θ)| = |v₁ᴴ f_m| + σ₁(G)‖h_{r,m}‖, the top of the
    /// single-user bound ‖h_m‖ ≤ ‖f_m‖ + σ₁‖h_{r,m}‖ (1e-9 relative: one SVD and a few
    /// products of O(1) entries).
    #[test]
    fn the_per_user_theta_reaches_the_coherent_single_user_gain() {
        let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
        for seed in 1..=5 {
            let inst = s.realize(seed, 0).instance;
            let svd = inst.g().clone().svd(true, true);
            let top = (0..svd.singular_values.len())
                .max_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))
                .unwrap();
            let sigma1 = svd.singular_values[top];
            let v1 = svd.v_t.as_ref().unwrap().row(top).adjoint();
            for m in 0..inst.m() {
                let theta = per_user_theta(&inst, m);
                let l = inst.l();
                let off = (&theta * theta.adjoint() - CMat::identity(l, l)).norm();
                assert!(
                    off < 1e-12 * l as f64,
                    "seed {seed} user {m}: ‖ΘΘᴴ − I‖ = {off}"
                );
                let h = &effective_channels(&inst, &theta)[m];
                let want = v1.dotc(&inst.f()[m]).norm() + sigma1 * inst.h_r()[m].norm();
                let got = v1.dotc(h).norm();
                assert!(
                    (got - want).abs() <= 1e-9 * want,
                    "seed {seed} user {m}: {got} vs {want}"
                );
                let bound = inst.f()[m].norm() + sigma1 * inst.h_r()[m].norm();
                assert!(h.norm() <= bound * (1.0 + 1e-12));
            }
        }
    }

    /// Known answer: the initial design's common precoder is √(P/2) along the sum of the
    /// normalized equivalent channels, each private one √(P/(2M)) along its user's
    /// channel, β = 1; a user with no channel at all gets a zero precoder (not NaN) and
    /// adds nothing to the common direction. Tolerance 1e-12: a few roundings.
    #[test]
    fn the_initial_design_follows_the_normalized_channels() {
        let inst = preset(2);
        let mut h_r = inst.h_r().to_vec();
        let mut f = inst.f().to_vec();
        h_r[1].fill(C64::new(0.0, 0.0));
        f[1].fill(C64::new(0.0, 0.0));
        let inst = Instance::new(inst.g().clone(), h_r, f, *inst.params()).unwrap();
        let (l, m, p) = (inst.l(), inst.m(), inst.params().p_max_w);
        let theta = CMat::identity(l, l);
        let h = effective_channels(&inst, &theta);
        let d = initial_design(&inst, theta);
        let close = |a: &CVec, b: &CVec| (a - b).norm() <= 1e-12 * b.norm().max(1e-300);
        let mut sum = CVec::zeros(inst.k());
        for (u, hu) in h.iter().enumerate() {
            if u == 1 {
                assert_eq!(hu.norm(), 0.0);
                assert!(d.v[u].iter().all(|z| *z == C64::new(0.0, 0.0)));
                continue;
            }
            let dir = hu / C64::new(hu.norm(), 0.0);
            sum += &dir;
            assert!(close(
                &d.v[u],
                &(dir * C64::new((p / (2.0 * m as f64)).sqrt(), 0.0))
            ));
        }
        let want = &sum * C64::new((p / 2.0).sqrt() / sum.norm(), 0.0);
        assert!(close(&d.v0, &want), "{} vs {}", d.v0, want);
        assert_eq!(d.beta, vec![1.0; m]);
    }

    /// Known answer (von Neumann's trace inequality): the aligned Θ is unitary and reaches
    /// Σ_m ‖Gᴴ Θ h_{r,m}‖² = Σ_i λ_i(G Gᴴ) λ_i(H Hᴴ), the largest value over U(L)
    /// (1e-9 relative: two eigendecompositions).
    #[test]
    fn the_aligned_theta_reaches_the_trace_bound() {
        let inst = preset(4);
        let (g, l) = (inst.g(), inst.l());
        let theta = aligned_theta(&inst);
        assert!((theta.adjoint() * &theta - CMat::identity(l, l)).norm() <= 1e-12);
        let reached: f64 = inst
            .h_r()
            .iter()
            .map(|hr| (g.adjoint() * &theta * hr).norm_squared())
            .sum();
        let eig = |a: CMat| {
            let mut v: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
            v.sort_by(|x, y| y.total_cmp(x));
            v
        };
        let mut hh = CMat::zeros(l, l);
        for hr in inst.h_r() {
            hh += hr * hr.adjoint();
        }
        let bound: f64 = eig(g * g.adjoint())
            .iter()
            .zip(eig(hh))
            .map(|(a, b)| a * b)
            .sum();
        assert!(
            (reached - bound).abs() <= 1e-9 * bound,
            "{reached} vs {bound}"
        );
    }

    /// The reflector maps ζe₁ to a (ζ the phase of a₁, 1 when a₁ = 0) and is unitary, also
    /// for a with a₁ = 0 and for a = ζe₁ itself (then it is I); 1e-12: a few roundings.
    #[test]
    fn the_reflector_maps_the_phased_first_axis_to_a() {
        let z = |re: f64, im: f64| C64::new(re, im);
        let n = 3;
        let unit = |v: Vec<C64>| {
            let v = CVec::from_vec(v);
            &v / z(v.norm(), 0.0)
        };
        for a in [
            unit(vec![z(0.3, -0.4), z(1.0, 0.5), z(-0.2, 0.7)]),
            unit(vec![z(0.0, 0.0), z(1.0, 0.0), z(0.0, 1.0)]),
            unit(vec![C64::from_polar(1.0, 0.3), z(0.0, 0.0), z(0.0, 0.0)]),
        ] {
            let zeta = if a[0].norm() > 0.0 {
                a[0] / a[0].norm()
            } else {
                z(1.0, 0.0)
            };
            assert_eq!(first_phase(&a), zeta);
            let p = reflector_to(&a);
            assert!((p.adjoint() * &p - CMat::identity(n, n)).norm() <= 1e-12);
            let mut e1 = CVec::zeros(n);
            e1[0] = zeta;
            assert!((&p * e1 - &a).norm() <= 1e-12, "{a}");
        }
    }

    /// Without a direct link (f_m = 0, so no phase to match) the per-user Θ is still a
    /// finite unitary that sends h_{r,m} along the strongest mode: ‖Gᴴ Θ h_{r,m}‖ =
    /// σ₁(G)‖h_{r,m}‖ (1e-9 relative).
    #[test]
    fn the_per_user_theta_needs_no_direct_link() {
        let inst = preset(3);
        let f = vec![CVec::zeros(inst.k()); inst.m()];
        let inst = Instance::new(inst.g().clone(), inst.h_r().to_vec(), f, *inst.params()).unwrap();
        let l = inst.l();
        let sigma1 = inst.g().clone().svd(false, false).singular_values.max();
        let theta = per_user_theta(&inst, 0);
        assert!((theta.adjoint() * &theta - CMat::identity(l, l)).norm() <= 1e-12);
        let gain = (inst.g().adjoint() * &theta * &inst.h_r()[0]).norm();
        let want = sigma1 * inst.h_r()[0].norm();
        assert!((gain - want).abs() <= 1e-9 * want, "{gain} vs {want}");
    }

    /// The per-user start is, of the M per-user Θ moved onto the architecture, the one
    /// whose weakest user's equivalent channel is strongest (computed here over all M).
    #[test]
    fn the_per_user_start_maximizes_the_weakest_channel() {
        let inst = preset(5);
        for arch in [Architecture::FullyConnected, Architecture::SingleConnected] {
            let manifold = arch.manifold(inst.l()).unwrap();
            let weakest = |t: &CMat| {
                effective_channels(&inst, t)
                    .iter()
                    .map(|h| h.norm_squared())
                    .fold(f64::INFINITY, f64::min)
            };
            let candidates: Vec<CMat> = (0..inst.m())
                .map(|m| manifold.nearest_point(&per_user_theta(&inst, m)))
                .collect();
            let scores: Vec<f64> = candidates.iter().map(weakest).collect();
            let best = (0..inst.m())
                .max_by(|&i, &j| scores[i].total_cmp(&scores[j]))
                .unwrap();
            let got = per_user_start(&inst, arch).unwrap();
            assert_eq!(got, candidates[best], "{arch:?}: scores {scores:?}");
        }
    }

    /// The strongest user by ‖f_m‖ + σ₁(G)‖h_{r,m}‖ on a hand-made instance where the
    /// terms disagree (G = 10 I, so σ₁ = 10: user 0 has no direct link and ‖h_r‖ = 1,
    /// bound 10; user 1 has ‖f‖ = 3 and ‖h_r‖ = 0.01, bound 3.1), and the first of two
    /// identical users.
    #[test]
    fn the_strongest_user_by_its_bound_and_the_first_on_ties() {
        let z = |re: f64| C64::new(re, 0.0);
        let p = *preset(1).params();
        let g = CMat::from_diagonal_element(2, 2, z(10.0));
        let v = |a: f64, b: f64| CVec::from_vec(vec![z(a), z(b)]);
        let inst = Instance::new(
            g.clone(),
            vec![v(1.0, 0.0), v(0.0, 0.01)],
            vec![v(0.0, 0.0), v(3.0, 0.0)],
            p,
        )
        .unwrap();
        assert_eq!(strongest_user(&inst), 0);
        let twins = Instance::new(g, vec![v(0.0, 1.0); 2], vec![v(1.0, 0.0); 2], p).unwrap();
        assert_eq!(strongest_user(&twins), 0);
    }

    /// At P_max = 4 W (not 1 W, where a power written as P/2 or 1/(2P) agree) the
    /// strongest-user start gives m* 97 % of the private half, the other users with a
    /// channel 3 % shared, and a user without any channel a zero precoder (not NaN).
    /// 1e-12 relative: a few roundings.
    #[test]
    fn the_strongest_user_start_splits_the_private_power() {
        let inst = preset(2);
        let mut p = *inst.params();
        p.p_max_w = 4.0;
        let (mut h_r, mut f) = (inst.h_r().to_vec(), inst.f().to_vec());
        let m_star = strongest_user(&inst);
        let off = (m_star + 1) % inst.m();
        h_r[off].fill(C64::new(0.0, 0.0));
        f[off].fill(C64::new(0.0, 0.0));
        let inst = Instance::new(inst.g().clone(), h_r, f, p).unwrap();
        assert_eq!(strongest_user(&inst), m_star);
        let d = strongest_user_start(&inst, Architecture::FullyConnected).unwrap();
        let others = (inst.m() - 1) as f64;
        for (m, v) in d.v.iter().enumerate() {
            let want = if m == off {
                0.0
            } else if m == m_star {
                0.97 * 2.0
            } else {
                0.03 * 2.0 / others
            };
            let got = v.norm_squared();
            assert!(
                (got - want).abs() <= 1e-12 * want.max(1.0),
                "user {m}: {got} vs {want}"
            );
        }
    }

    /// A design is copied only from a symmetric Θ: an asymmetry ‖Θ − Θᵀ‖_F of 1e-9 (below
    /// the bound 1e-9·√L, above 1e-9/√L) is rounding and copied, one of 1e-4 is refused
    /// (None), as is an architecture that does not copy (the fully-connected one).
    #[test]
    fn only_a_symmetric_theta_is_copied() {
        let inst = preset(1);
        let l = inst.l();
        assert!(l >= 4);
        let skewed = |asym: f64| {
            // Θ − Θᵀ = ε(e₁e₂ᵀ − e₂e₁ᵀ)·2 has Frobenius norm 2√2 ε.
            let eps = asym / (2.0 * 2f64.sqrt());
            let mut t = CMat::identity(l, l);
            t[(0, 1)] += C64::new(eps, 0.0);
            t[(1, 0)] -= C64::new(eps, 0.0);
            initial_design(&inst, t)
        };
        let tree = Architecture::Tree;
        assert!(mapped_start(&inst, tree, &skewed(1e-9)).unwrap().is_some());
        assert!(mapped_start(&inst, tree, &skewed(1e-4)).unwrap().is_none());
        let sym = skewed(0.0);
        assert!(
            mapped_start(&inst, Architecture::FullyConnected, &sym)
                .unwrap()
                .is_none()
        );
    }
}

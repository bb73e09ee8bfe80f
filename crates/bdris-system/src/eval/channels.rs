//! The equivalent channels h_m = f_m + Gᴴ Θ h_{r,m}, through the product Θ·H_r.

use crate::{C64, CMat, CVec, Instance};
use bdris_manifold::faer_bridge::{SEQ, view, view_mut};

/// Equivalent channels h_m = f_m + Gᴴ Θ h_{r,m}. Θ [h_{r,1} … h_{r,M}] is one L × M
/// product on faer's kernels, faster than M matrix-vector loops at large L, where Stage 3
/// evaluates this at every line-search trial.
pub fn effective_channels(inst: &Instance, theta: &CMat) -> Vec<CVec> {
    channels_through(inst, theta, &reflected_channels(inst))
}

/// [`effective_channels`] with H_r = [h_{r,1} … h_{r,M}] given ([`reflected_channels`]), for
/// a caller that evaluates many Θ of one instance (Stage 3's cost).
pub(crate) fn channels_through(inst: &Instance, theta: &CMat, hr: &CMat) -> Vec<CVec> {
    use faer::linalg::matmul::matmul;
    let (l, m) = (theta.nrows(), hr.ncols());
    let mut th = CMat::zeros(l, m);
    matmul(
        view_mut(&mut th),
        faer::Accum::Replace,
        view(theta),
        view(hr),
        C64::new(1.0, 0.0),
        SEQ,
    );
    channels_from_product(inst, &th)
}

/// The RIS–user channels as the L × M matrix H_r = [h_{r,1} … h_{r,M}]: every cost of
/// Θ depends on Θ only through Θ·H_r.
pub(crate) fn reflected_channels(inst: &Instance) -> CMat {
    let (l, m) = (inst.l(), inst.h_r().len());
    CMat::from_fn(l, m, |i, u| inst.h_r()[u][i])
}

/// Equivalent channels h_m = f_m + Gᴴ (Θ H_r)_m from the product Θ·H_r (L × M).
pub(crate) fn channels_from_product(inst: &Instance, th: &CMat) -> Vec<CVec> {
    use faer::linalg::matmul::matmul;
    let gf = view(inst.g());
    let m = th.ncols();
    let mut h = faer::Mat::<C64>::zeros(gf.ncols(), m);
    matmul(
        h.as_mut(),
        faer::Accum::Replace,
        gf.adjoint(),
        view(th),
        C64::new(1.0, 0.0),
        SEQ,
    );
    inst.f()
        .iter()
        .enumerate()
        .map(|(u, f)| CVec::from_fn(f.len(), |k, _| f[k] + h[(k, u)]))
        .collect()
}

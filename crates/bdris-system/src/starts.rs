//! Starting points of Algorithm 1 beside Θ = I: the scattering matrix that aligns the
//! BS–RIS and RIS–user channels, projected onto each architecture.

use crate::architecture::Architecture;
use crate::error::SystemError;
use crate::{CMat, Instance};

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
        b.gerc(crate::C64::new(1.0, 0.0), hr, hr, crate::C64::new(1.0, 0.0));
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

//! nalgebra ↔ faer: views of a nalgebra matrix as faer's (both column-major and
//! contiguous, so no copy), for faer's SIMD kernels (nalgebra's complex products are
//! plain loops), and the sequential parallelism every product of bdris runs with.
//!
//! ```
//! use bdris_manifold::faer_bridge::{SEQ, view, view_mut};
//! use bdris_manifold::{CMat, C64};
//!
//! let a = CMat::from_fn(2, 3, |i, j| C64::new((i + j) as f64, 0.0));
//! let mut p = CMat::zeros(2, 2);
//! let one = C64::new(1.0, 0.0);
//! faer::linalg::matmul::matmul(view_mut(&mut p), faer::Accum::Replace, view(&a), view(&a).adjoint(), one, SEQ);
//! assert_eq!(p, &a * a.adjoint());
//! ```

use crate::{C64, CMat};

/// faer runs sequentially: deterministic bits whatever the caller's threads.
pub const SEQ: faer::Par = faer::Par::Seq;

/// A faer view of a nalgebra matrix.
pub fn view(a: &CMat) -> faer::MatRef<'_, C64> {
    faer::MatRef::from_column_major_slice(a.as_slice(), a.nrows(), a.ncols())
}

/// A mutable faer view of a nalgebra matrix.
pub fn view_mut(a: &mut CMat) -> faer::MatMut<'_, C64> {
    let (n, p) = a.shape();
    faer::MatMut::from_column_major_slice_mut(a.as_mut_slice(), n, p)
}

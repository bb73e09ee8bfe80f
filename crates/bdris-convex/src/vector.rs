//! Complex vector variables, for second-order-cone models of rank-one precoders.

use crate::CVec;
use crate::affine::{Affine, Scalar};

/// A complex vector variable x ∈ ℂⁿ of a [`crate::Model`], held by its 2n real
/// coordinates: Re x_i at `offset + i`, Im x_i at `offset + n + i`. Unconstrained until
/// a constraint names it; norms of it enter through [`CVar::coordinates`] and
/// [`crate::Model::constrain_soc`] or [`crate::Model::constrain_sum_squares_le`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CVar {
    pub(crate) n: usize,
    pub(crate) offset: usize,
}

impl CVar {
    /// Length n.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Re x_i.
    pub fn re(&self, i: usize) -> Scalar {
        assert!(i < self.n, "CVar::re({i}) of a vector of length {}", self.n);
        Scalar(self.offset + i)
    }

    /// Im x_i.
    pub fn im(&self, i: usize) -> Scalar {
        assert!(i < self.n, "CVar::im({i}) of a vector of length {}", self.n);
        Scalar(self.offset + self.n + i)
    }

    /// gᴴx = Σ conj(g_i) x_i as (Re, Im) affine expressions. A `g` of another length
    /// is reported when the expression reaches the model.
    pub fn inner(&self, g: &CVec) -> (Affine, Affine) {
        let (mut re, mut im) = (Affine::zero(), Affine::zero());
        if self.check_len(g, &mut re, &mut im) {
            for (i, z) in g.iter().enumerate() {
                // conj(g)(a + jb) = (g.re a + g.im b) + j(g.re b − g.im a).
                re.terms.push((self.offset + i, z.re));
                re.terms.push((self.offset + self.n + i, z.im));
                im.terms.push((self.offset + self.n + i, z.re));
                im.terms.push((self.offset + i, -z.im));
            }
        }
        (re, im)
    }

    /// Re(gᴴx) alone: the linear minorant of |gᴴx| is Re(gᴴx) for a g whose phase is
    /// that of gᴴx at the expansion point.
    pub fn re_inner(&self, g: &CVec) -> Affine {
        let mut re = Affine::zero();
        let mut unused = Affine::zero();
        if self.check_len(g, &mut re, &mut unused) {
            for (i, z) in g.iter().enumerate() {
                re.terms.push((self.offset + i, z.re));
                re.terms.push((self.offset + self.n + i, z.im));
            }
        }
        re
    }

    /// The 2n real coordinates times `w`, appended to `out`: ‖x‖² · w² is the sum of
    /// their squares.
    pub fn coordinates(&self, w: f64, out: &mut Vec<Affine>) {
        out.extend((0..2 * self.n).map(|k| Affine {
            terms: vec![(self.offset + k, w)],
            ..Affine::default()
        }));
    }

    fn check_len(&self, g: &CVec, re: &mut Affine, im: &mut Affine) -> bool {
        if g.len() == self.n {
            return true;
        }
        let msg = format!(
            "a vector of length {} for a complex variable of length {}",
            g.len(),
            self.n
        );
        re.invalid = Some(msg.clone());
        im.invalid = Some(msg);
        false
    }
}

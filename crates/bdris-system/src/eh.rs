//! The sigmoid energy-harvesting model (paper eqs. 12–13, 21, 32), written in forms that
//! stay accurate when the harvested power is many orders of magnitude below C.

use bdris_channel::EhParams;

/// D = 1 / (1 + e^{c d}).
pub fn d_const(p: &EhParams) -> f64 {
    1.0 / (1.0 + (p.c * p.d).exp())
}

/// Λ(E) = C / (1 + e^{−c (E − d)}): the raw logistic output for incoming RF power E.
pub fn logistic(p: &EhParams, e: f64) -> f64 {
    p.c_max_w / (1.0 + (-p.c * (e - p.d)).exp())
}

/// Harvested DC power (Λ(E) − C D) / (1 − D), computed as
/// −C expm1(−cE) / (1 + e^{c (d − E)}), which has no cancellation at small E.
pub fn harvested(p: &EhParams, e: f64) -> f64 {
    -p.c_max_w * (-p.c * e).exp_m1() / (1.0 + (p.c * (p.d - e)).exp())
}

/// Ψ (eq. 32): the incoming RF power at which the harvested DC power equals ϑ,
/// Ψ = d − (1/c) ln(C / (C D + (1 − D) ϑ) − 1), computed as
/// (ln1p(ϑ e^{cd} / C) − ln1p(−ϑ / C)) / c, which is the same number without the
/// cancellation of d against (1/c) ln(…) (the naive form loses 8 digits at ϑ = −160 dBm).
/// `None` when ϑ ≥ C (the harvester saturates below the target).
pub fn psi(p: &EhParams) -> Option<f64> {
    let r = p.threshold_w / p.c_max_w;
    if r >= 1.0 {
        return None;
    }
    let u = r * (p.c * p.d).exp();
    Some((u.ln_1p() - (-r).ln_1p()) / p.c)
}

/// Ψ of an instance's parameters, as a typed error when ϑ ≥ C (instances are validated
/// on load, so this only fails for hand-built parameters).
pub fn psi_of(p: &EhParams) -> Result<f64, crate::SystemError> {
    psi(p).ok_or_else(|| {
        crate::SystemError::invalid(
            "params.eh.threshold_w",
            "target not below the saturation power C",
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper(threshold_w: f64) -> EhParams {
        EhParams {
            c: 6400.0,
            d: 0.003,
            c_max_w: 2e-4,
            threshold_w,
        }
    }

    #[test]
    fn psi_inverts_the_harvester() {
        for t in [1e-19, 1e-12, 1e-9, 1.58e-6, 1e-4, 1.9e-4] {
            let p = paper(t);
            let s = psi(&p).unwrap();
            let back = harvested(&p, s);
            assert!(
                (back - t).abs() <= 1e-12 * t,
                "ϑ = {t}: harvested(Ψ) = {back}"
            );
            // And agrees with the paper's formula where that is accurate (large ϑ).
            if t > 1e-9 {
                let dd = d_const(&p);
                let naive = p.d - (p.c_max_w / (p.c_max_w * dd + (1.0 - dd) * t) - 1.0).ln() / p.c;
                assert!((naive - s).abs() <= 1e-9 * s);
                let raw = (logistic(&p, s) - p.c_max_w * dd) / (1.0 - dd);
                assert!((raw - t).abs() <= 1e-6 * t);
            }
        }
        // The paper's −28 dBm needs about 2.2 mW of RF input (model.md).
        let s = psi(&paper(1.585e-6)).unwrap();
        assert!((s - 2.245e-3).abs() < 1e-5, "Ψ = {s}");
        assert_eq!(psi(&paper(0.0)), Some(0.0));
        assert!(psi(&paper(2e-4)).is_none());
    }

    #[test]
    fn harvested_is_increasing_and_saturates() {
        let p = paper(0.0);
        let mut last = harvested(&p, 0.0);
        assert_eq!(last, 0.0);
        for k in 1..200 {
            let e = k as f64 * 1e-4;
            let h = harvested(&p, e);
            // Strictly increasing until it saturates in floating point.
            assert!(h > last || (e > 0.008 && h >= last), "E = {e}");
            last = h;
        }
        assert!(last <= p.c_max_w && last > 0.99 * p.c_max_w);
    }
}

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
/// ln1p(ϑ e^{cd} / C) is evaluated from its logarithm a = ln(ϑ/C) + cd, so that e^{cd}
/// cannot overflow (c d > 709.78 with c = 7.1e14, d = 1e-12 gave Ψ = ∞ and a false
/// "proven infeasible"): ln1p(e^a) = a + ln1p(e^{−a}) for a > 0.
/// `None` when ϑ ≥ C (the harvester saturates below the target).
pub fn psi(p: &EhParams) -> Option<f64> {
    let r = p.threshold_w / p.c_max_w;
    if r >= 1.0 {
        return None;
    }
    let cd = p.c * p.d;
    // The direct product where e^{cd} is representable (so results keep their bits), the
    // logarithmic form beyond.
    let l1 = if cd < 700.0 {
        (r * cd.exp()).ln_1p()
    } else {
        let a = r.ln() + cd;
        if a > 0.0 {
            a + (-a).exp().ln_1p()
        } else {
            a.exp().ln_1p()
        }
    };
    Some((l1 - (-r).ln_1p()) / p.c)
}

/// Ψ of an instance's parameters, as a typed error when ϑ ≥ C (instances are validated
/// on load, so this only fails for hand-built parameters).
pub fn psi_of(p: &EhParams) -> Result<f64, crate::SystemError> {
    let psi = psi(p).ok_or_else(|| {
        crate::SystemError::invalid(
            "params.eh.threshold_w",
            "target not below the saturation power C",
        )
    })?;
    if psi.is_finite() {
        Ok(psi)
    } else {
        // Never a verdict computed from an overflow.
        Err(crate::SystemError::invalid(
            "params.eh",
            format!(
                "the RF threshold Ψ is not finite ({psi}) for c = {}, d = {}",
                p.c, p.d
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// c d = 710 overflows e^{cd}; Ψ must stay the finite root of the harvester equation:
    /// with ϑ ≪ C, Ψ ≈ (ln(ϑ/C) + c d) / c when that is positive, ≈ d + ln(ϑ/C)/c.
    #[test]
    fn psi_does_not_overflow_at_large_cd() {
        let p = EhParams {
            c: 7.1e14,
            d: 1e-12,
            c_max_w: 2e-4,
            threshold_w: 1e-19,
        };
        let psi = psi(&p).unwrap();
        let approx = p.d + (p.threshold_w / p.c_max_w).ln() / p.c;
        assert!(
            psi.is_finite() && (psi - approx).abs() <= 1e-12 * approx.abs(),
            "{psi} vs {approx}"
        );
        // The harvested power at Ψ is the target (to the float accuracy of e^{c(d−Ψ)}).
        let h = harvested(&p, psi);
        assert!((h - p.threshold_w).abs() <= 1e-9 * p.threshold_w, "{h}");
    }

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

    /// The paper's forms at points where they have closed forms (c = 2, d = ln 3 / 2, so
    /// e^{cd} = 3, and C = 8): D = 1/4; Λ(d) = C/2; Λ(0) = C/4 = C D, so nothing is
    /// harvested at E = 0; Λ(d + ln 3 / c) = 3C/4, where the harvested power
    /// (Λ(E) − C D)/(1 − D) is (3C/4 − C/4)/(3/4) = 2C/3. `harvested` (the
    /// cancellation-free form) agrees with the paper's at every E, and Ψ inverts it.
    /// Tolerance 1e-14: a few roundings of O(1) numbers.
    #[test]
    fn the_sigmoid_forms_have_their_closed_forms() {
        let p = EhParams {
            c: 2.0,
            d: 3f64.ln() / 2.0,
            c_max_w: 8.0,
            threshold_w: 0.0,
        };
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs().max(1.0);
        assert!(close(d_const(&p), 0.25), "{}", d_const(&p));
        assert!(close(logistic(&p, p.d), 4.0));
        assert!(close(logistic(&p, 0.0), 2.0));
        let e = p.d + 3f64.ln() / p.c;
        assert!(close(logistic(&p, e), 6.0));
        assert!(close(harvested(&p, e), 16.0 / 3.0), "{}", harvested(&p, e));
        assert_eq!(harvested(&p, 0.0), 0.0);
        for k in 0..=40 {
            let e = f64::from(k) * 0.1;
            let paper = (logistic(&p, e) - p.c_max_w * d_const(&p)) / (1.0 - d_const(&p));
            assert!(close(harvested(&p, e), paper), "E = {e}");
        }
        // Ψ inverts it: the harvested power at Ψ(ϑ) is ϑ.
        for t in [1e-3, 0.5, 2.0, 7.9] {
            let q = EhParams {
                threshold_w: t,
                ..p
            };
            let s = psi(&q).unwrap();
            assert!(close(harvested(&q, s), t), "ϑ = {t}");
        }
    }

    /// Below c d = 700 Ψ is the direct form, bit for bit (so results keep their bits);
    /// beyond, the logarithmic form's two branches have closed forms: at a = ln(ϑ/C) + cd
    /// = 1 (c d = 705) Ψ = ln(1 + e)/c, where e^{cd} is still finite; at c d = 1000 (e^{cd}
    /// and e^a both overflow) Ψ = d + (ln(ϑ/C) − ln1p(−ϑ/C))/c, the term ln1p(e^{−a})
    /// below 1e-400.
    #[test]
    fn psi_takes_the_direct_form_below_cd_700_and_the_logarithmic_one_beyond() {
        for t in [1e-19, 1e-12, 1e-9, 1.58e-6, 1e-4] {
            let p = paper(t);
            let r = t / p.c_max_w;
            let direct = ((r * (p.c * p.d).exp()).ln_1p() - (-r).ln_1p()) / p.c;
            assert_eq!(psi(&p).unwrap().to_bits(), direct.to_bits(), "ϑ = {t}");
        }
        let c = 1000.0;
        let p = EhParams {
            c,
            d: 0.705,
            c_max_w: 1.0,
            threshold_w: (1.0 - 705.0f64).exp(),
        };
        let s = psi(&p).unwrap();
        let want = std::f64::consts::E.ln_1p() / c;
        assert!((s - want).abs() <= 1e-13 * want, "{s} vs {want}");
        assert!((harvested(&p, s) - p.threshold_w).abs() <= 1e-9 * p.threshold_w);
        let p = EhParams {
            c: 1e15,
            d: 1e-12,
            c_max_w: 1.0,
            threshold_w: 1e-10,
        };
        let s = psi(&p).unwrap();
        let r = 1e-10f64;
        let want = p.d + (r.ln() - (-r).ln_1p()) / p.c;
        assert!(
            s.is_finite() && (s - want).abs() <= 1e-14 * want,
            "{s} vs {want}"
        );
    }
}

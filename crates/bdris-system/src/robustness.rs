//! Robustness verification: a design against sampled CSI errors under both error models
//! of model.md.
//!
//! - **Covariance** (what Lemma 1 bounds): user m's covariance is h_m h_mᴴ + ΔH_m with
//!   ΔH_m Hermitian, ‖ΔH_m‖₂ ≤ δ_m². Draws: the extreme points ±δ_m² I and random
//!   Hermitian directions of random norm (`bdris_channel::csi::sample_hermitian_bounded`).
//!   The worst-case design must show no outage here.
//! - **Vector** (what the paper states): the true channel is h_m + Δh_m with
//!   ‖Δh_m‖ ≤ δ_m. Draws: ∓δ_m h_m/‖h_m‖, the errors that most reduce user m's private
//!   and common useful powers (−δ_m e^{−jφ} v/‖v‖), then uniform on the sphere and in
//!   the ball in turn. The worst case of Lemma 1 does not cover this model; a design
//!   made for it (`SystemParams::error_model = Vector`) does.
//!
//! At each draw the design's common-rate split (from its worst-case evaluation) is kept.
//! User m is in QoS outage if it cannot decode the common stream (true R^o_m < Σ_k r^c_k)
//! or r^c_m + true R^p_m < R_min; in EH outage if (1 − β_m) × true incoming power < Ψ_m.
//! The true sum-rate counts the common rate only if every user decodes it.

use crate::design::Design;
use crate::eh;
use crate::error::SystemError;
use crate::eval::{CHECK_TOL, effective_channels, evaluate, wc_rate};
use crate::{C64, CMat, CVec, Instance};
use bdris_channel::csi::{sample_hermitian_bounded, sample_in_ball};
use bdris_channel::rng::StreamRng;
use serde::{Deserialize, Serialize};

/// True rates of one user under an actual channel error, for comparison with the
/// worst case: (R^o_m, R^p_m, incoming RF power E_m before splitting).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrueRates {
    /// Common-stream rate.
    pub r_common: f64,
    /// Private rate.
    pub r_private: f64,
    /// Σ_i v_iᴴ (H + ΔH) v_i + σ², W.
    pub rf_in_w: f64,
}

fn true_rates_from_powers(inst: &Instance, d: &Design, u: usize, pw: &[f64]) -> TrueRates {
    let p = inst.params();
    // A received power cannot be negative; the covariance model's extreme point
    // H − δ²I is indefinite, so clamp each stream's power at 0.
    let pw: Vec<f64> = pw.iter().map(|x| x.max(0.0)).collect();
    let b = d.beta[u];
    let nb = b * p.noise_w + p.noise_dec_w;
    let interf: f64 = pw[1..].iter().sum();
    TrueRates {
        r_common: wc_rate(b, pw[0], interf, nb),
        r_private: wc_rate(b, pw[u + 1], interf - pw[u + 1], nb),
        rf_in_w: pw.iter().sum::<f64>() + p.noise_w,
    }
}

/// Rates under the covariance error model of Lemma 1 (paper eqs. 8–9): user m's channel
/// covariance is H_m + ΔH_m with H_m = h_m h_mᴴ, and `dh[m]` = ΔH_m Hermitian.
pub fn rates_with_covariance_error(
    inst: &Instance,
    d: &Design,
    dh: &[CMat],
) -> Result<Vec<TrueRates>, SystemError> {
    d.check(inst)?;
    if dh.len() != inst.m() || dh.iter().any(|x| x.shape() != (inst.k(), inst.k())) {
        return Err(SystemError::invalid(
            "dh",
            format!(
                "expected {} matrices of {}×{}",
                inst.m(),
                inst.k(),
                inst.k()
            ),
        ));
    }
    let h = effective_channels(inst, &d.theta);
    let streams: Vec<&CVec> = std::iter::once(&d.v0).chain(d.v.iter()).collect();
    Ok((0..inst.m())
        .map(|u| {
            let pw: Vec<f64> = streams
                .iter()
                .map(|v| h[u].dotc(v).norm_sqr() + (v.adjoint() * &dh[u] * *v)[(0, 0)].re)
                .collect();
            true_rates_from_powers(inst, d, u, &pw)
        })
        .collect())
}

/// Rates under the vector error model the paper states: the true channel is
/// h_m + Δh_m with `dh[m]` = Δh_m.
pub fn rates_with_vector_error(
    inst: &Instance,
    d: &Design,
    dh: &[CVec],
) -> Result<Vec<TrueRates>, SystemError> {
    d.check(inst)?;
    if dh.len() != inst.m() || dh.iter().any(|x| x.len() != inst.k()) {
        return Err(SystemError::invalid(
            "dh",
            format!("expected {} vectors of length {}", inst.m(), inst.k()),
        ));
    }
    let h = effective_channels(inst, &d.theta);
    let streams: Vec<&CVec> = std::iter::once(&d.v0).chain(d.v.iter()).collect();
    Ok((0..inst.m())
        .map(|u| {
            let ht = &h[u] + &dh[u];
            let pw: Vec<f64> = streams.iter().map(|v| ht.dotc(v).norm_sqr()).collect();
            true_rates_from_powers(inst, d, u, &pw)
        })
        .collect())
}

/// Which error model to sample (the same type as the design's
/// `SystemParams::error_model`).
pub use bdris_channel::ErrorModel;

/// r x / ‖x‖ (0 for x = 0).
fn along(x: &CVec, r: f64) -> CVec {
    let n = x.norm();
    if n > 0.0 {
        x * C64::new(r / n, 0.0)
    } else {
        x.clone()
    }
}

/// The error of norm r that minimizes |(h + Δh)ᴴ v|: Δh = −r e^{−jφ} v/‖v‖ with
/// e^{jφ} = hᴴv/|hᴴv|, so that (h + Δh)ᴴ v = (|hᴴv| − r‖v‖) e^{jφ}.
fn against(h: &CVec, v: &CVec, r: f64) -> CVec {
    let a = h.dotc(v);
    let (na, nv) = (a.norm(), v.norm());
    if na == 0.0 || nv == 0.0 {
        return CVec::zeros(h.len());
    }
    v * (-(a / na).conj() * (r / nv))
}

/// Outage statistics of a design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobustnessReport {
    /// The error model.
    pub model: ErrorModel,
    /// Number of draws.
    pub draws: usize,
    /// Fraction of draws with at least one user in QoS outage.
    pub qos_outage: f64,
    /// Fraction of draws with at least one user in EH outage.
    pub eh_outage: f64,
    /// Smallest true sum-rate over the draws, bit/s/Hz.
    pub sum_rate_min: f64,
    /// Mean true sum-rate, bit/s/Hz.
    pub sum_rate_mean: f64,
    /// The design's worst-case sum-rate, for comparison.
    pub worst_case_sum_rate: f64,
}

/// Draws `draws` errors (seeded by `seed`) of the size of `inst`'s ϱ under `model` and
/// reports outages. The common-rate split is the one the design was made with: the
/// worst-case split on `designed_for` (the same instance for a robust design; the ϱ = 0
/// instance for the non-robust one).
///
/// # Examples
/// ```
/// use bdris_channel::{Preset, ScenarioConfig};
/// use bdris_system::robustness::{ErrorModel, verify};
/// use bdris_system::{AoSettings, Outcome, solve};
///
/// let mut config = ScenarioConfig::preset(Preset::Default);
/// config.set("csi_error_ratio", "0.05").unwrap();
/// let inst = config.validate().unwrap().realize(2, 0).instance;
/// let Outcome::Solved(s) = solve(&inst, &AoSettings::default()).unwrap() else { panic!() };
/// let cov = verify(&inst, &inst, &s.design, ErrorModel::Covariance, 500, 1).unwrap();
/// assert_eq!(cov.qos_outage, 0.0); // Lemma 1's worst case covers every such error
/// assert!(cov.sum_rate_min >= s.evaluation.sum_rate_bps_hz * (1.0 - 1e-9));
/// let vec = verify(&inst, &inst, &s.design, ErrorModel::Vector, 500, 1).unwrap();
/// println!("vector errors: QoS outage {:.1} %", 100.0 * vec.qos_outage);
/// ```
pub fn verify(
    inst: &Instance,
    designed_for: &Instance,
    d: &Design,
    model: ErrorModel,
    draws: usize,
    seed: u64,
) -> Result<RobustnessReport, SystemError> {
    let ev = evaluate(designed_for, d)?;
    let p = inst.params();
    let psi = eh::psi_of(&p.eh)?;
    let shares: Vec<f64> = ev.users.iter().map(|u| u.common_rate).collect();
    let total_shares: f64 = shares.iter().sum();
    let h = effective_channels(inst, &d.theta);
    let d2: Vec<f64> = h
        .iter()
        .map(|x| p.csi_error_ratio * x.norm_squared())
        .collect();
    let (k, m) = (inst.k(), inst.m());
    let mut rng = StreamRng::new(seed, 0x524f_4255_5354);
    let (mut qos_out, mut eh_out, mut sum, mut min) = (0usize, 0usize, 0.0, f64::INFINITY);
    for draw in 0..draws {
        let rates = match model {
            ErrorModel::Covariance => {
                let dh: Vec<CMat> = (0..m)
                    .map(|u| match draw {
                        0 => CMat::identity(k, k) * C64::new(-d2[u], 0.0),
                        1 => CMat::identity(k, k) * C64::new(d2[u], 0.0),
                        _ => sample_hermitian_bounded(&mut rng, k, d2[u]),
                    })
                    .collect();
                rates_with_covariance_error(inst, d, &dh)?
            }
            ErrorModel::Vector => {
                let dh: Vec<CVec> = (0..m)
                    .map(|u| {
                        let r = d2[u].sqrt();
                        match draw {
                            0 => along(&h[u], -r),
                            1 => along(&h[u], r),
                            2 => against(&h[u], &d.v[u], r),
                            3 => against(&h[u], &d.v0, r),
                            _ => {
                                let x = sample_in_ball(&mut rng, k, r);
                                // Every other draw on the sphere ‖Δh‖ = δ, where the
                                // worst cases of convex terms lie.
                                if draw % 2 == 0 { along(&x, r) } else { x }
                            }
                        }
                    })
                    .collect();
                rates_with_vector_error(inst, d, &dh)?
            }
        };
        // Tolerances as in the evaluator: equality cases are not outages.
        let decodes = rates.iter().all(|r| r.r_common >= total_shares - CHECK_TOL);
        let qos = rates
            .iter()
            .zip(&shares)
            .all(|(r, c)| decodes && c + r.r_private >= p.r_min_bps_hz - CHECK_TOL);
        let eh_ok = rates
            .iter()
            .zip(&d.beta)
            .all(|(r, b)| (1.0 - b) * r.rf_in_w >= psi * (1.0 - CHECK_TOL));
        qos_out += usize::from(!qos);
        eh_out += usize::from(!eh_ok);
        let s = if decodes { total_shares } else { 0.0 }
            + rates.iter().map(|r| r.r_private).sum::<f64>();
        sum += s;
        min = min.min(s);
    }
    let n = draws.max(1) as f64;
    Ok(RobustnessReport {
        model,
        draws,
        qos_outage: qos_out as f64 / n,
        eh_outage: eh_out as f64 / n,
        sum_rate_min: min,
        sum_rate_mean: sum / n,
        worst_case_sum_rate: ev.sum_rate_bps_hz,
    })
}

//! Multi-user MISO power minimization with SINR targets, the classic SDR problem:
//! min Σ tr W_k s.t. h_kᴴ W_k h_k / γ_k − Σ_{j≠k} h_kᴴ W_j h_k ≥ σ², W_k ⪰ 0.
//! The relaxation is tight (rank one), every SINR constraint is active, and the optimal
//! power equals the uplink–downlink duality fixed point.

mod common;
use bdris_convex::*;
use common::*;

/// Uplink powers by the fixed point λ_k = 1 / ((1 + 1/γ_k) h_kᴴ (I + Σ_j λ_j h_j h_jᴴ)⁻¹ h_k)
/// (unit noise); the minimum downlink power is Σ λ_k.
fn duality_power(h: &[CVec], gamma: &[f64]) -> f64 {
    let n = h[0].len();
    let mut lam = vec![1.0; h.len()];
    for _ in 0..2000 {
        let mut s = CMat::identity(n, n);
        for (l, hk) in lam.iter().zip(h) {
            s += hk * hk.adjoint() * C64::new(*l, 0.0);
        }
        let inv = s.try_inverse().unwrap();
        for k in 0..h.len() {
            let q = (h[k].adjoint() * &inv * &h[k])[(0, 0)].re;
            lam[k] = 1.0 / ((1.0 + 1.0 / gamma[k]) * q);
        }
    }
    lam.iter().sum()
}

#[test]
fn sdr_is_tight_and_matches_duality() {
    for (seed, n, users, g_db) in [
        (1u64, 4usize, 3usize, 0.0f64),
        (2, 4, 4, 3.0),
        (3, 6, 3, 10.0),
    ] {
        let mut r = rng(seed);
        let h: Vec<CVec> = (0..users).map(|_| random_vec(&mut r, n)).collect();
        let gamma = vec![10f64.powf(g_db / 10.0); users];
        let (m, w) = miso_power_model(&h, &gamma);
        let sol = m.solve(&SolverSettings::default()).unwrap();
        let p_star = duality_power(&h, &gamma);
        // Clarabel's default gaps are 1e-8: 1e-7 relative leaves a factor 10 (was 1e-6).
        assert!(
            (sol.objective - p_star).abs() <= 1e-7 * p_star,
            "{} vs {p_star}",
            sol.objective
        );
        let ws: Vec<CMat> = w.iter().map(|wk| sol.herm(wk)).collect();
        for k in 0..users {
            let ro = principal_rank_one(&ws[k], 1e-6).unwrap();
            assert!(ro.ratio < 1e-6, "user {k}: λ₂/λ₁ = {}", ro.ratio);
            assert_eq!(ro.numerical_rank, 1);
            // SINR with the extracted vectors: active constraint, SINR = γ within 1e-5.
            let vk: Vec<CVec> = ws
                .iter()
                .map(|x| principal_rank_one(x, 1e-6).unwrap().v)
                .collect();
            let sig = h[k].dotc(&vk[k]).norm_sqr();
            let intf: f64 = (0..users)
                .filter(|&j| j != k)
                .map(|j| h[k].dotc(&vk[j]).norm_sqr())
                .sum();
            let sinr = sig / (intf + 1.0);
            assert!(
                (sinr - gamma[k]).abs() <= 1e-5 * gamma[k],
                "user {k}: SINR {sinr} vs {}",
                gamma[k]
            );
        }
    }
}

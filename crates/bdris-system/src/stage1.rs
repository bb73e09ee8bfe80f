//! Stage 1 (P4): the precoders, on one of two engines ([`Stage1Engine`]): SCA on the
//! rank-one precoders by SOCP (`crate::stage1_socp`, the default), or the paper's SCA on
//! the semidefinite relaxation (eqs. 24–33) with rank-one extraction and Gaussian
//! randomization (`crate::stage1_sdr`). This module holds the dispatch, the input checks
//! and the EH phase one; what the engines share (the settings, the input, the outcome,
//! the data in solver units, the candidate judge) is in `crate::stage1_input`, re-exported
//! here.
//!
//! Data are scaled before solving (model.md, numerical notes): precoder matrices in units
//! of P_max, channels in units of √(P_max / σ_d²), so every power term is relative to σ_d²
//! and O(1).

use crate::error::SystemError;
pub(crate) use crate::stage1_input::scale;
pub use crate::stage1_input::{
    Stage1Engine, Stage1Goal, Stage1Input, Stage1Outcome, Stage1Settings,
};
use crate::{C64, CVec, Context};
use bdris_convex::{
    Affine, Model, gaussian_randomization, principal_rank_one, worst_case_quadratic_ge,
};
use rand::Rng;

/// Runs Stage 1 from the current precoders `input.streams` with fixed β and channels
/// `input.h`, on the engine `settings.engine` asks for. Candidates are judged by the
/// true worst-case sum-rate and constraints; the best feasible one replaces the current
/// precoders only if it is better (or, in phase one, if the current ones are infeasible).
///
/// The SOCP engine hands a call to the SDR engine when the current precoders have a zero
/// stream (its vector minorant cannot switch it on) or when its first step fails (it
/// stalls, or its model cannot be built). A call that stalls on the engine that runs it
/// returns an outcome with [`Stage1Outcome::stalled`] set; errors are invalid inputs and
/// failures beyond the convex solve.
pub fn stage1(
    input: &Stage1Input,
    settings: &Stage1Settings,
    rng: &mut dyn Rng,
) -> Result<Stage1Outcome, SystemError> {
    check_input(input)?;
    if settings.engine == Stage1Engine::Socp
        && !crate::stage1_socp::needs_relaxation(input.streams, settings.no_common)
    {
        match crate::stage1_socp::stage1_vectors(input, settings) {
            Ok(out) if out.stalled.is_none() => return Ok(out),
            _ => {}
        }
    }
    crate::stage1_sdr::stage1_sdr(input, settings, rng)
}

/// The sizes and values of a Stage-1 input: M channels and M + 1 precoders of K finite
/// entries, M ratios in [0, 1], a finite Ψ ≥ 0. Errors name the field.
fn check_input(input: &Stage1Input) -> Result<(), SystemError> {
    let (k, m) = (input.cx.inst().k(), input.cx.inst().m());
    let finite = |v: &CVec| v.iter().all(|z| z.re.is_finite() && z.im.is_finite());
    let vectors = |field: &str, vs: &[CVec], n: usize| -> Result<(), SystemError> {
        if vs.len() != n {
            return Err(SystemError::invalid(
                field,
                format!("expected {n} vectors, got {}", vs.len()),
            ));
        }
        for (i, v) in vs.iter().enumerate() {
            if v.len() != k {
                return Err(SystemError::invalid(
                    format!("{field}[{i}]"),
                    format!("expected {k} entries, got {}", v.len()),
                ));
            }
            if !finite(v) {
                return Err(SystemError::invalid(
                    format!("{field}[{i}]"),
                    "an entry is not finite",
                ));
            }
        }
        Ok(())
    };
    vectors("h", input.h, m)?;
    vectors("streams", input.streams, m + 1)?;
    if input.beta.len() != m {
        return Err(SystemError::invalid(
            "beta",
            format!("expected {m} ratios, got {}", input.beta.len()),
        ));
    }
    if let Some((u, b)) = input
        .beta
        .iter()
        .enumerate()
        .find(|(_, b)| !(0.0..=1.0).contains(*b))
    {
        return Err(SystemError::invalid(
            format!("beta[{u}]"),
            format!("must lie in [0, 1], got {b}"),
        ));
    }
    Ok(())
}

/// EH phase one: precoders that maximize min_m S_m / Ψ_m (S_m the worst-case incoming
/// power), for a start when even β → 0 cannot meet some user's EH target with the
/// initial precoders. Only the total transmit covariance W = Σ_i V_i matters, so the SDP
/// has one PSD variable: maximize t s.t. tr((H̃_m − δ̃_m² I) W) + σ̃² ≥ t Ψ̃_m, tr W ≤ 1.
/// The power goes to the common stream (principal eigenvector or the best Gaussian draw);
/// private streams start at zero and Stage 1 then shares the power out.
/// Returns the precoders and the ratio min_m S_m / Ψ_m they reach (≥ 1: EH feasible).
pub fn eh_phase_one(
    cx: &Context,
    h: &[CVec],
    settings: &Stage1Settings,
    rng: &mut dyn Rng,
) -> Result<(Vec<CVec>, f64), SystemError> {
    let (inst, psi) = (cx.inst(), cx.psi());
    let p = inst.params();
    let sc = scale(cx, h, &vec![1.0; h.len()]);
    let k = inst.k();
    let mut model = Model::new();
    let w = model.hermitian_psd(k);
    let t = model.scalar();
    model.constrain_le(w.trace_identity(), 1.0)?;
    // Every row relative to Ψ (t, the smallest ratio received / Ψ, is O(1)): in solver
    // units a watt-scale Ψ is 1e8 or more, where Clarabel fails numerically on the raw
    // rows. The channels and error radii scale by √(1/Ψ), the received powers by 1/Ψ.
    let unit = if sc.psi > 0.0 { 1.0 / sc.psi } else { 1.0 };
    let root = unit.sqrt();
    for (u, a) in sc.minus.iter().enumerate() {
        let worst = if sc.vector {
            // The exact worst case over the error ball; equal to the evaluator's per-term
            // bound for the rank-one (common-stream only) precoders extracted below.
            let su = model.scalar();
            let hu = &sc.hs[u] * C64::new(root, 0.0);
            worst_case_quadratic_ge(&mut model, &w, &hu, sc.delta[u] * root, su)?;
            Affine::from(su)
        } else {
            w.trace(a) * unit
        };
        model.constrain_ge(worst + sc.noise * unit, Affine::term(t, sc.psi * unit))?;
    }
    model.maximize(t)?;
    let sol = model.solve(&settings.solver)?;
    let wm = sol.herm(&w);
    let full = C64::new(p.p_max_w.sqrt(), 0.0);
    let ratio = |v: &CVec| -> f64 {
        h.iter()
            .map(|hu| {
                let d2 = p.csi_error_ratio * hu.norm_squared();
                let (worst, _) = crate::eval::vector_or_covariance_terms(
                    hu.dotc(v).norm_sqr(),
                    v.norm_squared(),
                    d2,
                    p.worst_case_model(),
                );
                (worst + p.noise_w) / psi
            })
            .fold(f64::INFINITY, f64::min)
    };
    let to_full = |v: &mut CVec| {
        let n = v.norm();
        if n > 0.0 {
            *v *= full / C64::new(n, 0.0);
        }
    };
    let mut best = principal_rank_one(&wm, 1e-6)?.v;
    to_full(&mut best);
    let mut best_ratio = ratio(&best);
    if let Some((c, r)) = gaussian_randomization(
        std::slice::from_ref(&wm),
        settings.randomizations,
        rng,
        |c| to_full(&mut c[0]),
        |c| Some(ratio(&c[0])),
    )? {
        if r > best_ratio {
            best = c[0].clone();
            best_ratio = r;
        }
    }
    let mut streams = vec![best];
    streams.extend((0..inst.m()).map(|_| CVec::zeros(k)));
    Ok((streams, best_ratio))
}

#[cfg(test)]
mod tests {
    use super::*;
    use bdris_channel::ScenarioConfig;

    /// The EH phase one where Ψ is watt-scale (the paper's harvester and ϑ = −28 dBm:
    /// Ψ = 2.2e-3 W, 1e8 in solver units; users 1.5–3.5 m from a 46 dBm BS), under each
    /// error model: it solves (its rows relative to Ψ; on the raw rows Clarabel stopped
    /// with a numerical error here under covariance errors, and on instance 204 of
    /// tests/data under vector ones: tests/solver.rs), with the common stream at full
    /// power, and its ratio is the smallest worst-case received power / Ψ of that stream
    /// (closed forms: |hᴴv|² − δ²‖v‖² for covariance errors, (|hᴴv| − δ‖v‖)² for vector
    /// ones), below every user's single-user bound.
    #[test]
    fn the_eh_phase_one_solves_where_psi_is_watt_scale() {
        let base = "preset = \"paper\"\np_max_dbm = 46.0\n[geometry]\nris = [3.0, 2.0, 0.0]\n\
                    user_center = [2.5, 0.0, 0.0]\nuser_radius = 1.0\n";
        for (vector, design) in [(false, ""), (true, "[design]\nerror_model = \"vector\"\n")] {
            let text = format!("{base}{design}");
            let s = ScenarioConfig::from_toml_str(&text, "test")
                .unwrap()
                .validate()
                .unwrap();
            let inst = s.realize(1, 0).instance;
            let cx = Context::new(&inst).unwrap();
            assert!(cx.psi() > 2e-3);
            let h = cx.channels(&crate::CMat::identity(inst.l(), inst.l()));
            let mut rng = <rand_chacha::ChaCha20Rng as rand::SeedableRng>::seed_from_u64(1);
            let (streams, ratio) =
                eh_phase_one(&cx, &h, &Stage1Settings::default(), &mut rng).unwrap();
            let p = inst.params();
            assert!((streams[0].norm_squared() - p.p_max_w).abs() <= 1e-9 * p.p_max_w);
            assert!(streams[1..].iter().all(|v| v.norm() == 0.0));
            let v = &streams[0];
            let received = |hu: &CVec| {
                let d2 = p.csi_error_ratio * hu.norm_squared();
                let worst = if vector {
                    (hu.dotc(v).norm() - (d2 * v.norm_squared()).sqrt())
                        .max(0.0)
                        .powi(2)
                } else {
                    hu.dotc(v).norm_sqr() - d2 * v.norm_squared()
                };
                worst + p.noise_w
            };
            let smallest = h.iter().map(received).fold(f64::INFINITY, f64::min) / cx.psi();
            let what = format!("vector errors {vector}");
            assert!(
                (ratio - smallest).abs() <= 1e-9 * smallest,
                "{what}: {ratio} vs {smallest}"
            );
            for hu in &h {
                let bound = p.p_max_w * hu.norm_squared() + p.noise_w;
                assert!(ratio * cx.psi() <= bound * (1.0 + 1e-12), "{what}");
            }
            assert!(ratio > 0.0 && ratio < 1.0, "{what}: {ratio}");
        }
    }
}

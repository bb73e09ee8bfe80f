//! Stage 3 (P7): the scattering matrix on the manifold of the surface's architecture,
//! maximizing the worst-case sum-rate while keeping the QoS, common-rate and EH
//! constraints.
//!
//! The paper handles the constraints with a Lagrangian and subgradient dual updates
//! (eqs. 51–64). We use an interior method instead: Riemannian CG on
//!
//! J(Θ) = −[softmin_τ(R^o_1, …, R^o_M) + Σ_m R^p_m] − μ Σ_m [ln(c_m + ε) + ln(e_m + ε)],
//!
//! with c_m = R^o_m − Σ_k max(0, R_min − R^p_k) (user m can decode a common stream that
//! covers every QoS deficit), e_m the relative EH slack, and J = +∞ outside the feasible
//! set, so the line search never leaves it. softmin_τ(x) = −τ ln Σ e^{−x_m/τ} is within
//! τ ln M of the minimum. The new Θ is accepted by the caller only if the exact evaluation
//! says it is feasible and not worse.
//!
//! Two forms (model.md): β fixed (the paper's, the default), where
//! e_m = (1 − β_m) S_m / Ψ_m − 1; and β = β*(Θ) = 1 − Ψ_m / S_m (Stage 2's closed form
//! substituted; the `fast` effort), where e_m = S_m / Ψ_m − 1, S_m = Σ_i s_m(v_i) + σ²
//! being the worst-case incoming power. Within Algorithm 1 the fixed form reaches a
//! 2–2.5 % higher mean sum-rate (docs/quality.md): a step that cannot trade β against Θ
//! leaves Stage 1 and 2 more to gain at the next outer iteration.
//!
//! Gradients are in the convention of model.md, including δ_m² = ϱ ‖h_m‖²'s dependence on
//! Θ: with h_m = f_m + Gᴴ Θ h_{r,m}, ∇_Θ = Σ_m G ∇_{h_m} h_{r,m}ᴴ.
//!
//! [`step`] is the driver: CG on the architecture's manifold, the switch-off of private
//! streams the step left without useful power, β*(Θ) in the implicit form, and the
//! acceptance of the new Θ by the exact evaluation.

use crate::architecture::Architecture;
use crate::design::Design;
use crate::error::SystemError;
use crate::eval::{
    Evaluation, accept_if_not_worse, channels_from_product, channels_through, user_terms,
};
use crate::reduction::Reduction;
use crate::stage2::optimal_beta;
use crate::{C64, CMat, CVec, Context, Instance};
use bdris_channel::ErrorModel;
use bdris_manifold::{
    BetaRule, ComplexCircle, ConjugateGradient, Manifold, Problem, ProductForm, Settings,
};

/// How β enters Stage 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BetaMode {
    /// β = β*(Θ), the Stage-2 closed form (the `fast` effort's).
    Implicit,
    /// β held fixed, as in the paper (default).
    #[default]
    Fixed,
    /// Both: a CG run in each form from the same Θ, and the better candidate after the
    /// exact evaluation is kept (the fixed form first, so ties keep it).
    Both,
}

crate::names::named_enum!(BetaMode, "beta-mode", {
    Implicit => "implicit",
    Fixed => "fixed",
    Both => "both",
});

/// The Stage-3 cost for fixed precoders.
pub struct ThetaCost<'a> {
    inst: &'a Instance,
    streams: &'a [CVec],
    powers: Vec<f64>,
    beta: &'a [f64],
    psi: f64,
    mode: BetaMode,
    /// Barrier weight μ (bit/s/Hz).
    pub mu: f64,
    /// Soft-min temperature τ (bit/s/Hz).
    pub tau: f64,
    /// Slack offset ε: constraints tight to within the evaluator's tolerance count as
    /// satisfied, so a start on the boundary has a finite cost.
    pub eps: f64,
    /// H_r = [h_{r,1} … h_{r,M}] (L × M): J depends on Θ only through Θ·H_r.
    hr: CMat,
    /// Θ = diag(θ) given as the column θ ([`ThetaCost::on_columns`]).
    column: bool,
}

/// Where [`ThetaCost::eval`] writes the Euclidean gradient Σ_m (G ∇_{h_m}) h_{r,m}ᴴ: as the
/// L × L matrix, or as its left factor [G∇_{h_1} … G∇_{h_M}] (the right one is H_r).
enum GradientOut<'g> {
    Full(&'g mut CMat),
    Factor(&'g mut CMat),
    /// The diagonal of the L × L gradient, as an L × 1 column (Θ = diag(θ)).
    Column(&'g mut CMat),
}

/// Value and partial derivatives of a per-user quantity with respect to the stream powers
/// a_i = |hᴴ v_i|² and δ².
#[derive(Clone, Debug, Default)]
struct Partials {
    value: f64,
    da: Vec<f64>,
    dd2: f64,
}

const LN2: f64 = std::f64::consts::LN_2;

/// One stream's worst-case terms under the vector error model with their partials:
/// with r = |hᴴv| = √a and e = δ‖v‖, s = (max(0, r − e))² and q = (r + e)².
/// ∂/∂a = ∂/∂r / (2r); ∂e/∂δ² = e / (2δ²). Where r = 0 (v ⟂ h, or v = 0) the partial in
/// a is taken as 0 (its product with ∂a/∂h = 2 v vᴴh vanishes there), and at δ² = 0
/// the partial in δ² as 0 (ϱ = 0 or h = 0: ∂δ²/∂h = 2ϱh vanishes).
struct VectorTerm {
    s: f64,
    q: f64,
    sa: f64,
    qa: f64,
    sd: f64,
    qd: f64,
}

impl VectorTerm {
    fn new(a: f64, pw: f64, d2: f64) -> Self {
        // The values are the evaluator's, to the bit.
        let (s, q) = crate::eval::vector_or_covariance_terms(a, pw, d2, ErrorModel::Vector);
        let (r, e) = (a.sqrt(), (d2 * pw).sqrt());
        let low = (r - e).max(0.0);
        let (sa, qa) = if r > 0.0 {
            (low / r, (r + e) / r)
        } else {
            (0.0, 0.0)
        };
        let de = if d2 > 0.0 { e / (2.0 * d2) } else { 0.0 };
        VectorTerm {
            s,
            q,
            sa,
            qa,
            sd: -2.0 * low * de,
            qd: 2.0 * (r + e) * de,
        }
    }
}

impl<'a> ThetaCost<'a> {
    /// The cost for precoders `streams` = [v₀, …, v_M], ratios `beta` (used in the fixed
    /// mode only) and EH threshold Ψ. One cost has one form: [`BetaMode::Both`] is the
    /// fixed form here ([`step`] runs both forms as two costs).
    pub fn new(cx: &Context<'a>, streams: &'a [CVec], beta: &'a [f64], mode: BetaMode) -> Self {
        let (inst, psi) = (cx.inst(), cx.psi());
        ThetaCost {
            inst,
            streams,
            powers: streams.iter().map(|v| v.norm_squared()).collect(),
            beta,
            psi,
            mode,
            mu: 1e-3,
            tau: 1e-2,
            eps: 1e-7,
            hr: cx.h_r().clone(),
            column: false,
        }
    }

    /// The same cost of a single-connected RIS written in θ, Θ = diag(θ): points and
    /// gradients are L × 1 columns (for [`bdris_manifold::ComplexCircle::column`]), and
    /// Θ·H_r is the row scaling diag(θ)·H_r, O(LM) where the matrix form's product is
    /// O(L²M). The gradient is the diagonal of the matrix form's.
    ///
    /// ```
    /// use bdris_channel::{Preset, ScenarioConfig};
    /// use bdris_manifold::{CMat, Problem};
    /// use bdris_system::stage3::{BetaMode, ThetaCost};
    /// use bdris_system::{AoSettings, Architecture, Context, Effort, Outcome, solve};
    ///
    /// let inst = ScenarioConfig::preset(Preset::Default).validate().unwrap().realize(1, 0).instance;
    /// // A feasible single-connected design, where the barrier is finite.
    /// let mut st = AoSettings::with_effort(Effort::Fast);
    /// st.architecture = Architecture::SingleConnected;
    /// let Outcome::Solved(s) = solve(&inst, &st).unwrap() else { panic!("feasible preset") };
    /// let d = s.design;
    /// let (streams, cx) = (d.streams(), Context::new(&inst).unwrap());
    /// let cx = &cx;
    /// let mut matrix = ThetaCost::new(cx, &streams, &d.beta, BetaMode::Fixed);
    /// let mut column = ThetaCost::new(cx, &streams, &d.beta, BetaMode::Fixed).on_columns();
    /// let theta = CMat::from_fn(inst.l(), 1, |l, _| d.theta[(l, l)]);
    /// let (j, jc) = (matrix.cost(&d.theta), column.cost(&theta));
    /// assert!(j.is_finite() && (j - jc).abs() <= 1e-12 * j.abs(), "{j} {jc}");
    /// ```
    pub fn on_columns(mut self) -> Self {
        self.column = true;
        self
    }

    /// The equivalent channels at the point `x` (Θ, or θ in the column form).
    fn channels(&self, x: &CMat) -> Vec<CVec> {
        if self.column {
            let th = CMat::from_fn(self.hr.nrows(), self.hr.ncols(), |l, u| {
                x[l] * self.hr[(l, u)]
            });
            channels_from_product(self.inst, &th)
        } else {
            channels_through(self.inst, x, &self.hr)
        }
    }

    /// Per-user rates and EH slack with their partials in (a, δ²) after the chain rule
    /// through β when β = β*(Θ). The worst-case terms s_i(a_i, δ²), q_i(a_i, δ²) are the
    /// evaluator's (`eval::vector_or_covariance_terms`); under the covariance model
    /// ∂s/∂a = ∂q/∂a = 1 and ∂s/∂δ² = −‖v‖², ∂q/∂δ² = ‖v‖², written out so that the
    /// default's arithmetic is the one it always was.
    fn user(&self, u: usize, a: &[f64], d2: f64) -> (Partials, Partials, Partials) {
        let p = self.inst.params();
        let n = a.len();
        let pw = &self.powers;
        let vector = p.worst_case_model() == ErrorModel::Vector;
        let (s, q, terms) = if vector {
            let t: Vec<VectorTerm> = (0..n).map(|i| VectorTerm::new(a[i], pw[i], d2)).collect();
            (
                t.iter().map(|x| x.s).collect::<Vec<f64>>(),
                t.iter().map(|x| x.q).collect::<Vec<f64>>(),
                Some(t),
            )
        } else {
            (
                (0..n).map(|i| a[i] - d2 * pw[i]).collect(),
                (0..n).map(|i| a[i] + d2 * pw[i]).collect(),
                None,
            )
        };
        let big_s = s.iter().sum::<f64>() + p.noise_w;
        let sum_pw: f64 = pw.iter().sum();
        // ∂(Σ_i s_i)/∂δ².
        let sum_sd = match &terms {
            Some(t) => t.iter().map(|x| x.sd).sum::<f64>(),
            None => -sum_pw,
        };
        // ∂s_i/∂a_i and ∂q_i/∂a_i (1 under the covariance model).
        let sa = |i: usize| terms.as_ref().map_or(1.0, |t| t[i].sa);
        let qa = |i: usize| terms.as_ref().map_or(1.0, |t| t[i].qa);
        // β and its partials (∂β/∂s_i = g for every i).
        let (beta, dbeta_ds, dbeta_dd2) = match self.mode {
            BetaMode::Fixed | BetaMode::Both => (self.beta[u], 0.0, 0.0),
            BetaMode::Implicit if self.psi > 0.0 => {
                let g = self.psi / (big_s * big_s);
                (1.0 - self.psi / big_s, g, g * sum_sd)
            }
            BetaMode::Implicit => (1.0, 0.0, 0.0),
        };
        let nb = beta * p.noise_w + p.noise_dec_w;
        // A rate log2(β X + β Y + σ̄²) − log2(β Y + σ̄²), X useful, Y interference.
        let rate = |useful: usize, interf: &[usize]| -> Partials {
            let y: f64 = interf.iter().map(|&i| q[i]).sum();
            let num = beta * (s[useful] + y) + nb;
            let den = beta * y + nb;
            let mut da = vec![0.0; n];
            // ∂R/∂s_useful and ∂R/∂q_i.
            let gs = beta / (num * LN2);
            let gq = beta / (num * LN2) - beta / (den * LN2);
            da[useful] = gs * sa(useful);
            for &i in interf {
                da[i] = gq * qa(i);
            }
            let dd2 = match &terms {
                Some(t) => gs * t[useful].sd + gq * interf.iter().map(|&i| t[i].qd).sum::<f64>(),
                None => {
                    let py: f64 = interf.iter().map(|&i| pw[i]).sum();
                    (beta * (py - pw[useful]) / num - beta * py / den) / LN2
                }
            };
            let dbeta = ((s[useful] + y + p.noise_w) / num - (y + p.noise_w) / den) / LN2;
            for (i, x) in da.iter_mut().enumerate() {
                *x += dbeta * (dbeta_ds * sa(i));
            }
            Partials {
                value: (num / den).ln() / LN2,
                da,
                dd2: dd2 + dbeta * dbeta_dd2,
            }
        };
        let privates: Vec<usize> = (1..n).collect();
        let ro = rate(0, &privates);
        let others: Vec<usize> = (1..n).filter(|&i| i != u + 1).collect();
        let rp = rate(u + 1, &others);
        // EH slack relative to Ψ (absolute when Ψ = 0, where it never binds).
        let scale = if self.psi > 0.0 { self.psi } else { 1.0 };
        let fac = match self.mode {
            BetaMode::Fixed | BetaMode::Both => 1.0 - self.beta[u],
            BetaMode::Implicit => 1.0,
        };
        let e = Partials {
            value: if self.psi > 0.0 {
                fac * big_s / scale - 1.0
            } else {
                1.0
            },
            da: (0..n)
                .map(|i| {
                    if self.psi > 0.0 {
                        fac / scale * sa(i)
                    } else {
                        0.0
                    }
                })
                .collect(),
            dd2: if self.psi > 0.0 {
                fac * sum_sd / scale
            } else {
                0.0
            },
        };
        (ro, rp, e)
    }

    /// J at the equivalent channels `h` and, if asked, its Euclidean gradient.
    fn eval(&self, h: &[CVec], grad: Option<GradientOut>) -> f64 {
        let p = self.inst.params();
        let m = h.len();
        let mut users = Vec::with_capacity(m);
        for (u, hu) in h.iter().enumerate() {
            let a: Vec<f64> = self.streams.iter().map(|v| hu.dotc(v).norm_sqr()).collect();
            let d2 = p.csi_error_ratio * hu.norm_squared();
            users.push(self.user(u, &a, d2));
        }
        // Soft-min of the common rates.
        let ro: Vec<f64> = users.iter().map(|x| x.0.value).collect();
        let rmin = ro.iter().copied().fold(f64::INFINITY, f64::min);
        let wexp: Vec<f64> = ro.iter().map(|r| (-(r - rmin) / self.tau).exp()).collect();
        let wsum: f64 = wexp.iter().sum();
        let softmin = rmin - self.tau * wsum.ln();
        let deficits: Vec<f64> = users
            .iter()
            .map(|x| (p.r_min_bps_hz - x.1.value).max(0.0))
            .collect();
        let total_def: f64 = deficits.iter().sum();
        let mut j = -softmin - users.iter().map(|x| x.1.value).sum::<f64>();
        let mut inv_c = vec![0.0; m];
        let mut inv_e = vec![0.0; m];
        for u in 0..m {
            let c = ro[u] - total_def + self.eps;
            let e = users[u].2.value + self.eps;
            if !(c > 0.0 && e > 0.0 && j.is_finite()) {
                return f64::INFINITY;
            }
            j -= self.mu * (c.ln() + e.ln());
            inv_c[u] = 1.0 / c;
            inv_e[u] = 1.0 / e;
        }
        let Some(grad) = grad else { return j };
        // dJ/dR^o_u, dJ/dR^p_u, dJ/de_u.
        let sum_inv_c: f64 = inv_c.iter().sum();
        let mut grad = grad;
        if let GradientOut::Full(g) | GradientOut::Column(g) = &mut grad {
            g.fill(C64::new(0.0, 0.0));
        }
        let g = self.inst.g();
        for u in 0..m {
            let alpha_o = -wexp[u] / wsum - self.mu * inv_c[u];
            let alpha_p = -1.0
                - if deficits[u] > 0.0 {
                    self.mu * sum_inv_c
                } else {
                    0.0
                };
            let alpha_e = -self.mu * inv_e[u];
            let (ro_u, rp_u, e_u) = &users[u];
            // ∇_h = Σ_i F_{a_i} 2 v_i (v_iᴴ h) + F_{δ²} 2ϱ h.
            let hu = &h[u];
            let f_d2 = alpha_o * ro_u.dd2 + alpha_p * rp_u.dd2 + alpha_e * e_u.dd2;
            let mut gh = hu * C64::new(2.0 * p.csi_error_ratio * f_d2, 0.0);
            for (i, v) in self.streams.iter().enumerate() {
                let f_a = alpha_o * ro_u.da[i] + alpha_p * rp_u.da[i] + alpha_e * e_u.da[i];
                gh += v * (v.dotc(hu) * (2.0 * f_a));
            }
            // ∇_Θ += G ∇_h h_rᴴ.
            let ggh = g * gh;
            match &mut grad {
                GradientOut::Full(grad) => grad.gerc(
                    C64::new(1.0, 0.0),
                    &ggh,
                    &self.inst.h_r()[u],
                    C64::new(1.0, 0.0),
                ),
                GradientOut::Factor(a) => a.set_column(u, &ggh),
                GradientOut::Column(g) => {
                    let hr = &self.inst.h_r()[u];
                    for l in 0..g.nrows() {
                        g[l] += ggh[l] * hr[l].conj();
                    }
                }
            }
        }
        j
    }
}

impl Problem for ThetaCost<'_> {
    fn cost(&mut self, x: &CMat) -> f64 {
        self.eval(&self.channels(x), None)
    }
    fn cost_and_gradient(&mut self, x: &CMat, egrad: &mut CMat) -> f64 {
        let h = self.channels(x);
        let out = if self.column {
            GradientOut::Column(egrad)
        } else {
            GradientOut::Full(egrad)
        };
        self.eval(&h, Some(out))
    }
    // The column form has no product θ·H_r: its cost is O(LM) as it is.
    fn product_form(&mut self) -> Option<&mut dyn ProductForm> {
        (!self.column).then_some(self as &mut dyn ProductForm)
    }
}

/// J through Θ·H_r: the channels need only the product.
impl ProductForm for ThetaCost<'_> {
    fn right_factor(&self) -> &CMat {
        &self.hr
    }
    fn cost_of_product(&mut self, xb: &CMat) -> f64 {
        self.eval(&channels_from_product(self.inst, xb), None)
    }
    fn cost_and_gradient_factor(&mut self, x: &CMat, a: &mut CMat) -> f64 {
        let h = channels_through(self.inst, x, &self.hr);
        self.eval(&h, Some(GradientOut::Factor(a)))
    }
    fn cost_and_gradient_factor_from_product(&mut self, _x: &CMat, xb: &CMat, a: &mut CMat) -> f64 {
        let h = channels_from_product(self.inst, xb);
        self.eval(&h, Some(GradientOut::Factor(a)))
    }
}

/// Settings of Stage 3.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct Stage3Settings {
    /// How β enters the cost. Default fixed (the paper's form; the `fast` effort uses
    /// the implicit one).
    pub beta_mode: BetaMode,
    /// Maximum CG iterations per outer iteration. Default 100.
    pub max_iters: usize,
    /// CG stops when J changes by less than this, relatively. Default 1e-6: over seeds
    /// 1–20 of the default preset, 1e-6 gave a higher mean sum-rate than 1e-10, 1e-8 (more
    /// AO alternation instead of polishing Θ against fixed precoders) in half the time;
    /// 1e-5 and 1e-4 were lower (docs/model.md).
    pub rel_tol: f64,
    /// After an outer iteration whose Stage 3 the exact evaluation rejected, skip Stage 3
    /// in the next one (one only). Default true: near convergence CG trades sum-rate for
    /// constraint slack (the barrier is worth more than what is left to gain), and after
    /// Stage 1's small change from the same Θ it is rejected again (docs/benchmarks.md).
    pub skip_after_rejection: bool,
    /// Run CG on the subspace the users see (docs/model.md: p = K + M dimensions for a
    /// fully-connected surface, 2(K + M) for a reciprocal one, where that is at most
    /// L / 2). Default true: the same steps as on L × L (exact arithmetic; rounding
    /// moves them), in O(p³) a step instead of O(L² M). False runs on L × L (the
    /// reference the tests compare with).
    pub subspace: bool,
}

impl Default for Stage3Settings {
    fn default() -> Self {
        Stage3Settings {
            beta_mode: BetaMode::Fixed,
            max_iters: 100,
            rel_tol: 1e-6,
            skip_after_rejection: true,
            subspace: true,
        }
    }
}

/// What one Stage-3 step did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stage3Outcome {
    /// The new Θ (and, in the implicit form, β*(Θ)) was accepted.
    pub accepted: bool,
    /// CG iterations run.
    pub iterations: usize,
    /// Cost evaluations of the CG runs (line-search trials and gradients included).
    pub cost_evaluations: usize,
}

/// Switches off (zero power) every private stream whose worst-case useful power
/// |h_mᴴv_m|² − δ_m²‖v_m‖² is negative for channels `h`, and returns how many. Such a
/// stream gives its user rate 0 and makes the evaluator reject the design (as the
/// reference's does); after a Stage-3 step it is a stream that carried (almost) no rate,
/// so switching it off keeps the step instead of losing it.
pub(crate) fn switch_off_dead_private_streams(
    inst: &Instance,
    h: &[CVec],
    d: &mut Design,
) -> usize {
    let (rho, model) = (
        inst.params().csi_error_ratio,
        inst.params().worst_case_model(),
    );
    let mut n = 0;
    for (hu, v) in h.iter().zip(d.v.iter_mut()) {
        // The evaluator's own worst-case useful power (covariance: |hᴴv|² − δ²‖v‖², which
        // can be negative; vector: never negative, so nothing is switched off).
        if user_terms(hu, &[&*v], rho, model).s[0] < 0.0 {
            v.fill(C64::new(0.0, 0.0));
            n += 1;
        }
    }
    n
}

/// Stage 3 on the manifold of `architecture` from the current design `d` (evaluated as
/// `ev`): CG on [`ThetaCost`], then Θ (and, in the implicit form, β*(Θ)) replaces the
/// current one only if the exact evaluation is feasible and not worse. `mode` is the
/// β form to use (the caller forces [`BetaMode::Fixed`] when β is held).
pub fn step(
    cx: &Context,
    d: &mut Design,
    ev: &mut Evaluation,
    architecture: Architecture,
    mode: BetaMode,
    settings: &Stage3Settings,
) -> Result<Stage3Outcome, SystemError> {
    let forms: &[BetaMode] = match mode {
        BetaMode::Both => &[BetaMode::Fixed, BetaMode::Implicit],
        BetaMode::Fixed => &[BetaMode::Fixed],
        BetaMode::Implicit => &[BetaMode::Implicit],
    };
    let start = d.clone();
    let mut out = Stage3Outcome {
        accepted: false,
        iterations: 0,
        cost_evaluations: 0,
    };
    for &form in forms {
        let (cand, iterations, evals) = candidate(cx, &start, architecture, form, settings)?;
        out.iterations += iterations;
        out.cost_evaluations += evals;
        if let Some(cand) = cand {
            out.accepted |= accept_if_not_worse(cx.inst(), d, ev, cand)?;
        }
    }
    Ok(out)
}

/// One CG run in β form `mode` (not `Both`) from `d`: the candidate design (Θ, streams
/// switched off, β*(Θ) in the implicit form), or none when CG or β* failed; and the CG
/// iterations and cost evaluations.
fn candidate(
    cx: &Context,
    d: &Design,
    architecture: Architecture,
    mode: BetaMode,
    settings: &Stage3Settings,
) -> Result<(Option<Design>, usize, usize), SystemError> {
    let inst = cx.inst();
    let streams = d.streams();
    // A fully-connected or reciprocal surface: the same CG on the subspace the users
    // see (crate::reduction), Θ lifted back.
    let reduced = settings
        .subspace
        .then(|| Reduction::new(cx, &d.theta, architecture))
        .flatten();
    let reduced_cx = reduced
        .as_ref()
        .map(|r| Context::new(r.instance()))
        .transpose()?;
    let cost_cx = reduced_cx.as_ref().unwrap_or(cx);
    let mut cost = ThetaCost::new(cost_cx, &streams, &d.beta, mode);
    // A single-connected Θ = diag(θ) runs CG on the column θ: O(L) per operation where
    // the diagonal matrix costs O(L²) passes (most of a CG iteration at L = 256).
    let column = architecture == Architecture::SingleConnected;
    if column {
        cost = cost.on_columns();
    }
    let mut cg_settings = Settings::default();
    cg_settings.max_iters = settings.max_iters;
    cg_settings.grad_tol = 1e-8;
    cg_settings.rel_cost_tol = settings.rel_tol;
    cg_settings.record_history = false;
    // Θ is the current design's, whose unitarity the evaluator has checked; CG's O(L³)
    // start check is skipped (its retraction lands on the manifold to rounding from any
    // start, and the candidate is evaluated again).
    cg_settings.check_start = false;
    let cg = ConjugateGradient::new(cg_settings, BetaRule::PolakRibierePlus);
    let (manifold, x0): (Box<dyn Manifold>, CMat) = if column {
        let theta = CMat::from_fn(inst.l(), 1, |l, _| d.theta[(l, l)]);
        (Box::new(ComplexCircle::try_column(inst.l())?), theta)
    } else if let Some(r) = &reduced {
        let n = r.dim();
        (architecture.manifold(n)?, CMat::identity(n, n))
    } else {
        (architecture.manifold(inst.l())?, d.theta.clone())
    };
    let report = match cg.solve(manifold.as_ref(), &mut cost, x0) {
        Ok(r) => r,
        // A start with an infinite barrier (constraints tight beyond the offset) or any
        // numerical failure: keep Θ.
        Err(_) => return Ok((None, 0, 0)),
    };
    let (iterations, evals) = (report.iterations, report.cost_evaluations);
    let mut cand = d.clone();
    cand.theta = if column {
        CMat::from_diagonal(&report.x.column(0))
    } else if let Some(r) = &reduced {
        r.lift(&d.theta, &report.x)
    } else {
        report.x
    };
    let h = cx.channels(&cand.theta);
    switch_off_dead_private_streams(inst, &h, &mut cand);
    if mode == BetaMode::Implicit {
        match optimal_beta(cx, &h, &cand.stream_refs()) {
            Ok(b) => cand.beta = b,
            Err(_) => return Ok((None, iterations, evals)),
        }
    }
    Ok((Some(cand), iterations, evals))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ao::initial_design;
    use crate::eval::evaluate;
    use bdris_channel::{Preset, ScenarioConfig};

    /// J = +∞ outside the feasible set, whichever constraint fails alone, and whichever
    /// user: the common stream short of the QoS deficits (R_min = 50 bit/s/Hz) with EH met,
    /// EH short for every user (a threshold of 0.9 of the harvester's maximum) with no QoS
    /// target, both β forms; EH short for the last user only (its β = 1) in the fixed form
    /// (the implicit one takes β*(Θ), which meets it). Finite with both met: the Θ = I start
    /// with β = 0.5, feasible for the preset without a QoS target.
    #[test]
    fn the_cost_is_infinite_outside_the_feasible_set() {
        use BetaMode::{Fixed, Implicit};
        let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
        let inst = s.realize(4, 0).instance;
        let mut d = initial_design(&inst, CMat::identity(inst.l(), inst.l()));
        d.beta = vec![0.5; inst.m()];
        let mut last_off = d.beta.clone();
        last_off[inst.m() - 1] = 1.0;
        let streams = d.streams();
        let mut qos = *inst.params();
        qos.r_min_bps_hz = 50.0;
        let mut eh = *inst.params();
        eh.r_min_bps_hz = 0.0;
        eh.eh.threshold_w = 0.9 * eh.eh.c_max_w;
        let mut met = *inst.params();
        met.r_min_bps_hz = 0.0;
        let both: &[BetaMode] = &[Fixed, Implicit];
        let cases = [
            (qos, &d.beta, both, false),
            (eh, &d.beta, both, false),
            (met, &last_off, &[Fixed][..], false),
            (met, &d.beta, both, true),
        ];
        for (params, beta, modes, finite) in cases {
            let inst = inst.with_params(params).unwrap();
            let cx = &Context::new(&inst).unwrap();
            assert!(!finite || evaluate(&inst, &d).unwrap().feasible);
            for &mode in modes {
                let j = ThetaCost::new(cx, &streams, beta, mode).cost(&d.theta);
                let what = (params.r_min_bps_hz, params.eh.threshold_w, beta, mode);
                if finite {
                    assert!(j.is_finite(), "{what:?}: {j}");
                } else {
                    assert_eq!(j, f64::INFINITY, "{what:?}");
                }
            }
        }
    }

    /// The work a step reports is its CG runs': with both β forms, the sum of what each
    /// form's own step from the same design reports (iterations and cost evaluations),
    /// each run within the iteration cap; and it reports an acceptance exactly when the
    /// design changed (the sum-rate never falls). The preset's seed 4 without a QoS
    /// target, from Θ = I with β = 0.5 (feasible, so CG runs in both forms).
    /// Seed 4 of the preset on `l` elements without a QoS target, and the design Θ = I
    /// with β = 0.5 on it (feasible, so CG runs in both β forms).
    fn seed4_without_qos(l: usize) -> (Instance, Design) {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.ris_elements = l;
        let inst = cfg.validate().unwrap().realize(4, 0).instance;
        let mut p = *inst.params();
        p.r_min_bps_hz = 0.0;
        let inst = inst.with_params(p).unwrap();
        let mut d0 = initial_design(&inst, CMat::identity(l, l));
        d0.beta = vec![0.5; inst.m()];
        (inst, d0)
    }

    #[test]
    fn a_step_with_both_forms_reports_the_work_of_each() {
        let (inst, d0) = seed4_without_qos(30);
        let cx = &Context::new(&inst).unwrap();
        let ev0 = evaluate(&inst, &d0).unwrap();
        assert!(ev0.feasible);
        let settings = Stage3Settings::default();
        // A step reports it accepted a candidate exactly when the design changed.
        let run = |mode| {
            let (mut d, mut ev) = (d0.clone(), ev0.clone());
            let arch = Architecture::FullyConnected;
            let out = step(cx, &mut d, &mut ev, arch, mode, &settings).unwrap();
            assert_eq!(out.accepted, d != d0, "{mode:?}: {out:?}");
            assert!(ev.sum_rate_bps_hz >= ev0.sum_rate_bps_hz, "{mode:?}");
            out
        };
        let fixed = run(BetaMode::Fixed);
        let implicit = run(BetaMode::Implicit);
        let both = run(BetaMode::Both);
        assert!(
            fixed.accepted && both.accepted,
            "Stage 3 improves on Θ = I here"
        );
        for one in [&fixed, &implicit] {
            assert!(
                one.iterations > 0 && one.iterations <= settings.max_iters,
                "{one:?}"
            );
            // Per iteration at most two line searches (the CG direction, then −grad) of
            // 30 Armijo trials and one refinement each, and the gradient; one more
            // iteration's searches where CG stops on a failed one; the start's evaluation.
            let cap = 1 + (one.iterations + 1) * (2 * 31 + 1);
            assert!(one.cost_evaluations > one.iterations, "{one:?}");
            assert!(one.cost_evaluations <= cap, "{one:?}");
        }
        assert_eq!(both.iterations, fixed.iterations + implicit.iterations);
        assert_eq!(
            both.cost_evaluations,
            fixed.cost_evaluations + implicit.cost_evaluations
        );
    }

    /// Known answer: CG on the subspace the users see takes the steps CG on L × L takes
    /// (crate::reduction: the gradient lies in the subspace, and the polar curve and the
    /// transport of the Lie coordinates map onto the subspace's). Fully-connected and
    /// reciprocal surfaces at L = 64 (seed 4 of the preset, no QoS target, β = 0.5), from
    /// Θ = I and from the design after a first step (a dense Θ₀), 10 CG iterations: the
    /// same iterations and cost evaluations, and the same Θ to 1e-10 relative. The two
    /// paths round differently and CG amplifies it (here 1e-16 after 3 iterations, 1e-12
    /// after 10 to 20, 1e-7 after 40), so the runs are compared over 10.
    #[test]
    fn cg_on_the_subspace_takes_the_steps_of_cg_on_the_surface() {
        let (inst, d0) = seed4_without_qos(64);
        let cx = &Context::new(&inst).unwrap();
        let sub = Stage3Settings {
            max_iters: 10,
            ..Stage3Settings::default()
        };
        let full = Stage3Settings {
            subspace: false,
            ..sub.clone()
        };
        for arch in [Architecture::FullyConnected, Architecture::Reciprocal] {
            let mut d = d0.clone();
            for round in 0..2 {
                let (a, ia, ea) = candidate(cx, &d, arch, BetaMode::Fixed, &full).unwrap();
                let (b, ib, eb) = candidate(cx, &d, arch, BetaMode::Fixed, &sub).unwrap();
                let (a, b) = (a.unwrap(), b.unwrap());
                let what = format!("{arch:?}, round {round}");
                assert_eq!((ia, ea), (ib, eb), "{what}");
                assert_eq!(ia, 10, "{what}");
                let diff = (&a.theta - &b.theta).norm() / a.theta.norm();
                assert!(diff < 1e-10, "{what}: {diff}");
                assert!((&a.theta - &d.theta).norm() > 1e-3, "{what}: CG moved Θ");
                d = a;
            }
        }
    }

    /// A private stream orthogonal to its user's channel has worst-case useful power
    /// −δ²‖v‖² < 0: the evaluator rejects the design until the stream is switched off;
    /// switching off again changes and counts nothing.
    #[test]
    fn dead_private_streams_are_switched_off() {
        let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
        let inst = s.realize(4, 0).instance;
        let mut d = initial_design(&inst, CMat::identity(inst.l(), inst.l()));
        let h = crate::eval::effective_channels(&inst, &d.theta);
        let e = CVec::from_fn(inst.k(), |i, _| C64::new(1.0 + i as f64, 0.5));
        let orth = &e - &h[0] * (h[0].dotc(&e) / h[0].norm_squared());
        let scale = C64::new(d.v[0].norm() / orth.norm(), 0.0);
        d.v[0] = orth * scale;
        let before = evaluate(&inst, &d).unwrap();
        assert!(before.users[0].neg_private_signal && !before.checks.signal_terms_nonneg);
        let others: Vec<CVec> = d.v[1..].to_vec();
        assert_eq!(switch_off_dead_private_streams(&inst, &h, &mut d), 1);
        assert_eq!(d.v[0].norm(), 0.0);
        assert_eq!(&d.v[1..], &others[..], "live streams are untouched");
        let after = evaluate(&inst, &d).unwrap();
        assert!(after.checks.signal_terms_nonneg && after.users[0].r_private == 0.0);
        // A stream already off has useful power 0, not below: it is not counted again.
        let off = d.clone();
        assert_eq!(switch_off_dead_private_streams(&inst, &h, &mut d), 0);
        assert_eq!(d, off);
    }
}

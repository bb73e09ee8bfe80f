//! Feasibility: the necessary conditions that prove an instance infeasible before any
//! solve (model.md), the phase one that makes the starting design feasible (EH first,
//! then the QoS targets), and the report of why an instance has no design.

use crate::design::Design;
use crate::error::SystemError;
use crate::eval::{Evaluation, evaluate};
use crate::stage1::{Stage1Goal, Stage1Input, Stage1Settings, eh_phase_one, stage1};
use crate::stage2::{EhShortfall, optimal_beta};
use crate::{CVec, Context, Instance};
use rand::Rng;
use serde::Serialize;

/// The constraint that makes an instance infeasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Constraint {
    /// A user's energy-harvesting target (eq. 31).
    Eh,
    /// A user's QoS target R_min (eq. 22).
    Qos,
    /// No random draw of a random benchmark met every constraint.
    Random,
    /// A check other than QoS and EH failed at the feasible start (transmit power,
    /// unitarity, β range, a negative worst-case useful power): a numerical problem of the
    /// instance's scale, named in the message.
    Numerics,
}

impl Constraint {
    /// The name used in reports and JSON: `eh`, `qos` or `random`.
    pub fn name(self) -> &'static str {
        match self {
            Constraint::Eh => "eh",
            Constraint::Qos => "qos",
            Constraint::Random => "random",
            Constraint::Numerics => "numerics",
        }
    }
}

impl std::fmt::Display for Constraint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Why an instance has no feasible design (or none was found).
#[derive(Clone, Debug, Serialize)]
pub struct Infeasibility {
    /// The constraint that fails.
    pub constraint: Constraint,
    /// The user (0-based) that fails.
    pub user: usize,
    /// What is required (W for EH, bit/s/Hz for QoS).
    pub required: f64,
    /// The best that could be reached.
    pub reachable: f64,
    /// True if the failure is proven (a necessary condition fails); false if only the
    /// solver's search did not find a feasible point.
    pub proven: bool,
    /// A sentence with the numbers.
    pub message: String,
}

pub(crate) fn eh_infeasible(e: &EhShortfall, proven: bool) -> Infeasibility {
    let dbm = bdris_channel::units::w_to_dbm;
    Infeasibility {
        constraint: Constraint::Eh,
        user: e.user,
        required: e.required_w,
        reachable: e.available_w,
        proven,
        message: format!(
            "energy harvesting: user {} needs {:.3e} W ({:.1} dBm) of RF input, but {} {:.3e} W ({:.1} dBm)",
            e.user + 1,
            e.required_w,
            dbm(e.required_w),
            if proven {
                "receives at most"
            } else {
                "the feasibility search reached only"
            },
            e.available_w,
            dbm(e.available_w)
        ),
    }
}

/// The necessary EH condition of model.md: P_max (1 − ϱ)(‖f_m‖ + σ₁(G) ‖h_{r,m}‖)² + σ² ≥ Ψ_m
/// must hold for every user whatever Θ and the precoders are.
pub fn eh_necessary(cx: &Context) -> Result<(), Infeasibility> {
    let (inst, psi) = (cx.inst(), cx.psi());
    let p = inst.params();
    let s1 = inst.g().singular_values().max();
    for (u, (f, hr)) in inst.f().iter().zip(inst.h_r()).enumerate() {
        let best =
            p.p_max_w * (1.0 - p.csi_error_ratio) * (f.norm() + s1 * hr.norm()).powi(2) + p.noise_w;
        if best < psi {
            return Err(eh_infeasible(
                &EhShortfall {
                    user: u,
                    required_w: psi,
                    available_w: best,
                },
                true,
            ));
        }
    }
    Ok(())
}

/// The necessary QoS condition of model.md: even alone (no interference, all of P_max on
/// its streams, the best Θ for it and the largest β its EH target allows), user m cannot
/// exceed R̄_m = log2(1 + β̄ P (1 − ϱ) ḡ_m / (β̄ σ² + σ_d²)) with ḡ_m = (‖f_m‖ + σ₁(G) ‖h_{r,m}‖)²
/// and β̄ = min(1, 1 − Ψ / (P (1 − ϱ) ḡ_m + σ²)); since r^c_m + R^p_m is at most that
/// single-user rate, R̄_m < R_min proves the instance infeasible.
pub fn qos_necessary(cx: &Context) -> Result<(), Infeasibility> {
    let (inst, psi) = (cx.inst(), cx.psi());
    let p = inst.params();
    let s1 = inst.g().singular_values().max();
    for (u, (f, hr)) in inst.f().iter().zip(inst.h_r()).enumerate() {
        let signal = p.p_max_w * (1.0 - p.csi_error_ratio) * (f.norm() + s1 * hr.norm()).powi(2);
        let beta = (1.0 - psi / (signal + p.noise_w)).min(1.0);
        let best = if beta > 0.0 {
            (1.0 + beta * signal / (beta * p.noise_w + p.noise_dec_w)).log2()
        } else {
            0.0
        };
        if best < p.r_min_bps_hz {
            return Err(Infeasibility {
                constraint: Constraint::Qos,
                user: u,
                required: p.r_min_bps_hz,
                reachable: best,
                proven: true,
                message: format!(
                    "QoS: user {} needs {:.3} bit/s/Hz but could reach at most {:.3} bit/s/Hz even alone with all the power",
                    u + 1,
                    p.r_min_bps_hz,
                    best
                ),
            });
        }
    }
    Ok(())
}

/// Both necessary conditions, EH first.
pub fn necessary_conditions(cx: &Context) -> Result<(), Infeasibility> {
    eh_necessary(cx).and_then(|()| qos_necessary(cx))
}

/// What phase one needs to know of the solver's settings.
pub(crate) struct PhaseOneSettings<'a> {
    /// β held at these values (Benchmarks 2 and 3): no Stage 2.
    pub fixed_beta: Option<&'a [f64]>,
    /// Stage 1 may change the precoders (false: Benchmark-3).
    pub run_stage1: bool,
    /// QoS phase-one rounds before giving up.
    pub rounds: usize,
    /// Stage 1's settings.
    pub stage1: &'a Stage1Settings,
}

/// The result of phase one: a feasible start with its evaluation, or the reason there is
/// none; and the SDP and SOCP solves it took.
pub(crate) struct PhaseOne {
    pub start: Result<Evaluation, Infeasibility>,
    pub sdp_solves: usize,
    pub socp_solves: usize,
}

/// Makes `d` a feasible start on its own Θ: β by Stage 2 (or the fixed β), the EH phase one
/// when even β → 0 misses some user's EH target, then Stage 1 on the smallest QoS margin
/// until the common rate covers every QoS deficit.
pub(crate) fn phase_one(
    cx: &Context,
    h: &[CVec],
    d: &mut Design,
    settings: &PhaseOneSettings,
    rng: &mut dyn Rng,
) -> Result<PhaseOne, SystemError> {
    let mut sdp_solves = 0;
    let mut socp_solves = 0;
    let infeasible = |why, (sdp_solves, socp_solves)| {
        Ok(PhaseOne {
            start: Err(why),
            sdp_solves,
            socp_solves,
        })
    };
    let first = match settings.fixed_beta {
        Some(b) => Ok(b.to_vec()),
        None => optimal_beta(cx, h, &d.stream_refs()),
    };
    match first {
        Ok(b) => d.beta = b,
        Err(_) => {
            // EH phase one: put the power where the weakest harvester needs it.
            let (s, _) = eh_phase_one(cx, h, settings.stage1, rng)?;
            sdp_solves += 1;
            d.set_streams(s);
            match optimal_beta(cx, h, &d.stream_refs()) {
                Ok(b) => d.beta = b,
                Err(e) => return infeasible(eh_infeasible(&e, false), (sdp_solves, socp_solves)),
            }
        }
    }
    // QoS phase one: raise the smallest QoS margin until the split is feasible.
    let inst = cx.inst();
    let mut ev = evaluate(inst, d)?;
    let mut rounds = 0;
    while settings.run_stage1 && ev.split_margin_bps_hz < 0.0 && rounds < settings.rounds {
        rounds += 1;
        let streams = d.streams();
        let input = Stage1Input {
            cx,
            h,
            streams: &streams,
            beta: &d.beta,
            goal: Stage1Goal::QosMargin,
        };
        let out = stage1(&input, settings.stage1, rng)?;
        sdp_solves += out.sdp_solves;
        socp_solves += out.socp_solves;
        if !out.improved {
            break;
        }
        d.set_streams(out.streams);
        if settings.fixed_beta.is_none() {
            match optimal_beta(cx, h, &d.stream_refs()) {
                Ok(b) => d.beta = b,
                Err(e) => return infeasible(eh_infeasible(&e, false), (sdp_solves, socp_solves)),
            }
        }
        ev = evaluate(inst, d)?;
    }
    if ev.split_margin_bps_hz < 0.0 || !ev.checks.qos || !ev.checks.common_rate {
        return infeasible(qos_unmet(inst, &ev), (sdp_solves, socp_solves));
    }
    if !ev.feasible {
        return infeasible(start_check_failed(&ev), (sdp_solves, socp_solves));
    }
    Ok(PhaseOne {
        start: Ok(ev),
        sdp_solves,
        socp_solves,
    })
}

/// The report for a start whose QoS targets are met but another check fails: it names
/// that check, never a QoS shortfall that is negative.
fn start_check_failed(ev: &Evaluation) -> Infeasibility {
    let c = &ev.checks;
    if !c.eh {
        let (user, slack) = ev
            .slack
            .eh_rel
            .iter()
            .copied()
            .enumerate()
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let u = &ev.users[user];
        return Infeasibility {
            constraint: Constraint::Eh,
            user,
            required: u.psi_w,
            reachable: u.eh_rf_w,
            proven: false,
            message: format!(
                "energy harvesting: user {} harvests {:.3e} W of RF power against Ψ = {:.3e} W ({:+.2e} relative) at the feasible start",
                user + 1,
                u.eh_rf_w,
                u.psi_w,
                slack
            ),
        };
    }
    let failed: Vec<&str> = [
        (c.power, "transmit power"),
        (c.unitary, "unitarity of Θ"),
        (c.beta_range, "β in [0, 1]"),
        (
            c.signal_terms_nonneg,
            "non-negative worst-case useful powers",
        ),
        (c.common_rates_nonneg, "non-negative common rates"),
    ]
    .into_iter()
    .filter(|(ok, _)| !ok)
    .map(|(_, what)| what)
    .collect();
    Infeasibility {
        constraint: Constraint::Numerics,
        user: 0,
        required: 0.0,
        reachable: 0.0,
        proven: false,
        message: format!(
            "the feasible start fails {} although its QoS and EH targets hold: a numerical problem at this scale",
            failed.join(", ")
        ),
    }
}

/// The report for a start whose QoS targets phase one could not meet.
fn qos_unmet(inst: &Instance, ev: &Evaluation) -> Infeasibility {
    let r_min = inst.params().r_min_bps_hz;
    let (user, worst) = ev
        .users
        .iter()
        .enumerate()
        .map(|(u, x)| (u, x.r_private))
        .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    let min_common = ev
        .users
        .iter()
        .map(|x| x.r_common)
        .fold(f64::INFINITY, f64::min);
    Infeasibility {
        constraint: Constraint::Qos,
        user,
        required: r_min,
        reachable: worst + min_common,
        proven: false,
        message: format!(
            "QoS: the targets of {:.3} bit/s/Hz per user could not all be met: the common rate {:.3} falls {:.3} short of the private-rate deficits (user {} reaches {:.3} privately)",
            r_min,
            min_common,
            -ev.split_margin_bps_hz,
            user + 1,
            worst
        ),
    }
}

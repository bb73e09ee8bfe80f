//! Finite-difference checks of the Stage-3 gradient (both β forms, every architecture),
//! including δ_m²'s dependence on Θ and a QoS deficit that activates the split term.

use bdris_channel::{ErrorModel, Preset, ScenarioConfig};
use bdris_manifold::{
    BlockDiagonalUnitary, CMat, ComplexCircle, Manifold, Problem, Unitary, UnitaryLie,
    check_gradient,
};
use bdris_system::stage3::{BetaMode, ThetaCost};
use bdris_system::{C64, CVec};
use rand::SeedableRng;

#[test]
fn stage3_gradient_passes_finite_differences() {
    gradient_check(ErrorModel::Covariance);
}

/// The vector error model's terms (max(0, |hᴴv| − δ‖v‖))² and (|hᴴv| + δ‖v‖)², with δ's
/// dependence on Θ through ‖h‖: every architecture, both β forms.
#[test]
fn stage3_gradient_under_the_vector_error_model() {
    gradient_check(ErrorModel::Vector);
}

/// Without an EH target (Ψ = 0) the EH slack is the constant 1 and takes no part.
#[test]
fn stage3_gradient_without_an_eh_target() {
    gradient_check_at(ErrorModel::Covariance, false);
}

fn gradient_check(model: ErrorModel) {
    gradient_check_at(model, true);
}

fn gradient_check_at(model: ErrorModel, eh_target: bool) {
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.csi_error_ratio = 0.05;
    cfg.design.error_model = model;
    // A QoS target above some users' private rates, so deficits enter the cost.
    cfg.r_min_mbps = 1.0;
    let s = cfg.validate().unwrap();
    let mut inst = s.realize(3, 0).instance;
    if !eh_target {
        let mut p = *inst.params();
        p.eh.threshold_w = 0.0;
        inst = inst.with_params(p).unwrap();
    }
    let cx = &bdris_system::Context::new(&inst).unwrap();
    let k = inst.k();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    // Precoders: the common stream along the sum of direct channels, privates along f_m.
    let mut streams = vec![inst.f().iter().fold(CVec::zeros(k), |acc, f| acc + f)];
    streams.extend(inst.f().iter().cloned());
    let tot: f64 = streams.iter().map(|v| v.norm_squared()).sum();
    for v in &mut streams {
        *v *= C64::new((inst.params().p_max_w / tot).sqrt(), 0.0);
    }
    let beta = vec![0.5; inst.m()];
    // The QoS target must exceed some private rate so the deficit terms are exercised.
    let d = bdris_system::Design {
        v0: streams[0].clone(),
        v: streams[1..].to_vec(),
        beta: beta.clone(),
        theta: nalgebra::DMatrix::identity(inst.l(), inst.l()),
    };
    let ev = bdris_system::evaluate(&inst, &d).unwrap();
    assert!(
        ev.users
            .iter()
            .any(|u| u.r_private < inst.params().r_min_bps_hz)
    );
    let l = inst.l();
    let manifolds: Vec<Box<dyn Manifold>> = vec![
        Box::new(Unitary::new(l)),
        Box::new(UnitaryLie::new(l)),
        Box::new(ComplexCircle::new(l)),
        Box::new(BlockDiagonalUnitary::uniform(l, 5)),
    ];
    for mode in [BetaMode::Implicit, BetaMode::Fixed] {
        for m in &manifolds {
            let mut cost = ThetaCost::new(cx, &streams, &beta, mode);
            // A large barrier weight and a wide soft-min make every term visible.
            cost.mu = 0.1;
            cost.tau = 0.5;
            // A large slack offset keeps the barrier finite at a random (possibly
            // infeasible) Θ without changing its derivatives.
            cost.eps = 100.0;
            let x = m.random_point(&mut rng);
            let chk = check_gradient(m.as_ref(), &mut cost, &x, &mut rng);
            assert!(
                chk.passed,
                "{model} {mode:?}: slope {} (tangency {})",
                chk.slope, chk.tangency_error
            );
            // The factored forms the solver uses give the same cost and gradient: J
            // through Θ·H_r, and ∇J = A·H_rᴴ (to rounding: 1e-12 relative).
            let mut full = CMat::zeros(l, l);
            let j = cost.cost_and_gradient(&x, &mut full);
            let form = cost.product_form().expect("Stage 3 declares Θ·H_r");
            let hr = form.right_factor().clone();
            let mut a = CMat::zeros(l, hr.ncols());
            let ja = form.cost_and_gradient_factor(&x, &mut a);
            let jp = form.cost_of_product(&(&x * &hr));
            let mut ap = CMat::zeros(l, hr.ncols());
            let jap = form.cost_and_gradient_factor_from_product(&x, &(&x * &hr), &mut ap);
            let scale = 1e-12 * (1.0 + j.abs());
            assert!(
                (ja - j).abs() <= scale && (jp - j).abs() <= scale && (jap - j).abs() <= scale,
                "{j} {ja} {jp} {jap}"
            );
            let diff = (&a * hr.adjoint() - &full).norm();
            assert!(
                diff <= 1e-12 * (1.0 + full.norm()),
                "{model} {mode:?}: {diff}"
            );
            assert!((&ap - &a).norm() <= 1e-12 * (1.0 + a.norm()));
        }
        // The single-connected cost in θ (the column form Stage 3 runs on): finite
        // differences on the column circle, and the same cost and gradient as the matrix
        // form at Θ = diag(θ) (the diagonal of its gradient; 1e-12 relative).
        let circle = ComplexCircle::column(l);
        let mut column = ThetaCost::new(cx, &streams, &beta, mode).on_columns();
        let mut matrix = ThetaCost::new(cx, &streams, &beta, mode);
        for c in [&mut column, &mut matrix] {
            (c.mu, c.tau, c.eps) = (0.1, 0.5, 100.0);
        }
        let theta = circle.random_point(&mut rng);
        let chk = check_gradient(&circle, &mut column, &theta, &mut rng);
        assert!(chk.passed, "{model} {mode:?} column: slope {}", chk.slope);
        assert!(column.product_form().is_none());
        let (mut gc, mut gm) = (CMat::zeros(l, 1), CMat::zeros(l, l));
        let jc = column.cost_and_gradient(&theta, &mut gc);
        let jm = matrix.cost_and_gradient(&CMat::from_diagonal(&theta.column(0)), &mut gm);
        assert!((jc - jm).abs() <= 1e-12 * (1.0 + jm.abs()), "{jc} {jm}");
        let diff = (gc.column(0) - gm.diagonal()).norm();
        assert!(
            diff <= 1e-12 * (1.0 + gm.norm()),
            "{model} {mode:?}: {diff}"
        );
    }
}

/// At the production weights (μ = 1e-3, τ = 1e-2, ε = 1e-7) and a solved, feasible design
/// — where the barrier is steep and every constraint near tight — the gradient still
/// passes; and with μ = 0 and a vanishing soft-min temperature the cost is minus the
/// evaluator's sum-rate (both β forms: the design's β is β*(Θ) after Stage 2), so Stage 3
/// optimizes the quantity that is reported.
#[test]
fn stage3_cost_at_production_settings_and_against_the_evaluator() {
    cost_against_the_evaluator(ErrorModel::Covariance);
}

#[test]
fn stage3_cost_against_the_evaluator_under_the_vector_error_model() {
    cost_against_the_evaluator(ErrorModel::Vector);
}

/// The same where EH binds (a −156 dBm threshold moves every β below 1, as in the Stage-2
/// test): the implicit form's β*(Θ) is then far from the β = 1 it takes without EH.
#[test]
fn stage3_cost_against_the_evaluator_where_eh_binds() {
    cost_against_the_evaluator_at(ErrorModel::Covariance, EhTarget::Dbm(-156.0));
}

/// And without an EH target (Ψ = 0), where the EH slack is the constant 1.
#[test]
fn stage3_cost_against_the_evaluator_without_an_eh_target() {
    cost_against_the_evaluator_at(ErrorModel::Covariance, EhTarget::Off);
}

/// The EH threshold of a check: the preset's, another one, or none (Ψ = 0).
#[derive(Clone, Copy, Debug)]
enum EhTarget {
    Preset,
    Dbm(f64),
    Off,
}

fn cost_against_the_evaluator(model: ErrorModel) {
    cost_against_the_evaluator_at(model, EhTarget::Preset);
}

fn cost_against_the_evaluator_at(model: ErrorModel, eh: EhTarget) {
    use bdris_system::{AoSettings, Effort, Outcome, solve};
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.design.error_model = model;
    if let EhTarget::Dbm(t) = eh {
        cfg.eh.threshold_dbm = t;
    }
    let s = cfg.validate().unwrap();
    let mut inst = s.realize(2, 0).instance;
    if let EhTarget::Off = eh {
        let mut p = *inst.params();
        p.eh.threshold_w = 0.0;
        inst = inst.with_params(p).unwrap();
    }
    let cx = &bdris_system::Context::new(&inst).unwrap();
    // The design of the SDR engine: the SOCP engine's design of this seed keeps private
    // streams whose worst-case useful power is barely positive (rates ~1e-6 to 1e-5
    // bit/s/Hz), next to the kink of the rate's max(0, ·): finite differences at steps
    // above ~1e-4 cross it, and the best-fitting window then has slope 1 whatever the
    // gradient (below 1e-4 the errors fall as t², as they must).
    let mut st = AoSettings::with_effort(Effort::Fast);
    st.stage1.engine = bdris_system::stage1::Stage1Engine::Sdr;
    let Outcome::Solved(sol) = solve(&inst, &st).unwrap() else {
        panic!("seed 2 is feasible")
    };
    let d = &sol.design;
    let streams = d.streams();
    let sum_rate = sol.evaluation.sum_rate_bps_hz;
    if let EhTarget::Dbm(_) = eh {
        assert!(
            d.beta.iter().all(|&b| b < 0.995),
            "β = {:?}: EH binds",
            d.beta
        );
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let m = Unitary::new(inst.l());
    // With β fixed at β*(Θ) every EH constraint is tight at the design, so the largest
    // finite-difference steps leave the barrier's domain (J = +∞); check_gradient skips
    // those and fits the rest.
    for mode in [BetaMode::Implicit, BetaMode::Fixed] {
        let mut probe = ThetaCost::new(cx, &streams, &d.beta, mode);
        let chk = check_gradient(&m, &mut probe, &d.theta, &mut rng);
        assert!(
            chk.passed,
            "{model} {mode:?} at production settings: slope {}, errors {:?}",
            chk.slope, chk.errors
        );
        let mut cost = ThetaCost::new(cx, &streams, &d.beta, mode);
        cost.mu = 0.0;
        cost.tau = 1e-9;
        let j = bdris_manifold::Problem::cost(&mut cost, &d.theta);
        // softmin_τ is within τ ln M below the minimum; the rest is round-off of sums of
        // O(1) rates.
        let tol = 1e-9 * (inst.m() as f64).ln() + 1e-12 * sum_rate;
        assert!(
            (j + sum_rate).abs() <= tol,
            "{model} {mode:?}: J = {j}, sum-rate {sum_rate}"
        );
    }
}

//! Statistics, steering vectors and determinism of drawn channels.

use bdris_channel::array::{Ula, Ura};
use bdris_channel::geometry::distance;
use bdris_channel::{Preset, ScenarioConfig};
use std::f64::consts::PI;

/// Mean of |entry|² / (ρ₀ d^-α) over 2000 realizations must be within 3 % of 1 for each
/// link. The NLoS part has variance ≤ 1/(1+ζ) ≤ 1/4 per entry, and every entry of every
/// draw is averaged (≥ 24 000 samples), so the standard error is below 0.5 %: 3 % is a
/// 6-sigma bound that still catches a wrong exponent, reference loss or Rician weight.
#[test]
fn mean_gains_match_path_loss() {
    let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
    let c = s.config().clone();
    let links = &c.links;
    let (mut g_sum, mut hr_sum, mut f_sum) = (0.0, 0.0, 0.0);
    let (mut g_n, mut hr_n, mut f_n) = (0usize, 0usize, 0usize);
    let pl_g = links
        .bs_ris
        .path_loss(distance(&c.geometry.bs, &c.geometry.ris));
    for idx in 0..2000 {
        let r = s.realize(11, idx);
        let inst = &r.instance;
        g_sum += inst.g().iter().map(|z| z.norm_sqr()).sum::<f64>() / pl_g;
        g_n += inst.g().len();
        for (m, u) in r.users.iter().enumerate() {
            let pl_r = links.ris_user.path_loss(distance(&c.geometry.ris, u));
            let pl_d = links.bs_user.path_loss(distance(&c.geometry.bs, u));
            hr_sum += inst.h_r()[m].norm_squared() / pl_r;
            hr_n += inst.l();
            f_sum += inst.f()[m].norm_squared() / pl_d;
            f_n += inst.k();
        }
    }
    for (name, sum, n) in [("G", g_sum, g_n), ("h_r", hr_sum, hr_n), ("f", f_sum, f_n)] {
        let ratio = sum / n as f64;
        assert!(
            (ratio - 1.0).abs() < 0.03,
            "{name}: mean gain / path loss = {ratio}"
        );
    }
}

#[test]
fn steering_vectors_have_unit_modulus_and_exact_phase_progression() {
    // A ULA along y seeing a wave from 30° off broadside in the x–y plane: direction
    // cosine sin 30° = 1/2, so element k has phase π k / 2.
    let ula = Ula {
        n: 8,
        axis: [0.0, 1.0, 0.0],
    };
    let u = [(PI / 6.0).cos(), (PI / 6.0).sin(), 0.0];
    let a = ula.steering(&u);
    for (k, z) in a.iter().enumerate() {
        assert!((z.norm() - 1.0).abs() < 1e-15);
        let expected = num_complex::Complex::from_polar(1.0, PI * k as f64 * 0.5);
        assert!(
            (z - expected).norm() < 1e-12,
            "element {k}: {z} vs {expected}"
        );
    }
    // URA: direction cosines (0.3, −0.4) along its axes.
    let ura = Ura {
        n_y: 3,
        n_z: 2,
        axis_y: [0.0, 1.0, 0.0],
        axis_z: [0.0, 0.0, 1.0],
    };
    let u = [(1.0f64 - 0.09 - 0.16).sqrt(), 0.3, -0.4];
    let b = ura.steering(&u);
    for l in 0..6 {
        let (iy, iz) = (l % 3, l / 3);
        let expected =
            num_complex::Complex::from_polar(1.0, PI * (0.3 * iy as f64 - 0.4 * iz as f64));
        assert!((b[l] - expected).norm() < 1e-12);
        assert!((b[l].norm() - 1.0).abs() < 1e-15);
    }
}

#[test]
fn los_only_link_is_rank_one() {
    let mut c = ScenarioConfig::preset(Preset::Default);
    c.links.bs_ris.rician_factor = f64::INFINITY;
    c.bs_antennas = 4;
    let s = c.validate().unwrap();
    let g = s.realize(3, 0).instance.g().clone();
    let sv = g.singular_values();
    assert!(sv[0] > 0.0);
    assert!(sv[1] / sv[0] < 1e-12, "σ₂/σ₁ = {}", sv[1] / sv[0]);
    // With NLoS the same link has full rank.
    let s2 = ScenarioConfig::preset(Preset::Default).validate().unwrap();
    let sv2 = s2.realize(3, 0).instance.g().singular_values();
    assert!(sv2[sv2.len() - 1] / sv2[0] > 1e-3);
}

#[test]
fn realizations_are_pure_functions_of_seed_and_index() {
    let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
    let a = s.realize(42, 7);
    let b = s.realize(42, 7);
    assert_eq!(a, b);
    // Bit-level equality, not just approximate.
    for (x, y) in a.instance.g().iter().zip(b.instance.g().iter()) {
        assert_eq!(x.re.to_bits(), y.re.to_bits());
        assert_eq!(x.im.to_bits(), y.im.to_bits());
    }
    assert_ne!(a.instance, s.realize(42, 8).instance);
    assert_ne!(a.instance, s.realize(43, 7).instance);
    // Drawing other realizations in between changes nothing (no hidden state).
    let _ = s.realize(1, 1);
    assert_eq!(a, s.realize(42, 7));
}

#[test]
fn users_lie_in_the_disc() {
    let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
    let c = s.config();
    for idx in 0..200 {
        for u in s.realize(5, idx).users {
            assert!(distance(&u, &c.geometry.user_center) <= c.geometry.user_radius + 1e-12);
        }
    }
}

#[test]
fn paper_preset_differs_only_in_eh_threshold() {
    let d = ScenarioConfig::preset(Preset::Default);
    let mut p = ScenarioConfig::preset(Preset::Paper);
    assert_eq!(p.eh.threshold_dbm, -28.0);
    p.eh.threshold_dbm = d.eh.threshold_dbm;
    assert_eq!(p, d);
    let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
    assert_eq!(s.ris_array().n_y * s.ris_array().n_z, 30);
    assert!((s.params().noise_w - 1e-11).abs() < 1e-24);
    assert!((s.params().p_max_w - 1.0).abs() < 1e-15);
    assert!((s.params().eh.threshold_w - 1e-19).abs() < 1e-32);
}

//! Statistics, steering vectors and determinism of drawn channels.

use bdris_channel::array::{Ula, Ura};
use bdris_channel::geometry::distance;
use bdris_channel::{C64, CMat, Preset, ScenarioConfig};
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

/// The Rician weights at a finite ζ (at ζ = 3: √(3/4) on LoS, √(1/4) on NLoS; swapped
/// weights also sum to 1 in power, so only a finite ζ tells them apart), and the sample
/// mean of many draws of one link: √ρ √(ζ/(1+ζ)) H_LoS, within 5 standard errors.
#[test]
fn rician_weights_and_mean_of_the_link() {
    use bdris_channel::link::LinkParams;
    use bdris_channel::rng::StreamRng;
    let link = LinkParams {
        path_loss_ref: 1e-3,
        exponent: 2.0,
        rician_factor: 3.0,
    };
    let (wl, wn) = link.weights();
    assert!(
        (wl - 0.75f64.sqrt()).abs() < 1e-15 && (wn - 0.5).abs() < 1e-15,
        "{wl} {wn}"
    );
    let los = CMat::from_fn(3, 2, |i, j| {
        C64::from_polar(1.0, 0.7 * i as f64 - 1.3 * j as f64)
    });
    let (d, n) = (10.0, 4000);
    let amp = link.path_loss(d).sqrt();
    let mut sum = CMat::zeros(3, 2);
    for k in 0..n {
        sum += link.draw(&los, d, &mut StreamRng::new(5, k));
    }
    let mean = sum / C64::from(n as f64);
    let expected = &los * C64::from(amp * wl);
    // Each entry's mean has standard error amp · wn / √n per complex dimension.
    let se = amp * wn / (n as f64).sqrt();
    for (m, e) in mean.iter().zip(expected.iter()) {
        assert!((m - e).norm() < 5.0 * se, "mean {m} vs {e} (se {se:e})");
    }
}

/// CN(0, 1) draws are circular: E[z²] = 0 (an implementation that drew real and
/// imaginary parts from one normal, or with unequal variances, fails), E|z|² = 1.
#[test]
fn complex_normal_draws_are_circular() {
    let mut r = bdris_channel::rng::StreamRng::new(9, 0);
    let n = 20_000;
    let (mut z2, mut p) = (C64::new(0.0, 0.0), 0.0);
    for _ in 0..n {
        let z = r.complex_normal();
        z2 += z * z;
        p += z.norm_sqr();
    }
    let (z2, p) = (z2 / n as f64, p / n as f64);
    // Var(z²) = E|z|⁴ = 2 and Var|z|² = 1 for CN(0, 1): 5 standard errors.
    assert!(z2.norm() < 5.0 * (2.0 / n as f64).sqrt(), "E[z²] = {z2}");
    assert!((p - 1.0).abs() < 5.0 / (n as f64).sqrt(), "E|z|² = {p}");
}

/// Golden values: the first words of the ChaCha20 stream (seed 1, stream 0) and the
/// first entries of the default preset's realization (1, 0), to the bit. "Same seed, same
/// bits" must hold across processes, machines and releases: a change of the generator, of
/// the order of draws or of a conversion fails here (update only on purpose, and say so).
#[test]
fn golden_bits_of_the_stream_and_the_default_channel() {
    let mut r = bdris_channel::rng::StreamRng::new(1, 0);
    assert_eq!(
        [r.next_u64(), r.next_u64(), r.next_u64()],
        [0x3be1ef3cd4299010, 0x9487784247d0fc57, 0x9ed549453f4ab493]
    );
    let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
    let inst = s.realize(1, 0).instance;
    let bits = |z: C64| (z.re.to_bits(), z.im.to_bits());
    assert_eq!(
        bits(inst.g()[(0, 0)]),
        (0x3f4259478796522d, 0xbf2247272384c062)
    );
    assert_eq!(
        bits(inst.h_r()[0][0]),
        (0x3f522a2f3174d239, 0xbefb669f697f72e5)
    );
    assert_eq!(
        bits(inst.f()[0][0]),
        (0x3ef03287375260b4, 0xbec97a277f05d4a6)
    );
}

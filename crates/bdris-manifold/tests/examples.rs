//! Every example program runs here with small sizes (as Pymanopt's test_examples does),
//! so the examples a new user copies keep working. Each example asserts its own known
//! answer; the test also checks the returned gap.

#[allow(dead_code)]
#[path = "../examples/procrustes.rs"]
mod procrustes;

#[allow(dead_code)]
#[path = "../examples/top_eigenspace.rs"]
mod top_eigenspace;

#[allow(dead_code)]
#[path = "../examples/phase_alignment.rs"]
mod phase_alignment;

#[allow(dead_code)]
#[path = "../examples/block_procrustes.rs"]
mod block_procrustes;

#[allow(dead_code)]
#[path = "../examples/single_user.rs"]
mod single_user;

#[allow(dead_code)]
#[path = "../examples/reciprocal_procrustes.rs"]
mod reciprocal_procrustes;

#[test]
fn procrustes_on_the_unitary_group() {
    assert!(procrustes::run(6).abs() < 1e-9);
}

#[test]
fn top_eigenspace_on_stiefel() {
    assert!(top_eigenspace::run(10, 3).abs() < 1e-9);
}

#[test]
fn reciprocal_procrustes_on_the_symmetric_unitaries() {
    for n in [1, 6, 24] {
        assert!(reciprocal_procrustes::run(n).abs() < 1e-9, "n = {n}");
    }
}

#[test]
fn phase_alignment_on_the_circle() {
    assert!(phase_alignment::run(16).abs() < 1e-9);
}

#[test]
fn block_procrustes_on_mixed_blocks() {
    assert!(block_procrustes::run(&[3, 1, 4, 2]).abs() < 1e-9);
    assert!(block_procrustes::run(&[2, 2, 2]).abs() < 1e-9);
}

#[test]
fn single_user_gain_reaches_its_bound() {
    assert!(single_user::run(12, bdris_manifold::BetaRule::PolakRibierePlus).abs() < 1e-6);
}

//! Links the system OpenBLAS (BLAS and LAPACK, the symbols Clarabel's SDP cones call) on
//! every target but macOS, whose Accelerate framework clarabel's `sdp-accelerate` links.
fn main() {
    let target_os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if target_os != "macos" {
        println!("cargo:rustc-link-lib=dylib=openblas");
    }
    println!("cargo:rerun-if-changed=build.rs");
}

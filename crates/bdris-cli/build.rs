//! Records the git commit the binary was built from (`provenance.git_commit` of solution
//! files); "unknown" outside a git checkout.

fn main() {
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=BDRIS_GIT_COMMIT={commit}");
    // A new commit moves the branch HEAD names (a loose ref or packed-refs).
    let git = std::path::Path::new("../../.git");
    let mut watch = vec![git.join("HEAD"), git.join("packed-refs")];
    if let Ok(head) = std::fs::read_to_string(git.join("HEAD")) {
        if let Some(r) = head.trim().strip_prefix("ref: ") {
            watch.push(git.join(r));
        }
    }
    for f in watch {
        if f.exists() {
            println!("cargo:rerun-if-changed={}", f.display());
        }
    }
}

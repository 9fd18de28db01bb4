//! Embeds the commit this crate is built from as `PHASETSP_COMMIT` (`phasetsp --version`, the
//! `reproduce` report), so that a result names the build that made it: asking git at run time
//! would name whatever repository the command happens to run in. Outside a git checkout (a
//! source archive) it is "unknown". Uncommitted changes are not marked: the perf scripts,
//! which record them, take the commit from git themselves (`perf/common.sh`).

use std::path::Path;
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let git = |args: &[&str]| {
        let o = Command::new("git").args(args).current_dir(&dir).output().ok()?;
        o.status.success().then(|| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = git(&["rev-parse", "--short=12", "HEAD"]);
    println!("cargo:rustc-env=PHASETSP_COMMIT={}", commit.as_deref().unwrap_or("unknown"));
    if commit.is_none() {
        return;
    }
    // Built again when HEAD moves: HEAD itself, the branch it names, and the packed refs,
    // wherever git keeps them (`--git-path`: worktrees too). Only files that exist: a missing
    // one would rerun this script on every build.
    let branch = git(&["symbolic-ref", "-q", "HEAD"]);
    for f in ["HEAD", "packed-refs"].into_iter().map(String::from).chain(branch) {
        if let Some(p) = git(&["rev-parse", "--git-path", &f]) {
            let p = Path::new(&dir).join(p);
            if p.exists() {
                println!("cargo:rerun-if-changed={}", p.display());
            }
        }
    }
}

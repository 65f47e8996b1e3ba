//! The build's identity for the campaign journal (`campaign::journal::Header::build`): a hash of
//! everything a run's result depends on that is compiled in or read from the repository, the
//! sources of the crates it links (exo-dynamics, exo-control, exo-model, exo-sim), Cargo.lock,
//! the model generator's parameters (assets/) and the motions (trajectories/). A journal written
//! by another build is refused instead of resumed: its rows would mix two versions' results.
//! FNV-1a (64 bit) over each file's path and bytes in path order: an identity, not a security
//! check, so no dependency for it.

use std::path::{Path, PathBuf};

/// The inputs, relative to the repository's root, and the file extensions that count there
/// (empty: all). The data folders count their data alone: a Python cache written there by a
/// test must not rebuild the simulator.
const INPUTS: [(&str, &[&str]); 8] = [
    ("crates/exo-dynamics/src", &[]),
    ("crates/exo-control/src", &[]),
    ("crates/exo-model/src", &[]),
    ("crates/exo-sim/src", &[]),
    ("crates/exo-sim/build.rs", &[]),
    ("Cargo.lock", &[]),
    ("assets", &["json", "urdf", "toml"]),
    ("trajectories", &["mcap", "json"]),
];

fn files(path: &Path, extensions: &[&str], out: &mut Vec<PathBuf>) {
    match std::fs::read_dir(path) {
        Ok(entries) => {
            for e in entries.flatten() {
                files(&e.path(), extensions, out);
            }
        }
        Err(_) => {
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
            if extensions.is_empty() || extensions.contains(&ext) {
                out.push(path.to_path_buf());
            }
        }
    }
}

fn fnv1a(hash: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *hash ^= u64::from(b);
        *hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut all = Vec::new();
    for (input, extensions) in INPUTS {
        let path = root.join(input);
        if extensions.is_empty() {
            println!("cargo:rerun-if-changed={}", path.display());
        }
        files(&path, extensions, &mut all);
    }
    all.sort();
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    for f in &all {
        let rel = f.strip_prefix(&root).unwrap_or(f);
        if !rel.starts_with("crates") && rel != Path::new("Cargo.lock") {
            println!("cargo:rerun-if-changed={}", f.display());
        }
        fnv1a(&mut hash, rel.to_string_lossy().as_bytes());
        fnv1a(&mut hash, &[0]);
        // An unreadable file (a dangling link) counts by its name alone.
        fnv1a(&mut hash, &std::fs::read(f).unwrap_or_default());
    }
    println!("cargo:rustc-env=EXO_SIM_BUILD_ID={}-{hash:016x}", env!("CARGO_PKG_VERSION"));
}

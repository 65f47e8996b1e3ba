//! Puts memory.x (the board's memory map) and the firmware image (`EXO_PIL_IMAGE`, the file
//! `exo-sim export-image` wrote; scripts/pil sets it) where the link and `include_bytes!` find
//! them.

use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    std::fs::copy("memory.x", out.join("memory.x")).expect("memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-env-changed=EXO_PIL_IMAGE");
    let Some(image) = std::env::var_os("EXO_PIL_IMAGE") else {
        panic!("EXO_PIL_IMAGE: set it to the firmware image to link (exo-sim export-image --motion M --out FILE); scripts/pil does");
    };
    let image = PathBuf::from(image);
    std::fs::copy(&image, out.join("image.bin")).unwrap_or_else(|e| panic!("EXO_PIL_IMAGE {}: {e}", image.display()));
    println!("cargo:rerun-if-changed={}", image.display());
}

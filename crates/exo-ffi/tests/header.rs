//! include/exo.h is what cbindgen makes of src/ today (cbindgen.toml). When it is not, the test
//! fails with the difference's first line; `EXO_BLESS=1 cargo test -p exo-ffi --test header`
//! rewrites the file.

use std::path::Path;

#[test]
fn the_committed_header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new().with_crate(dir).with_config(config).generate().expect("cbindgen");
    let mut made = Vec::new();
    bindings.write(&mut made);
    let made = String::from_utf8(made).expect("UTF-8");
    let path = dir.join("include/exo.h");
    if std::env::var_os("EXO_BLESS").is_some() {
        std::fs::write(&path, &made).expect("write include/exo.h");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != made {
        let line = committed.lines().zip(made.lines()).position(|(a, b)| a != b);
        let line = line.unwrap_or_else(|| committed.lines().count().min(made.lines().count()));
        panic!(
            "crates/exo-ffi/include/exo.h is not what cbindgen makes of src/ (first difference at line {}); \
             regenerate it with `EXO_BLESS=1 cargo test -p exo-ffi --test header` and commit it",
            line + 1
        );
    }
}

//! The nominal data set shipped with the wheel: the four plant URDFs of Table 1, the limits
//! sidecar (Tables 7, 8), the two committed motions and the motion library (its index and
//! every solved cell, listed by build.rs), with the repository's relative layout.
//!
//! How it ships: the files are compiled into the extension module (`include_bytes!` of the
//! repository files, about 230 kB and the library's cells, about 40 kB each), so the wheel is one `.so` plus stubs and nothing can drift
//! between the repository and a copy of it. The simulator reads its files from a directory
//! (`exo_sim::closed_loop::simulate` takes a `root`, and a motion names its URDF relative to
//! it), so on first use [`nominal_root`] writes them once under the system's temporary
//! directory, in `exo-<version>-<hash>/` with the repository layout (`assets/urdf/...`,
//! `trajectories/...`). The directory name carries a hash of the content, every file is checked
//! byte for byte before it is reused (and rewritten if it differs), and each write goes to a
//! temporary name first and is renamed into place, so concurrent processes and older wheels
//! can share the temporary directory safely. `root=`, `motion_file=` and a user URDF path in
//! `exo.simulate` bypass it.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use pyo3::prelude::*;

use crate::errors::io_err;

/// One file of the data set: its repository-relative path and its bytes.
struct DataFile {
    rel: &'static str,
    bytes: &'static [u8],
}

macro_rules! repo_file {
    ($rel:literal) => {
        DataFile { rel: $rel, bytes: include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../", $rel)) }
    };
}

include!(concat!(env!("OUT_DIR"), "/library_files.rs"));

/// The files `exo.simulate` reads for the nominal motions and the four users, besides the
/// library's.
const FILES: [DataFile; 7] = [
    repo_file!("assets/urdf/exo_nominal.urdf"),
    repo_file!("assets/urdf/exo_user1.urdf"),
    repo_file!("assets/urdf/exo_user2.urdf"),
    repo_file!("assets/urdf/exo_user3.urdf"),
    repo_file!("assets/urdf/limits.json"),
    repo_file!("trajectories/chair_to_stand.mcap"),
    repo_file!("trajectories/chair_to_crouch_to_stand.mcap"),
];

/// The directory holding the data set, written on first call (module docs).
pub(crate) fn nominal_root() -> PyResult<PathBuf> {
    static ROOT: OnceLock<Result<PathBuf, (std::io::ErrorKind, String)>> = OnceLock::new();
    ROOT.get_or_init(materialise).clone().map_err(|(kind, message)| io_err(kind, message))
}

fn materialise() -> Result<PathBuf, (std::io::ErrorKind, String)> {
    let mut all = Vec::new();
    for f in FILES.iter().chain(LIBRARY) {
        all.extend_from_slice(f.rel.as_bytes());
        all.push(0);
        all.extend_from_slice(f.bytes);
    }
    let hash = exo_control::motion::sha256_hex(&all);
    let dir = std::env::temp_dir().join(format!("exo-{}-{}", env!("CARGO_PKG_VERSION"), &hash[..16]));
    for f in FILES.iter().chain(LIBRARY) {
        write_if_different(&dir.join(f.rel), f.bytes)
            .map_err(|e| (e.kind(), format!("cannot write exo's nominal data under {}: {e}", dir.display())))?;
    }
    Ok(dir)
}

fn write_if_different(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if std::fs::read(path).is_ok_and(|b| b == bytes) {
        return Ok(());
    }
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)?;
    }
    let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}

/// The root of the nominal data set: `root` if given (checked to be a directory), else the
/// shipped one.
pub(crate) fn root_or_nominal(root: Option<PathBuf>) -> PyResult<PathBuf> {
    match root {
        Some(r) if r.is_dir() => Ok(r),
        Some(r) => Err(pyo3::exceptions::PyFileNotFoundError::new_err(format!(
            "root {}: no such directory (it should hold assets/urdf/ and trajectories/)",
            r.display()
        ))),
        None => nominal_root(),
    }
}

/// The directory of exo's nominal data set (the four URDFs of Table 1 and `limits.json` under
/// `assets/urdf/`, the two nominal motions and the motion library under `trajectories/`), as
/// a path string.
///
/// The files are compiled into the module and written there on first use; the layout is the
/// repository's, so the path works as `root=` of `exo.simulate`, and e.g.
/// `exo.Model.from_urdf(os.path.join(exo.data_root(), "assets/urdf/exo_user1.urdf"))` loads a
/// user model.
#[pyfunction]
pub(crate) fn data_root() -> PyResult<String> {
    Ok(nominal_root()?.display().to_string())
}

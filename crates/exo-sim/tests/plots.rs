//! The report's plots: a short real run drawn into PNG files.

use std::path::Path;

use exo_sim::closed_loop::{simulate, RunSettings};
use exo_sim::scenario::Scenario;

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

#[test]
fn a_short_run_draws_every_plot_as_a_png() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scenario = Scenario { duration: Some(0.3), ..Scenario::default() };
    let run = simulate(&root, &scenario, &RunSettings::default(), &mut |_| {}).expect("simulation");
    let dir = std::env::temp_dir().join(format!("exo-sim-plots-{}", std::process::id()));
    let plots = exo_sim::outputs::plots::draw_all(&run, &dir).expect("plots drawn");
    if plots.is_empty() {
        eprintln!("NOTE: no font found (DejaVuSans.ttf or EXO_PLOT_FONT): no plots drawn");
        return;
    }
    assert_eq!(plots.len(), 7, "{plots:?}");
    for (path, caption) in &plots {
        assert!(!caption.is_empty(), "{}", path.display());
        let bytes = std::fs::read(path).expect("plot file");
        assert!(bytes.starts_with(&PNG_SIGNATURE), "{} is not a PNG", path.display());
        assert!(bytes.len() > 5_000, "{} has only {} bytes", path.display(), bytes.len());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

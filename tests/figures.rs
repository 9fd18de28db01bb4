//! Figures in every format: the SVG plotters draws, the PNG rasterised from it, both side by
//! side, and nothing else left in the folder.

use phasetsp::cost::{CostKind, CostSpec, Model};
use phasetsp::report::plot::{self, Figure, Format};
use phasetsp::space::{GridKind, Points};
use phasetsp::stats::distribution::summarize;

fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let r = png::Decoder::new(bytes).read_info().unwrap();
    (r.info().width, r.info().height)
}

#[test]
fn figures_are_written_in_the_formats_asked() {
    let dir = tempfile::tempdir().unwrap();
    let pts = Points::grid(2, 3, GridKind::Rect, 1, None).unwrap();
    let spec = CostSpec::new(Model::Exact, CostKind::Time, 2.0).unwrap();
    let order: Vec<u32> = (0..9).collect();
    let costs: Vec<f64> = (0..500).map(|i| (i as f64 * 0.37).sin() * 3.0 + 10.0).collect();
    let s = summarize(&costs, 40);
    for (stem, format) in [("both", Format::Both), ("png", Format::Png), ("svg", Format::Svg)] {
        let fig = Figure::new(dir.path().join(format!("path_{stem}")), format);
        plot::phase_path(&fig, &pts, &order, &spec, "a path").unwrap();
        let fig = Figure::new(dir.path().join(format!("hist_{stem}")), format);
        plot::histograms(&fig, &[("costs", &s)], "costs", "cost").unwrap();
        assert_eq!(fig.files().len(), format.extensions().len());
    }
    let mut names: Vec<String> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    let want = [
        "hist_both.png",
        "hist_both.svg",
        "hist_png.png",
        "hist_svg.svg",
        "path_both.png",
        "path_both.svg",
        "path_png.png",
        "path_svg.svg",
    ];
    assert_eq!(names, want);
    for name in &names {
        let bytes = std::fs::read(dir.path().join(name)).unwrap();
        if name.ends_with(".png") {
            assert_eq!(png_size(&bytes), (1600, 1120), "{name}");
            assert!(bytes.len() > 20_000, "{name}: {} bytes", bytes.len());
        } else {
            let text = String::from_utf8(bytes).unwrap();
            assert!(text.starts_with("<svg") && text.contains("<polyline"), "{name}");
        }
    }
}

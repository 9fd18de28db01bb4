//! `phasetsp reproduce --quick`: every file is written, the numbers are the library's, and the
//! paper-model rows of Table 1 fall in the published ranges.

use phasetsp::cost::{CostKind, CostSpec, Model};
use phasetsp::experiment::reproduce::{reproduce, Config};
use phasetsp::matrix::build::build;
use phasetsp::path::Objective;
use phasetsp::report::plot::Format;
use phasetsp::search::{run, Method, NnStarts, Options};
use phasetsp::space::{GridKind, Points};

#[test]
fn quick_reproduction_writes_everything_consistently() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = Config { out: dir.path().to_path_buf(), quick: true, seed: 1, progress: false, format: Format::Svg };
    let r = reproduce(&cfg).unwrap();
    // Files: the report and every listed figure, valid SVG with plotted series.
    assert!(dir.path().join("report.md").metadata().unwrap().len() > 2000);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap()).unwrap();
    assert!(r.figures.len() >= 40, "{}", r.figures.len());
    for kind in ["fig01", "fig02", "fig05", "fig06", "fig07", "fig08", "fig11", "fig13", "fig15"] {
        assert!(r.figures.iter().any(|f| f.starts_with(kind)), "no {kind}");
    }
    for f in &r.figures {
        let text = std::fs::read_to_string(dir.path().join(f)).unwrap();
        assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"), "{f}");
        assert!(text.len() > 5000, "{f} is only {} bytes", text.len());
        assert!(text.contains("<polyline") || text.contains("<rect") || text.contains("<circle"), "{f} has no series");
    }
    // The numbers in report.json are what the library computes for the same seed.
    let pts = Points::grid(6, 3, GridKind::Rect, 1, None).unwrap();
    let m = build(&pts, &CostSpec::new(Model::Paper, CostKind::Time, 2.0).unwrap(), None).unwrap();
    let opt = Options { seed: 1, runs: Some(10), nn_starts: NnStarts::Paper, bins: 80, ..Options::default() };
    let nn = run(&m, Objective::Path, Method::Nn, &opt).unwrap();
    let rows = json["table1"].as_array().unwrap();
    let row = |space: &str, model: &str, cost: &str, method: &str| {
        rows.iter()
            .find(|t| t["space"] == space && t["model"] == model && t["cost"] == cost && t["row"]["method"] == method)
            .unwrap_or_else(|| panic!("no row {space} {model} {cost} {method}"))["row"]
            .clone()
    };
    let nn_row = row("6D N=3 rect", "paper", "time", "nn");
    assert_eq!(nn_row["mean"].as_f64().unwrap(), nn.runs.as_ref().unwrap().mean);
    assert_eq!(nn_row["min"].as_f64().unwrap(), nn.cost);
    // Published ranges (paper-model.md).
    let t = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    let nt = row("6D N=3 rect", "paper", "time", "nn");
    assert!((1010.0..=1019.0).contains(&t(&nt, "min")), "{}", t(&nt, "min"));
    assert!((1012.0..=1022.0).contains(&t(&nt, "mean")), "{}", t(&nt, "mean"));
    let ne = row("6D N=3 rect", "paper", "energy", "nn");
    assert!((3390.0..=3420.0).contains(&t(&ne, "mean")), "{}", t(&ne, "mean"));
    assert!((3340.0..=3390.0).contains(&t(&ne, "min")), "{}", t(&ne, "min"));
    let st = row("6D N=3 rect", "paper", "time", "sample");
    assert!((t(&st, "mean") - 2245.4).abs() < 1.0 && (t(&st, "sd") - 16.6).abs() < 1.0);
    let se = row("6D N=3 rect", "paper", "energy", "sample");
    assert!((t(&se, "mean") - 9411.6).abs() < 6.0 && (t(&se, "sd") - 121.0).abs() < 8.0);
    assert!(t(&nt, "z").abs() > 45.0 && t(&ne, "z") < -45.0);
    // 2D N=3: the exhaustive optima of both models.
    let e = &json["experiments"][0]["results"];
    assert!((e["paper_time"]["optimum"].as_f64().unwrap() - 8.7690).abs() < 5e-5);
    assert!((e["exact_energy"]["optimum"].as_f64().unwrap() - 12.328866).abs() < 5e-7);
}

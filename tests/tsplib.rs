//! TSPLIB reading and writing: round trips on every shipped instance, malformed files, and
//! mutated files (property test: an error or a valid matrix, never a panic).

use phasetsp::io::tsplib;
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/atsp")
}

fn files() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> =
        std::fs::read_dir(data()).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "atsp")).collect();
    v.sort();
    v
}

#[test]
fn round_trip_every_instance() {
    let dir = tempfile::tempdir().unwrap();
    let optima = std::fs::read_to_string(data().join("optima.tsv")).unwrap();
    assert_eq!(files().len(), 13);
    for f in files() {
        let a = tsplib::read(&f).unwrap();
        let name = f.file_stem().unwrap().to_string_lossy().to_string();
        let dim: usize = optima.lines().find(|l| l.starts_with(&format!("{name}\t"))).unwrap().split('\t').nth(1).unwrap().parse().unwrap();
        assert_eq!(a.matrix.n(), dim, "{name}");
        let out = dir.path().join(format!("{name}.atsp"));
        tsplib::write(&a.matrix, &a.name, None, &out).unwrap();
        let b = tsplib::read(&out).unwrap();
        assert_eq!(a.matrix.data(), b.matrix.data(), "{name}");
        assert_eq!(a.matrix.meta.instance_id, b.matrix.meta.instance_id);
        let out2 = dir.path().join(format!("{name}2.atsp"));
        tsplib::write(&b.matrix, &b.name, None, &out2).unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&out2).unwrap());
    }
}

#[test]
fn float_matrices_round_trip_exactly() {
    use phasetsp::cost::*;
    use phasetsp::space::*;
    let p = Points::grid(2, 3, GridKind::Rect, 0, None).unwrap();
    let m = phasetsp::matrix::build::build(&p, &CostSpec::new(Model::Exact, CostKind::Energy, 2.0).unwrap(), None).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("e.atsp");
    tsplib::write(&m, "e", None, &f).unwrap();
    assert_eq!(tsplib::read(&f).unwrap().matrix.data(), m.data());
    tsplib::write(&m, "e", Some(1e6), &f).unwrap();
    let s = tsplib::read(&f).unwrap();
    assert!(s.matrix.data().iter().all(|v| v.fract() == 0.0));
    assert!((s.matrix.get(0, 1) - (m.get(0, 1) * 1e6).round()).abs() < 0.5);
    // A scale that makes the integers inexact is refused, and nothing is written (they used
    // to saturate at i64::MAX).
    let g = dir.path().join("g.atsp");
    let e = tsplib::write(&m, "e", Some(1e300), &g).unwrap_err().to_string();
    assert!(e.contains("scale") && e.contains("2^53"), "{e}");
    assert!(!g.exists());
}

const SMALL: &str = "NAME: t\nTYPE: ATSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n9999 1 2\n3 9999 4\n5 6 9999\nEOF\n";

fn parse(s: &str) -> Result<tsplib::Tsplib, String> {
    tsplib::parse(s, Path::new("t.atsp")).map_err(|e| e.to_string())
}

#[test]
fn malformed_files_are_rejected_with_a_reason() {
    assert!(parse(SMALL).is_ok());
    let cases = [
        (SMALL.replace("DIMENSION: 3", "DIMENSION: 4"), "needs 16"),
        (SMALL.replace("DIMENSION: 3", "DIMENSION: x"), "DIMENSION"),
        (SMALL.replace("DIMENSION: 3\n", ""), "missing DIMENSION"),
        (SMALL.replace("EDGE_WEIGHT_SECTION\n", ""), "EDGE_WEIGHT_SECTION"),
        (SMALL.replace("5 6", "5 abc"), "not a number"),
        (SMALL.replace("5 6", "5 nan"), "not finite"),
        (SMALL.replace("5 6", "5 inf"), "not finite"),
        (SMALL.replace("5 6 9999\nEOF\n", ""), "truncated"),
        (SMALL.replace("FULL_MATRIX", "UPPER_ROW"), "FULL_MATRIX"),
        (SMALL.replace("TYPE: ATSP", "TYPE: CVRP"), "TYPE"),
        (SMALL.replace("5 6 9999", "5 6 9999 7"), "more than"),
        (SMALL.replace("EDGE_WEIGHT_TYPE: EXPLICIT\n", ""), "missing EDGE_WEIGHT_TYPE"),
        (SMALL.replace("EXPLICIT", "EUC_2D"), "\"EUC_2D\" is not supported"),
        (SMALL.replace("EDGE_WEIGHT_FORMAT: FULL_MATRIX\n", ""), "missing EDGE_WEIGHT_FORMAT"),
        (
            "NAME: c\nTYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 3 4\nEOF\n".to_string(),
            "line 4: EDGE_WEIGHT_TYPE \"EUC_2D\" is not supported",
        ),
        (SMALL.replace("DIMENSION: 3\n", "DIMENSION: 3\nDIMENSION: 3\n"), "line 4: DIMENSION given twice"),
        // Finite weights whose sums overflow: a path's cost would be infinite.
        (SMALL.replace("1 2\n", "1e308 1e308\n"), "overflow"),
    ];
    for (text, want) in cases {
        let e = parse(&text).expect_err(want);
        assert!(e.contains(want), "{e:?} should mention {want:?}");
        // A line number is given only where one line is at fault.
        assert!(!e.contains("line 0"), "{e:?}");
    }
    assert!(parse(&SMALL.replace("5 6", "5 nan")).unwrap_err().starts_with("t.atsp: line 9: "));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn mutated_files_never_panic(cut in 0usize..200, pos in 0usize..200, byte in any::<u8>(), shift in 0usize..200) {
        let mut b = SMALL.as_bytes().to_vec();
        let p = pos % b.len();
        b[p] = byte;
        let c = cut.min(b.len());
        let keep = b.len() - c % (b.len() / 2);
        b.truncate(keep);
        let r = shift % b.len().max(1) / 10;
        b.rotate_left(r);
        let text = String::from_utf8_lossy(&b).to_string();
        if let Ok(t) = parse(&text) {
            prop_assert!(t.matrix.data().iter().all(|v| v.is_finite()));
        }
    }
}

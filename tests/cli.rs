//! The binary end to end: documented commands, JSON keys, and clear errors on bad input.

use std::process::Command;

fn phasetsp(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_phasetsp")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = phasetsp(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"))
}

#[test]
fn matrix_stats_json_has_the_documented_keys() {
    let v = json(&["matrix", "--dim", "2", "--n", "3", "--stats", "--json"]);
    for k in ["n", "mean", "min", "max", "asymmetric_pairs", "triangle_violations", "distinct_values", "instance_id"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["n"], 9);
    assert!((v["mean"].as_f64().unwrap() - 2.2093615).abs() < 1e-6);
}

#[test]
fn eval_matches_solve_and_rejects_non_permutations() {
    let s = json(&["solve", "--dim", "2", "--n", "3", "--method", "brute", "--json"]);
    let path: Vec<String> = s["path"].as_array().unwrap().iter().map(|x| x.to_string()).collect();
    let e = json(&["eval", "--dim", "2", "--n", "3", "--path", &path.join(","), "--json"]);
    assert!((e["cost"].as_f64().unwrap() - s["cost"].as_f64().unwrap()).abs() < 1e-12);
    // The arcs by cost add up to the path: 8 arcs, summing to its cost.
    let arcs = e["arc_counts"].as_array().expect("arc_counts");
    let count: u64 = arcs.iter().map(|a| a["count"].as_u64().unwrap()).sum();
    let total: f64 = arcs.iter().map(|a| a["cost"].as_f64().unwrap() * a["count"].as_u64().unwrap() as f64).sum();
    assert_eq!(count, 8);
    assert!((total - e["cost"].as_f64().unwrap()).abs() < 1e-9);
    assert!(arcs.windows(2).all(|w| w[0]["cost"].as_f64() < w[1]["cost"].as_f64()), "not ascending");
    for bad in ["0,1,2", "0,1,2,3,4,5,6,7,7", "0,1,2,3,4,5,6,7,9", "0,1,x"] {
        let (code, _, err) = phasetsp(&["eval", "--dim", "2", "--n", "3", "--path", bad]);
        assert_ne!(code, 0, "{bad}");
        assert!(err.contains("path") || err.contains("point"), "{bad}: {err}");
    }
}

/// A `solve --json` result feeds the next command as it is: `--start FILE` continues from its
/// path (and ends no worse), `eval --path FILE` gives its cost, and a path saved from another
/// instance is refused by name.
#[test]
fn solve_output_is_a_start_and_an_eval_path() {
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("first.json");
    let (code, out, err) = phasetsp(&["solve", "--dim", "4", "--n", "3", "--method", "nn", "--runs", "1", "--json"]);
    assert_eq!(code, 0, "{err}");
    std::fs::write(&first, &out).unwrap();
    let nn: serde_json::Value = serde_json::from_str(&out).unwrap();
    let f = first.to_str().unwrap();
    let e = json(&["eval", "--dim", "4", "--n", "3", "--path", f, "--json"]);
    assert_eq!(e["cost"], nn["cost"]);
    let improved = json(&["solve", "--dim", "4", "--n", "3", "--method", "oropt", "--start", f, "--json"]);
    assert!(improved["cost"].as_f64().unwrap() <= nn["cost"].as_f64().unwrap() + 1e-12);
    // A bare JSON array is a path too.
    let array = dir.path().join("array.json");
    std::fs::write(&array, serde_json::to_string(&nn["path"]).unwrap()).unwrap();
    assert_eq!(json(&["eval", "--dim", "4", "--n", "3", "--path", array.to_str().unwrap(), "--json"])["cost"], nn["cost"]);
    for args in [
        &["solve", "--dim", "4", "--n", "3", "--grid", "random", "--method", "oropt", "--start", f][..],
        &["eval", "--dim", "4", "--n", "3", "--grid", "random", "--path", f][..],
    ] {
        let (code, _, err) = phasetsp(args);
        assert_ne!(code, 0, "{args:?}");
        assert!(err.contains("from instance") && err.contains(nn["instance_id"].as_str().unwrap()), "{args:?}: {err}");
    }
}

#[test]
fn solve_json_has_the_documented_keys() {
    let v = json(&["solve", "--dim", "2", "--n", "3", "--method", "brute", "--json", "--bins", "20"]);
    for k in ["method", "n", "objective", "cost", "path", "optimal", "lower_bound", "seconds", "instance_id"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    for k in ["count", "mean", "sd", "min", "max", "histogram"] {
        assert!(v["distribution"].get(k).is_some(), "missing distribution.{k}");
    }
    assert_eq!(v["distribution"]["count"], 362880);
    let arcs: u64 = v["arc_counts"].as_array().expect("arc_counts").iter().map(|a| a["count"].as_u64().unwrap()).sum();
    assert_eq!(arcs, 8);
    let nn = json(&["solve", "--dim", "6", "--n", "3", "--method", "nn", "--runs", "5", "--json"]);
    for k in ["count", "mean", "sd", "min", "max"] {
        assert!(nn["runs"].get(k).is_some(), "missing runs.{k}");
    }
    assert!(nn["ties"].get("max").is_some() && nn["ties"].get("histogram").is_some());
    let ils = json(&["solve", "--dim", "2", "--n", "5", "--method", "ils", "--iterations", "50", "--target", "1e9", "--json"]);
    assert_eq!(ils["target_reached"], true);
    assert!(v.get("target_reached").is_none(), "target_reached only with --target");
    let b = json(&["bound", "--dim", "2", "--n", "3", "--json"]);
    for k in ["assignment", "lagrangian", "lagrangian_steps", "seconds"] {
        assert!(b.get(k).is_some(), "missing {k}");
    }
    assert!(b["lagrangian"].as_f64().unwrap() <= 8.711466 + 1e-6);
}

/// A step cap bounds the Lagrangian ascent and makes it repeatable; fewer steps give no
/// better a bound than more.
#[test]
fn bound_steps_cap_the_ascent() {
    let run = |steps: &str| json(&["bound", "--dim", "6", "--n", "3", "--steps", steps, "--json"]);
    let (a, b, more) = (run("20"), run("20"), run("60"));
    assert!(a["lagrangian_steps"].as_u64().unwrap() <= 20);
    assert_eq!(a["lagrangian"], b["lagrangian"]);
    assert!(a["lagrangian"].as_f64().unwrap() <= more["lagrangian"].as_f64().unwrap() + 1e-9);
    // A time limit that the assignment alone uses up: no ascent step, said in words (the
    // text printed -inf), null in JSON.
    let (code, out, err) = phasetsp(&["bound", "--dim", "6", "--n", "3", "--time-limit", "1e-9"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("lagrangian bound: none") && !out.contains("inf"), "{out}");
    let j = json(&["bound", "--dim", "6", "--n", "3", "--time-limit", "1e-9", "--json"]);
    assert!(j["lagrangian"].is_null() && j["lagrangian_steps"] == 0, "{j}");
}

#[test]
fn grid_and_matrix_files_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("g.csv");
    let bin = dir.path().join("m.bin");
    let (code, _, err) = phasetsp(&["grid", "--dim", "2", "--n", "4", "--grid", "random", "--seed", "5", "--out", csv.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let a = json(&["matrix", "--points", csv.to_str().unwrap(), "--out", bin.to_str().unwrap(), "--json"]);
    let b = json(&["matrix", "--matrix", bin.to_str().unwrap(), "--json"]);
    let c = json(&["matrix", "--dim", "2", "--n", "4", "--grid", "random", "--seed", "5", "--json"]);
    assert_eq!(a["mean"], b["mean"]);
    assert_eq!(a["instance_id"], b["instance_id"]);
    assert_eq!(a["instance_id"], c["instance_id"]);
    let d = json(&["matrix", "--dim", "2", "--n", "4", "--grid", "random", "--seed", "6", "--json"]);
    assert_ne!(a["instance_id"], d["instance_id"]);
    // No temporary files left beside the outputs.
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn bad_input_gets_a_clear_error_and_non_zero_exit() {
    let cases: &[(&[&str], &str)] = &[
        (&["matrix", "--dim", "3", "--n", "3"], "dim"),
        (&["matrix", "--dim", "2", "--n", "1"], "n"),
        (&["matrix", "--dim", "2", "--n", "3", "--amax", "0"], "amax"),
        (&["matrix", "--dim", "2", "--n", "3", "--amax", "-1"], "amax"),
        (&["matrix", "--dim", "2", "--n", "3", "--cost", "money"], "money"),
        (&["matrix", "--dim", "2", "--n", "3", "--model", "magic"], "magic"),
        (&["matrix", "--dim", "2", "--n", "3", "--bogus"], "bogus"),
        (&["matrix", "--dim", "6", "--n", "7"], "points"),
        (&["matrix", "--dim", "4", "--n", "12", "--max-memory", "100"], "needs"),
        (&["matrix", "--tsplib", "/nonexistent.atsp"], "nonexistent"),
        (&["matrix", "--matrix", "Cargo.toml"], "magic"),
        (&["solve", "--dim", "2", "--n", "4", "--method", "brute"], "safe limit"),
        (&["solve", "--dim", "2", "--n", "5", "--method", "dp", "--max-memory", "64"], "Held-Karp table"),
        // The 400-point matrix fits in 2 MiB; the four working copies of bnb and bound do not.
        (&["solve", "--dim", "2", "--n", "20", "--method", "bnb", "--max-memory", "2"], "branch and bound (4 copies"),
        (&["bound", "--dim", "2", "--n", "20", "--max-memory", "2"], "the bound computation (4 copies"),
        (&["solve", "--dim", "2", "--n", "3", "--method", "ils", "--time-limit", "-1"], "time-limit"),
        (&["solve", "--dim", "2", "--n", "3", "--method", "ils", "--target", "inf"], "target"),
        (&["solve", "--dim", "2", "--n", "3", "--method", "nn", "--target", "9"], "ils only"),
        (&["solve", "--dim", "2", "--n", "3", "--method", "nn", "--node-bound", "assignment"], "bnb and exact only"),
        (&["solve", "--dim", "2", "--n", "3", "--method", "bnb", "--node-bound", "lp"], "lp"),
        (&["bound", "--dim", "2", "--n", "3", "--time-limit", "-1"], "time-limit"),
        (&["bound", "--dim", "2", "--n", "3", "--steps", "many"], "steps"),
        (&["bound", "--dim", "2", "--n", "3", "--steps", "0"], "steps"),
        (&["solve", "--dim", "2", "--n", "3", "--method", "nn", "--seed", "-1"], "seed"),
        (&["matrix", "--dim", "2", "--n", "3", "--tsplib-out", "never.atsp", "--scale", "-1"], "scale"),
        (&["solve", "--dim", "2", "--n", "3", "--method", "nn", "--tie-tol", "-1"], "tie-tol"),
        (&["solve", "--dim", "2", "--n", "3", "--method", "ils", "--runs", "0"], "runs"),
        (&["solve", "--dim", "2", "--n", "3", "--method", "brute", "--bins", "0"], "bins"),
        (&["compare", "--dim", "2", "--n", "3", "--budget", "-1"], "budget"),
        (&["compare", "--dim", "2", "--n", "3", "--budget", "nan"], "budget"),
        (&["compare", "--dim", "2", "--n", "3", "--evaluations", "0"], "evaluations"),
        (&["compare", "--dim", "2", "--n", "3", "--methods", "nn,foo"], "foo"),
    ];
    for (args, want) in cases {
        let (code, _, err) = phasetsp(args);
        assert_ne!(code, 0, "{args:?} should fail");
        assert!(err.contains(want), "{args:?}: {err:?} should mention {want:?}");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        // Each cause once: the printed chain must not repeat a message it already holds.
        let parts: Vec<&str> = err.trim().split(": ").collect();
        assert!(parts.windows(2).all(|w| w[0] != w[1]) && err.matches("os error").count() <= 1, "{args:?}: {err:?} repeats itself");
    }
}

#[test]
fn threads_option_works_for_every_search_command() {
    let one =
        json(&["solve", "--dim", "6", "--n", "3", "--method", "ils", "--iterations", "50", "--runs", "2", "--threads", "1", "--json"]);
    let two =
        json(&["solve", "--dim", "6", "--n", "3", "--method", "ils", "--iterations", "50", "--runs", "2", "--threads", "2", "--json"]);
    assert_eq!(one["threads"], 1);
    assert_eq!(two["threads"], 2);
    assert_eq!(one["cost"], two["cost"]);
    assert_eq!(one["path"], two["path"]);
}

/// `compare` scores every method against sampling with the paper's statistics, each computed
/// from the row's own mean, min and max, in the order asked and with `sample` added first.
#[test]
fn compare_scores_methods_against_sampling() {
    let dir = tempfile::tempdir().unwrap();
    let md = dir.path().join("table.md");
    let v = json(&["compare", "--dim", "4", "--n", "3", "--budget", "0.3", "--methods", "nn,ils", "--out", md.to_str().unwrap(), "--json"]);
    assert_eq!(v["budget"], serde_json::json!({ "seconds": 0.3 }));
    let rows = v["rows"].as_array().expect("rows");
    let names: Vec<&str> = rows.iter().map(|r| r["method"].as_str().unwrap()).collect();
    assert_eq!(names, ["sample", "nn", "ils"]);
    let g = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap_or_else(|| panic!("{k}: {r}"));
    let s = &rows[0];
    assert!(s["z"].is_null() && g(s, "sd") > 0.0 && s["count"].as_u64().unwrap() > 1000);
    for r in &rows[1..] {
        let z = g(r, "z");
        assert!((z - (g(r, "mean") - g(s, "mean")) / g(s, "sd")).abs() < 1e-9, "{r}");
        assert!((g(r, "z_min") - (g(r, "min") - g(s, "min")) / g(s, "sd")).abs() < 1e-9, "{r}");
        assert!((g(r, "z_max") - (g(r, "max") - g(s, "min")) / g(s, "sd")).abs() < 1e-9, "{r}");
        assert!(g(r, "min") <= g(r, "mean") && g(r, "mean") <= g(r, "max"));
        assert!(0.0 <= g(r, "p_c") && g(r, "p_c") <= g(r, "p_ln") && g(r, "p_ln") <= 1.0, "{r}");
    }
    let (nn, ils) = (&rows[1], &rows[2]);
    assert!(g(ils, "min") <= g(nn, "min") && g(nn, "min") < g(s, "min"));
    assert!(g(ils, "z") < g(nn, "z") && g(nn, "z") < -3.0);
    assert!(g(ils, "p_c") <= g(nn, "p_c"));
    let table = std::fs::read_to_string(&md).unwrap();
    assert!(table.contains("| method | count | mean | min |"), "{table}");
    for m in names {
        assert!(table.lines().any(|l| l.starts_with(&format!("| {m} |"))), "{m}: {table}");
    }
}

/// Under an evaluation budget the table is the same on any number of threads (the seconds
/// aside), and sampling draws the budget's worth of paths.
#[test]
fn compare_by_evaluations_does_not_depend_on_threads() {
    let run = |threads: &str| {
        let mut v = json(&[
            "compare",
            "--dim",
            "4",
            "--n",
            "3",
            "--evaluations",
            "810000",
            "--methods",
            "nn,2opt,ils",
            "--threads",
            threads,
            "--json",
        ]);
        for r in v["rows"].as_array_mut().unwrap() {
            r.as_object_mut().unwrap().remove("seconds");
        }
        v
    };
    let (one, two) = (run("1"), run("2"));
    assert_eq!(one["budget"], serde_json::json!({ "evaluations": 810000 }));
    assert_eq!(one["rows"][0]["method"], "sample");
    assert_eq!(one["rows"][0]["count"], 10000);
    assert_eq!(one, two);
}

/// `--version` names the commit the binary was built from, wherever it runs: from a
/// directory outside any repository too (git asked at run time would know nothing there, or
/// name another repository's commit).
#[test]
fn version_names_the_build_commit() {
    let root = env!("CARGO_MANIFEST_DIR");
    let head = Command::new("git").args(["rev-parse", "--short=12", "HEAD"]).current_dir(root).output().ok();
    let head = head.filter(|o| o.status.success()).map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    let elsewhere = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_phasetsp")).arg("--version").current_dir(elsewhere.path()).output().unwrap();
    let version = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    let want = head.unwrap_or_else(|| "unknown".into());
    assert!(version.contains(&format!("(commit {want})")), "{version}");
}

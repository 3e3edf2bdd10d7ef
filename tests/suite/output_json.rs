//! JSON output: pretty, parseable back to the same value, parent directories created, errors
//! naming the file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use muav::error::Error;
use muav::output::write_json;
use serde::{Deserialize, Serialize};

fn out_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("output_json")
        .join(name)
}

#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Summary {
    scenario: String,
    t_end: f64,
    contact_onset_s: Option<f64>,
    exponents: Vec<f64>,
}

#[test]
fn writes_pretty_json_that_reads_back() {
    let summary = Summary {
        scenario: "force-tracking".into(),
        t_end: 20.0,
        contact_onset_s: None,
        exponents: vec![0.9056, 1.0 / 3.0, -14.5723],
    };
    let path = out_path("deep/er/summary.json");
    write_json(&path, &summary).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("{\n  \"scenario\""), "{text}");
    assert!(text.ends_with("}\n"));
    assert!(text.contains("\"contact_onset_s\": null"));
    let back: Summary = serde_json::from_str(&text).unwrap();
    assert_eq!(back, summary);
    assert_eq!(back.exponents[1].to_bits(), (1.0f64 / 3.0).to_bits());
}

#[test]
fn errors_name_the_file() {
    let dir = out_path("is_a_dir.json");
    std::fs::create_dir_all(&dir).unwrap();
    let e = write_json(&dir, &1).unwrap_err();
    assert!(
        matches!(e, Error::Io { ref path, .. } if path.ends_with("is_a_dir.json")),
        "{e}"
    );
    // Map keys that are not strings cannot be encoded.
    let bad: BTreeMap<Vec<u8>, i32> = BTreeMap::from([(vec![1], 2)]);
    let path = out_path("bad.json");
    let e = write_json(&path, &bad).unwrap_err();
    assert!(
        matches!(&e, Error::Input { .. } if e.to_string().contains("bad.json")),
        "{e}"
    );
    assert!(!path.exists());
}

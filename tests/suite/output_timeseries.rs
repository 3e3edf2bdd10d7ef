//! The streaming CSV writer: exact round trip, partial output surviving failures, and
//! refusal of non-finite values.

use std::path::{Path, PathBuf};

use muav::error::Error;
use muav::output::TimeSeriesWriter;

fn out_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("output_timeseries")
        .join(name)
}

/// Reads a CSV file back with the csv crate: header and rows of f64.
fn read_back(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| {
            r.unwrap()
                .iter()
                .map(|f| f.parse::<f64>().unwrap())
                .collect()
        })
        .collect();
    (header, rows)
}

/// Deterministic finite f64 values spread over the whole range of bit patterns
/// (subnormals, huge and tiny magnitudes, both signs), from a 64-bit LCG.
fn tricky_values(n: usize) -> Vec<f64> {
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut out = vec![
        0.0,
        -0.0,
        1.0,
        0.1,
        1.0 / 3.0,
        5e-324,
        f64::MAX,
        f64::MIN_POSITIVE,
        1e16,
        9.999_999_999_999_998e15,
        1e-5,
    ];
    while out.len() < n {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let v = f64::from_bits(state);
        if v.is_finite() {
            out.push(v);
        }
    }
    out
}

#[test]
fn values_round_trip_bitwise() {
    let path = out_path("nested/dirs/round_trip.csv");
    let columns = ["t", "a", "b", "c"];
    let values = tricky_values(4000);
    let rows: Vec<Vec<f64>> = values.chunks_exact(4).map(<[f64]>::to_vec).collect();
    let mut writer = TimeSeriesWriter::create(&path, &columns).unwrap();
    for row in &rows {
        writer.push(row).unwrap();
    }
    assert_eq!(writer.rows(), rows.len());
    writer.finish().unwrap();
    let (header, back) = read_back(&path);
    assert_eq!(header, columns);
    assert_eq!(back.len(), rows.len());
    for (r, (written, read)) in rows.iter().zip(&back).enumerate() {
        for (k, (w, b)) in written.iter().zip(read).enumerate() {
            assert_eq!(
                w.to_bits(),
                b.to_bits(),
                "row {r} column {k}: {w} read back as {b}"
            );
        }
    }
}

/// A run that fails after `rows` rows, returning its error with `?` like a simulation.
fn failing_run(path: &Path, rows: usize) -> muav::error::Result<()> {
    let mut writer = TimeSeriesWriter::create(path, &["t", "x"])?.with_flush_rows(10_000);
    for i in 0..rows {
        writer.push(&[i as f64 * 0.01, (i as f64).sqrt()])?;
    }
    Err(Error::diverged("state blew up"))
}

#[test]
fn rows_survive_a_failing_run() {
    let path = out_path("failing.csv");
    assert!(failing_run(&path, 37).is_err());
    let (_, rows) = read_back(&path);
    assert_eq!(rows.len(), 37);
    assert_eq!(rows[36], vec![0.36, 36f64.sqrt()]);
}

#[test]
fn rows_survive_a_panic() {
    let path = out_path("panicking.csv");
    let outcome = std::panic::catch_unwind(|| {
        let mut writer = TimeSeriesWriter::create(&path, &["t", "x"])
            .unwrap()
            .with_flush_rows(10_000);
        for i in 0..12 {
            writer.push(&[f64::from(i), 2.0]).unwrap();
        }
        panic!("solver bug");
    });
    assert!(outcome.is_err());
    assert_eq!(read_back(&path).1.len(), 12);
}

#[test]
fn regular_flushes_keep_rows_even_without_drop() {
    // `forget` stands for a process killed mid-run: only what was flushed is on disk.
    let path = out_path("forgotten.csv");
    let mut writer = TimeSeriesWriter::create(&path, &["t", "x"])
        .unwrap()
        .with_flush_rows(25);
    for i in 0..110 {
        writer.push(&[f64::from(i), 0.5]).unwrap();
    }
    std::mem::forget(writer);
    let (header, rows) = read_back(&path);
    assert_eq!(header, ["t", "x"]);
    // 4 full flushes of 25 rows; the last 10 rows may still be buffered.
    assert!(
        rows.len() >= 100 && rows.len() <= 110,
        "{} rows",
        rows.len()
    );
    assert_eq!(rows[99], vec![99.0, 0.5]);
}

#[test]
fn non_finite_values_are_refused_naming_column_and_time() {
    let path = out_path("nan.csv");
    let mut writer = TimeSeriesWriter::create(&path, &["t", "theta", "z"])
        .unwrap()
        .with_flush_rows(10_000);
    writer.push(&[0.0, 0.1, 1.0]).unwrap();
    writer.push(&[0.25, 0.2, 1.0]).unwrap();
    let e = writer.push(&[0.5, f64::NAN, 1.0]).unwrap_err();
    let message = e.to_string();
    assert!(matches!(e, Error::Diverged { .. }), "{e:?}");
    assert!(
        message.contains("'theta'")
            && message.contains("not-a-number")
            && message.contains("t = 0.5"),
        "{message}"
    );
    assert!(message.contains("nan.csv"), "{message}");
    // The refusal flushed the earlier rows, and nothing of the bad row was written.
    assert_eq!(
        read_back(&path).1,
        vec![vec![0.0, 0.1, 1.0], vec![0.25, 0.2, 1.0]]
    );
    let e = writer
        .push(&[0.75, 0.3, f64::NEG_INFINITY])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'z'") && e.contains("-inf") && e.contains("t = 0.75"),
        "{e}"
    );
    // The writer stays usable.
    writer.push(&[1.0, 0.4, 1.0]).unwrap();
    writer.finish().unwrap();
    assert_eq!(read_back(&path).1.len(), 3);
}

#[test]
fn bad_shapes_and_paths_are_errors() {
    let path = out_path("shape.csv");
    let mut writer = TimeSeriesWriter::create(&path, &["t", "x"]).unwrap();
    let e = writer.push(&[1.0]).unwrap_err().to_string();
    assert!(
        e.contains("shape.csv") && e.contains("1 values for 2 columns"),
        "{e}"
    );
    let none: [&str; 0] = [];
    assert!(TimeSeriesWriter::create(out_path("none.csv"), &none).is_err());
    let e = TimeSeriesWriter::create(out_path("dup.csv"), &["t", "x", "x"])
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("'x' appears twice"), "{e}");
    // Owned names work as well as string slices.
    let owned = vec!["t".to_string(), "y".to_string()];
    assert!(TimeSeriesWriter::create(out_path("owned.csv"), &owned).is_ok());
    // A directory where the file should be.
    let dir = out_path("a_directory.csv");
    std::fs::create_dir_all(&dir).unwrap();
    let e = TimeSeriesWriter::create(&dir, &["t"]).err().unwrap();
    assert!(
        matches!(e, Error::Io { ref path, .. } if path.ends_with("a_directory.csv")),
        "{e}"
    );
}

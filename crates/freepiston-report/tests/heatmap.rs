//! Heat maps with contours: files written, bad input refused, no panics at the edges.

use std::path::PathBuf;

use freepiston_report::{write_heatmap, Contours, HeatMap, ReportError};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fp-heatmap-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

fn sample() -> HeatMap {
    let x = linspace(1.0, 7.0, 13);
    let y = linspace(300.0, 1000.0, 8);
    let z: Vec<f64> = y
        .iter()
        .flat_map(|&y| {
            x.iter()
                .map(move |&x| 0.2 * (1.0 - (-x / 2.0).exp()) - 1e-4 * y)
        })
        .collect();
    HeatMap::new(
        "eta_sys over P_e0 and P_s",
        "P_e0 [MPa]",
        "P_s [kPa]",
        "eta_sys [-]",
        x,
        y,
        z,
    )
    .with_marker(3.548, 653.0, "design")
}

#[test]
fn heat_map_writes_png_and_svg_with_contours() {
    let d = temp_dir("basic");
    let mut hm = sample();
    hm.z[5] = f64::NAN; // a failed case
    let files = write_heatmap(&hm, &d.join("map")).unwrap();
    assert_eq!(files, vec![d.join("map.png"), d.join("map.svg")]);
    let png = std::fs::read(&files[0]).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(&files[1]).unwrap();
    assert!(svg.contains("eta_sys over P_e0 and P_s") && svg.contains("design"));
    assert!(
        svg.contains("<polyline") || svg.contains("<line"),
        "contours drawn"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn unsorted_log_axes_single_rows_and_constant_values() {
    let d = temp_dir("edges");
    // unsorted y, log x
    let mut hm = HeatMap::new(
        "",
        "x",
        "y",
        "z",
        vec![1.0, 10.0, 100.0],
        vec![2.0, 1.0],
        vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
    );
    hm.log_x = true;
    write_heatmap(&hm, &d.join("log")).unwrap();
    // one row, constant z, explicit levels
    let hm = HeatMap::new(
        "one row",
        "x",
        "y",
        "z",
        vec![1.0, 2.0],
        vec![5.0],
        vec![3.0, 3.0],
    )
    .with_contours(Contours::Levels(vec![3.0]));
    write_heatmap(&hm, &d.join("row")).unwrap();
    // a single cell, tiny image
    let mut hm = HeatMap::new("", "", "", "", vec![0.0], vec![0.0], vec![1.0]);
    hm.width = 10;
    hm.height = 10;
    write_heatmap(&hm, &d.join("tiny")).unwrap();
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_heat_maps_are_errors() {
    let d = temp_dir("bad");
    let hm = HeatMap::new("", "", "", "", vec![1.0, 2.0], vec![1.0], vec![1.0]);
    assert!(matches!(
        write_heatmap(&hm, &d.join("a")),
        Err(ReportError::LengthMismatch { .. })
    ));
    let hm = HeatMap::new("", "", "", "", vec![1.0], vec![1.0], vec![f64::NAN]);
    assert!(matches!(
        write_heatmap(&hm, &d.join("b")),
        Err(ReportError::EmptyData { .. })
    ));
    let hm = HeatMap::new("", "", "", "", vec![1.0, 1.0], vec![1.0], vec![1.0, 2.0]);
    let e = write_heatmap(&hm, &d.join("c")).unwrap_err().to_string();
    assert!(e.contains("repeat"), "{e}");
    let mut hm = HeatMap::new("", "", "", "", vec![0.0, 1.0], vec![1.0], vec![1.0, 2.0]);
    hm.log_x = true;
    assert!(write_heatmap(&hm, &d.join("d")).is_err());
    assert!(!d.join("a.png").exists() && !d.join("d.png").exists());
    std::fs::remove_dir_all(&d).ok();
}

/// Writes the sample map for a look: `FP_HEATMAP_OUT=/tmp/x cargo test -p freepiston-report`.
#[test]
fn sample_for_a_look() {
    if let Ok(out) = std::env::var("FP_HEATMAP_OUT") {
        let mut hm = sample();
        hm.z[5] = f64::NAN;
        write_heatmap(&hm, &PathBuf::from(out).join("sample")).unwrap();
    }
}

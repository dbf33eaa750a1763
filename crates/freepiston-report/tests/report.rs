//! Integration tests: figures and CSV files written to a temporary folder.

use std::path::PathBuf;

use freepiston_report::{
    write_csv_rows, write_figure, Figure, Panel, ReportError, Series, SeriesStyle, Table,
};

/// A fresh folder under the system temp dir, unique per test and process,
/// removed again when the test ends unless `FREEPISTON_REPORT_KEEP_TEST_OUTPUT`
/// is set (to look at the images).
struct TempDir(PathBuf);

impl TempDir {
    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if std::env::var_os("FREEPISTON_REPORT_KEEP_TEST_OUTPUT").is_none() {
            let _ = std::fs::remove_dir_all(&self.0);
        } else {
            eprintln!("test output kept in {}", self.0.display());
        }
    }
}

fn temp_dir(name: &str) -> TempDir {
    let dir = std::env::temp_dir().join(format!(
        "freepiston-report-test-{}-{}",
        std::process::id(),
        name
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    TempDir(dir)
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// A p–V loop and a piston trajectory, like the CLI will draw.
fn sample_figure() -> Figure {
    let t = linspace(0.0, 0.02, 400);
    let w = 2.0 * std::f64::consts::PI * 100.0;
    let x1: Vec<f64> = t.iter().map(|t| 0.03 * (w * t).sin()).collect();
    let x2: Vec<f64> = t.iter().map(|t| -0.028 * (w * t + 0.3).sin()).collect();
    let v: Vec<f64> = x1.iter().map(|x| 40.0 + 500.0 * (0.035 - x)).collect();
    let p: Vec<f64> = v.iter().map(|v| 1.2e6 * (40.0 / v).powf(1.35)).collect();
    let ms: Vec<f64> = t.iter().map(|t| t * 1e3).collect();
    let mut fig = Figure::new("Free-piston compressor, operating point A");
    fig.columns = 2;
    fig.panels.push(
        Panel::new("Piston position", "time [ms]", "position [m]")
            .with_series(Series::new("piston 1", ms.clone(), x1))
            .with_series(Series::dashed("piston 2", ms, x2)),
    );
    fig.panels.push(
        Panel::new("Indicator diagram", "volume [cm³]", "pressure [Pa]")
            .with_series(Series::new("cylinder", v.clone(), p.clone()))
            .with_series(Series::points(
                "measured",
                v.iter().step_by(25).copied().collect(),
                p.iter().step_by(25).map(|p| p * 1.03).collect(),
            ))
            .with_hline(101_325.0, "atmospheric pressure"),
    );
    fig
}

fn assert_written(paths: &[PathBuf], title: &str) {
    assert_eq!(paths.len(), 2);
    assert_eq!(paths[0].extension().unwrap(), "png");
    assert_eq!(paths[1].extension().unwrap(), "svg");
    let png = std::fs::read(&paths[0]).unwrap();
    assert!(png.len() > 10_000, "PNG only {} bytes", png.len());
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    assert!(svg.contains("<svg"));
    assert!(svg.contains("<text"));
    assert!(svg.contains(title), "title missing from SVG");
    assert!(!svg.contains("NaN"), "NaN in SVG");
}

#[test]
fn two_panel_figure_writes_png_and_svg() {
    let dir = temp_dir("two-panel");
    let fig = sample_figure();
    let paths = write_figure(&fig, &dir.join("operating_point")).unwrap();
    assert_written(&paths, &fig.title);
    assert_eq!(paths[0], dir.join("operating_point.png"));
    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    for text in [
        "Piston position",
        "time [ms]",
        "volume [cm³]",
        "atmospheric pressure",
        "piston 2",
    ] {
        assert!(svg.contains(text), "{text:?} missing from SVG");
    }
    // the text names the font its layout was measured with, then the generic family
    assert!(svg.contains("font-family=\"DejaVu Sans, sans-serif\""));
    assert!(!svg.contains("font-family=\"sans-serif\""));
    // PNG dimensions from the IHDR chunk.
    let png = std::fs::read(&paths[0]).unwrap();
    let w = u32::from_be_bytes(png[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(png[20..24].try_into().unwrap());
    assert_eq!((w, h), (1600, 1000));
}

#[test]
fn stacked_figure_with_nans_constant_series_and_log_axis() {
    let dir = temp_dir("nan");
    let x = linspace(0.0, 1.0, 50);
    let mut noisy: Vec<f64> = x.iter().map(|x| (6.0 * x).sin()).collect();
    noisy[3] = f64::NAN;
    noisy[20] = f64::INFINITY;
    noisy[21] = f64::NEG_INFINITY;
    let mut fig = Figure::new("Degenerate data");
    fig.panels.push(
        Panel::new("Gaps in the data", "x [-]", "y [-]")
            .with_series(Series::new("sin with gaps", x.clone(), noisy))
            .with_series(Series::new("all NaN", x.clone(), vec![f64::NAN; 50]))
            .with_hline(f64::NAN, "invalid reference line"),
    );
    fig.panels.push(
        Panel::new("Constant", "time [s]", "temperature [K]").with_series(Series::new(
            "",
            x.clone(),
            vec![300.0; 50],
        )),
    );
    let mut log = Panel::new("Residual", "iteration [-]", "residual [-]").with_series(
        Series::new(
            "",
            x.iter().map(|x| x * 100.0).collect(),
            x.iter().map(|x| 10f64.powf(-8.0 * x)).collect(),
        )
        .with_style(SeriesStyle::Points),
    );
    log.log_y = true;
    fig.panels.push(log);
    fig.panels.push(
        Panel::new("Single point", "x [-]", "y [-]").with_series(Series::new(
            "",
            vec![2.0],
            vec![1e-6],
        )),
    );
    let paths = write_figure(&fig, &dir.join("degenerate.png")).unwrap();
    assert_written(&paths, "Degenerate data");
    assert_eq!(paths[0], dir.join("degenerate.png"));
    assert_eq!(paths[1], dir.join("degenerate.svg"));
}

#[test]
fn panel_without_data_is_drawn_empty_if_another_has_data() {
    let dir = temp_dir("partial");
    let mut fig = sample_figure();
    fig.panels.push(Panel::new("Nothing yet", "x [-]", "y [-]"));
    fig.width = 1200;
    fig.height = 900;
    let paths = write_figure(&fig, &dir.join("partial")).unwrap();
    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    assert!(svg.contains("no finite data"));
}

#[test]
fn empty_data_is_an_error_and_writes_nothing() {
    let dir = temp_dir("empty");
    let stem = dir.join("empty");
    let fig = Figure::new("Empty");
    assert!(matches!(
        write_figure(&fig, &stem),
        Err(ReportError::EmptyData { .. })
    ));
    let mut fig = Figure::new("Only NaN");
    fig.panels.push(
        Panel::new("a", "x", "y")
            .with_series(Series::new("nan", vec![f64::NAN, 1.0], vec![1.0, f64::NAN]))
            .with_series(Series::new("none", vec![], vec![])),
    );
    fig.panels.push(Panel::new("b", "x", "y"));
    let err = write_figure(&fig, &stem).unwrap_err();
    assert!(matches!(err, ReportError::EmptyData { .. }), "{err}");
    assert!(err.to_string().contains("Only NaN"));
    assert!(!dir.join("empty.png").exists());
    assert!(!dir.join("empty.svg").exists());
}

#[test]
fn series_length_mismatch_is_an_error() {
    let dir = temp_dir("series-mismatch");
    let fig = Figure::new("Bad").with_panel(Panel::new("p", "x", "y").with_series(Series::new(
        "s",
        vec![1.0, 2.0, 3.0],
        vec![1.0, 2.0],
    )));
    match write_figure(&fig, &dir.join("bad")) {
        Err(ReportError::LengthMismatch {
            expected, found, ..
        }) => assert_eq!((expected, found), (3, 2)),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn csv_round_trip() {
    let dir = temp_dir("csv");
    let path = dir.join("sub").join("trajectory.csv");
    let time = vec![0.0, 1e-4, 2e-4, 0.1 + 0.2];
    let pressure = vec![101_325.0, f64::NAN, 1.0 / 3.0, 6.02214076e23];
    let tiny = vec![1e-300, -0.0, f64::INFINITY, 5e-324];
    let mut t = Table::new();
    t.push("time [s]", time.clone())
        .unwrap()
        .push("pressure [Pa]", pressure.clone())
        .unwrap()
        .push("odd, \"quoted\" [-]", tiny.clone())
        .unwrap();
    assert_eq!(t.len(), 4);
    assert_eq!(t.column("time [s]"), Some(&time[..]));
    t.write_csv(&path).unwrap();

    let mut r = csv::Reader::from_path(&path).unwrap();
    let headers: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        headers,
        ["time [s]", "pressure [Pa]", "odd, \"quoted\" [-]"]
    );
    let mut cols = vec![Vec::new(); 3];
    for rec in r.records() {
        let rec = rec.unwrap();
        assert_eq!(rec.len(), 3);
        for (c, field) in rec.iter().enumerate() {
            cols[c].push(if field.is_empty() {
                f64::NAN
            } else {
                field.parse::<f64>().unwrap()
            });
        }
    }
    for (read, written) in cols.iter().zip([&time, &pressure, &tiny]) {
        assert_eq!(read.len(), written.len());
        for (a, b) in read.iter().zip(written.iter()) {
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "{a} != {b}"
            );
        }
    }
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(!text.contains("NaN"));
    assert_eq!(text.lines().nth(2).unwrap(), "0.0001,,-0");
}

#[test]
fn table_length_mismatch() {
    let mut t = Table::new();
    t.push("a [m]", vec![1.0, 2.0]).unwrap();
    let err = t.push("b [m]", vec![1.0]).unwrap_err();
    match err {
        ReportError::LengthMismatch {
            ref column,
            expected,
            found,
        } => {
            assert_eq!(column, "b [m]");
            assert_eq!((expected, found), (2, 1));
        }
        ref other => panic!("unexpected {other:?}"),
    }
    assert!(err.to_string().contains("b [m]"));
    assert_eq!(t.columns.len(), 1, "failed push must not add the column");

    // A mismatch made by editing the public field is caught on writing.
    t.columns.push(("c [m]".into(), vec![]));
    let dir = temp_dir("table-mismatch");
    assert!(matches!(
        t.write_csv(&dir.join("t.csv")),
        Err(ReportError::LengthMismatch { .. })
    ));
    assert!(matches!(
        Table::new().write_csv(&dir.join("e.csv")),
        Err(ReportError::EmptyData { .. })
    ));
}

#[test]
fn csv_rows_with_text_cells() {
    let dir = temp_dir("rows");
    let path = dir.join("summary.csv");
    let headers = vec!["case".to_string(), "efficiency [-]".to_string()];
    let rows = vec![
        vec![
            "baseline".to_string(),
            freepiston_report::format_csv_f64(0.42),
        ],
        vec![
            "with, comma".to_string(),
            freepiston_report::format_csv_f64(f64::NAN),
        ],
    ];
    write_csv_rows(&path, &headers, &rows).unwrap();
    let mut r = csv::Reader::from_path(&path).unwrap();
    let recs: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    assert_eq!(&recs[0][0], "baseline");
    assert_eq!(&recs[0][1], "0.42");
    assert_eq!(&recs[1][0], "with, comma");
    assert_eq!(&recs[1][1], "");

    let bad = vec![vec!["only one".to_string()]];
    match write_csv_rows(&path, &headers, &bad) {
        Err(ReportError::LengthMismatch {
            column,
            expected,
            found,
        }) => assert_eq!((column.as_str(), expected, found), ("row 1", 2, 1)),
        other => panic!("unexpected {other:?}"),
    }
}

/// A closed p–V loop (the line overlaps itself where compression and
/// expansion nearly coincide) on log–log axes, with many points.
#[test]
fn closed_loop_on_log_axes_with_many_points() {
    let dir = temp_dir("loop");
    let n = 50_000;
    let phase = linspace(0.0, 2.0 * std::f64::consts::PI, n);
    let v: Vec<f64> = phase.iter().map(|a| 50.0 + 12.0 * a.cos()).collect();
    let p: Vec<f64> = phase
        .iter()
        .zip(&v)
        .map(|(a, v)| 2.0e5 * (62.0 / v).powf(1.3) * (1.0 + 0.08 * a.sin()))
        .collect();
    let mut panel = Panel::new(
        "Indicator diagram (log–log)",
        "volume [cm³]",
        "pressure [Pa]",
    )
    .with_series(Series::new("cycle", v, p))
    .with_hline(101_325.0, "p_atm");
    panel.log_x = true;
    panel.log_y = true;
    let fig = Figure {
        title: "Closed loop".into(),
        panels: vec![panel],
        columns: 1,
        width: 1600,
        height: 1000,
    };
    let paths = write_figure(&fig, &dir.join("loop")).unwrap();
    assert_written(&paths, "Closed loop");
}

/// Tiny images, many panels, extreme magnitudes: no panic, files written.
#[test]
fn extreme_sizes_and_values_do_not_panic() {
    let dir = temp_dir("extreme");
    let x = linspace(0.0, 1.0, 20);
    let mut log_panel = Panel::new("log", "x", "y").with_series(Series::new(
        "",
        vec![1e-300, 1e300],
        vec![5e-324, f64::MAX],
    ));
    log_panel.log_x = true;
    log_panel.log_y = true;
    let panels = vec![
        Panel::new("huge", "x", "y").with_series(Series::new(
            "",
            x.clone(),
            x.iter().map(|v| (v - 0.5) * 1.7e308).collect(),
        )),
        Panel::new("tiny", "x", "y").with_series(Series::new(
            "",
            x.clone(),
            x.iter().map(|v| v * 1e-310).collect(),
        )),
        Panel::new("offset", "x", "y").with_series(Series::new(
            "",
            x.clone(),
            x.iter().map(|v| 101_325.0 + v * 1e-3).collect(),
        )),
        log_panel,
        Panel::new("", "", "").with_series(Series::points("", vec![f64::MAX], vec![-f64::MAX])),
    ];
    for (w, h, cols) in [(1, 1, 3), (320, 240, 2), (1600, 1000, 9), (3000, 400, 0)] {
        let fig = Figure {
            title: "Extremes".into(),
            panels: panels.clone(),
            columns: cols,
            width: w,
            height: h,
        };
        let paths = write_figure(&fig, &dir.join(&format!("extreme-{w}x{h}"))).unwrap();
        assert!(std::fs::metadata(&paths[0]).unwrap().len() > 1000);
        let svg = std::fs::read_to_string(&paths[1]).unwrap();
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
    }
}

#[test]
fn unwritable_destination_is_an_io_error() {
    let dir = temp_dir("io");
    let file = dir.join("not-a-folder");
    std::fs::write(&file, b"x").unwrap();
    let err = write_figure(&sample_figure(), &file.join("fig")).unwrap_err();
    assert!(matches!(err, ReportError::Io { .. }), "{err:?}");
    let mut t = Table::new();
    t.push("a [-]", vec![1.0]).unwrap();
    let err = t.write_csv(&file.join("t.csv")).unwrap_err();
    assert!(matches!(err, ReportError::Io { .. }), "{err:?}");
    fn assert_send_sync<T: Send + Sync + std::error::Error + 'static>(_: &T) {}
    assert_send_sync(&err);
}

//! Plots written to disk: valid PNG files of the requested size (checked by decoding them with
//! the small decoder below), not blank, and robust to degenerate data.

use std::path::{Path, PathBuf};

use muav::output::{Heatmap, Line, LineStyle, Panel, plot_heatmap, plot_panels};

fn out_dir(test: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("output_plots")
        .join(test)
}

fn time_grid(n: usize, dt: f64) -> Vec<f64> {
    (0..n).map(|i| i as f64 * dt).collect()
}

/// A figure like `muav simulate` draws: responses against references in four panels.
fn response_panels() -> Vec<Panel> {
    let t = time_grid(400, 0.05);
    let theta: Vec<f64> = t
        .iter()
        .map(|&t| 0.08 * (-0.5 * t).exp() * (3.0 * t).sin())
        .collect();
    let x: Vec<f64> = t
        .iter()
        .map(|&t| 1.0 + 0.02 * (-t).exp() * t.sin())
        .collect();
    let force: Vec<f64> = t
        .iter()
        .map(|&t| {
            if t < 1.2 {
                0.0
            } else {
                0.862 * (1.0 - (-(t - 1.2)).exp())
            }
        })
        .collect();
    let a: Vec<f64> = t
        .iter()
        .map(|&t| 0.5 * (std::f64::consts::PI * t).sin())
        .collect();
    vec![
        Panel::new("Pitch", "t [s]", "θ [rad]")
            .with_line(Line::new("θ", t.clone(), theta))
            .with_line(Line::new("θ_ref", t.clone(), vec![0.0; t.len()]).styled(LineStyle::Dashed)),
        Panel::new("Position", "t [s]", "x [m]")
            .with_line(Line::new("x", t.clone(), x))
            .with_line(Line::new("x_ref", t.clone(), vec![1.0; t.len()]).styled(LineStyle::Dashed)),
        Panel::new("Contact force", "t [s]", "f [N]")
            .with_line(Line::new("f", t.clone(), force))
            .with_line(Line::new("F_d", t.clone(), vec![0.862; t.len()]).styled(LineStyle::Dotted)),
        Panel::new("Joint angle", "t [s]", "a [rad]")
            .with_line(Line::new("a", t.clone(), a.clone()))
            .with_line(
                Line::new("a_ref", t.clone(), a.iter().map(|v| 1.1 * v).collect())
                    .styled(LineStyle::Dashed),
            ),
    ]
}

#[test]
fn figure_is_a_png_of_the_requested_size_and_not_blank() {
    let path = out_dir("figure").join("responses.png");
    plot_panels(
        &path,
        "trajectory-tracking",
        &response_panels(),
        2,
        (1200, 800),
    )
    .unwrap();
    let image = raster::decode(&std::fs::read(&path).unwrap()).unwrap();
    assert_eq!((image.width, image.height), (2 * 1200, 2 * 800));
    let colours = image.distinct_colours();
    assert!(colours > 50, "only {colours} colours");
    // The first two palette colours (blue, vermillion) are drawn.
    assert!(image.contains([0x00, 0x72, 0xB2]) && image.contains([0xD5, 0x5E, 0x00]));
    // The background is white.
    assert_eq!(image.pixel(2, 2), [255, 255, 255]);
}

/// PNG files decoded by the `png` crate into 8-bit RGB pixels.
mod raster {
    /// A decoded image.
    pub struct Image {
        pub width: u32,
        pub height: u32,
        pub rgb: Vec<[u8; 3]>,
    }

    impl Image {
        pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
            self.rgb[(y * self.width + x) as usize]
        }
        pub fn distinct_colours(&self) -> usize {
            self.rgb
                .iter()
                .collect::<std::collections::HashSet<_>>()
                .len()
        }
        pub fn contains(&self, c: [u8; 3]) -> bool {
            self.rgb.contains(&c)
        }
        /// How many pixels have colour `c`.
        pub fn count(&self, c: [u8; 3]) -> usize {
            self.rgb.iter().filter(|&&p| p == c).count()
        }
    }

    /// Decodes an 8-bit RGB or RGBA PNG (the alpha channel dropped).
    pub fn decode(file: &[u8]) -> Result<Image, String> {
        let mut reader = png::Decoder::new(std::io::Cursor::new(file))
            .read_info()
            .map_err(|e| e.to_string())?;
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
        let channels = match (info.color_type, info.bit_depth) {
            (png::ColorType::Rgb, png::BitDepth::Eight) => 3,
            (png::ColorType::Rgba, png::BitDepth::Eight) => 4,
            other => return Err(format!("not 8-bit RGB(A): {other:?}")),
        };
        let rgb = buf[..info.buffer_size()]
            .chunks_exact(channels)
            .map(|p| [p[0], p[1], p[2]])
            .collect();
        Ok(Image {
            width: info.width,
            height: info.height,
            rgb,
        })
    }
}

#[test]
fn png_file_is_the_rendering_at_twice_the_size() {
    // The PNG is the same drawing as the in-memory rendering, rasterised at twice the size:
    // averaged over blocks of 10 × 10 nominal pixels the two images agree.
    let panels = response_panels();
    let path = out_dir("same_pixels").join("stacked.png");
    plot_panels(&path, "stacked", &panels[..2], 1, (700, 700)).unwrap();
    let image = raster::decode(&std::fs::read(&path).unwrap()).unwrap();
    assert_eq!((image.width, image.height), (1400, 1400));
    let rgb = muav::output::render_panels_rgb("stacked", &panels[..2], 1, (700, 700)).unwrap();
    let mut worst = 0.0_f64;
    for by in 0..70 {
        for bx in 0..70 {
            for c in 0..3 {
                let mut big = 0.0;
                let mut small = 0.0;
                for y in 0..10 {
                    for x in 0..10 {
                        let (px, py) = (10 * bx + x, 10 * by + y);
                        let (ux, uy) = (px as u32, py as u32);
                        small += f64::from(rgb[3 * (py * 700 + px) + c]);
                        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            big += f64::from(image.pixel(2 * ux + dx, 2 * uy + dy)[c]) / 4.0;
                        }
                    }
                }
                worst = worst.max((big - small).abs() / 100.0);
            }
        }
    }
    assert!(worst < 16.0, "block means differ by up to {worst}");
}

/// Panels of the data a failing or degenerate run produces.
fn degenerate_panels() -> Vec<Panel> {
    let t = time_grid(50, 0.1);
    let mut with_nan: Vec<f64> = t.iter().map(|t| t.cos()).collect();
    with_nan[10] = f64::NAN;
    with_nan[11] = f64::INFINITY;
    with_nan[30] = f64::NEG_INFINITY;
    vec![
        Panel::new("empty line", "t [s]", "y [-]").with_line(Line::new("nothing", vec![], vec![])),
        Panel::new("constant", "t [s]", "y [-]").with_line(Line::new(
            "c",
            t.clone(),
            vec![2.5; t.len()],
        )),
        Panel::new("zero", "t [s]", "y [-]")
            .with_line(Line::new("0", t.clone(), vec![0.0; t.len()]).styled(LineStyle::Dotted)),
        Panel::new("gaps", "t [s]", "y [-]").with_line(Line::new("cos", t.clone(), with_nan)),
        Panel::new("single point", "t [s]", "y [-]").with_line(Line::new(
            "p",
            vec![1.0],
            vec![-3.0],
        )),
        Panel::new("all NaN", "t [s]", "y [-]").with_line(Line::new(
            "nan",
            t.clone(),
            vec![f64::NAN; t.len()],
        )),
        Panel::new("huge", "t [s]", "y [-]").with_line(Line::new(
            "big",
            vec![0.0, 1.0, 2.0],
            vec![1e300, 1.0, -1e200],
        )),
        Panel::new("", "", ""),
        Panel::new("constant x", "x [m]", "y [m]").with_line(Line::new(
            "v",
            vec![1.0; 5],
            (0..5).map(f64::from).collect(),
        )),
    ]
}

#[test]
fn degenerate_data_still_make_a_valid_image() {
    let path = out_dir("degenerate").join("edge_cases.png");
    plot_panels(&path, "edge cases", &degenerate_panels(), 3, (1200, 900)).unwrap();
    let image = raster::decode(&std::fs::read(&path).unwrap()).unwrap();
    assert_eq!((image.width, image.height), (2 * 1200, 2 * 900));
    assert!(image.distinct_colours() > 20);
    // Every panel on its own, too (each alone decides the axis ranges).
    for (k, panel) in degenerate_panels().into_iter().enumerate() {
        let path = out_dir("degenerate").join(format!("panel{k}.png"));
        plot_panels(&path, "", std::slice::from_ref(&panel), 1, (400, 300)).unwrap();
        let image = raster::decode(&std::fs::read(&path).unwrap()).unwrap();
        assert_eq!((image.width, image.height), (2 * 400, 2 * 300));
        // a panel with a finite point draws its line in the first palette colour (beyond
        // its legend swatch: the panel without the data has only that); one without says
        // "no data" (grey text)
        let mut bare = panel.clone();
        for line in &mut bare.lines {
            (line.x, line.y) = (vec![], vec![]);
        }
        let bare_path = out_dir("degenerate").join(format!("panel{k}_bare.png"));
        plot_panels(&bare_path, "", std::slice::from_ref(&bare), 1, (400, 300)).unwrap();
        let bare_image = raster::decode(&std::fs::read(&bare_path).unwrap()).unwrap();
        let blue = [0x00, 0x72, 0xB2];
        let drawn = image.count(blue) - bare_image.count(blue).min(image.count(blue));
        if matches!(k, 0 | 5 | 7) {
            assert_eq!(drawn, 0, "panel {k}");
            assert!(
                image.contains([0x80, 0x80, 0x80]),
                "panel {k}: no \"no data\""
            );
        } else {
            assert!(
                drawn > 20,
                "panel {k}: its line is not drawn ({drawn} pixels)"
            );
        }
    }
}

#[test]
fn svg_output_is_a_drawing_with_the_text() {
    let path = out_dir("svg").join("responses.svg");
    plot_panels(
        &path,
        "trajectory-tracking",
        &response_panels(),
        2,
        (1000, 700),
    )
    .unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("width=\"1000\"") && svg.contains("height=\"700\""));
    for text in ["trajectory-tracking", "Contact force", "θ_ref", "t [s]"] {
        assert!(svg.contains(text), "{text} missing");
    }
}

/// A plot request that must fail: file, panels, columns, size, expected message part.
type BadRequest = (PathBuf, Vec<Panel>, usize, (u32, u32), &'static str);

#[test]
fn bad_requests_are_errors_naming_the_file() {
    let dir = out_dir("errors");
    let panels = response_panels();
    let cases: Vec<BadRequest> = vec![
        (
            dir.join("a.jpg"),
            panels.clone(),
            1,
            (800, 600),
            ".png, .svg or .pdf",
        ),
        (
            dir.join("b.png"),
            vec![],
            1,
            (800, 600),
            "at least one panel",
        ),
        (dir.join("c.png"), panels.clone(), 0, (800, 600), "columns"),
        (dir.join("d.png"), panels.clone(), 1, (100, 600), "minimum"),
        (
            dir.join("e.png"),
            panels.clone(),
            1,
            (800, 300),
            "per panel",
        ),
        (
            dir.join("f.png"),
            vec![Panel::new("p", "t", "y").with_line(Line::new(
                "short",
                vec![0.0, 1.0],
                vec![1.0],
            ))],
            1,
            (800, 600),
            "2 x values but 1 y values",
        ),
    ];
    for (path, panels, columns, size, expected) in cases {
        let e = plot_panels(&path, "t", &panels, columns, size)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&path.display().to_string()) && e.contains(expected),
            "{e}"
        );
        assert!(
            !path.exists(),
            "{} written despite the error",
            path.display()
        );
    }
    // An unwritable target: a directory in place of the file.
    let blocked = dir.join("blocked.png");
    std::fs::create_dir_all(&blocked).unwrap();
    let e = plot_panels(&blocked, "t", &panels, 2, (800, 600)).unwrap_err();
    assert!(
        matches!(e, muav::error::Error::Io { ref path, .. } if path.ends_with("blocked.png")),
        "{e}"
    );
}

/// A sweep-like map: the maximal exponent over amplitude × frequency, negative at small
/// amplitude and frequency and positive beyond a curve.
fn sweep_heatmap() -> Heatmap {
    let x: Vec<f64> = (0..30).map(|i| 0.05 * f64::from(i)).collect();
    let y: Vec<f64> = (0..20).map(|j| 0.1 + 0.1 * f64::from(j)).collect();
    let values = y
        .iter()
        .flat_map(|&f| {
            x.iter()
                .map(move |&a| 0.4 * (a * f - 0.6) - 0.05 * (3.0 * a).sin())
        })
        .collect();
    Heatmap {
        title: "maximal Lyapunov exponent".into(),
        x_label: "amplitude [rad]".into(),
        y_label: "frequency [Hz]".into(),
        value_label: "λ_max [1/s]".into(),
        x,
        y,
        values,
        contour_zero: true,
        ..Heatmap::default()
    }
}

#[test]
fn heatmap_is_a_valid_png_with_both_signs_and_the_zero_contour() {
    let path = out_dir("heatmap").join("sweep.png");
    let mut map = sweep_heatmap();
    map.values[5] = f64::NAN;
    plot_heatmap(&path, &map, (900, 650)).unwrap();
    let image = raster::decode(&std::fs::read(&path).unwrap()).unwrap();
    assert_eq!((image.width, image.height), (2 * 900, 2 * 650));
    // Missing cell grey, contour black, both ends of the diverging map appear.
    assert!(image.contains([0x9E, 0x9E, 0x9E]));
    assert!(image.contains([0, 0, 0]));
    assert!(image.distinct_colours() > 100);
}

#[test]
fn heatmap_edge_cases_do_not_break() {
    let base = sweep_heatmap();
    let n = base.values.len();
    let cases = vec![
        (
            "all_nan",
            Heatmap {
                values: vec![f64::NAN; n],
                ..base.clone()
            },
        ),
        (
            "constant",
            Heatmap {
                values: vec![-0.2; n],
                ..base.clone()
            },
        ),
        (
            "zero",
            Heatmap {
                values: vec![0.0; n],
                ..base.clone()
            },
        ),
        (
            "positive",
            Heatmap {
                values: (0..n).map(|k| k as f64).collect(),
                ..base.clone()
            },
        ),
        (
            "single_cell",
            Heatmap {
                x: vec![0.3],
                y: vec![2.0],
                values: vec![0.1],
                ..base.clone()
            },
        ),
        (
            "one_row",
            Heatmap {
                y: vec![1.0],
                values: base.values[..30].to_vec(),
                ..base.clone()
            },
        ),
        (
            "no_labels",
            Heatmap {
                title: String::new(),
                x_label: String::new(),
                y_label: String::new(),
                value_label: String::new(),
                ..base.clone()
            },
        ),
    ];
    for (name, map) in cases {
        let path = out_dir("heatmap_edges").join(format!("{name}.png"));
        plot_heatmap(&path, &map, (500, 400)).unwrap();
        let image = raster::decode(&std::fs::read(&path).unwrap()).unwrap();
        assert_eq!((image.width, image.height), (2 * 500, 2 * 400), "{name}");
        // the cells fill the plot area: coloured where finite, grey where missing
        let area = image.rgb.len() / 100;
        if name == "all_nan" {
            assert!(
                image.count([0x9E, 0x9E, 0x9E]) > area,
                "{name}: no grey cells"
            );
        } else {
            let coloured = image
                .rgb
                .iter()
                .filter(|p| p[0] != p[1] || p[1] != p[2])
                .count();
            assert!(coloured > area, "{name}: {coloured} coloured pixels");
        }
    }
    let bad = Heatmap {
        values: vec![0.0; 3],
        ..base.clone()
    };
    let path = out_dir("heatmap_edges").join("bad.png");
    let e = plot_heatmap(&path, &bad, (500, 400))
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.png") && e.contains("600 expected"), "{e}");
    let svg = out_dir("heatmap_edges").join("sweep.svg");
    plot_heatmap(&svg, &base, (600, 450)).unwrap();
    assert!(
        std::fs::read_to_string(&svg)
            .unwrap()
            .contains("λ_max [1/s]")
    );
}

#[test]
fn the_paper_figures_refuse_a_time_series_without_a_column_they_draw() {
    use muav::error::Error;
    use muav::scenario::{TimeSeries, builtin, figure_specs, simulate, timeseries_columns};
    let mut sc = builtin("trajectory-tracking").unwrap();
    sc.t_end = 0.1;
    let mut ts = TimeSeries::new(timeseries_columns(&sc.closed_loop(None).unwrap()));
    simulate(&sc, None, Some(&mut ts)).unwrap();
    assert_eq!(figure_specs(&sc, &ts, None).unwrap().len(), 7);
    // a renamed column is an error naming it, not a figure without its curve
    let k = ts.columns.iter().position(|c| c == "U3").unwrap();
    ts.columns[k] = "thrust_3".into();
    match figure_specs(&sc, &ts, None) {
        Err(Error::Input { field, message, .. }) => {
            assert_eq!(field, "U3");
            assert!(message.contains("thrust_3"), "{message}");
        }
        other => panic!(
            "expected an error naming U3, got {:?}",
            other.map(|f| f.len())
        ),
    }
}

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
    let image = png::decode(&std::fs::read(&path).unwrap()).unwrap();
    assert_eq!((image.width, image.height), (2 * 1200, 2 * 800));
    let colours = image.distinct_colours();
    assert!(colours > 50, "only {colours} colours");
    // The first two palette colours (blue, vermillion) are drawn.
    assert!(image.contains([0x00, 0x72, 0xB2]) && image.contains([0xD5, 0x5E, 0x00]));
    // The background is white.
    assert_eq!(image.pixel(2, 2), [255, 255, 255]);
}

/// A minimal PNG decoder (8-bit RGB or RGBA, not interlaced) for checking written files
/// without an image library: chunk CRCs, zlib (deflate with stored, fixed and dynamic Huffman
/// blocks, Adler-32) and the five scanline filters.
mod png {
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
    }

    fn crc32(bytes: &[u8]) -> u32 {
        let mut crc = 0xFFFF_FFFFu32;
        for &b in bytes {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 == 1 {
                    (crc >> 1) ^ 0xEDB8_8320
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }

    fn be32(b: &[u8]) -> u32 {
        u32::from_be_bytes([b[0], b[1], b[2], b[3]])
    }

    pub fn decode(file: &[u8]) -> Result<Image, String> {
        const SIGNATURE: [u8; 8] = [137, 80, 78, 71, 13, 10, 26, 10];
        if file.len() < 8 || file[..8] != SIGNATURE {
            return Err("no PNG signature".into());
        }
        let (mut pos, mut header, mut idat, mut ended) = (8, None, Vec::new(), false);
        while pos + 12 <= file.len() {
            let len = be32(&file[pos..]) as usize;
            let body = file.get(pos + 4..pos + 8 + len).ok_or("truncated chunk")?;
            let crc = be32(
                file.get(pos + 8 + len..pos + 12 + len)
                    .ok_or("truncated CRC")?,
            );
            if crc32(body) != crc {
                return Err("chunk CRC mismatch".into());
            }
            let (kind, data) = body.split_at(4);
            match kind {
                b"IHDR" => {
                    header = Some((be32(data), be32(&data[4..]), data[8], data[9], data[12]))
                }
                b"IDAT" => idat.extend_from_slice(data),
                b"IEND" => {
                    ended = true;
                    break;
                }
                _ => {}
            }
            pos += 12 + len;
        }
        let (width, height, depth, colour, interlace) = header.ok_or("no IHDR")?;
        if !ended {
            return Err("no IEND".into());
        }
        let bpp = match (depth, colour, interlace) {
            (8, 2, 0) => 3,
            (8, 6, 0) => 4,
            other => return Err(format!("unsupported format {other:?}")),
        };
        let raw = zlib(&idat)?;
        let stride = width as usize * bpp;
        if raw.len() != height as usize * (stride + 1) {
            return Err(format!(
                "{} bytes of scanlines for {width}×{height}",
                raw.len()
            ));
        }
        let mut pixels = vec![0u8; height as usize * stride];
        for y in 0..height as usize {
            let filter = raw[y * (stride + 1)];
            let line = &raw[y * (stride + 1) + 1..(y + 1) * (stride + 1)];
            for i in 0..stride {
                let a = if i >= bpp {
                    pixels[y * stride + i - bpp]
                } else {
                    0
                };
                let b = if y > 0 {
                    pixels[(y - 1) * stride + i]
                } else {
                    0
                };
                let c = if y > 0 && i >= bpp {
                    pixels[(y - 1) * stride + i - bpp]
                } else {
                    0
                };
                let predicted = match filter {
                    0 => 0,
                    1 => a,
                    2 => b,
                    3 => ((u16::from(a) + u16::from(b)) / 2) as u8,
                    4 => {
                        let p = i16::from(a) + i16::from(b) - i16::from(c);
                        let (pa, pb, pc) = (
                            (p - i16::from(a)).abs(),
                            (p - i16::from(b)).abs(),
                            (p - i16::from(c)).abs(),
                        );
                        if pa <= pb && pa <= pc {
                            a
                        } else if pb <= pc {
                            b
                        } else {
                            c
                        }
                    }
                    f => return Err(format!("bad filter {f}")),
                };
                pixels[y * stride + i] = line[i].wrapping_add(predicted);
            }
        }
        let rgb = pixels
            .chunks_exact(bpp)
            .map(|p| [p[0], p[1], p[2]])
            .collect();
        Ok(Image { width, height, rgb })
    }

    struct Bits<'a> {
        data: &'a [u8],
        pos: usize,
    }

    impl Bits<'_> {
        fn bit(&mut self) -> Result<u32, String> {
            let byte = *self
                .data
                .get(self.pos / 8)
                .ok_or("deflate stream ends early")?;
            let b = (byte >> (self.pos % 8)) & 1;
            self.pos += 1;
            Ok(u32::from(b))
        }
        fn bits(&mut self, n: u32) -> Result<u32, String> {
            let mut v = 0;
            for k in 0..n {
                v |= self.bit()? << k;
            }
            Ok(v)
        }
    }

    /// A canonical Huffman code from code lengths.
    struct Huffman {
        counts: [u16; 16],
        symbols: Vec<u16>,
    }

    impl Huffman {
        fn new(lengths: &[u8]) -> Self {
            let mut counts = [0u16; 16];
            for &l in lengths {
                counts[l as usize] += 1;
            }
            counts[0] = 0;
            let mut symbols = Vec::new();
            for len in 1..16 {
                for (s, &l) in lengths.iter().enumerate() {
                    if l as usize == len {
                        symbols.push(s as u16);
                    }
                }
            }
            Huffman { counts, symbols }
        }
        fn decode(&self, bits: &mut Bits) -> Result<u16, String> {
            let (mut code, mut first, mut index) = (0i32, 0i32, 0i32);
            for len in 1..16 {
                code |= bits.bit()? as i32;
                let count = i32::from(self.counts[len]);
                if code - first < count {
                    return Ok(self.symbols[(index + code - first) as usize]);
                }
                index += count;
                first = (first + count) << 1;
                code <<= 1;
            }
            Err("bad Huffman code".into())
        }
    }

    const LBASE: [u16; 29] = [
        3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115,
        131, 163, 195, 227, 258,
    ];
    const LEXT: [u8; 29] = [
        0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
    ];
    const DBASE: [u16; 30] = [
        1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537,
        2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577,
    ];
    const DEXT: [u8; 30] = [
        0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12,
        13, 13,
    ];
    const ORDER: [usize; 19] = [
        16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15,
    ];

    fn zlib(data: &[u8]) -> Result<Vec<u8>, String> {
        if data.len() < 6
            || data[0] & 0x0F != 8
            || (u16::from(data[0]) * 256 + u16::from(data[1])) % 31 != 0
        {
            return Err("bad zlib header".into());
        }
        let mut bits = Bits {
            data: &data[2..],
            pos: 0,
        };
        let mut out = Vec::new();
        loop {
            let last = bits.bit()?;
            match bits.bits(2)? {
                0 => {
                    bits.pos = bits.pos.div_ceil(8) * 8;
                    let len = bits.bits(16)? as usize;
                    let _nlen = bits.bits(16)?;
                    let start = bits.pos / 8;
                    out.extend_from_slice(
                        bits.data
                            .get(start..start + len)
                            .ok_or("stored block ends early")?,
                    );
                    bits.pos += 8 * len;
                }
                1 => {
                    let mut lengths = [0u8; 288];
                    lengths[..144].fill(8);
                    lengths[144..256].fill(9);
                    lengths[256..280].fill(7);
                    lengths[280..].fill(8);
                    inflate_block(
                        &mut bits,
                        &mut out,
                        &Huffman::new(&lengths),
                        &Huffman::new(&[5; 30]),
                    )?;
                }
                2 => {
                    let hlit = bits.bits(5)? as usize + 257;
                    let hdist = bits.bits(5)? as usize + 1;
                    let hclen = bits.bits(4)? as usize + 4;
                    let mut cl = [0u8; 19];
                    for &k in &ORDER[..hclen] {
                        cl[k] = bits.bits(3)? as u8;
                    }
                    let cl = Huffman::new(&cl);
                    let mut lengths = Vec::with_capacity(hlit + hdist);
                    while lengths.len() < hlit + hdist {
                        match cl.decode(&mut bits)? {
                            s @ 0..=15 => lengths.push(s as u8),
                            16 => {
                                let prev = *lengths.last().ok_or("repeat with no length")?;
                                for _ in 0..3 + bits.bits(2)? {
                                    lengths.push(prev);
                                }
                            }
                            17 => {
                                lengths.extend(std::iter::repeat_n(0, 3 + bits.bits(3)? as usize))
                            }
                            _ => {
                                lengths.extend(std::iter::repeat_n(0, 11 + bits.bits(7)? as usize))
                            }
                        }
                    }
                    let lit = Huffman::new(&lengths[..hlit]);
                    let dist = Huffman::new(&lengths[hlit..hlit + hdist]);
                    inflate_block(&mut bits, &mut out, &lit, &dist)?;
                }
                _ => return Err("reserved block type".into()),
            }
            if last == 1 {
                break;
            }
        }
        let end = 2 + bits.pos.div_ceil(8);
        let adler = be32(data.get(end..end + 4).ok_or("no Adler-32")?);
        let (mut s1, mut s2) = (1u32, 0u32);
        for &b in &out {
            s1 = (s1 + u32::from(b)) % 65521;
            s2 = (s2 + s1) % 65521;
        }
        if (s2 << 16 | s1) != adler {
            return Err("Adler-32 mismatch".into());
        }
        Ok(out)
    }

    fn inflate_block(
        bits: &mut Bits,
        out: &mut Vec<u8>,
        lit: &Huffman,
        dist: &Huffman,
    ) -> Result<(), String> {
        loop {
            let s = lit.decode(bits)? as usize;
            if s < 256 {
                out.push(s as u8);
            } else if s == 256 {
                return Ok(());
            } else {
                let k = s - 257;
                let len = usize::from(*LBASE.get(k).ok_or("bad length code")?)
                    + bits.bits(u32::from(LEXT[k]))? as usize;
                let d = dist.decode(bits)? as usize;
                let back = usize::from(*DBASE.get(d).ok_or("bad distance code")?)
                    + bits.bits(u32::from(DEXT[d]))? as usize;
                if back > out.len() {
                    return Err("distance beyond output".into());
                }
                for _ in 0..len {
                    out.push(out[out.len() - back]);
                }
            }
        }
    }
}

#[test]
fn png_file_is_the_rendering_at_twice_the_size() {
    // The PNG is the same drawing as the in-memory rendering, rasterised at twice the size:
    // averaged over blocks of 10 × 10 nominal pixels the two images agree.
    let panels = response_panels();
    let path = out_dir("same_pixels").join("stacked.png");
    plot_panels(&path, "stacked", &panels[..2], 1, (700, 700)).unwrap();
    let image = png::decode(&std::fs::read(&path).unwrap()).unwrap();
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
    let image = png::decode(&std::fs::read(&path).unwrap()).unwrap();
    assert_eq!((image.width, image.height), (2 * 1200, 2 * 900));
    assert!(image.distinct_colours() > 20);
    // Every panel on its own, too (each alone decides the axis ranges).
    for (k, panel) in degenerate_panels().into_iter().enumerate() {
        let path = out_dir("degenerate").join(format!("panel{k}.png"));
        plot_panels(&path, "", std::slice::from_ref(&panel), 1, (400, 300)).unwrap();
        let image = png::decode(&std::fs::read(&path).unwrap()).unwrap();
        assert_eq!((image.width, image.height), (2 * 400, 2 * 300));
        assert!(image.distinct_colours() > 2, "panel {k} is blank");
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
    let image = png::decode(&std::fs::read(&path).unwrap()).unwrap();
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
        let image = png::decode(&std::fs::read(&path).unwrap()).unwrap();
        assert_eq!((image.width, image.height), (2 * 500, 2 * 400), "{name}");
        assert!(image.distinct_colours() > 2, "{name} is blank");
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

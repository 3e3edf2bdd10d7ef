//! What a figure shows, as plain data: the panels and lines of a line plot, a heatmap, the
//! side view of the Gymnasium environments, and the image formats. The plotting layer (the
//! `plots` feature) draws them; without it these types still exist, so that every command
//! computes the same results and only the drawing is left out.

/// A PNG has this many pixels per nominal pixel along each axis.
pub const PNG_SCALE: u32 = 2;

/// The image formats a figure can be written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ImageFormat {
    /// Anti-aliased bitmap at twice the nominal size.
    #[default]
    Png,
    /// Vector graphics, the font named by family.
    Svg,
    /// Vector graphics, the font embedded.
    Pdf,
}

impl ImageFormat {
    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Png => "png",
            ImageFormat::Svg => "svg",
            ImageFormat::Pdf => "pdf",
        }
    }

    /// The format named `name` (`png`, `svg` or `pdf`, any case).
    pub fn parse(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "png" => Some(ImageFormat::Png),
            "svg" => Some(ImageFormat::Svg),
            "pdf" => Some(ImageFormat::Pdf),
            _ => None,
        }
    }
}

/// How a line is stroked.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LineStyle {
    /// A continuous line (measured or simulated data).
    #[default]
    Solid,
    /// Dashes (references and set points).
    Dashed,
    /// Dots (secondary references).
    Dotted,
}

/// One curve of a panel: `y` against `x`, point by point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Line {
    /// Legend entry; an empty label leaves the line out of the legend.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates, as many as abscissae.
    pub y: Vec<f64>,
    /// Stroke.
    pub style: LineStyle,
}

impl Line {
    /// A solid line.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Line {
            label: label.into(),
            x,
            y,
            style: LineStyle::Solid,
        }
    }

    /// The same line with stroke `style`.
    pub fn styled(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }
}

/// One set of axes with its lines.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    /// Caption above the axes (may be empty).
    pub title: String,
    /// Horizontal axis description, with its unit, e.g. `"t [s]"`.
    pub x_label: String,
    /// Vertical axis description, with its unit, e.g. `"θ [rad]"`.
    pub y_label: String,
    /// The curves, coloured in order (beyond the seven colours of the palette, the next
    /// seven solid lines are dashed, then dotted, then long-dashed).
    pub lines: Vec<Line>,
    /// When set, the vertical range covers only the points at x ≥ this value (e.g. leaving
    /// out the first moments of a running average); lines are clipped to it.
    pub y_range_from: Option<f64>,
}

impl Panel {
    /// An empty panel with a caption and axis descriptions.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            lines: Vec::new(),
            y_range_from: None,
        }
    }

    /// The same panel with `line` added.
    pub fn with_line(mut self, line: Line) -> Self {
        self.lines.push(line);
        self
    }

    /// The same panel with its vertical range set by the points at x ≥ `x0` alone.
    pub fn with_y_range_from(mut self, x0: f64) -> Self {
        self.y_range_from = Some(x0);
        self
    }
}

/// Which colour map a heatmap uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MapKind {
    /// Diverging when the data take both signs, sequential otherwise.
    #[default]
    Auto,
    /// Always the diverging map, symmetric about zero (for quantities whose sign matters,
    /// so that maps of the same quantity compare).
    Diverging,
    /// Always viridis over the data range.
    Sequential,
}

/// A quantity sampled on a rectangular grid of parameter values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Heatmap {
    /// Figure title.
    pub title: String,
    /// Horizontal axis description with unit.
    pub x_label: String,
    /// Vertical axis description with unit.
    pub y_label: String,
    /// Description of the value, with unit, shown on the colour bar.
    pub value_label: String,
    /// Horizontal grid values, strictly increasing (cell centres; spacing may vary).
    pub x: Vec<f64>,
    /// Vertical grid values, strictly increasing.
    pub y: Vec<f64>,
    /// Values, row-major with y the slow index: `values[j * x.len() + i]` at `(x[i], y[j])`.
    pub values: Vec<f64>,
    /// Whether to draw the zero level (where the sign changes between neighbouring nodes).
    pub contour_zero: bool,
    /// Cells marked with a black dot over their colour, same layout as `values` (empty:
    /// none), e.g. the sweep cells where the vehicle lost control. The colour scale spans
    /// the unmarked cells' values; marked cells beyond it take the colours of its ends.
    pub marked: Vec<bool>,
    /// What a mark means, shown under the colour bar when some cell is marked.
    pub mark_label: String,
    /// Names of the columns, one per `x` value, written on the horizontal axis instead of
    /// numbers (empty: numeric ticks).
    pub x_names: Vec<String>,
    /// Names of the rows, one per `y` value (empty: numeric ticks).
    pub y_names: Vec<String>,
    /// The colour map.
    pub map: MapKind,
}

/// What the side view shows, in world (x, z) coordinates (m).
#[derive(Clone, Debug, PartialEq)]
pub struct SideView {
    /// Centre of the picture (the station).
    pub centre: [f64; 2],
    /// The vehicle's centre.
    pub body: [f64; 2],
    /// The rotor centres.
    pub rotors: Vec<[f64; 2]>,
    /// The arm's links, joint to joint and the last to the tip.
    pub links: Vec<[[f64; 2]; 2]>,
    /// The tip.
    pub tip: [f64; 2],
    /// A point of the wall (x infinite: no wall).
    pub wall_point: [f64; 2],
    /// The wall's outward normal in the x–z plane.
    pub wall_normal: [f64; 2],
    /// Surfaces seen as circles in the x–z plane (a pipe along y, a sphere): centre, radius.
    pub circles: Vec<([f64; 2], f64)>,
    /// The tip's path so far (empty: none drawn).
    pub trail: Vec<[f64; 2]>,
    /// The contact force on the tip in the x–z plane (N), drawn as an arrow of 0.1 m per N.
    pub force: [f64; 2],
    /// Measured contact force (N).
    pub contact_force: f64,
    /// Desired contact force (N).
    pub force_desired: f64,
    /// Time (s).
    pub time: f64,
}

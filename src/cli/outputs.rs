//! The flags that choose a command's optional outputs: figures and their format, the report.

use clap::Args;
use muav::output::{ImageFormat, Outputs};

/// `--format`, `--no-plots`, `--no-report`.
#[derive(Args, Debug, Default, Clone)]
pub struct OutputArgs {
    /// Image format of the figures: png (anti-aliased, at twice the nominal size), svg or pdf.
    #[arg(long, global = true, value_enum, default_value_t = FormatArg::Png)]
    format: FormatArg,
    /// Skip the figures.
    #[arg(long, global = true)]
    no_plots: bool,
    /// Skip the interactive HTML report (report.html).
    #[arg(long, global = true)]
    no_report: bool,
}

/// `--format` values.
#[derive(clap::ValueEnum, Debug, Clone, Copy, Default)]
pub enum FormatArg {
    /// Bitmap.
    #[default]
    Png,
    /// Scalable vector graphics.
    Svg,
    /// Portable document format.
    Pdf,
}

impl OutputArgs {
    /// The outputs the flags ask for; no figures from a build without the `plots` feature.
    pub fn outputs(&self) -> Outputs {
        let format = match self.format {
            FormatArg::Png => ImageFormat::Png,
            FormatArg::Svg => ImageFormat::Svg,
            FormatArg::Pdf => ImageFormat::Pdf,
        };
        Outputs {
            figures: (!self.no_plots && muav::output::DRAWS_FIGURES).then_some(format),
            report: !self.no_report,
        }
    }
}

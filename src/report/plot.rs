//! Figures (plotters): paths in 2D phase space with their trajectories, cost histograms with
//! fitted normal curves, Q-Q plots, and tie-count distributions. Each is drawn once as SVG and
//! written as SVG, PNG or both ([`Format`]); a PNG is the SVG rasterised by resvg at twice its
//! size, its text set in the embedded DejaVu Sans (so it needs no system fonts).
//!
//! ```
//! use phasetsp::report::plot::{self, Figure, Format};
//! use phasetsp::stats::distribution::summarize;
//! let dir = tempfile::tempdir().unwrap();
//! let fig = Figure::new(dir.path().join("costs"), Format::Both);
//! let s = summarize(&[1.0, 2.0, 2.5, 3.0], 8);
//! plot::histograms(&fig, &[("costs", &s)], "four costs", "cost").unwrap();
//! assert!(dir.path().join("costs.svg").exists() && dir.path().join("costs.png").exists());
//! ```

use crate::cost::{CostSpec, Model};
use crate::error::{Error, Result};
use crate::space::Points;
use crate::stats::Summary;
use phasetsp_kernels::trajectory as tj;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use resvg::{tiny_skia, usvg};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

const W: u32 = 800;
const H: u32 = 560;
/// PNG pixels per SVG unit: 1600 x 1120, sharp enough to print.
const PNG_SCALE: f32 = 2.0;

/// The font of every PNG's text: without one resvg drops text silently.
static FONT: &[u8] = include_bytes!("DejaVuSans.ttf");

/// File formats of a figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
pub enum Format {
    /// SVG (vector; plotters' own output).
    Svg,
    /// PNG (the SVG rasterised at twice its size).
    Png,
    /// Both, side by side.
    Both,
}

impl Format {
    /// File extensions written, in order.
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            Format::Svg => &["svg"],
            Format::Png => &["png"],
            Format::Both => &["svg", "png"],
        }
    }
}

/// Where a figure goes: a path without extension, and the formats to write there.
#[derive(Clone, Debug)]
pub struct Figure {
    stem: PathBuf,
    format: Format,
}

impl Figure {
    /// A figure at `stem` plus each format's extension.
    pub fn new(stem: impl Into<PathBuf>, format: Format) -> Figure {
        Figure { stem: stem.into(), format }
    }
    /// The files it writes: the stem with each extension appended (a dot in the stem stays).
    pub fn files(&self) -> Vec<PathBuf> {
        self.format
            .extensions()
            .iter()
            .map(|e| {
                let mut name = self.stem.clone().into_os_string();
                name.push(".");
                name.push(e);
                PathBuf::from(name)
            })
            .collect()
    }
}

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::io(path, std::io::Error::other(e.to_string()))
}

/// Rasterises an SVG document to PNG bytes (RGB) at twice its size, its text in the embedded
/// font.
pub fn rasterize(svg: &str) -> std::result::Result<Vec<u8>, String> {
    static FONTS: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    let fonts = FONTS.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(FONT.to_vec());
        db.set_sans_serif_family("DejaVu Sans");
        Arc::new(db)
    });
    let opt = usvg::Options { font_family: "DejaVu Sans".into(), fontdb: fonts.clone(), ..usvg::Options::default() };
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| e.to_string())?;
    let size = tree.size().to_int_size().scale_by(PNG_SCALE).ok_or("figure too large")?;
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).ok_or("empty figure")?;
    // Opaque (the figure fills its background): RGB without alpha, and the best compression,
    // about a tenth of the bytes of tiny-skia's RGBA at the default level.
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::from_scale(PNG_SCALE, PNG_SCALE), &mut pixmap.as_mut());
    let rgb: Vec<u8> = pixmap.pixels().iter().flat_map(|p| [p.red(), p.green(), p.blue()]).collect();
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, size.width(), size.height());
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Best);
    enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    enc.write_header().and_then(|mut w| w.write_image_data(&rgb)).map_err(|e| e.to_string())?;
    Ok(out)
}

/// Draws the figure once as SVG and writes each of its formats into a temporary file, then
/// renames it into place.
fn with_svg(
    fig: &Figure,
    draw: impl FnOnce(&DrawingArea<SVGBackend, plotters::coord::Shift>) -> std::result::Result<(), Box<dyn std::error::Error>>,
) -> Result<()> {
    let path = fig.stem.as_path();
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (W, H)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        draw(&root).map_err(|e| err(path, e))?;
        root.present().map_err(|e| err(path, e))?;
    }
    for (&ext, file) in fig.format.extensions().iter().zip(fig.files()) {
        if ext == "png" {
            let png = rasterize(&text).map_err(|e| err(&file, e))?;
            crate::error::write_atomic(&file, |w| w.write_all(&png))?;
        } else {
            crate::error::write_atomic(&file, |w| w.write_all(text.as_bytes()))?;
        }
    }
    Ok(())
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The common frame: caption, margins, label areas, axis descriptions.
fn chart<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    title: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    xdesc: &str,
    ydesc: &str,
) -> std::result::Result<Chart<'a, 'b>, Box<dyn std::error::Error>> {
    let mut ch = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x, y)?;
    ch.configure_mesh().x_desc(xdesc).y_desc(ydesc).draw()?;
    Ok(ch)
}

/// Duration of an arc under the spec's model (the trajectory actually flown).
fn duration(spec: &CostSpec, p: &[f64], q: &[f64]) -> f64 {
    let k = p.len() / 2;
    match spec.model {
        Model::Exact => tj::exact_min_time(p, q, k, spec.amax),
        Model::Paper => tj::paper_time(p, q, k, spec.amax, if k == 1 { tj::PaperSchedule::TWO_D } else { tj::PaperSchedule::SIX_D }),
    }
}

/// A path through 2D phase space: points (grey), arrows of the visiting order (red), the
/// solved trajectories (blue curves), the start enlarged (green). For m > 2 the first axis
/// is drawn.
pub fn phase_path(fig: &Figure, pts: &Points, order: &[u32], spec: &CostSpec, title: &str) -> Result<()> {
    let k = pts.axes();
    let mut curves: Vec<Vec<(f64, f64)>> = Vec::new();
    let (mut xmin, mut xmax, mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for w in order.windows(2) {
        let (p, q) = (pts.point(w[0] as usize), pts.point(w[1] as usize));
        let t = duration(spec, p, q);
        let (dx, vi, vj) = (q[0] - p[0], p[k], q[k]);
        let (a2, a3) =
            if t > 0.0 { ((3.0 * dx - (2.0 * vi + vj) * t) / (t * t), ((vi + vj) * t - 2.0 * dx) / (t * t * t)) } else { (0.0, 0.0) };
        let c: Vec<(f64, f64)> = (0..=24)
            .map(|s| {
                let tt = t * s as f64 / 24.0;
                (p[0] + vi * tt + a2 * tt * tt + a3 * tt * tt * tt, vi + 2.0 * a2 * tt + 3.0 * a3 * tt * tt)
            })
            .collect();
        for &(x, v) in &c {
            xmin = xmin.min(x);
            xmax = xmax.max(x);
            vmin = vmin.min(v);
            vmax = vmax.max(v);
        }
        curves.push(c);
    }
    for i in 0..pts.len() {
        let p = pts.point(i);
        xmin = xmin.min(p[0]);
        xmax = xmax.max(p[0]);
        vmin = vmin.min(p[k]);
        vmax = vmax.max(p[k]);
    }
    let pad = |a: f64, b: f64| (a - 0.05 * (b - a).max(1e-9), b + 0.05 * (b - a).max(1e-9));
    let (x0, x1) = pad(xmin, xmax);
    let (v0, v1) = pad(vmin, vmax);
    with_svg(fig, |root| {
        let mut ch = chart(root, title, x0..x1, v0..v1, "x", "xdot")?;
        for c in &curves {
            ch.draw_series(LineSeries::new(c.iter().copied(), BLUE.mix(0.6)))?;
        }
        for w in order.windows(2) {
            let (p, q) = (pts.point(w[0] as usize), pts.point(w[1] as usize));
            let (a, b) = ((p[0], p[k]), (q[0], q[k]));
            ch.draw_series(LineSeries::new([a, b], RED.stroke_width(1)))?;
            // Arrow head at 85% of the way.
            let (hx, hy) = (a.0 + 0.85 * (b.0 - a.0), a.1 + 0.85 * (b.1 - a.1));
            ch.draw_series(std::iter::once(TriangleMarker::new((hx, hy), 4, RED.filled())))?;
        }
        ch.draw_series((0..pts.len()).map(|i| Circle::new((pts.point(i)[0], pts.point(i)[k]), 4, BLACK.mix(0.5).filled())))?;
        if let Some(&s) = order.first() {
            let p = pts.point(s as usize);
            ch.draw_series(std::iter::once(Circle::new((p[0], p[k]), 9, GREEN.filled())))?;
        }
        Ok(())
    })
}

/// Overlaid histograms with fitted normal curves. Each series is scaled to its own peak (the
/// paper scales NN results "by area to visually match"), so narrow and wide distributions can
/// be seen together; the x range spans the observed minimum to maximum.
pub fn histograms(fig: &Figure, series: &[(&str, &Summary)], title: &str, xlabel: &str) -> Result<()> {
    let lo = series.iter().map(|s| s.1.min).fold(f64::INFINITY, f64::min);
    let hi = series.iter().map(|s| s.1.max).fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if hi > lo { (lo - 0.03 * (hi - lo), hi + 0.03 * (hi - lo)) } else { (lo - 1.0, lo + 1.0) };
    // (left, right, density) of every non-empty bin, and the density's peak.
    let dens = |s: &Summary| -> (Vec<(f64, f64, f64)>, f64) {
        let nb = s.histogram.counts.len() as f64;
        let w = (s.histogram.hi - s.histogram.lo) / nb;
        let total = s.count.max(1) as f64;
        let bins: Vec<(f64, f64, f64)> = s
            .histogram
            .counts
            .iter()
            .enumerate()
            .filter(|(_, &c)| c > 0)
            .map(|(b, &c)| (s.histogram.lo + b as f64 * w, s.histogram.lo + (b + 1) as f64 * w, c as f64 / total / w.max(1e-300)))
            .collect();
        let peak = bins.iter().map(|b| b.2).fold(0.0, f64::max).max(1e-300);
        (bins, peak)
    };
    let colors = [BLUE, RED, GREEN, MAGENTA, CYAN];
    with_svg(fig, |root| {
        let mut ch = chart(root, title, lo..hi, 0.0..1.25, xlabel, "frequency (scaled to each series' peak)")?;
        for (i, (name, s)) in series.iter().enumerate() {
            let col = colors[i % colors.len()];
            let (bins, peak) = dens(s);
            ch.draw_series(
                bins.into_iter().map(|(a, b, d)| Rectangle::new([(a.max(lo), 0.0), (b.min(hi), d / peak)], col.mix(0.35).filled())),
            )?
            .label(format!("{name} (n = {}, mean {:.3}, sd {:.3})", s.count, s.mean, s.sd))
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], col.filled()));
            if s.sd > 0.0 {
                let (mu, sd) = (s.mean, s.sd);
                let curve = (0..=300).map(|t| {
                    let x = lo + (hi - lo) * t as f64 / 300.0;
                    (x, (-(x - mu).powi(2) / (2.0 * sd * sd)).exp() / (sd * (2.0 * std::f64::consts::PI).sqrt()) / peak)
                });
                ch.draw_series(LineSeries::new(curve.filter(|p| p.1 <= 1.25), col.stroke_width(2)))?;
            }
        }
        ch.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
        Ok(())
    })
}

/// Q-Q plot of standardised samples against N(0, 1), with the line y = x.
pub fn qq(fig: &Figure, series: &[(&str, &[(f64, f64)])], title: &str) -> Result<()> {
    let all = series.iter().flat_map(|s| s.1.iter());
    let m = all.fold(3.0f64, |a, &(x, y)| a.max(x.abs()).max(y.abs())).min(12.0) * 1.05;
    let colors = [BLUE, RED, GREEN];
    with_svg(fig, |root| {
        let mut ch = chart(root, title, -m..m, -m..m, "normal quantile", "standardised cost")?;
        ch.draw_series(LineSeries::new([(-m, -m), (m, m)], BLACK.mix(0.5)))?;
        for (i, (name, pts)) in series.iter().enumerate() {
            let col = colors[i % colors.len()];
            ch.draw_series(pts.iter().map(|&(x, y)| Circle::new((x, y), 2, col.filled())))?
                .label(name.to_string())
                .legend(move |(x, y)| Circle::new((x + 6, y), 3, col.filled()));
        }
        ch.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
        Ok(())
    })
}

/// Distribution of log tie-set sizes: `hist[s]` steps had a tie set of size `s`.
pub fn ties(fig: &Figure, series: &[(&str, &[u64])], title: &str) -> Result<()> {
    let maxs = series.iter().map(|s| s.1.len()).max().unwrap_or(2).max(2);
    let xmax = (maxs as f64).ln().max(0.7) * 1.05;
    let prob = |h: &[u64]| -> Vec<(f64, f64)> {
        let total: u64 = h.iter().skip(1).sum();
        h.iter().enumerate().skip(1).filter(|(_, &c)| c > 0).map(|(s, &c)| ((s as f64).ln(), c as f64 / total.max(1) as f64)).collect()
    };
    let ymax = series.iter().flat_map(|s| prob(s.1)).map(|p| p.1).fold(0.0, f64::max).max(1e-9) * 1.1;
    let colors = [BLUE, RED, GREEN, MAGENTA];
    with_svg(fig, |root| {
        let mut ch = chart(root, title, -0.05..xmax, 0.0..ymax, "ln(tie-set size)", "fraction of steps")?;
        for (i, (name, h)) in series.iter().enumerate() {
            let col = colors[i % colors.len()];
            ch.draw_series(LineSeries::new(prob(h), col.stroke_width(2)))?
                .label(name.to_string())
                .legend(move |(x, y)| Rectangle::new([(x, y - 2), (x + 12, y + 2)], col.filled()));
            ch.draw_series(prob(h).into_iter().map(|p| Circle::new(p, 3, col.filled())))?;
        }
        ch.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dark pixels of a PNG (every channel below 128).
    fn dark_pixels(png_bytes: &[u8]) -> (u32, u32, usize) {
        let mut r = png::Decoder::new(png_bytes).read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        let dark = buf[..info.buffer_size()].chunks(3).filter(|p| p.iter().all(|&c| c < 128)).count();
        (info.width, info.height, dark)
    }

    /// Text is drawn in the embedded font, which the SVG names only as `sans-serif` (as
    /// plotters writes it): without the font the text would vanish and this would fail.
    #[test]
    fn rasterized_text_uses_the_embedded_font() {
        let svg = |s: &str| {
            format!(
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="60"><rect width="200" height="60" fill="white"/><text x="10" y="40" font-family="sans-serif" font-size="30">{s}</text></svg>"#
            )
        };
        let (w, h, dark) = dark_pixels(&rasterize(&svg("phasetsp")).unwrap());
        assert_eq!((w, h), (400, 120));
        assert!(dark > 500, "{dark} dark pixels");
        assert_eq!(dark_pixels(&rasterize(&svg("")).unwrap()).2, 0);
        assert!(rasterize("<svg").is_err());
    }

    #[test]
    fn file_names_append_each_extension() {
        let fig = Figure::new("out/fig_0.5", Format::Both);
        assert_eq!(fig.files(), [PathBuf::from("out/fig_0.5.svg"), PathBuf::from("out/fig_0.5.png")]);
        assert_eq!(Figure::new("a", Format::Png).files(), [PathBuf::from("a.png")]);
    }
}

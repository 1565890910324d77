//! Line charts as PNG bytes, with `plotters` on a bitmap buffer and the bundled DejaVu Sans
//! (`DejaVuSans.ttf`, its licence beside it), so that a plot needs no system font.
//!
//! ```text
//!   Chart { title, x_label, y_label, series: [Series { name, points, band (lo, hi) }] }
//!     ─▶ png(width, height) ─▶ bytes
//! ```

use plotters::prelude::*;

static FONT: &[u8] = include_bytes!("DejaVuSans.ttf");
const FONT_NAME: &str = "dejavu-sans";

/// One line of a chart, with an optional band (e.g. the spread across runs).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Its name in the legend.
    pub name: String,
    /// (x, y) points, in order of x.
    pub points: Vec<(f64, f64)>,
    /// (x, low, high) for a shaded band, or empty.
    pub band: Vec<(f64, f64, f64)>,
    /// RGB colour.
    pub colour: [u8; 3],
}

/// A chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Above the plot.
    pub title: String,
    /// Under the x axis.
    pub x_label: String,
    /// Beside the y axis.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
}

/// Why a chart could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("drawing the chart {title:?}: {reason}")]
pub struct PlotError {
    /// The chart's title.
    pub title: String,
    /// What failed.
    pub reason: String,
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bundled font always parses; a failure would leave text undrawn, not crash.
        let _ = plotters::style::register_font(FONT_NAME, FontStyle::Normal, FONT);
    });
}

/// The colours of successive series.
pub const PALETTE: [[u8; 3]; 6] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [255, 127, 14],
    [148, 103, 189],
    [120, 120, 120],
];

/// Draws `charts` side by side (one row), each `width` × `height` pixels, as a PNG.
pub fn png(charts: &[Chart], width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
    register_font();
    let total_w = width * charts.len().max(1) as u32;
    let mut buffer = vec![255u8; (total_w * height * 3) as usize];
    let err = |title: &str, e: &dyn std::fmt::Display| PlotError {
        title: title.to_string(),
        reason: e.to_string(),
    };
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (total_w, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err("", &e))?;
        let areas = root.split_evenly((1, charts.len().max(1)));
        for (chart, area) in charts.iter().zip(areas) {
            draw(chart, &area).map_err(|e| err(&chart.title, &e))?;
        }
        root.present().map_err(|e| err("", &e))?;
    }
    let image = image::RgbImage::from_raw(total_w, height, buffer).ok_or_else(|| PlotError {
        title: String::new(),
        reason: "buffer size".into(),
    })?;
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| err("", &e))?;
    Ok(bytes)
}

fn bounds(chart: &Chart) -> (f64, f64, f64, f64) {
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for s in &chart.series {
        for &(x, y) in &s.points {
            xs.push(x);
            ys.push(y);
        }
        for &(x, lo, hi) in &s.band {
            xs.push(x);
            ys.push(lo);
            ys.push(hi);
        }
    }
    let fold = |v: &[f64]| {
        v.iter()
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            })
    };
    let (mut x0, mut x1) = fold(&xs);
    let (mut y0, mut y1) = fold(&ys);
    if !x0.is_finite() {
        (x0, x1) = (0.0, 1.0);
    }
    if !y0.is_finite() {
        (y0, y1) = (0.0, 1.0);
    }
    if x1 - x0 < 1e-9 {
        x1 = x0 + 1.0;
    }
    let pad = ((y1 - y0) * 0.05).max(1e-3);
    (x0, x1, y0 - pad, y1 + pad)
}

fn draw<DB: DrawingBackend>(
    chart: &Chart,
    area: &DrawingArea<DB, plotters::coord::Shift>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x0, x1, y0, y1) = bounds(chart);
    let font = |size: f64| FontDesc::new(FontFamily::Name(FONT_NAME), size, FontStyle::Normal);
    let mut ctx = ChartBuilder::on(area)
        .caption(&chart.title, font(18.0))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(52)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    ctx.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(font(12.0))
        .axis_desc_style(font(13.0))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for s in &chart.series {
        let colour = RGBColor(s.colour[0], s.colour[1], s.colour[2]);
        if !s.band.is_empty() {
            let mut poly: Vec<(f64, f64)> = s.band.iter().map(|&(x, _, hi)| (x, hi)).collect();
            poly.extend(s.band.iter().rev().map(|&(x, lo, _)| (x, lo)));
            ctx.draw_series(std::iter::once(Polygon::new(
                poly,
                colour.mix(0.18).filled(),
            )))?;
        }
        ctx.draw_series(LineSeries::new(
            s.points.iter().copied(),
            colour.stroke_width(2),
        ))?
        .label(s.name.clone())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
        ctx.draw_series(
            s.points
                .iter()
                .map(|&(x, y)| Circle::new((x, y), 3, colour.filled())),
        )?;
    }
    if chart.series.iter().any(|s| !s.name.is_empty()) {
        ctx.configure_series_labels()
            .label_font(font(12.0))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chart_is_a_png_of_the_asked_size() {
        let chart = Chart {
            title: "return per experiment".into(),
            x_label: "experiment".into(),
            y_label: "return".into(),
            series: vec![Series {
                name: "robust".into(),
                points: vec![(1.0, -0.5), (2.0, 0.1), (3.0, 0.9)],
                band: vec![(1.0, -0.8, -0.2), (2.0, -0.1, 0.3), (3.0, 0.7, 1.0)],
                colour: PALETTE[0],
            }],
        };
        let bytes = png(&[chart.clone(), chart], 400, 300).unwrap();
        let img = image::load_from_memory(&bytes).unwrap();
        assert_eq!((img.width(), img.height()), (800, 300));
    }
}

//! The report's figures as PNG bytes: grouped bars per song, and a song's
//! joint speed over time with the music's beats marked. Drawn with plotters'
//! bitmap backend; text uses the bundled DejaVu Sans Mono through ab_glyph,
//! so no system font is needed.

use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::features::FPS;

/// The typeface of every label.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSansMono.ttf");

/// The family name the font is registered under.
const FAMILY: &str = "sans-serif";

/// Colour of the real dance's bars and curves.
const REAL: RGBColor = RGBColor(55, 110, 180);
/// Colour of the generated dance's.
const GENERATED: RGBColor = RGBColor(230, 120, 30);
/// Colour of the music's beat marks.
const BEAT: RGBColor = RGBColor(200, 200, 200);

/// A figure that could not be drawn or encoded.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw the figure {name}: {message}")]
pub struct PlotError {
    /// The figure.
    pub name: String,
    /// What went wrong.
    pub message: String,
}

fn font_ready() -> bool {
    static READY: OnceLock<bool> = OnceLock::new();
    *READY.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT).is_ok())
}

/// Draws on a white RGB canvas of `size` and encodes it as PNG.
fn png(
    name: &str,
    size: (u32, u32),
    draw: impl FnOnce(DrawingArea<BitMapBackend, plotters::coord::Shift>) -> Result<(), String>,
) -> Result<Vec<u8>, PlotError> {
    let err = |message: String| PlotError {
        name: name.to_string(),
        message,
    };
    if !font_ready() {
        return Err(err("the bundled font is not a valid font".into()));
    }
    let mut pixels = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        draw(root.clone()).map_err(err)?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, size.0, size.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| err(e.to_string()))?;
    writer
        .write_image_data(&pixels)
        .map_err(|e| err(e.to_string()))?;
    writer.finish().map_err(|e| err(e.to_string()))?;
    Ok(out)
}

/// Grouped bars: per song, one bar for the real dance and one for the
/// generated one, with a legend.
pub fn song_bars(
    name: &str,
    title: &str,
    songs: &[String],
    real: &[f64],
    generated: &[f64],
) -> Result<Vec<u8>, PlotError> {
    png(name, (900, 420), |root| {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        let top = real
            .iter()
            .chain(generated)
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max);
        let top = if top > 0.0 { top * 1.15 } else { 1.0 };
        let n = songs.len().max(1);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FAMILY, 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5f64..n as f64 - 0.5, 0.0f64..top)
            .map_err(|x| e(&x))?;
        let label = |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                songs.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(WHITE)
            .x_labels(n)
            .x_label_formatter(&label)
            .label_style((FAMILY, 14))
            .draw()
            .map_err(|x| e(&x))?;
        for (k, (values, colour, legend)) in
            [(real, REAL, "real"), (generated, GENERATED, "generated")]
                .into_iter()
                .enumerate()
        {
            let bars = values.iter().enumerate().map(move |(i, &v)| {
                let x0 = i as f64 - 0.4 + 0.4 * k as f64;
                Rectangle::new([(x0, 0.0), (x0 + 0.38, v.max(0.0))], colour.filled())
            });
            chart
                .draw_series(bars)
                .map_err(|x| e(&x))?
                .label(legend)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 12, y + 6)], colour.filled())
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|x| e(&x))?;
        Ok(())
    })
}

/// A song's smoothed mean joint speed (cm/s) over its first `seconds`: the
/// real dance above, the generated one below (each on its own scale), the
/// music's beats as grey lines.
pub fn speed_over_time(
    name: &str,
    song: &str,
    real: &[f64],
    generated: &[f64],
    beats: &[usize],
    seconds: f64,
) -> Result<Vec<u8>, PlotError> {
    png(name, (900, 520), |root| {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        let frames = ((seconds * FPS) as usize).min(real.len().max(generated.len()));
        let end = frames as f64 / FPS;
        let panels = root.split_evenly((2, 1));
        for (panel, (values, colour, who)) in panels
            .iter()
            .zip([(real, REAL, "real"), (generated, GENERATED, "generated")])
        {
            let shown = &values[..frames.min(values.len())];
            let top = shown.iter().copied().fold(0.0f64, f64::max);
            let top = if top > 0.0 { top * 1.1 } else { 1.0 };
            let mut chart = ChartBuilder::on(panel)
                .caption(
                    format!("{song}, {who}: mean joint speed in the room (cm/s), beats in grey"),
                    (FAMILY, 16),
                )
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0f64..end.max(1.0 / FPS), 0.0f64..top)
                .map_err(|x| e(&x))?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("s")
                .label_style((FAMILY, 13))
                .draw()
                .map_err(|x| e(&x))?;
            let marks = beats.iter().filter(|&&b| b < frames).map(|&b| {
                let t = b as f64 / FPS;
                PathElement::new(vec![(t, 0.0), (t, top)], BEAT.stroke_width(1))
            });
            chart.draw_series(marks).map_err(|x| e(&x))?;
            let line = shown.iter().enumerate().map(|(t, &v)| (t as f64 / FPS, v));
            chart
                .draw_series(LineSeries::new(line, colour.stroke_width(2)))
                .map_err(|x| e(&x))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_are_png_files_with_text_drawn() {
        let songs = vec!["A".to_string(), "B".to_string()];
        let bytes = song_bars("t.png", "test", &songs, &[1.0, 2.0], &[0.5, 0.0]).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        let speed: Vec<f64> = (0..100).map(|t| (t as f64 / 5.0).sin().abs()).collect();
        let bytes = speed_over_time("s.png", "A", &speed, &speed, &[10, 20], 3.0).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
    }
}

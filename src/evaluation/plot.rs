//! The report's figures as PNG bytes: grouped bars per song, a song's
//! joint speed over time with the music's beats marked, and contact sheets
//! of stick figures, a generated dance above the real one. Drawn with plotters'
//! bitmap backend; text uses the bundled DejaVu Sans Mono through ab_glyph,
//! so no system font is needed.

use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::features::FPS;
use crate::measure::tells::Heads;
use crate::skeleton::Bone;

/// The typeface of every label.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSansMono.ttf");

/// The family name the font is registered under.
const FAMILY: &str = "sans-serif";

/// Colour of the first series (the real dance) and of the ones after it
/// (the methods), in turn.
const COLOURS: [RGBColor; 6] = [
    RGBColor(55, 110, 180),
    RGBColor(230, 120, 30),
    RGBColor(60, 160, 80),
    RGBColor(200, 60, 60),
    RGBColor(140, 90, 180),
    RGBColor(120, 120, 120),
];

/// One named series of values.
pub type Series<'a> = (&'a str, &'a [f64]);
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

/// Grouped bars: per song, one bar for each series (the real dance first,
/// then the methods), with a legend.
pub fn song_bars(
    name: &str,
    title: &str,
    songs: &[String],
    series: &[Series<'_>],
) -> Result<Vec<u8>, PlotError> {
    png(name, (900, 420), |root| {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        let top = series
            .iter()
            .flat_map(|(_, v)| v.iter())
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
        let width = 0.8 / series.len().max(1) as f64;
        for (k, &(legend, values)) in series.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let bars = values.iter().enumerate().map(move |(i, &v)| {
                let x0 = i as f64 - 0.4 + width * k as f64;
                Rectangle::new(
                    [(x0, 0.0), (x0 + 0.95 * width, v.max(0.0))],
                    colour.filled(),
                )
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

/// A song's smoothed mean joint speed (cm/s) over its first `seconds`, one
/// panel a series (the real dance on top, then the methods), each on its
/// own scale, the music's beats as grey lines.
pub fn speed_over_time(
    name: &str,
    song: &str,
    series: &[Series<'_>],
    beats: &[usize],
    seconds: f64,
) -> Result<Vec<u8>, PlotError> {
    let height = 60 + 230 * series.len().max(1) as u32;
    png(name, (900, height), |root| {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        let longest = series.iter().map(|(_, v)| v.len()).max().unwrap_or(0);
        let frames = ((seconds * FPS) as usize).min(longest);
        let end = frames as f64 / FPS;
        let panels = root.split_evenly((series.len().max(1), 1));
        for (k, (panel, &(who, values))) in panels.iter().zip(series).enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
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

/// A contact sheet: one row of stick figures a dance (the generated one
/// above the real one), at `frames` of each, seen from the front of the
/// room (+Z towards the camera, X to the right), each figure centred on its
/// hips, all at one scale; the feet's floor as a grey line.
pub fn contact_sheet(
    name: &str,
    title: &str,
    rows: &[(&str, &[Heads])],
    frames: &[usize],
) -> Result<Vec<u8>, PlotError> {
    const CELL: (u32, u32) = (150, 230);
    let width = 40 + CELL.0 * frames.len().max(1) as u32;
    let height = 40 + (CELL.1 + 24) * rows.len().max(1) as u32;
    png(name, (width, height), |root| {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        root.titled(title, (FAMILY, 18)).map_err(|x| e(&x))?;
        let body = root.margin(34, 6, 20, 20);
        let bands = body.split_evenly((rows.len().max(1), 1));
        for (k, (band, &(who, heads))) in bands.iter().zip(rows).enumerate() {
            let colour = COLOURS[(k + 1) % COLOURS.len()];
            let (label, cells) = band.split_vertically(22);
            label
                .draw(&Text::new(who.to_string(), (0, 2), (FAMILY, 15)))
                .map_err(|x| e(&x))?;
            let floor = heads
                .iter()
                .flat_map(|h| h.iter().map(|p| p.y))
                .fold(f32::INFINITY, f32::min);
            for (cell, &f) in cells
                .split_evenly((1, frames.len().max(1)))
                .iter()
                .zip(frames)
            {
                let Some(h) = heads.get(f) else { continue };
                let hips = h[Bone::Hips.index()];
                let mut chart = ChartBuilder::on(cell)
                    .margin(4)
                    .build_cartesian_2d(-0.9f32..0.9, floor - 0.05..floor + 2.05)
                    .map_err(|x| e(&x))?;
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(-0.9, floor), (0.9, floor)],
                        BEAT.stroke_width(1),
                    )))
                    .map_err(|x| e(&x))?;
                let bones = Bone::ALL.into_iter().filter_map(|b| {
                    let p = b.parent()?;
                    let (a, z) = (h[p.index()], h[b.index()]);
                    Some(PathElement::new(
                        vec![(a.x - hips.x, a.y), (z.x - hips.x, z.y)],
                        colour.stroke_width(3),
                    ))
                });
                chart.draw_series(bones).map_err(|x| e(&x))?;
                let t = f as f64 / FPS;
                cell.draw(&Text::new(format!("{t:.1} s"), (4, 4), (FAMILY, 12)))
                    .map_err(|x| e(&x))?;
            }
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
        let bars = [
            ("real", &[1.0, 2.0][..]),
            ("m", &[0.5, 0.0][..]),
            ("n", &[0.2, 3.0][..]),
        ];
        let bytes = song_bars("t.png", "test", &songs, &bars).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        let speed: Vec<f64> = (0..100).map(|t| (t as f64 / 5.0).sin().abs()).collect();
        let curves = [("real", speed.as_slice()), ("m", speed.as_slice())];
        let bytes = speed_over_time("s.png", "A", &curves, &[10, 20], 3.0).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        let standing: Vec<Heads> = (0..30)
            .map(|k| {
                std::array::from_fn(|b| glam::Vec3::new(0.01 * b as f32, 0.07 * b as f32, k as f32))
            })
            .collect();
        let rows = [
            ("generated", standing.as_slice()),
            ("real", standing.as_slice()),
        ];
        let bytes = contact_sheet("c.png", "A", &rows, &[0, 10, 20]).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
    }
}

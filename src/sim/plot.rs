//! PNG plot of a run: speed and grade, slip per wheel against the setpoint, torque command,
//! sinkage, slip phase — one panel each, time on the x axis.

use super::Sample;
use crate::vehicle::N_WHEELS;
use plotters::prelude::*;
use std::path::Path;

/// Default font: Debian's `fonts-dejavu-core`.
pub const DEFAULT_FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// One colour and name per wheel, in wheel order.
pub const COLORS: [RGBColor; N_WHEELS] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];
pub const NAMES: [&str; N_WHEELS] = ["front left", "front right", "rear left", "rear right"];

/// Plot errors are reported as text (plotters' error types are generic over the backend).
pub fn plot_run(samples: &[Sample], title: &str, png: &Path, font: &Path) -> Result<(), String> {
    if samples.len() < 2 {
        return Err("nothing to plot: fewer than two samples".into());
    }
    let per_wheel = |f: &dyn Fn(&Sample, usize) -> f64| -> Series {
        (0..N_WHEELS)
            .map(|i| {
                (
                    NAMES[i].to_string(),
                    COLORS[i],
                    samples.iter().map(|s| (s.time, f(s, i))).collect(),
                    false,
                )
            })
            .collect()
    };
    let mut slip = per_wheel(&|s, i| s.slip[i]);
    slip.push((
        "setpoint s*".into(),
        BLACK,
        samples.iter().map(|s| (s.time, s.slip_setpoint)).collect(),
        true,
    ));
    let figures: Vec<(&str, Series)> = vec![
        (
            "chassis speed (m/s)",
            vec![(
                "speed".into(),
                BLACK,
                samples.iter().map(|s| (s.time, s.speed)).collect(),
                false,
            )],
        ),
        (
            "grade (deg)",
            vec![(
                "grade".into(),
                RGBColor(120, 80, 20),
                samples
                    .iter()
                    .map(|s| (s.time, s.grade.to_degrees()))
                    .collect(),
                false,
            )],
        ),
        ("slip (–)", slip),
        (
            "motor torque command (N·m)",
            per_wheel(&|s, i| s.torque_command[i]),
        ),
        ("sinkage (mm)", per_wheel(&|s, i| 1e3 * s.sinkage[i])),
        (
            "phase (−1 braking, 0 rising, 1 transitional, 2 high-sinkage)",
            per_wheel(&|s, i| s.phase[i] as f64 + 0.04 * i as f64),
        ),
    ];
    draw_panels(title, png, font, (1200, 1500), figures)
}

/// One curve: its legend name, colour, points (x, y) and whether it is dashed.
pub type Series = Vec<(String, RGBColor, Vec<(f64, f64)>, bool)>;

/// Panels stacked top to bottom, time on each x axis; a panel whose label starts with
/// "phase" gets the slip phases' fixed y range.
pub fn draw_panels(
    title: &str,
    png: &Path,
    font: &Path,
    size: (u32, u32),
    figures: Vec<(&str, Series)>,
) -> Result<(), String> {
    let bytes = std::fs::read(font).map_err(|e| format!("font {}: {e}", font.display()))?;
    // plotters keeps fonts for the process lifetime: leaking the bytes is the intended use.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).map_err(|_| {
        format!(
            "font {}: not a usable TrueType/OpenType font",
            font.display()
        )
    })?;
    let (mut t0, mut t1) = (f64::INFINITY, f64::NEG_INFINITY);
    for (_, series) in &figures {
        for (_, _, pts, _) in series {
            for &(t, _) in pts {
                t0 = t0.min(t);
                t1 = t1.max(t);
            }
        }
    }
    if !(t0.is_finite() && t1.is_finite()) {
        return Err("nothing to plot".into());
    }
    let t1 = t1.max(t0 + 1e-9);
    let root = BitMapBackend::new(png, size).into_drawing_area();
    let e = |e: &dyn std::fmt::Display| e.to_string();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let root = root.titled(title, ("sans-serif", 26)).map_err(|x| e(&x))?;
    let panels = root.split_evenly((figures.len(), 1));
    for (area, (label, series)) in panels.iter().zip(figures) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (_, _, pts, _) in &series {
            for &(_, y) in pts.iter().filter(|p| p.1.is_finite()) {
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(format!("{label}: non-finite data"));
        }
        if label.starts_with("phase") {
            (lo, hi) = (-1.0, 2.12);
        }
        let pad = ((hi - lo) * 0.08).max(1e-3);
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .caption(label, ("sans-serif", 18))
            .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|x| e(&x))?;
        let multi = series.len() > 1;
        for (name, color, pts, dashed) in series {
            let pts: Vec<(f64, f64)> = pts.into_iter().filter(|p| p.1.is_finite()).collect();
            let style = ShapeStyle::from(&color).stroke_width(if dashed { 1 } else { 2 });
            let drawn = if dashed {
                chart.draw_series(DashedLineSeries::new(pts, 6, 4, style))
            } else {
                chart.draw_series(LineSeries::new(pts, style))
            }
            .map_err(|x| e(&x))?;
            if multi {
                drawn.label(name).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
            }
        }
        if multi {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 12))
                .draw()
                .map_err(|x| e(&x))?;
        }
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

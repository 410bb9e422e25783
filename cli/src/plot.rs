//! SVG plots on `plotters` (SVG backend only: text is emitted as SVG
//! `<text>` elements, so no font is loaded at plot time): lines, point
//! clouds and shaded bands.

use super::args::Law;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;

/// Line style of a series: one per controller plus the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// GIC-1: red, solid, wide (drawn first of the controllers, so a curve
    /// on top of it leaves a red rim).
    Gic1,
    /// GIC-2 (published): blue, dashed, medium.
    Gic2,
    /// GIC-2 with the exact gradient: dark green, dotted, thin, on top.
    Gic2Exact,
    /// Desired trajectory: a wide light-grey band under every curve.
    Reference,
    /// The `i`-th curve of a family (joints of a group, quantities of one
    /// run): solid, colour `i` of a fixed palette (wraps after 7).
    Palette(u8),
    /// A bound drawn as a line (torque or speed limit): grey, dashed, thin.
    Limit,
    /// A statistic over runs (a median): black, solid.
    Statistic,
    /// `gic safety`'s plain law: light blue, wide, solid (drawn first, so
    /// the other two show on it where they coincide).
    LawPlain,
    /// `gic safety`'s clip law: orange, dashed.
    LawClip,
    /// `gic safety`'s safe law: black, dotted.
    LawSafe,
}

impl Style {
    /// Style of a controller.
    pub fn of_controller(law: Law) -> Style {
        match law {
            Law::Gic1 => Style::Gic1,
            Law::Gic2 => Style::Gic2,
            Law::Gic2Exact => Style::Gic2Exact,
        }
    }

    fn color(self) -> RGBColor {
        match self {
            Style::Gic1 => RGBColor(214, 39, 40),
            Style::Gic2 => RGBColor(31, 119, 180),
            Style::Gic2Exact => RGBColor(0, 128, 0),
            Style::Reference => RGBColor(170, 170, 170),
            Style::Palette(i) => PALETTE[usize::from(i) % PALETTE.len()],
            Style::Limit => RGBColor(110, 110, 110),
            Style::Statistic => BLACK,
            Style::LawPlain => RGBColor(140, 190, 235),
            Style::LawClip => RGBColor(230, 110, 0),
            Style::LawSafe => BLACK,
        }
    }

    fn width(self) -> u32 {
        match self {
            Style::Gic1 => 4,
            Style::Reference => 7,
            Style::Gic2
            | Style::Palette(_)
            | Style::Statistic
            | Style::LawClip
            | Style::LawSafe => 2,
            Style::Gic2Exact | Style::Limit => 1,
            Style::LawPlain => 6,
        }
    }

    /// Dash length and gap in pixels; `None` for solid.
    fn dashes(self) -> Option<(i32, i32)> {
        match self {
            Style::Gic1
            | Style::Palette(_)
            | Style::Statistic
            | Style::Reference
            | Style::LawPlain => None,
            Style::Gic2 => Some((8, 5)),
            Style::Gic2Exact => Some((2, 3)),
            Style::LawClip => Some((10, 6)),
            Style::LawSafe => Some((2, 4)),
            Style::Limit => Some((9, 5)),
        }
    }

    /// Drawing order: the reference band first, then the controllers from
    /// the widest to the thinnest line, so coinciding curves all show.
    fn layer(self) -> u8 {
        match self {
            Style::Reference => 0,
            Style::Gic1 => 1,
            Style::Gic2 => 2,
            Style::Gic2Exact => 3,
            _ => 4,
        }
    }

    /// How the legend names the style, so the reader knows which line is
    /// which where they coincide.
    pub fn legend_note(self) -> &'static str {
        match self {
            Style::Gic1 => " (solid, wide)",
            Style::Gic2 => " (dashed)",
            Style::Gic2Exact => " (dotted, on top)",
            Style::Reference => " (grey band)",
            _ => "",
        }
    }
}

/// A tick label: at most 9 decimals, no trailing zeros, no `-0`
/// (`300`, `0.25`, `-0.001`, `2e-7` for ticks below 1e−4).
pub fn tick(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 || v.abs() < 1e-12 {
        return "0".into();
    }
    if v.abs() < 1e-4 || v.abs() >= 1e7 {
        let s = format!("{:.3e}", v);
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{e}");
    }
    let s = format!("{v:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// `points` without consecutive repeats (a zero-length dash or segment
/// makes resvg's stroker fail).
fn distinct(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(points.len());
    for p in points {
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    out
}

/// Colours of [`Style::Palette`]: purple, orange, teal, brown, pink, olive,
/// dark grey (apart from the controllers' red, blue and green).
const PALETTE: [RGBColor; 7] = [
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(128, 128, 0),
    RGBColor(70, 70, 70),
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kind {
    /// Polylines through the points of each segment, in the style's dashes.
    #[default]
    Line,
    /// One small translucent dot per point (the style's colour).
    Points,
    /// A shaded area: `segments[0]` is the lower edge, `segments[1]` the
    /// upper edge, both in increasing x (the style's colour, light).
    Band,
}

/// One curve, possibly broken into several polyline segments.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Line style.
    pub style: Style,
    /// Polylines in data coordinates (non-finite points are dropped).
    pub segments: Vec<Vec<(f64, f64)>>,
    /// Line, points or band.
    pub kind: Kind,
}

impl Series {
    /// A single unbroken curve.
    pub fn line(label: impl Into<String>, style: Style, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            style,
            segments: vec![points],
            kind: Kind::Line,
        }
    }

    /// A polyline broken into `segments` (a gap between consecutive ones).
    pub fn broken(
        label: impl Into<String>,
        style: Style,
        segments: Vec<Vec<(f64, f64)>>,
    ) -> Series {
        Series {
            label: label.into(),
            style,
            segments,
            kind: Kind::Line,
        }
    }

    /// A cloud of points.
    pub fn points(label: impl Into<String>, style: Style, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            style,
            segments: vec![points],
            kind: Kind::Points,
        }
    }

    /// The area between `lower` and `upper` (same x values, increasing).
    pub fn band(
        label: impl Into<String>,
        style: Style,
        lower: Vec<(f64, f64)>,
        upper: Vec<(f64, f64)>,
    ) -> Series {
        Series {
            label: label.into(),
            style,
            segments: vec![lower, upper],
            kind: Kind::Band,
        }
    }
}

/// One chart: title, axis labels (with units) and its curves.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Caption above the chart.
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
    /// Corner of the legend box.
    pub legend: Legend,
    /// Fixed vertical range; `None`: the data's range, padded. Curves are
    /// not clipped here: pass them through [`clip_y`] first.
    pub y_range: Option<(f64, f64)>,
}

/// Where a panel's legend goes (pick an empty corner).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Top right.
    #[default]
    UpperRight,
    /// Top centre.
    UpperMiddle,
    /// Bottom right.
    LowerRight,
    /// Top left.
    UpperLeft,
}

fn finite(p: &(f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

fn padded_range(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 1e-12 * (lo.abs() + hi.abs()).max(1e-300) {
        0.05 * span
    } else {
        1e-3 * lo.abs().max(1.0)
    };
    (lo - pad, hi + pad)
}

fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in panel
        .series
        .iter()
        .flat_map(|s| s.segments.iter().flatten())
        .filter(|p| finite(p))
    {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y0 = y0.min(p.1);
        y1 = y1.max(p.1);
    }
    let x = if x0.is_finite() && x1 > x0 {
        (x0, x1)
    } else {
        padded_range(x0, x1)
    };
    let y = match panel.y_range {
        Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => (lo, hi),
        _ => padded_range(y0, y1),
    };
    (x, y)
}

/// Gives every panel of `panels` one vertical range, the union of their
/// own (padded, or fixed) ranges, so that panels meant to be compared side
/// by side are read on one scale. Panels without data keep theirs out of
/// the union.
pub fn share_y(panels: &mut [Panel]) {
    let has_data = |p: &Panel| {
        p.series
            .iter()
            .flat_map(|s| s.segments.iter().flatten())
            .any(finite)
    };
    let (lo, hi) = panels
        .iter()
        .filter(|p| has_data(p))
        .map(|p| bounds(p).1)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (a, b)| {
            (lo.min(a), hi.max(b))
        });
    if lo < hi {
        for p in panels {
            p.y_range = Some((lo, hi));
        }
    }
}

/// The parts of the polyline `points` with `lo ≤ y ≤ hi`, each piece ending
/// where the curve crosses a bound (linear interpolation), so that a curve
/// leaving a fixed [`Panel::y_range`] stops at its edge instead of being
/// drawn outside the chart. A non-finite point breaks the curve.
pub fn clip_y(points: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false; // the last piece ends at the previous point
    let inside = |y: f64| (lo..=hi).contains(&y);
    if let [p] = points {
        if finite(p) && inside(p.1) {
            out.push(vec![*p]);
        }
        return out;
    }
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        if !(finite(&a) && finite(&b)) {
            open = false;
            continue;
        }
        let dy = b.1 - a.1;
        let (t0, t1) = if dy == 0.0 {
            if inside(a.1) {
                (0.0, 1.0)
            } else {
                (1.0, 0.0)
            }
        } else {
            let (s0, s1) = ((lo - a.1) / dy, (hi - a.1) / dy);
            (s0.min(s1).max(0.0), s0.max(s1).min(1.0))
        };
        if t0 > t1 {
            open = false;
            continue;
        }
        let at = |t: f64| {
            if t == 0.0 {
                a
            } else if t == 1.0 {
                b
            } else {
                (a.0 + t * (b.0 - a.0), (a.1 + t * dy).clamp(lo, hi))
            }
        };
        match out.last_mut() {
            Some(piece) if open && t0 == 0.0 => piece.push(at(t1)),
            _ => out.push(vec![at(t0), at(t1)]),
        }
        open = t1 == 1.0;
    }
    out
}

/// Draws `panels` in a grid of `columns` columns, each panel `size` pixels,
/// into an SVG file at `path`.
pub fn write_svg(
    path: &Path,
    panels: &[Panel],
    columns: usize,
    size: (u32, u32),
) -> Result<(), String> {
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns).max(1);
    let root =
        SVGBackend::new(path, (size.0 * columns as u32, size.1 * rows as u32)).into_drawing_area();
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let areas = root.split_evenly((rows, columns));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        draw_panel(area, panel).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    drop(areas);
    drop(root);
    let svg = std::fs::read_to_string(path).map_err(|e| err(&e))?;
    std::fs::write(path, without_degenerate_polylines(&svg)).map_err(|e| err(&e))?;
    Ok(())
}

/// `svg` without the `<polyline>`s whose points all coincide: the dashed
/// series' rounding leaves zero-length dashes, which draw nothing and make
/// resvg's stroker fail ("path stroking failed").
pub fn without_degenerate_polylines(svg: &str) -> String {
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    while let Some(i) = rest.find("<polyline") {
        out.push_str(&rest[..i]);
        let tail = &rest[i..];
        let end = tail.find("/>").map_or(tail.len(), |e| e + 2);
        let element = &tail[..end];
        let points: Vec<&str> = element
            .split("points=\"")
            .nth(1)
            .and_then(|p| p.split('"').next())
            .map_or(Vec::new(), |p| p.split_whitespace().collect());
        let degenerate = points.windows(2).all(|w| w[0] == w[1]);
        if !degenerate {
            out.push_str(element);
        }
        rest = &tail[end..];
    }
    out.push_str(rest);
    out
}

/// What a panel without a finite point shows.
pub const NO_DATA: &str = "no data: no run reached this plot (see the table)";

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn draw_panel(area: &Area<'_>, panel: &Panel) -> Result<(), Box<dyn std::error::Error + 'static>> {
    let ((x0, x1), (y0, y1)) = bounds(panel);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 20))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(62)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .x_labels(8)
        .y_labels(7)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(|e| e.to_string())?;
    let drawn = panel
        .series
        .iter()
        .flat_map(|s| s.segments.iter().flatten())
        .any(finite);
    if !drawn {
        // An empty panel says so rather than showing bare axes.
        let style = ("sans-serif", 20).into_font().color(&BLACK.mix(0.6));
        chart
            .draw_series(std::iter::once(Text::new(
                NO_DATA,
                (x0 + 0.05 * (x1 - x0), 0.5 * (y0 + y1)),
                style,
            )))
            .map_err(|e| e.to_string())?;
    }
    let mut order: Vec<&Series> = panel.series.iter().collect();
    order.sort_by_key(|s| s.style.layer());
    for s in order {
        let color = s.style.color();
        let style = ShapeStyle::from(&color).stroke_width(s.style.width());
        match s.kind {
            Kind::Points => {
                let pts: Vec<(f64, f64)> = s
                    .segments
                    .iter()
                    .flatten()
                    .copied()
                    .filter(finite)
                    .collect();
                if pts.is_empty() {
                    continue;
                }
                let dot = ShapeStyle::from(&color.mix(0.45)).filled();
                let anno = chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 2, dot)))
                    .map_err(|e| e.to_string())?;
                if !s.label.is_empty() {
                    anno.label(s.label.as_str()).legend(move |(x, y)| {
                        Circle::new((x + 12, y), 3, ShapeStyle::from(&color.mix(0.6)).filled())
                    });
                }
            }
            Kind::Band => {
                let (Some(lower), Some(upper)) = (s.segments.first(), s.segments.get(1)) else {
                    continue;
                };
                let mut outline: Vec<(f64, f64)> = lower.iter().copied().filter(finite).collect();
                outline.extend(upper.iter().rev().copied().filter(finite));
                if outline.len() < 3 {
                    continue;
                }
                let fill = ShapeStyle::from(&color.mix(0.18)).filled();
                let anno = chart
                    .draw_series(std::iter::once(Polygon::new(outline, fill)))
                    .map_err(|e| e.to_string())?;
                if !s.label.is_empty() {
                    anno.label(s.label.as_str()).legend(move |(x, y)| {
                        Rectangle::new(
                            [(x, y - 5), (x + 24, y + 5)],
                            ShapeStyle::from(&color.mix(0.25)).filled(),
                        )
                    });
                }
            }
            Kind::Line => {
                let mut labelled = false;
                for seg in &s.segments {
                    let pts = distinct(seg.iter().copied().filter(finite).collect());
                    if pts.len() < 2 {
                        continue;
                    }
                    let anno = match s.style.dashes() {
                        None => chart
                            .draw_series(LineSeries::new(pts, style))
                            .map_err(|e| e.to_string())?,
                        Some((dash, gap)) => chart
                            .draw_series(DashedLineSeries::new(pts, dash, gap, style))
                            .map_err(|e| e.to_string())?,
                    };
                    if !labelled && !s.label.is_empty() {
                        labelled = true;
                        let st = s.style;
                        let label = format!("{}{}", s.label, st.legend_note());
                        anno.label(label).legend(move |(x, y)| {
                            let style = ShapeStyle::from(&st.color()).stroke_width(st.width());
                            // A solid sample is one dash as long as the sample.
                            let (dash, gap) = st.dashes().unwrap_or((24, 1));
                            DashedPathElement::new(vec![(x, y), (x + 24, y)], dash, gap, style)
                        });
                    }
                }
            }
        }
    }
    chart
        .configure_series_labels()
        .position(match panel.legend {
            Legend::UpperRight => SeriesLabelPosition::UpperRight,
            Legend::UpperMiddle => SeriesLabelPosition::UpperMiddle,
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        })
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compared_panels_share_one_y_scale() {
        let panel = |pts: Vec<(f64, f64)>| Panel {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series::line("a", Style::Reference, pts)],
            legend: Legend::default(),
            y_range: None,
        };
        let mut panels = vec![
            panel(vec![(0.0, 0.0), (1.0, 30.0)]),
            panel(vec![(0.0, 0.0), (1.0, 99.0)]),
            panel(vec![]),
        ];
        let own: Vec<(f64, f64)> = panels.iter().map(|p| bounds(p).1).collect();
        assert!(own[0].1 < own[1].1, "different before: {own:?}");
        share_y(&mut panels);
        let shared = panels[0].y_range.unwrap();
        for p in &panels {
            assert_eq!(p.y_range, Some(shared));
            assert_eq!(bounds(p).1, shared);
        }
        // The union of the two with data: the empty one adds nothing.
        assert_eq!(shared, (own[0].0.min(own[1].0), own[1].1));
    }

    #[test]
    fn a_panel_without_data_says_so() {
        let dir = std::env::temp_dir().join(format!("gic-plot-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let panel = |series| Panel {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series,
            legend: Legend::default(),
            y_range: None,
        };
        let nan = vec![(0.0, f64::NAN), (1.0, f64::NAN)];
        for (k, (series, empty)) in [
            (vec![], true),
            (vec![Series::line("a", Style::Reference, vec![])], true),
            (vec![Series::line("a", Style::Reference, nan)], true),
            (
                vec![Series::line(
                    "a",
                    Style::Reference,
                    vec![(0.0, 1.0), (1.0, 2.0)],
                )],
                false,
            ),
        ]
        .into_iter()
        .enumerate()
        {
            let path = dir.join(format!("{k}.svg"));
            write_svg(&path, &[panel(series)], 1, (400, 300)).unwrap();
            let svg = std::fs::read_to_string(&path).unwrap();
            assert_eq!(svg.contains(NO_DATA), empty, "case {k}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn svg_has_labels_and_one_path_per_style() {
        let path = std::env::temp_dir().join(format!("gic-plot-test-{}.svg", std::process::id()));
        let xs: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
        let panel = Panel {
            title: "demo".into(),
            x_label: "time t [s]".into(),
            y_label: "x [m]".into(),
            series: vec![
                Series::line(
                    "GIC-1",
                    Style::Gic1,
                    xs.iter().map(|&x| (x, x.sin())).collect(),
                ),
                Series::line(
                    "ref",
                    Style::Reference,
                    xs.iter().map(|&x| (x, f64::NAN)).collect(),
                ),
            ],
            legend: Legend::default(),
            y_range: None,
        };
        write_svg(&path, &[panel.clone(), panel], 2, (400, 300)).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert!(svg.starts_with("<svg"));
        assert_eq!(svg.matches(">\ntime t [s]\n<").count(), 2);
        assert_eq!(svg.matches(">\nGIC-1 (solid, wide)\n<").count(), 2);
        // Red solid polyline present, all-NaN reference produced no curve.
        assert!(svg.contains("stroke=\"#D62728\""));
        assert!(!svg.contains(">\nref\n<"));
    }

    #[test]
    fn ticks_are_clean_and_degenerate_polylines_go() {
        for (v, want) in [
            (300.0, "300"),
            (-0.0, "0"),
            (0.25, "0.25"),
            (0.30000000000000004, "0.3"),
            (-0.001, "-0.001"),
            (2e-7, "2e-7"),
            (-1e-13, "0"),
        ] {
            assert_eq!(tick(v), want, "{v}");
        }
        let svg = "<svg><polyline points=\"1,2 1,2 \"/><polyline points=\"1,2 3,4 \"/></svg>";
        assert_eq!(
            without_degenerate_polylines(svg),
            "<svg><polyline points=\"1,2 3,4 \"/></svg>"
        );
    }

    #[test]
    fn clip_y_cuts_curves_at_the_bounds() {
        let zigzag = [(0.0, 0.0), (1.0, 2.0), (2.0, 0.0), (3.0, -2.0), (4.0, 0.0)];
        assert_eq!(
            clip_y(&zigzag, -1.0, 1.0),
            vec![
                vec![(0.0, 0.0), (0.5, 1.0)],
                vec![(1.5, 1.0), (2.0, 0.0), (2.5, -1.0)],
                vec![(3.5, -1.0), (4.0, 0.0)],
            ]
        );
        // Inside throughout: one piece, unchanged.
        let inside = [(0.0, 0.1), (1.0, -0.2), (2.0, 0.3)];
        assert_eq!(clip_y(&inside, -1.0, 1.0), vec![inside.to_vec()]);
        // A jump across the whole range keeps the part inside it.
        assert_eq!(
            clip_y(&[(0.0, -3.0), (1.0, 3.0)], -1.0, 1.0),
            vec![vec![(1.0 / 3.0, -1.0), (2.0 / 3.0, 1.0)]]
        );
        // Outside throughout, flat outside, NaN breaks, single points.
        assert!(clip_y(&[(0.0, 5.0), (1.0, 6.0), (2.0, 5.0)], -1.0, 1.0).is_empty());
        assert_eq!(
            clip_y(
                &[
                    (0.0, 0.0),
                    (1.0, 0.0),
                    (2.0, f64::NAN),
                    (3.0, 0.5),
                    (4.0, 0.5)
                ],
                -1.0,
                1.0
            ),
            vec![vec![(0.0, 0.0), (1.0, 0.0)], vec![(3.0, 0.5), (4.0, 0.5)]]
        );
        assert_eq!(clip_y(&[(1.0, 0.0)], -1.0, 1.0), vec![vec![(1.0, 0.0)]]);
        assert!(clip_y(&[(1.0, 2.0)], -1.0, 1.0).is_empty());
        assert!(clip_y(&[], -1.0, 1.0).is_empty());
    }
}

//! Reports of the reproduction harness: one record per run, the Markdown table shaped like
//! the paper's Table I, CSV, and plots (SVG and PNG, log scale).

use std::path::Path;

use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use crate::Error;

/// One run of one scenario under one engine and encoding, as the harness saw it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct RunRecord {
    /// Scenario name.
    pub scenario: String,
    /// `symbolic` or `explicit`.
    pub engine: String,
    /// Encoding (or `explicit`).
    pub encoding: String,
    /// Ordering description (symbolic engine).
    pub ordering: Option<String>,
    /// Number of blocks (scale studies).
    pub blocks: Option<usize>,
    /// `ok`, `TO` (time limit), `OOM` (memory limit), `IT` (iteration bound) or `error`.
    pub status: String,
    /// What ended a run that is not `ok`.
    pub message: Option<String>,
    /// Wall-clock seconds of the run (child process, as the harness measured it).
    pub time_s: Option<f64>,
    /// Peak resident memory of the child process.
    pub peak_rss_bytes: Option<u64>,
    /// The computed Pmax.
    pub pmax: Option<f64>,
    /// Reachable MDP states.
    pub mdp_states: Option<u128>,
    /// Reachable product states.
    pub product_states: Option<u128>,
    /// Value-iteration iterations.
    pub iterations: Option<u64>,
    /// Nodes of the transition ADD.
    pub dd_transition: Option<u64>,
    /// Nodes of the reachable-state BDD.
    pub dd_reachable: Option<u64>,
    /// Peak live nodes.
    pub dd_peak: Option<u64>,
}

impl RunRecord {
    /// The column of a combination: `engine` for the explicit engine, else the encoding.
    pub fn combo(&self) -> String {
        if self.engine == "explicit" {
            "explicit".into()
        } else {
            self.encoding.clone()
        }
    }

    /// The time cell: seconds, or `TO` / `OOM` / `IT` / `ERR`.
    pub fn time_cell(&self) -> String {
        match self.status.as_str() {
            "ok" => fmt_secs(self.time_s.unwrap_or(0.0)),
            "error" => "ERR".into(),
            s => s.to_string(),
        }
    }

    /// Time and memory in one cell (`0.3s / 62MB`), or the status alone (`TO`) when the run
    /// did not finish.
    pub fn time_mem_cell(&self) -> String {
        match self.status.as_str() {
            "ok" => format!("{} / {}", self.time_cell(), self.mem_cell()),
            _ => self.time_cell(),
        }
    }

    /// The memory cell.
    pub fn mem_cell(&self) -> String {
        match self.status.as_str() {
            "ok" => fmt_bytes(self.peak_rss_bytes.unwrap_or(0)),
            "error" => "ERR".into(),
            s => s.to_string(),
        }
    }
}

/// Seconds for a table cell.
pub fn fmt_secs(s: f64) -> String {
    if s < 10.0 {
        format!("{s:.3}s")
    } else {
        format!("{s:.1}s")
    }
}

/// Bytes for a table cell.
pub fn fmt_bytes(b: u64) -> String {
    let mb = b as f64 / 1e6;
    if mb < 1000.0 {
        format!("{mb:.0}MB")
    } else {
        format!("{:.2}GB", mb / 1000.0)
    }
}

fn distinct(v: impl Iterator<Item = String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for s in v {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// The Markdown table shaped like Table I: a column per scenario, a `Time` row and a
/// `Size` row per encoding (and engine), `TO` / `OOM` cells where a limit ended a run.
pub fn table1(records: &[RunRecord]) -> String {
    let scen = distinct(records.iter().map(|r| r.scenario.clone()));
    let combos = distinct(records.iter().map(RunRecord::combo));
    let cell = |sc: &str, c: &str, f: &dyn Fn(&RunRecord) -> String| -> String {
        records
            .iter()
            .find(|r| r.scenario == sc && r.combo() == c)
            .map(f)
            .unwrap_or_else(|| "-".into())
    };
    let mut s = format!(
        "| | {} |\n|---|{}\n",
        scen.join(" | "),
        "---|".repeat(scen.len())
    );
    for c in &combos {
        let row: Vec<String> = scen
            .iter()
            .map(|sc| cell(sc, c, &RunRecord::time_cell))
            .collect();
        s.push_str(&format!(
            "| Time {} | {} |\n",
            capitalise(c),
            row.join(" | ")
        ));
    }
    for c in &combos {
        let row: Vec<String> = scen
            .iter()
            .map(|sc| cell(sc, c, &RunRecord::mem_cell))
            .collect();
        s.push_str(&format!(
            "| Size {} | {} |\n",
            capitalise(c),
            row.join(" | ")
        ));
    }
    s
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}

/// The records as CSV (one line per run).
pub fn csv(records: &[RunRecord]) -> String {
    let mut s = String::from("scenario,engine,encoding,blocks,status,time_s,peak_rss_bytes,pmax,mdp_states,product_states,iterations,dd_transition,dd_reachable,dd_peak,ordering\n");
    let o = |x: Option<String>| x.unwrap_or_default();
    for r in records {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},\"{}\"\n",
            r.scenario,
            r.engine,
            r.encoding,
            o(r.blocks.map(|b| b.to_string())),
            r.status,
            o(r.time_s.map(|t| format!("{t:.6}"))),
            o(r.peak_rss_bytes.map(|b| b.to_string())),
            o(r.pmax.map(|p| format!("{p:.12}"))),
            o(r.mdp_states.map(|b| b.to_string())),
            o(r.product_states.map(|b| b.to_string())),
            o(r.iterations.map(|b| b.to_string())),
            o(r.dd_transition.map(|b| b.to_string())),
            o(r.dd_reachable.map(|b| b.to_string())),
            o(r.dd_peak.map(|b| b.to_string())),
            r.ordering.clone().unwrap_or_default().replace('"', "'")
        ));
    }
    s
}

/// Makes a font available to the bitmap backend (once per process): DejaVu Sans from the
/// system's font folders.
fn ensure_font() -> Result<(), Error> {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        let candidates = [
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
            "/usr/share/fonts/dejavu/DejaVuSans.ttf",
            "/usr/share/fonts/TTF/DejaVuSans.ttf",
            "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
        ];
        for c in candidates {
            if let Ok(bytes) = std::fs::read(c) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                return plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
                    .map_err(|_| format!("cannot load the font {c}"));
            }
        }
        Err("no TrueType font found for PNG plots (install fonts-dejavu-core)".into())
    })
    .clone()
    .map_err(Error::Usage)
}

/// One series of a line plot: a name and a value per x position (`None` where the run did
/// not finish).
pub type Series = (String, Vec<Option<f64>>);

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// A line through `line` with a legend entry `name`, and a dot of `radius` at each of
/// `dots`.
fn labelled_line<DB: DrawingBackend, CT: CoordTranslate<From = (f64, f64)>>(
    chart: &mut ChartContext<'_, DB, CT>,
    name: &str,
    color: RGBColor,
    line: Vec<(f64, f64)>,
    dots: &[(f64, f64)],
    radius: u32,
) -> Result<(), String> {
    chart
        .draw_series(LineSeries::new(line, color.stroke_width(2)))
        .map_err(|e| e.to_string())?
        .label(name.to_string())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2)));
    chart
        .draw_series(dots.iter().map(|&p| Circle::new(p, radius, color.filled())))
        .map_err(|e| e.to_string())?;
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    ylabel: &str,
    x_labels: &[String],
    xdesc: &str,
    series: &[Series],
) -> Result<(), String> {
    let vals: Vec<f64> = series
        .iter()
        .flat_map(|(_, v)| v.iter().flatten().copied())
        .filter(|&x| x > 0.0)
        .collect();
    let (lo, hi) = if vals.is_empty() {
        (1e-3, 1.0)
    } else {
        (
            vals.iter().copied().fold(f64::INFINITY, f64::min),
            vals.iter().copied().fold(0.0, f64::max),
        )
    };
    // Whole decades: plotters labels a log axis cleanly only between powers of ten.
    let (lo, hi) = (
        10f64.powf((lo * 0.9).log10().floor()),
        10f64.powf((hi * 1.1).log10().ceil()),
    );
    let n = x_labels.len().max(1);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), (lo..hi).log_scale())
        .map_err(|e| e.to_string())?;
    let labels = x_labels.to_vec();
    chart
        .configure_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| {
            let i = x.round() as i64;
            if (x - i as f64).abs() < 1e-6 && i >= 0 && (i as usize) < labels.len() {
                labels[i as usize].clone()
            } else {
                String::new()
            }
        })
        .x_desc(xdesc)
        .y_desc(ylabel)
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, (name, v)) in series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        let pts: Vec<(f64, f64)> = v
            .iter()
            .enumerate()
            .filter_map(|(i, y)| y.filter(|&y| y > 0.0).map(|y| (i as f64, y)))
            .collect();
        labelled_line(&mut chart, name, color, pts.clone(), &pts, 4)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Two panels side by side (for instance time and memory), written as `stem.svg` and
/// `stem.png`.
///
/// # Errors
/// [`Error::Output`] when a file cannot be written or drawn.
pub fn plot_panels(
    stem: &Path,
    x_labels: &[String],
    xdesc: &str,
    panels: &[(&str, &str, Vec<Series>)],
) -> Result<(), Error> {
    let fail = |m: String| Error::Output {
        path: stem.display().to_string(),
        message: m,
    };
    if let Some(dir) = stem.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
    }
    ensure_font()?;
    let w = 640 * panels.len() as u32;
    let svg = stem.with_extension("svg");
    {
        let root = SVGBackend::new(&svg, (w, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (a, (t, y, s)) in areas.iter().zip(panels) {
            draw_panel(a, t, y, x_labels, xdesc, s).map_err(fail)?;
        }
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    let png = stem.with_extension("png");
    {
        let root = BitMapBackend::new(&png, (w, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (a, (t, y, s)) in areas.iter().zip(panels) {
            draw_panel(a, t, y, x_labels, xdesc, s).map_err(fail)?;
        }
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(())
}

/// Step lines on linear axes with y in [0, 1] (probabilities against a count), written as
/// the SVG file `path`; each series is a name and its points in x order.
///
/// # Errors
/// [`Error::Output`] when the file cannot be written or drawn.
pub fn plot_steps_svg(
    path: &Path,
    title: &str,
    xdesc: &str,
    ydesc: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<(), Error> {
    let fail = |m: String| Error::Output {
        path: path.display().to_string(),
        message: m,
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
    }
    ensure_font()?;
    let x1 = series
        .iter()
        .flat_map(|(_, v)| v.iter().map(|p| p.0))
        .fold(1.0, f64::max);
    let draw = || -> Result<(), String> {
        let root = SVGBackend::new(path, (720, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.25f64..x1 + 0.25, 0f64..1.05)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(xdesc)
            .y_desc(ydesc)
            .draw()
            .map_err(|e| e.to_string())?;
        for (k, (name, pts)) in series.iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            // A step: each value holds until the next count.
            let mut steps = Vec::with_capacity(2 * pts.len());
            for (i, &(x, y)) in pts.iter().enumerate() {
                steps.push((x, y));
                if let Some(&(nx, _)) = pts.get(i + 1) {
                    steps.push((nx, y));
                }
            }
            labelled_line(&mut chart, name, color, steps, pts, 3)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())
    };
    draw().map_err(fail)
}

/// A log-log scatter plot (`stem.svg` and `stem.png`), for diagram size against time.
///
/// # Errors
/// [`Error::Output`] when a file cannot be written or drawn.
pub fn plot_scatter(
    stem: &Path,
    title: &str,
    xdesc: &str,
    ydesc: &str,
    points: &[(f64, f64)],
    best: Option<(f64, f64)>,
) -> Result<(), Error> {
    let fail = |m: String| Error::Output {
        path: stem.display().to_string(),
        message: m,
    };
    let pts: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|&(x, y)| x > 0.0 && y > 0.0)
        .collect();
    let span = |f: fn(&(f64, f64)) -> f64| -> (f64, f64) {
        let v: Vec<f64> = pts.iter().map(f).collect();
        if v.is_empty() {
            (1.0, 10.0)
        } else {
            (
                v.iter().copied().fold(f64::INFINITY, f64::min) / 1.5,
                v.iter().copied().fold(0.0, f64::max) * 1.5,
            )
        }
    };
    let ((x0, x1), (y0, y1)) = (span(|p| p.0), span(|p| p.1));
    fn draw<DB: DrawingBackend>(
        root: DrawingArea<DB, plotters::coord::Shift>,
        title: &str,
        xd: &str,
        yd: &str,
        pts: &[(f64, f64)],
        best: Option<(f64, f64)>,
        r: ((f64, f64), (f64, f64)),
    ) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d((r.0 .0..r.0 .1).log_scale(), (r.1 .0..r.1 .1).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(xd)
            .y_desc(yd)
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, COLORS[0].filled())))
            .map_err(|e| e.to_string())?;
        if let Some(b) = best {
            chart
                .draw_series(std::iter::once(Circle::new(
                    b,
                    7,
                    COLORS[3].stroke_width(3),
                )))
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())
    }
    ensure_font()?;
    let svg = stem.with_extension("svg");
    draw(
        SVGBackend::new(&svg, (720, 520)).into_drawing_area(),
        title,
        xdesc,
        ydesc,
        &pts,
        best,
        ((x0, x1), (y0, y1)),
    )
    .map_err(fail)?;
    let png = stem.with_extension("png");
    draw(
        BitMapBackend::new(&png, (720, 520)).into_drawing_area(),
        title,
        xdesc,
        ydesc,
        &pts,
        best,
        ((x0, x1), (y0, y1)),
    )
    .map_err(fail)?;
    Ok(())
}

//! Storyboards: one run of a policy as a sheet of panels, a panel per step, like the
//! paper's Figs. 6-7. Each panel shows the table (named locations drawn where they rest:
//! supports at the bottom, what rests on them above, grid cells as a grid), the blocks by
//! name, the `else` tray, the gripper, the human's position, the DFA stage and the robot's
//! action.
//!
//! Written by hand as SVG text rather than with `plotters`: a storyboard is boxes and
//! labels, not a chart, and every panel carries its step, DFA state and action as
//! attributes (`data-step`, `data-dfa`, `data-action`) for whoever reads the file back.

use std::fmt::Write;

use crate::domain::{Domain, ObjId, State, ELSE, GRIPPER};

/// One panel: a state of the run and what happened there.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// The state.
    pub state: State,
    /// The DFA state after reading its label.
    pub dfa: usize,
    /// The robot's action here (`None` at the end of the run).
    pub action: Option<String>,
    /// The policy's value here, when known.
    pub value: Option<f64>,
}

/// The storyboard's headline facts.
pub struct Sheet<'a> {
    /// The title (scenario and what the run is).
    pub title: &'a str,
    /// A line under the last panel (`the task is satisfied`, ...).
    pub ending: &'a str,
    /// Which DFA states accept.
    pub accepting: &'a [bool],
}

const PANEL_W: f64 = 320.0;
const PANEL_H: f64 = 300.0;
const COLS: usize = 4;
const BLOCK_W: f64 = 44.0;
const BLOCK_H: f64 = 24.0;

/// Fill colours: an object named after a colour gets that colour; the others take these
/// in turn.
const PALETTE: [&str; 8] = [
    "#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#b07aa1", "#76b7b2", "#edc948", "#9c755f",
];
const COLOUR_NAMES: [&str; 16] = [
    "red", "green", "blue", "yellow", "orange", "purple", "pink", "brown", "black", "white",
    "grey", "gray", "cyan", "magenta", "violet", "gold",
];

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn fill(d: &Domain, o: usize) -> String {
    let name = d.objects[o].name.to_ascii_lowercase();
    match COLOUR_NAMES.iter().find(|c| name == **c) {
        Some(c) => c.to_string(),
        None => PALETTE[o % PALETTE.len()].to_string(),
    }
}

/// Text on a fill: dark on light colours.
fn ink(fill: &str) -> &'static str {
    match fill {
        "yellow" | "white" | "gold" | "cyan" | "pink" | "#edc948" | "#76b7b2" => "#222",
        _ => "#fff",
    }
}

/// `r{i}c{j}` of a grid cell.
fn grid_cell(name: &str) -> Option<(usize, usize)> {
    let rest = name.strip_prefix('r')?;
    let (r, c) = rest.split_once('c')?;
    Some((r.parse().ok()?, c.parse().ok()?))
}

/// Where each named location is drawn in a panel (relative to the panel), as the top-left
/// corner of its slot.
fn slots(d: &Domain) -> Vec<Option<(f64, f64)>> {
    let n = d.locations.len();
    let mut out = vec![None; n];
    let named: Vec<usize> = (0..n)
        .filter(|&l| l != GRIPPER as usize && l != ELSE as usize)
        .collect();
    let grid: Vec<(usize, (usize, usize))> = named
        .iter()
        .filter(|&&l| d.locations[l].rests_on.is_empty())
        .filter_map(|&l| grid_cell(&d.locations[l].name).map(|rc| (l, rc)))
        .collect();
    let in_grid = |l: usize| grid.iter().any(|(g, _)| *g == l);
    // Stacks: level 0 on the table, each location one above the highest of its supports.
    let mut level = vec![0usize; n];
    for _ in 0..n {
        for &l in &named {
            let up = d.locations[l]
                .rests_on
                .iter()
                .map(|&r| level[r as usize] + 1)
                .max()
                .unwrap_or(0);
            level[l] = up;
        }
    }
    let ground: Vec<usize> = named
        .iter()
        .copied()
        .filter(|&l| !in_grid(l) && d.locations[l].rests_on.is_empty())
        .collect();
    let step = (PANEL_W - 40.0) / (ground.len().max(1) as f64);
    let step = step.clamp(BLOCK_W + 4.0, BLOCK_W * 2.0);
    let base_y = PANEL_H - 110.0;
    let mut x = vec![0.0f64; n];
    for (i, &l) in ground.iter().enumerate() {
        x[l] = 20.0 + i as f64 * step;
        out[l] = Some((x[l], base_y));
    }
    let max_level = named.iter().map(|&l| level[l]).max().unwrap_or(0);
    for lv in 1..=max_level {
        for &l in named.iter().filter(|&&l| level[l] == lv && !in_grid(l)) {
            let sup = &d.locations[l].rests_on;
            x[l] = sup.iter().map(|&r| x[r as usize]).sum::<f64>() / sup.len().max(1) as f64;
            out[l] = Some((x[l], base_y - lv as f64 * (BLOCK_H + 4.0)));
        }
    }
    if !grid.is_empty() {
        let cols = grid.iter().map(|(_, (_, c))| c + 1).max().unwrap_or(1);
        let cell = ((PANEL_W - 40.0) / cols as f64).min(BLOCK_W + 8.0);
        for (l, (r, c)) in &grid {
            out[*l] = Some((20.0 + *c as f64 * cell, 70.0 + *r as f64 * (BLOCK_H + 10.0)));
        }
    }
    out
}

fn block(out: &mut String, d: &Domain, o: usize, x: f64, y: f64) {
    let f = fill(d, o);
    let _ = write!(
        out,
        r##"<g class="block" data-object="{name}"><rect x="{x:.1}" y="{y:.1}" width="{BLOCK_W}" height="{BLOCK_H}" rx="3" fill="{f}" stroke="#333"/><text x="{tx:.1}" y="{ty:.1}" font-size="12" text-anchor="middle" fill="{ink}">{name}</text></g>"##,
        name = esc(&d.objects[o].name),
        tx = x + BLOCK_W / 2.0,
        ty = y + BLOCK_H / 2.0 + 4.0,
        ink = ink(&f),
    );
}

/// One panel at (`ox`, `oy`).
fn panel(
    out: &mut String,
    d: &Domain,
    slots: &[Option<(f64, f64)>],
    (k, p): (usize, &Panel),
    sheet: &Sheet<'_>,
    (ox, oy): (f64, f64),
) {
    let accepting = sheet.accepting.get(p.dfa).copied().unwrap_or(false);
    let action = p.action.as_deref().unwrap_or("");
    let _ = write!(
        out,
        r##"<g class="panel" data-step="{k}" data-state="{state}" data-dfa="{dfa}" data-action="{act}" transform="translate({ox:.1},{oy:.1})"><rect x="2" y="2" width="{w}" height="{h}" rx="8" fill="{bg}" stroke="#999"/>"##,
        state = esc(&d.state_assignment(&p.state)),
        dfa = p.dfa,
        act = esc(action),
        w = PANEL_W - 4.0,
        h = PANEL_H - 4.0,
        bg = if accepting { "#eef8ee" } else { "#fafafa" },
    );
    let _ = write!(
        out,
        r##"<text x="14" y="24" font-size="15" font-weight="bold">step {k}</text><text x="{rx}" y="24" font-size="13" text-anchor="end">DFA state {q}{acc}</text>"##,
        rx = PANEL_W - 14.0,
        q = p.dfa,
        acc = if accepting { " (accepting)" } else { "" },
    );
    // The gripper, top right.
    let gx = PANEL_W - BLOCK_W - 30.0;
    let _ = write!(
        out,
        r##"<text x="{tx:.1}" y="44" font-size="11" text-anchor="middle" fill="#555">gripper</text><rect x="{x:.1}" y="48" width="{w:.1}" height="{h:.1}" fill="none" stroke="#555" stroke-dasharray="4 2"/>"##,
        tx = gx + BLOCK_W / 2.0,
        x = gx - 4.0,
        w = BLOCK_W + 8.0,
        h = BLOCK_H + 8.0,
    );
    // The table line (under the locations that rest on nothing) and the named locations.
    let table_y = PANEL_H - 110.0 + BLOCK_H;
    let on_table = slots
        .iter()
        .flatten()
        .any(|&(_, y)| (y - (PANEL_H - 110.0)).abs() < 1e-9);
    if on_table {
        let _ = write!(
            out,
            r##"<line x1="12" y1="{table_y:.1}" x2="{x2:.1}" y2="{table_y:.1}" stroke="#333" stroke-width="2"/>"##,
            x2 = PANEL_W - 12.0,
        );
    }
    for (l, slot) in slots.iter().enumerate() {
        if let Some((x, y)) = slot {
            let _ = write!(
                out,
                r##"<rect class="location" data-location="{name}" x="{x:.1}" y="{y:.1}" width="{BLOCK_W}" height="{BLOCK_H}" fill="none" stroke="#bbb" stroke-dasharray="3 2"/><text x="{tx:.1}" y="{ty:.1}" font-size="9" text-anchor="middle" fill="#999">{name}</text>"##,
                name = esc(&d.locations[l].name),
                tx = x + BLOCK_W / 2.0,
                ty = y - 2.0,
            );
        }
    }
    // The blocks where they are; `else` as a tray at the bottom left.
    let mut in_else = 0usize;
    for o in 0..d.objects.len() {
        let l = p.state.loc(o as ObjId);
        if l == GRIPPER {
            block(out, d, o, gx, 52.0);
        } else if l == ELSE {
            let x = 16.0 + (in_else % 5) as f64 * (BLOCK_W + 4.0);
            let y = PANEL_H - 70.0 + (in_else / 5) as f64 * (BLOCK_H + 2.0);
            block(out, d, o, x, y);
            in_else += 1;
        } else if let Some((x, y)) = slots[l as usize] {
            block(out, d, o, x, y);
        }
    }
    let _ = write!(
        out,
        r##"<text x="14" y="{y:.1}" font-size="10" fill="#555">else</text>"##,
        y = PANEL_H - 74.0,
    );
    // The human.
    if !d.human.positions.is_empty() {
        let pos = &d.human.positions[p.state.human() as usize].name;
        let _ = write!(
            out,
            r##"<g class="human" data-position="{pos}"><circle cx="{cx:.1}" cy="104" r="7" fill="#d4a373" stroke="#333"/><line x1="{cx:.1}" y1="111" x2="{cx:.1}" y2="128" stroke="#333" stroke-width="2"/><text x="{tx:.1}" y="144" font-size="11" text-anchor="end">human: {pos}</text></g>"##,
            pos = esc(pos),
            cx = gx + BLOCK_W / 2.0,
            tx = PANEL_W - 12.0,
        );
    }
    // The action and the value.
    let shown = match &p.action {
        Some(a) => format!("action: {a}"),
        None => sheet.ending.to_string(),
    };
    let _ = write!(
        out,
        r##"<text class="action" x="14" y="{y:.1}" font-size="13" font-weight="bold">{shown}</text>"##,
        y = PANEL_H - 14.0,
        shown = esc(&shown),
    );
    if let Some(v) = p.value {
        let _ = write!(
            out,
            r##"<text x="{x:.1}" y="{y:.1}" font-size="11" text-anchor="end" fill="#555">value {v:.4}</text>"##,
            x = PANEL_W - 14.0,
            y = PANEL_H - 32.0,
        );
    }
    out.push_str("</g>");
}

/// The storyboard of `panels` as an SVG document.
pub fn storyboard_svg(d: &Domain, sheet: &Sheet<'_>, panels: &[Panel]) -> String {
    let cols = panels.len().clamp(1, COLS);
    let rows = panels.len().div_ceil(COLS).max(1);
    let (w, h) = (cols as f64 * PANEL_W, rows as f64 * PANEL_H + 40.0);
    let mut out = format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="DejaVu Sans, Arial, sans-serif"><rect width="100%" height="100%" fill="#fff"/><text x="12" y="26" font-size="18" font-weight="bold">{title}</text>"##,
        title = esc(sheet.title),
    );
    let slots = slots(d);
    for (k, p) in panels.iter().enumerate() {
        let (c, r) = (k % COLS, k / COLS);
        panel(
            &mut out,
            d,
            &slots,
            (k, p),
            sheet,
            (c as f64 * PANEL_W, 40.0 + r as f64 * PANEL_H),
        );
    }
    out.push_str("</svg>\n");
    out
}

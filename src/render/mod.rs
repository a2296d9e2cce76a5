//! SVG rendering: force-flow diagrams, pictures of Phi's projections (Fig. 4 and 5 style
//! polygons, orthographic 3-D views), and torque atlases (heat maps).
//!
//! Each flow cell shows one arrow: the sum of the unit vectors of the tested in-plane axes
//! whose Theorem 1 verdict is determined, each signed the way the object is guaranteed to slide
//! (so x "+" and y "-" give an arrow toward +x -y; an undetermined axis adds nothing), drawn
//! at a fixed length; a circle where no in-plane axis is determined; a cross where there is no equilibrium (Phi empty); a small dot
//! where `p_G` is outside U_G. Axes are in metres, with ticks, labels, a legend and a title.
//! In a certified diagram ([`crate::certify`]) an arrow is filled (blue) when every axis behind
//! it is certified and hollow (orange) when one of them holds for the model only.

use crate::diagram::{CellState, Certainty, Diagram, Grid};
use crate::math::Real;
use crate::sliding::Sense;
use std::fmt::Write;

mod atlas;
mod polytope;
pub use atlas::{atlas_svg, atlas_svg_with_optimum, AtlasLabels, AtlasOptimum};
pub use polytope::{projection_svg, projection_svg_3d, ProjectionLabels};

/// Labels of a rendered diagram.
#[derive(Clone, Debug, PartialEq)]
pub struct Labels {
    /// The title (first line).
    pub title: String,
    /// A subtitle (parameters).
    pub subtitle: String,
    /// Name of the horizontal (first in-plane) axis, e.g. `"x"`.
    pub u_name: String,
    /// Name of the vertical (second in-plane) axis.
    pub v_name: String,
}

impl Labels {
    /// The labels of one of the paper's figures with `n` points per axis: `title`, and as
    /// subtitle the fixed plane and `N` followed by `detail` (with its own separator).
    #[must_use]
    pub fn of_figure(fig: &crate::paper::Figure, n: usize, title: String, detail: &str) -> Self {
        let names: Vec<String> = fig.axes().iter().map(|a| a.name.clone()).collect();
        Self {
            title,
            subtitle: format!(
                "{} = {:.2} m, N = {n}{detail}",
                ["x", "y", "z"][fig.fixed.0],
                fig.fixed.1
            ),
            u_name: names[0].clone(),
            v_name: names[1].clone(),
        }
    }

    /// The labels of a paper figure as the paper's model draws it (the figures in `docs/`):
    /// its name and object, the plane, `N`, and the paper's torques, friction and weight.
    #[must_use]
    pub fn of_paper_figure(fig: &crate::paper::Figure, n: usize) -> Self {
        Self::of_figure(
            fig,
            n,
            format!("Force-flow diagram {}: {}", fig.name, fig.object_name()),
            ", tau = (0.5, 0.1) N m, mu = tan(pi/18), L = 8 inscribed, Mg = (0, 0, -1) N",
        )
    }
}

pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `s` as SVG text with `_sub` and `^sup` written as sub- and superscripts (`f_x^min`: `f`,
/// subscript `x`, superscript `min`); a script is the run of letters and digits after the mark.
pub(crate) fn rich(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 16);
    let mut chars = s.chars().peekable();
    let mut prev_word = false;
    while let Some(c) = chars.next() {
        let shift = match c {
            '_' if prev_word => Some("sub"),
            '^' if prev_word => Some("super"),
            _ => None,
        };
        match shift {
            Some(shift) if chars.peek().is_some_and(|n| n.is_alphanumeric()) => {
                let mut script = String::new();
                while let Some(&n) = chars.peek() {
                    if !n.is_alphanumeric() {
                        break;
                    }
                    script.push(n);
                    chars.next();
                }
                let _ = write!(
                    out,
                    r#"<tspan baseline-shift="{shift}" font-size="75%">{}</tspan>"#,
                    esc(&script)
                );
                prev_word = true;
            }
            _ => {
                out.push_str(&esc(&c.to_string()));
                prev_word = c.is_alphanumeric() || c == ')';
            }
        }
    }
    out
}

pub(crate) fn tick_step(span: Real) -> Real {
    tick_step_for(span, 5.0)
}

/// The 1-2-5 step that puts at least about `ticks` ticks over `span`.
pub(crate) fn tick_step_for(span: Real, ticks: Real) -> Real {
    let raw = span / ticks;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p)
}

/// The opening of a standalone SVG picture: the root element, a white background, the title and
/// the subtitle, with `_` and `^` as sub- and superscripts (the projection and atlas pictures
/// share it).
pub(crate) fn titled_header(s: &mut String, width: Real, height: Real, title: &str, subtitle: &str) {
    let _ = write!(
        s,
        r##"<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="Helvetica, Arial, sans-serif">
<rect width="100%" height="100%" fill="white"/>
<text x="{cx:.1}" y="26" font-size="16" text-anchor="middle">{title}</text>
<text x="{cx:.1}" y="46" font-size="11" text-anchor="middle" fill="#444">{sub}</text>
"##,
        cx = width / 2.0,
        title = rich(title),
        sub = rich(subtitle),
    );
}

/// Where a tick row sits: along the bottom edge at this `y`, or the left edge at this `x`.
#[derive(Clone, Copy)]
pub(crate) enum Edge {
    Bottom(Real),
    Left(Real),
}

/// Ticks over `range` (a 1-2-5 step) on `edge`, placed by `pos`, labelled by `label` (values
/// within rounding of 0 shown as 0), text of `font` px.
pub(crate) fn ticks(
    s: &mut String,
    range: (Real, Real),
    edge: Edge,
    pos: &dyn Fn(Real) -> Real,
    label: &dyn Fn(Real) -> String,
    font: Real,
) {
    ticks_every(s, range, tick_step(range.1 - range.0), edge, pos, label, font);
}

/// [`ticks`] at a given step.
fn ticks_every(
    s: &mut String,
    (lo, hi): (Real, Real),
    step: Real,
    edge: Edge,
    pos: &dyn Fn(Real) -> Real,
    label: &dyn Fn(Real) -> String,
    font: Real,
) {
    // A tick on the range's first end survives the division's rounding.
    let mut t = (lo / step - 1e-9).ceil() * step;
    while t <= hi + 1e-9 * step {
        let lab = esc(&label(if t.abs() < 1e-9 * step { 0.0 } else { t }));
        let _ = match edge {
            Edge::Bottom(b) => {
                let x = pos(t);
                writeln!(
                    s,
                    r##"<line x1="{x:.1}" y1="{b:.1}" x2="{x:.1}" y2="{b2:.1}" stroke="#444"/><text x="{x:.1}" y="{ty:.1}" font-size="{font}" text-anchor="middle">{lab}</text>"##,
                    b2 = b + 5.0,
                    ty = b + 2.0 * font - 3.0
                )
            }
            Edge::Left(l) => {
                let y = pos(t);
                writeln!(
                    s,
                    r##"<line x1="{l2:.1}" y1="{y:.1}" x2="{l:.1}" y2="{y:.1}" stroke="#444"/><text x="{tx:.1}" y="{ty:.1}" font-size="{font}" text-anchor="end">{lab}</text>"##,
                    l2 = l - 5.0,
                    tx = l - 8.0,
                    ty = y + (font - 3.0) / 2.0
                )
            }
        };
        t += step;
    }
}

/// The marks of a diagram: one per cell kind, and the same marks in the legend.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Mark {
    /// An arrow from `(x, y)` along the unit screen direction `(dx, dy)`, `len` long; hollow
    /// (an open head, in orange) for a verdict that holds for the model only.
    Arrow {
        dx: Real,
        dy: Real,
        len: Real,
        hollow: bool,
        /// Stroke width (1.2 plain; thinner or heavier by torque robustness).
        weight: Real,
    },
    /// An open circle of radius `r`.
    Circle { r: Real },
    /// A cross of half-width `k`.
    Cross { k: Real },
    /// A filled dot of radius `r`.
    Dot { r: Real },
    /// An open square of half-width `k`.
    Square { k: Real },
    /// A filled grey square of half-width `k` (the palm's region, in the legend).
    Fill { k: Real },
}

/// Writes `mark` centred at `(x, y)`.
fn mark(s: &mut String, m: Mark, x: Real, y: Real) {
    let _ = match m {
        Mark::Arrow {
            dx,
            dy,
            len,
            hollow,
            weight,
        } => {
            let (ex, ey) = (x + dx * len, y + dy * len);
            let (bx, by) = (x - dx * len * 0.5, y - dy * len * 0.5);
            if hollow {
                writeln!(
                    s,
                    r##"<line x1="{bx:.1}" y1="{by:.1}" x2="{ex:.1}" y2="{ey:.1}" stroke="#d9631e" stroke-width="{w:.1}" marker-end="url(#hollow)"/>"##,
                    w = weight - 0.1
                )
            } else {
                writeln!(
                    s,
                    r##"<line x1="{bx:.1}" y1="{by:.1}" x2="{ex:.1}" y2="{ey:.1}" stroke="#1f4e9c" stroke-width="{weight:.1}" marker-end="url(#head)"/>"##
                )
            }
        }
        Mark::Circle { r } => writeln!(
            s,
            r##"<circle cx="{x:.1}" cy="{y:.1}" r="{r:.1}" fill="none" stroke="#2a2a2a" stroke-width="1"/>"##
        ),
        Mark::Cross { k } => writeln!(
            s,
            r##"<path d="M{a:.1},{b:.1} L{c:.1},{e:.1} M{a:.1},{e:.1} L{c:.1},{b:.1}" stroke="#c0392b" stroke-width="1"/>"##,
            a = x - k,
            b = y - k,
            c = x + k,
            e = y + k
        ),
        Mark::Dot { r } => writeln!(
            s,
            r##"<circle cx="{x:.1}" cy="{y:.1}" r="{r:.1}" fill="#bbbbbb"/>"##
        ),
        Mark::Square { k } => writeln!(
            s,
            r##"<rect x="{a:.1}" y="{b:.1}" width="{w:.1}" height="{w:.1}" fill="none" stroke="#7b3fa0" stroke-width="1"/>"##,
            a = x - k,
            b = y - k,
            w = 2.0 * k
        ),
        Mark::Fill { k } => writeln!(
            s,
            r##"<rect x="{a:.1}" y="{b:.1}" width="{w:.1}" height="{w:.1}" fill="{PALM_FILL}"/>"##,
            a = x - k,
            b = y - k,
            w = 2.0 * k
        ),
    };
}

/// The fill of the palm's region in a diagram.
const PALM_FILL: &str = "#dcdcdc";

/// Screen geometry of a diagram: the plot's placement and the cell pitch.
struct Frame {
    left: Real,
    top: Real,
    plot_w: Real,
    plot_h: Real,
    scale: Real,
    u0: Real,
    v1: Real,
    cell: Real,
}

impl Frame {
    /// The plot of grid `g`: its range and half a cell more on every side, so that the edge
    /// rows' and columns' glyphs sit inside the frame.
    fn new(g: &Grid) -> Self {
        let (u0, u1) = g.u_range;
        let (v0, v1) = g.v_range;
        let steps = (g.n.max(2) - 1) as Real;
        let (mu, mv) = (0.5 * (u1 - u0).abs() / steps, 0.5 * (v1 - v0).abs() / steps);
        let plot_w = 520.0;
        let scale = plot_w / ((u1 - u0).abs() + 2.0 * mu).max(1e-12);
        Self {
            left: 80.0,
            top: 70.0,
            plot_w,
            plot_h: ((v1 - v0).abs() + 2.0 * mv) * scale,
            scale,
            u0: u0 - mu,
            v1: v1 + mv,
            cell: scale * (u1 - u0).abs() / steps,
        }
    }

    fn px(&self, u: Real) -> Real {
        self.left + (u - self.u0) * self.scale
    }

    fn py(&self, v: Real) -> Real {
        self.top + (self.v1 - v) * self.scale
    }
}

/// Renders `d` as a standalone SVG document.
#[must_use]
pub fn diagram_svg(d: &Diagram, labels: &Labels) -> String {
    diagram_svg_with_palm(d, labels, &[])
}

/// [`diagram_svg`] with the palm drawn where it crosses the diagram's plane: `palm` lists
/// rectangles `[u0, u1, v0, v1]` of the plane (metres, the grid's axes) filled in grey under
/// the cells, with a legend entry (none when `palm` is empty: then this is [`diagram_svg`]).
/// Rectangles reaching past the plotted range are clipped to it.
#[must_use]
pub fn diagram_svg_with_palm(d: &Diagram, labels: &Labels, palm: &[[Real; 4]]) -> String {
    let f = Frame::new(&d.grid);
    let mut items = legend_items(d);
    if !palm.is_empty() {
        items.push((
            Mark::Fill { k: 5.0 },
            "the palm's collision geometry in this plane".to_string(),
        ));
    }
    let certified = is_certified(d);
    let legend_h = 70.0 + 22.0 * legend_rows(&items).saturating_sub(2) as Real;
    let (width, height) = (f.left + f.plot_w + 30.0, f.top + f.plot_h + 60.0 + legend_h);
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="Helvetica, Arial, sans-serif">
<defs><marker id="head" viewBox="0 0 10 10" refX="8" refY="5" markerWidth="5" markerHeight="5" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#1f4e9c"/></marker>{hollow_def}</defs>
<rect width="100%" height="100%" fill="white"/>
<text x="{cx:.1}" y="28" font-size="17" text-anchor="middle">{title}</text>
<text x="{cx:.1}" y="50" font-size="12" text-anchor="middle" fill="#444">{sub}</text>
<rect x="{left}" y="{top}" width="{plot_w:.1}" height="{plot_h:.1}" fill="none" stroke="#888"/>
"##,
        hollow_def = if certified {
            r##"<marker id="hollow" viewBox="0 0 12 12" refX="9" refY="6" markerWidth="6" markerHeight="6" orient="auto-start-reverse"><path d="M1,1 L11,6 L1,11 z" fill="white" stroke="#d9631e" stroke-width="1.6"/></marker>"##
        } else {
            ""
        },
        cx = width / 2.0,
        title = esc(&labels.title),
        sub = esc(&labels.subtitle),
        left = f.left,
        top = f.top,
        plot_w = f.plot_w,
        plot_h = f.plot_h,
    );
    // The palm's region, clipped to the frame, under everything else.
    let (x0, x1) = (f.left, f.left + f.plot_w);
    let (y0, y1) = (f.top, f.top + f.plot_h);
    for r in palm {
        let (ax, bx) = (f.px(r[0]).max(x0), f.px(r[1]).min(x1));
        let (ay, by) = (f.py(r[3]).max(y0), f.py(r[2]).min(y1));
        if bx > ax && by > ay {
            let _ = writeln!(
                s,
                r##"<rect x="{ax:.1}" y="{ay:.1}" width="{w:.1}" height="{h:.1}" fill="{PALM_FILL}" shape-rendering="crispEdges"/>"##,
                w = bx - ax,
                h = by - ay
            );
        }
    }
    axes(&mut s, &f, &d.grid, labels);
    for (k, c) in d.cells.iter().enumerate() {
        let (u, v) = d.grid.coords(c.i, c.j);
        let weight = d
            .robustness
            .get(k)
            .copied()
            .flatten()
            .map_or(PLAIN_WEIGHT, robust_weight);
        mark(&mut s, cell_mark(d, &c.state, f.cell, weight), f.px(u), f.py(v));
    }
    legend(&mut s, &f, &items);
    s.push_str("</svg>\n");
    s
}

/// Ticks, tick labels and axis names.
fn axes(s: &mut String, f: &Frame, g: &Grid, labels: &Labels) {
    let (top, left, plot_h) = (f.top, f.left, f.plot_h);
    let bottom = top + plot_h;
    // Ticks over the whole range (about eight per axis), labelled to the step's digits.
    for (range, edge, pos) in [
        (
            g.u_range,
            Edge::Bottom(bottom),
            &(|u| f.px(u)) as &dyn Fn(Real) -> Real,
        ),
        (g.v_range, Edge::Left(left), &|v| f.py(v)),
    ] {
        let step = tick_step_for((range.1 - range.0).abs(), 8.0);
        let digits = (-step.log10().floor()).max(0.0) as usize;
        let label = |t: Real| format!("{t:.digits$}");
        ticks_every(s, range, step, edge, pos, &label, 11.0);
    }
    let _ = writeln!(
        s,
        r##"<text x="{x:.1}" y="{y:.1}" font-size="13" text-anchor="middle">{u} [m]</text>"##,
        x = left + f.plot_w / 2.0,
        y = top + plot_h + 38.0,
        u = esc(&labels.u_name)
    );
    let _ = writeln!(
        s,
        r##"<text x="{x:.1}" y="{y:.1}" font-size="13" text-anchor="middle" transform="rotate(-90 {x:.1} {y:.1})">{v} [m]</text>"##,
        x = left - 50.0,
        y = top + plot_h / 2.0,
        v = esc(&labels.v_name)
    );
}

/// The mark of one cell: an arrow along the sum of the determined axes' senses, a circle when
/// none is determined, a cross without equilibrium, a dot outside U_G.
/// The stroke width of an arrow without a robustness.
const PLAIN_WEIGHT: Real = 1.2;

/// The robustness classes drawn (upper bounds of the relative torque error), thin to heavy.
const ROBUST_CLASSES: [(Real, Real, &str); 3] = [
    (0.02, 0.6, "verdict lost within 2 % torque error"),
    (0.10, 1.4, "verdict holds to 2 %, lost within 10 %"),
    (Real::INFINITY, 2.6, "verdict holds to 10 % torque error or more"),
];

/// The stroke width of an arrow whose verdict survives a relative torque error `r`.
fn robust_weight(r: Real) -> Real {
    ROBUST_CLASSES
        .iter()
        .find(|c| r < c.0)
        .map_or(PLAIN_WEIGHT, |c| c.1)
}

fn cell_mark(d: &Diagram, state: &CellState, cell: Real, weight: Real) -> Mark {
    let (u_axis, v_axis) = (d.grid.plane.u().into_inner(), d.grid.plane.v().into_inner());
    match state {
        CellState::Flow { axes, .. } => {
            let hollow = axes.iter().any(|a| a.certainty == Some(Certainty::ModelOnly));
            let (mut su, mut sv) = (0.0, 0.0);
            for a in axes {
                let Some(sense) = a.verdict.slides else { continue };
                let Some(f) = d.axes.iter().find(|f| f.name == a.name) else {
                    continue;
                };
                let sg = if sense == Sense::Positive { 1.0 } else { -1.0 };
                su += sg * f.dir.dot(&u_axis);
                sv += sg * f.dir.dot(&v_axis);
            }
            let len = su.hypot(sv);
            if len > 1e-9 {
                // Screen y points down.
                Mark::Arrow {
                    dx: su / len,
                    dy: -sv / len,
                    len: 0.45 * cell,
                    hollow,
                    weight,
                }
            } else {
                Mark::Circle { r: 0.22 * cell }
            }
        }
        CellState::NoEquilibrium { .. } | CellState::Unbounded { .. } | CellState::SolverTrouble { .. } => {
            Mark::Cross { k: 0.18 * cell }
        }
        CellState::Outside { .. } => Mark::Dot {
            r: (0.08 * cell).max(0.8),
        },
        CellState::Undetermined { .. } => Mark::Square { k: 0.16 * cell },
    }
}

/// Whether the diagram's verdicts were certified ([`crate::certify`]).
fn is_certified(d: &Diagram) -> bool {
    d.cells.iter().any(|c| match &c.state {
        CellState::Flow { axes, .. } => axes.iter().any(|a| a.certainty.is_some()),
        _ => false,
    })
}

/// The legend's marks and meanings: the two arrows of a certified diagram (with its
/// orientation count), and the reduced-accuracy square only where a cell has it.
fn legend_items(d: &Diagram) -> Vec<(Mark, String)> {
    let arrow = |hollow| Mark::Arrow {
        dx: 1.0,
        dy: 0.0,
        len: 10.0,
        hollow,
        weight: PLAIN_WEIGHT,
    };
    let mut items = vec![(arrow(false), "guaranteed sliding, Theorem 1 (i)".to_string())];
    if d.robustness.iter().any(Option::is_some) {
        for &(_, weight, text) in &ROBUST_CLASSES {
            let m = Mark::Arrow {
                dx: 1.0,
                dy: 0.0,
                len: 10.0,
                hollow: false,
                weight,
            };
            items.push((m, text.to_string()));
        }
    }
    if is_certified(d) {
        items[0].1 = match d.certified_orientations {
            Some(n) => format!("certified: exact Coulomb cone at these {n} orientations"),
            None => "certified: exact Coulomb cone at the certification's orientations".to_string(),
        };
        items.push((arrow(true), "model only (not certified)".to_string()));
    }
    items.extend([
        (
            Mark::Circle { r: 4.0 },
            "undetermined, Theorem 1 (ii)".to_string(),
        ),
        (Mark::Cross { k: 4.0 }, "no equilibrium (Phi empty)".to_string()),
        (
            Mark::Dot { r: 2.0 },
            "outside U_G (no enveloping posture)".to_string(),
        ),
    ]);
    if d.cells
        .iter()
        .any(|c| matches!(c.state, CellState::Undetermined { .. }))
    {
        items.push((
            Mark::Square { k: 4.0 },
            "no verdict: reduced accuracy or unproven bound".to_string(),
        ));
    }
    items
}

/// Longer legend texts than this (in characters) take a row of their own.
const LEGEND_COLUMN_CHARS: usize = 40;

/// Each legend item's (column, row): two per row, a long text alone on its row.
fn legend_slots(items: &[(Mark, String)]) -> Vec<(usize, usize)> {
    let (mut col, mut row) = (0, 0);
    let mut slots = Vec::with_capacity(items.len());
    for (_, text) in items {
        let wide = text.chars().count() > LEGEND_COLUMN_CHARS;
        if col == 1 && wide {
            (col, row) = (0, row + 1);
        }
        slots.push((col, row));
        (col, row) = if col == 0 && !wide { (1, row) } else { (0, row + 1) };
    }
    slots
}

/// The number of legend rows.
fn legend_rows(items: &[(Mark, String)]) -> usize {
    legend_slots(items).last().map_or(0, |&(_, r)| r + 1)
}

/// Writes the legend below the plot ([`legend_slots`]).
fn legend(s: &mut String, f: &Frame, items: &[(Mark, String)]) {
    let ly = f.top + f.plot_h + 62.0;
    for ((m, text), (col, row)) in items.iter().zip(legend_slots(items)) {
        let x = f.left + col as Real * 270.0;
        let y = ly + row as Real * 22.0;
        mark(s, *m, x + 8.0, y);
        let _ = writeln!(
            s,
            r##"<text x="{tx:.1}" y="{ty:.1}" font-size="12">{t}</text>"##,
            tx = x + 24.0,
            ty = y + 4.0,
            t = esc(text)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::rich;

    #[test]
    fn scripts_are_tspans_and_the_rest_is_escaped() {
        let sub = |t: &str| format!(r#"<tspan baseline-shift="sub" font-size="75%">{t}</tspan>"#);
        let sup = |t: &str| format!(r#"<tspan baseline-shift="super" font-size="75%">{t}</tspan>"#);
        assert_eq!(rich("f_x^min"), format!("f{}{}", sub("x"), sup("min")));
        assert_eq!(rich("Phi_ext = -Phi"), format!("Phi{} = -Phi", sub("ext")));
        assert_eq!(rich("N^3 <"), format!("N{} &lt;", sup("3")));
        // A mark with nothing to raise, or after no word, stays as it is.
        assert_eq!(rich("a_ b ^c _"), "a_ b ^c _");
        assert_eq!(
            rich("(tau_1, tau_2)"),
            format!("(tau{}, tau{})", sub("1"), sub("2"))
        );
    }
}

//! The report of a run as one self-contained HTML page: inline CSS and SVG, no scripts, no
//! fonts or anything else fetched. It shows the header of the run, a table of steps, a Gantt
//! chart of every state, a top-down drawing per step (table, obstacles, parts after the step,
//! the base's path) and tables of state times and final part positions.

use super::summary::{RunOutcome, StateInterval, StepOutcome, StepSummary, Summary, fixed, step_outcome_text};
use super::trace::{Event, Outcome, PartState, Rect};
use std::fmt::Write;

/// Fills of the step bands and the nested bars of the timeline, per step in turn.
const STEP_LIGHT: [&str; 6] = ["#dbe8f6", "#dff0dc", "#fbe6cf", "#e8e0f4", "#f7dde4", "#d9efed"];
const STEP_DARK: [&str; 6] = ["#8db4de", "#92c98a", "#eeb076", "#b39fd8", "#e39fb1", "#7fc4bd"];
const FAILED_FILL: &str = "#e5534b";
const FAILED_STROKE: &str = "#a8322b";

/// The page for a run: `events` is its trace (for the geometry and the base samples) and
/// `summary` what [`Summary::from_events`] made of it.
pub fn render_html(events: &[Event], summary: &Summary) -> String {
    let world = World::of(events);
    let mut out = String::with_capacity(64 * 1024);
    let title = format!("skillasm run: {}", summary.program);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n",
        esc(&title)
    );
    header(&mut out, summary);
    steps_table(&mut out, summary);
    timeline(&mut out, summary);
    drawings(&mut out, &world, summary);
    states_table(&mut out, summary);
    parts_table(&mut out, summary);
    out.push_str(
        "<footer>made by skillasm from the run's trace; times are simulated seconds</footer>\n</body>\n</html>\n",
    );
    out
}

/// `text` safe in HTML text and in attribute values.
pub fn esc(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

const CSS: &str = r#"
:root { --ink: #1f2328; --muted: #656d76; --line: #e3e6ea; --ok: #1a7f37; --bad: #c0362c; --warn: #9a6700; }
* { box-sizing: border-box; }
body { margin: 0 auto; padding: 28px 32px 40px; max-width: 1360px; color: var(--ink); background: #f6f7f9;
  font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; }
h1 { font-size: 24px; margin: 0 0 10px; font-weight: 650; }
h2 { font-size: 17px; margin: 0 0 12px; font-weight: 620; }
h3 { font-size: 14px; margin: 0; font-weight: 620; }
section, header { background: #fff; border: 1px solid var(--line); border-radius: 10px; padding: 18px 20px; margin: 0 0 18px; }
code { font: 12.5px ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; background: #f1f3f5; padding: 1px 5px; border-radius: 4px; }
.badge { display: inline-block; font-size: 12.5px; font-weight: 600; padding: 2px 9px; border-radius: 999px; vertical-align: middle; margin-left: 8px; }
.badge.ok { background: #dafbe1; color: var(--ok); }
.badge.bad { background: #ffebe9; color: var(--bad); }
.badge.warn { background: #fff8c5; color: var(--warn); }
.badge.none { background: #eef0f2; color: var(--muted); }
.meta { display: flex; flex-wrap: wrap; gap: 8px 28px; margin: 0; }
.meta div { min-width: 90px; }
.meta dt { font-size: 11.5px; text-transform: uppercase; letter-spacing: .04em; color: var(--muted); }
.meta dd { margin: 0; font-size: 15px; font-weight: 560; font-variant-numeric: tabular-nums; }
.failure { margin: 12px 0 0; padding: 8px 12px; background: #fff5f4; border-left: 3px solid var(--bad); border-radius: 4px; }
table { border-collapse: collapse; width: 100%; font-variant-numeric: tabular-nums; }
th { text-align: left; font-weight: 600; font-size: 12px; color: var(--muted); border-bottom: 1px solid var(--line); padding: 5px 10px; }
td { padding: 5px 10px; border-bottom: 1px solid #f0f1f3; vertical-align: middle; }
tr.sum td { border-top: 1px solid var(--line); font-weight: 600; border-bottom: none; }
tr.quiet td { color: var(--muted); }
td.n, th.n { text-align: right; white-space: nowrap; }
td.num { color: var(--muted); width: 28px; }
.share { width: 150px; }
.bar { height: 8px; background: #eef1f4; border-radius: 4px; overflow: hidden; }
.bar span { display: block; height: 100%; background: #8db4de; border-radius: 4px; }
.o-ok { color: var(--ok); } .o-bad { color: var(--bad); } .o-warn { color: var(--warn); } .o-none { color: var(--muted); }
.legend { display: flex; flex-wrap: wrap; gap: 6px 20px; margin: 0 0 14px; font-size: 12.5px; color: var(--muted); }
.legend span { display: inline-flex; align-items: center; gap: 6px; }
.grid { display: grid; grid-template-columns: repeat(auto-fill, minmax(560px, 1fr)); gap: 16px; }
.card { border: 1px solid var(--line); border-radius: 8px; padding: 12px 14px 8px; }
.card .sub { margin: 2px 0 8px; color: var(--muted); font-size: 12.5px; }
.card svg { margin: 0 auto; }
.idle b { font-weight: 560; color: var(--ink); }
svg { display: block; max-width: 100%; height: auto; }
svg text { font-family: system-ui, -apple-system, "Segoe UI", Roboto, Arial, sans-serif; }
.note { color: var(--muted); font-size: 12.5px; margin: 8px 0 0; }
footer { color: var(--muted); font-size: 12px; text-align: center; }
"#;

fn outcome_badge(summary: &Summary) -> (&'static str, String) {
    let class = match summary.outcome {
        RunOutcome::Succeeded => "ok",
        RunOutcome::Failed { .. } => "bad",
        RunOutcome::Interrupted | RunOutcome::Incomplete => "warn",
    };
    (class, summary.outcome_text())
}

fn step_class(s: &StepSummary) -> &'static str {
    match s.outcome {
        StepOutcome::Succeeded => "ok",
        StepOutcome::Failed { .. } => "bad",
        StepOutcome::Interrupted | StepOutcome::Unfinished => "warn",
        StepOutcome::NotRun => "none",
    }
}

/// `1 · P.R case rest Back`, or the text alone for a step without a number.
fn step_title(s: &StepSummary) -> String {
    match s.number {
        Some(n) => format!("{n} · {}", s.text),
        None => s.text.clone(),
    }
}

fn header(out: &mut String, summary: &Summary) {
    let (class, text) = outcome_badge(summary);
    let ran = summary.steps.iter().filter(|s| s.outcome != StepOutcome::NotRun).count();
    let _ = write!(
        out,
        "<header>\n<h1>{} <span class=\"badge {class}\">{}</span></h1>\n<dl class=\"meta\">",
        esc(&summary.program),
        esc(&text)
    );
    let faults = if summary.faults.is_empty() { "none" } else { &summary.faults };
    let items = [
        ("total time", format!("{:.1} s", summary.total_s)),
        ("platform translation", format!("{} m", fixed(summary.traverse.translation_m, 2))),
        ("platform rotation", format!("{} deg", fixed(summary.traverse.rotation_rad.to_degrees(), 0))),
        ("steps run", format!("{ran} of {}", summary.steps.len())),
        ("mode", summary.mode.clone()),
        ("seed", summary.seed.to_string()),
        ("faults", faults.to_string()),
    ];
    for (key, value) in items {
        let _ = write!(out, "<div><dt>{key}</dt><dd>{}</dd></div>", esc(&value));
    }
    out.push_str("</dl>\n");
    if let Some(f) = &summary.failure {
        let _ = writeln!(
            out,
            "<p class=\"failure\">failed in <code>{}</code> at {:.1} s: {}</p>",
            esc(&f.path.join(" › ")),
            f.t_s,
            esc(&f.reason)
        );
    }
    out.push_str("</header>\n");
}

fn share_bar(out: &mut String, part: f64, whole: f64, color: &str) {
    let pct = if whole > 0.0 { (100.0 * part / whole).clamp(0.0, 100.0) } else { 0.0 };
    let _ = write!(
        out,
        "<td class=\"share\" title=\"{pct:.0}% of the run\"><div class=\"bar\"><span style=\"width:{pct:.1}%;background:{color}\"></span></div></td>"
    );
}

fn steps_table(out: &mut String, summary: &Summary) {
    out.push_str(
        "<section>\n<h2>Steps</h2>\n<table>\n<tr><th></th><th>step</th><th class=\"n\">start</th>\
         <th class=\"n\">time</th><th>share</th><th class=\"n\">translation</th><th class=\"n\">rotation</th>\
         <th>outcome</th></tr>\n",
    );
    for (k, s) in summary.steps.iter().enumerate() {
        let number = s.number.map(|n| n.to_string()).unwrap_or_default();
        let quiet = if s.outcome == StepOutcome::NotRun { " class=\"quiet\"" } else { "" };
        let _ = write!(out, "<tr{quiet}><td class=\"num\">{number}</td><td>{}</td>", esc(&s.text));
        match s.span_s {
            Some((start, _)) => {
                let _ = write!(out, "<td class=\"n\">{start:.1} s</td><td class=\"n\">{:.1} s</td>", s.duration_s);
                share_bar(out, s.duration_s, summary.total_s, STEP_DARK[k % STEP_DARK.len()]);
                let _ = write!(
                    out,
                    "<td class=\"n\">{} m</td><td class=\"n\">{} deg</td>",
                    fixed(s.traverse.translation_m, 2),
                    fixed(s.traverse.rotation_rad.to_degrees(), 0)
                );
            }
            None => out.push_str("<td></td><td class=\"n\">-</td><td></td><td></td><td></td>"),
        }
        let _ = writeln!(out, "<td class=\"o-{}\">{}</td></tr>", step_class(s), esc(&step_outcome_text(s)));
    }
    let between = summary.between_steps_s();
    let _ =
        write!(out, "<tr class=\"quiet\"><td></td><td>between steps</td><td></td><td class=\"n\">{between:.1} s</td>");
    share_bar(out, between, summary.total_s, "#c4c9cf");
    out.push_str("<td></td><td></td><td></td></tr>\n");
    let _ = writeln!(
        out,
        "<tr class=\"sum\"><td></td><td>total</td><td></td><td class=\"n\">{:.1} s</td><td></td>\
         <td class=\"n\">{} m</td><td class=\"n\">{} deg</td><td></td></tr>",
        summary.total_s,
        fixed(summary.traverse.translation_m, 2),
        fixed(summary.traverse.rotation_rad.to_degrees(), 0)
    );
    out.push_str("</table>\n</section>\n");
}

/// A tick spacing for `range` giving about `target` ticks: 1, 2 or 5 times a power of ten.
fn nice_step(range: f64, target: f64) -> f64 {
    if !(range.is_finite() && range > 0.0) {
        return 1.0;
    }
    let raw = range / target;
    let magnitude = 10f64.powf(raw.log10().floor());
    let norm = raw / magnitude;
    let nice = if norm < 1.5 {
        1.0
    } else if norm < 3.5 {
        2.0
    } else if norm < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * magnitude
}

/// Tick values from `lo` to `hi` at multiples of `step`.
fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick label: as many decimals as the spacing needs.
fn tick_label(value: f64, step: f64) -> String {
    let decimals = if step >= 1.0 { 0 } else { (-step.log10()).ceil() as usize };
    fixed(value, decimals)
}

/// How a state's bar reads when hovered: its path, times and outcome.
fn interval_title(iv: &StateInterval) -> String {
    let outcome = match &iv.outcome {
        Some(Outcome::Succeeded) => "succeeded".to_string(),
        Some(Outcome::Failed { reason }) => format!("failed: {reason}"),
        None => "not left".to_string(),
    };
    format!(
        "{}\n{:.2} – {:.2} s ({:.2} s), {outcome}",
        iv.path.join(" › "),
        iv.start_s,
        iv.end_s,
        iv.end_s - iv.start_s
    )
}

fn timeline(out: &mut String, summary: &Summary) {
    const WIDTH: f64 = 1280.0;
    const LABEL_W: f64 = 250.0;
    const X0: f64 = LABEL_W + 14.0;
    const X1: f64 = WIDTH - 24.0;
    const LANE_H: [f64; 4] = [18.0, 16.0, 12.0, 8.0];
    const LANE_GAP: f64 = 2.0;
    const ROW_PAD: f64 = 6.0;

    out.push_str("<section>\n<h2>Timeline</h2>\n");
    out.push_str(&legend(&[
        (swatch_rect(STEP_LIGHT[0], STEP_DARK[0], false), "step"),
        (swatch_rect(STEP_DARK[0], STEP_DARK[0], false), "state (nested states below, thinner)"),
        (swatch_rect(FAILED_FILL, FAILED_STROKE, false), "failed"),
        (swatch_rect("#ffffff", "#8a8f96", true), "not left (run ended or trace cut)"),
    ]));
    let rows: Vec<(usize, &StepSummary)> =
        summary.steps.iter().enumerate().filter(|(_, s)| s.span_s.is_some()).collect();
    if rows.is_empty() {
        out.push_str("<p class=\"note\">no state was entered</p>\n</section>\n");
        return;
    }
    let t_max = if summary.total_s > 0.0 { summary.total_s } else { 1.0 };
    let x_of = |t: f64| X0 + (X1 - X0) * (t / t_max).clamp(0.0, 1.0);
    let lane_h = |lane: usize| LANE_H[lane.min(LANE_H.len() - 1)];
    let row_h = |depth: usize| 2.0 * ROW_PAD + (0..depth).map(|l| lane_h(l) + LANE_GAP).sum::<f64>() - LANE_GAP;
    let depth_of = |s: &StepSummary| {
        summary
            .timeline
            .iter()
            .filter(|iv| iv.path.first() == Some(&s.machine))
            .map(|iv| iv.path.len())
            .max()
            .unwrap_or(1)
    };
    let top = 8.0;
    let body_h: f64 = rows.iter().map(|(_, s)| row_h(depth_of(s))).sum();
    let height = top + body_h + 44.0;
    let _ = writeln!(
        out,
        "<svg viewBox=\"0 0 {WIDTH} {height:.0}\" width=\"{WIDTH}\" height=\"{height:.0}\" role=\"img\" aria-label=\"timeline of states\">"
    );
    let step = nice_step(t_max, 12.0);
    let axis_y = top + body_h;
    // Row stripes first, grid over them, bars on top.
    let mut y = top;
    for (k, (_, s)) in rows.iter().enumerate() {
        let h = row_h(depth_of(s));
        if k % 2 == 0 {
            let _ = writeln!(out, "<rect x=\"0\" y=\"{y:.1}\" width=\"{WIDTH}\" height=\"{h:.1}\" fill=\"#f7f8fa\"/>");
        }
        y += h;
    }
    for t in ticks(0.0, t_max, step) {
        let x = x_of(t);
        let _ = writeln!(
            out,
            "<line x1=\"{x:.1}\" y1=\"{top}\" x2=\"{x:.1}\" y2=\"{axis_y:.1}\" stroke=\"#e3e6ea\"/>\
             <line x1=\"{x:.1}\" y1=\"{axis_y:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#8a8f96\"/>\
             <text x=\"{x:.1}\" y=\"{:.1}\" font-size=\"11\" fill=\"#656d76\" text-anchor=\"middle\">{}</text>",
            axis_y + 4.0,
            axis_y + 17.0,
            tick_label(t, step)
        );
    }
    let _ = writeln!(
        out,
        "<line x1=\"{X0}\" y1=\"{axis_y:.1}\" x2=\"{X1}\" y2=\"{axis_y:.1}\" stroke=\"#8a8f96\"/>\
         <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11.5\" fill=\"#656d76\" text-anchor=\"middle\">simulated time (s)</text>",
        0.5 * (X0 + X1),
        axis_y + 36.0
    );

    let mut y = top;
    for (k, s) in &rows {
        let depth = depth_of(s);
        let h = row_h(depth);
        let light = STEP_LIGHT[k % STEP_LIGHT.len()];
        let dark = STEP_DARK[k % STEP_DARK.len()];
        let label = truncate(&step_title(s), 38);
        let _ = writeln!(
            out,
            "<text x=\"10\" y=\"{:.1}\" font-size=\"12.5\" fill=\"#1f2328\"><title>{}</title>{}</text>",
            y + ROW_PAD + 13.0,
            esc(&format!("{}\n{}", step_title(s), step_outcome_text(s))),
            esc(&label)
        );
        let _ = writeln!(
            out,
            "<text x=\"10\" y=\"{:.1}\" font-size=\"11\" fill=\"#656d76\">{:.1} s · {}</text>",
            y + ROW_PAD + 27.0,
            s.duration_s,
            esc(&truncate(&step_outcome_text(s), 28))
        );
        for iv in summary.timeline.iter().filter(|iv| iv.path.first() == Some(&s.machine)) {
            let lane = iv.path.len() - 1;
            let lane_y = y + ROW_PAD + (0..lane).map(|l| lane_h(l) + LANE_GAP).sum::<f64>();
            let x = x_of(iv.start_s);
            let w = (x_of(iv.end_s) - x).max(1.5);
            let failed = matches!(iv.outcome, Some(Outcome::Failed { .. }));
            let (fill, stroke) = match (failed, lane) {
                (true, _) => (FAILED_FILL, FAILED_STROKE),
                (false, 0) => (light, dark),
                (false, _) => (dark, "#ffffff"),
            };
            let dash = if iv.outcome.is_none() { " stroke-dasharray=\"3 2\"" } else { "" };
            let opacity = if lane >= 2 && !failed { " fill-opacity=\"0.75\"" } else { "" };
            let _ = write!(
                out,
                "<rect x=\"{x:.1}\" y=\"{lane_y:.1}\" width=\"{w:.1}\" height=\"{:.1}\" rx=\"2\" fill=\"{fill}\"{opacity} stroke=\"{stroke}\" stroke-width=\"{}\"{dash}><title>{}</title></rect>",
                lane_h(lane),
                if lane == 0 { 1.0 } else { 0.6 },
                esc(&interval_title(iv))
            );
            // Names where they fit: the step's time in its own bar, state names in theirs.
            let name =
                if lane == 0 { format!("{:.1} s", s.duration_s) } else { iv.path.last().cloned().unwrap_or_default() };
            let size = if lane <= 1 { 10.5 } else { 9.0 };
            if lane <= 2 && w > name.chars().count() as f64 * size * 0.58 + 8.0 {
                let color = if failed { "#ffffff" } else { "#1f2328" };
                let _ = write!(
                    out,
                    "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"{size}\" fill=\"{color}\" pointer-events=\"none\">{}</text>",
                    x + 4.0,
                    lane_y + 0.5 * lane_h(lane) + size * 0.36,
                    esc(&name)
                );
            }
            out.push('\n');
        }
        y += h;
    }
    out.push_str("</svg>\n<p class=\"note\">one row per step; each deeper level of nested states is a thinner bar below its parent. Hover a bar for its path, times and outcome.</p>\n</section>\n");
}

fn truncate(text: &str, max_chars: usize) -> String {
    if text.chars().count() <= max_chars {
        text.to_string()
    } else {
        let mut t: String = text.chars().take(max_chars.saturating_sub(1)).collect();
        t.push('…');
        t
    }
}

/// The fixed world of a run and its base and part samples, read off the trace.
struct World<'a> {
    table: Option<&'a Rect>,
    obstacles: &'a [Vec<[f64; 2]>],
    base_footprint: &'a [[f64; 2]],
    base: Vec<(f64, [f64; 3])>,
    /// Time, `after_step` and parts of every `Parts` event.
    parts: Vec<(f64, Option<usize>, &'a [PartState])>,
}

impl<'a> World<'a> {
    fn of(events: &'a [Event]) -> World<'a> {
        let mut world = World { table: None, obstacles: &[], base_footprint: &[], base: Vec::new(), parts: Vec::new() };
        for event in events {
            match event {
                Event::Start { table, obstacles, base_footprint, .. } => {
                    world.table = Some(table);
                    world.obstacles = obstacles;
                    world.base_footprint = base_footprint;
                }
                Event::Base { t_s, pose } => world.base.push((*t_s, *pose)),
                Event::Parts { t_s, after_step, parts } => world.parts.push((*t_s, *after_step, parts)),
                _ => {}
            }
        }
        world
    }

    /// The base footprint at `pose`, in world x, y.
    fn footprint_at(&self, pose: [f64; 3]) -> Vec<[f64; 2]> {
        let (s, c) = pose[2].sin_cos();
        self.base_footprint.iter().map(|[x, y]| [pose[0] + c * x - s * y, pose[1] + s * x + c * y]).collect()
    }

    /// Everything any drawing shows, so that every step is drawn at one scale.
    fn bounds(&self) -> Bounds {
        let mut b = Bounds::empty();
        if let Some(t) = self.table {
            b.add(t.min);
            b.add(t.max);
        }
        self.obstacles.iter().flatten().for_each(|p| b.add(*p));
        for (_, pose) in &self.base {
            self.footprint_at(*pose).into_iter().for_each(|p| b.add(p));
            b.add([pose[0], pose[1]]);
        }
        self.parts.iter().flat_map(|(_, _, parts)| parts.iter()).flat_map(|p| &p.footprint).for_each(|p| b.add(*p));
        if !b.is_valid() {
            b = Bounds { min: [-1.0, -1.0], max: [1.0, 1.0] };
        }
        b.grow(0.12);
        b
    }

    /// The parts after step `s`: the `Parts` event for it, else the last one by its end.
    fn parts_after(&self, s: &StepSummary, end_s: f64) -> Option<&'a [PartState]> {
        let own = self.parts.iter().find(|(_, after, _)| after.is_some() && *after == s.number);
        own.or_else(|| self.parts.iter().rev().find(|(t, _, _)| *t <= end_s)).map(|(_, _, p)| *p)
    }

    /// The parts before step `s` began: the last `Parts` event at or before its start.
    fn parts_before(&self, start_s: f64) -> Option<&'a [PartState]> {
        self.parts.iter().rev().find(|(t, _, _)| *t <= start_s).map(|(_, _, p)| *p)
    }
}

#[derive(Clone, Copy)]
struct Bounds {
    min: [f64; 2],
    max: [f64; 2],
}

impl Bounds {
    fn empty() -> Bounds {
        Bounds { min: [f64::INFINITY; 2], max: [f64::NEG_INFINITY; 2] }
    }
    fn add(&mut self, p: [f64; 2]) {
        for ((lo, hi), v) in self.min.iter_mut().zip(&mut self.max).zip(p) {
            if v.is_finite() {
                *lo = lo.min(v);
                *hi = hi.max(v);
            }
        }
    }
    fn is_valid(&self) -> bool {
        (0..2).all(|i| self.min[i].is_finite() && self.max[i].is_finite() && self.max[i] >= self.min[i])
    }
    fn grow(&mut self, margin: f64) {
        for i in 0..2 {
            let extra = (0.3 - (self.max[i] - self.min[i])).max(0.0) / 2.0;
            self.min[i] -= margin + extra;
            self.max[i] += margin + extra;
        }
    }
}

/// World metres to SVG pixels: one scale for x and y, y up.
struct View {
    bounds: Bounds,
    scale: f64,
    left: f64,
    top: f64,
    width: f64,
    height: f64,
}

impl View {
    const MARGIN_LEFT: f64 = 46.0;
    const MARGIN_TOP: f64 = 10.0;
    const MARGIN_RIGHT: f64 = 14.0;
    const MARGIN_BOTTOM: f64 = 40.0;

    fn fit(bounds: Bounds, max_w: f64, max_h: f64) -> View {
        let wx = bounds.max[0] - bounds.min[0];
        let wy = bounds.max[1] - bounds.min[1];
        let scale = (max_w / wx).min(max_h / wy);
        View { bounds, scale, left: Self::MARGIN_LEFT, top: Self::MARGIN_TOP, width: wx * scale, height: wy * scale }
    }
    fn px(&self, p: [f64; 2]) -> (f64, f64) {
        (self.left + (p[0] - self.bounds.min[0]) * self.scale, self.top + (self.bounds.max[1] - p[1]) * self.scale)
    }
    fn points(&self, polygon: &[[f64; 2]]) -> String {
        let mut s = String::new();
        for p in polygon {
            let (x, y) = self.px(*p);
            let _ = write!(s, "{x:.1},{y:.1} ");
        }
        s.trim_end().to_string()
    }
    fn svg_width(&self) -> f64 {
        self.left + self.width + Self::MARGIN_RIGHT
    }
    fn svg_height(&self) -> f64 {
        self.top + self.height + Self::MARGIN_BOTTOM
    }
}

const TABLE_FILL: &str = "#f1e7d3";
const TABLE_STROKE: &str = "#c8b48a";
const OBSTACLE_FILL: &str = "#d6d9de";
const OBSTACLE_STROKE: &str = "#99a0a8";
const PART_FILL: &str = "#9ed8ae";
const PART_STROKE: &str = "#347a4a";
const HELD_FILL: &str = "#d5c0f2";
const HELD_STROKE: &str = "#7447b8";
const BASE_STROKE: &str = "#2f6fdf";

fn swatch_rect(fill: &str, stroke: &str, dashed: bool) -> String {
    let dash = if dashed { " stroke-dasharray=\"3 2\"" } else { "" };
    format!(
        "<svg width=\"18\" height=\"12\" aria-hidden=\"true\"><rect x=\"1\" y=\"1\" width=\"16\" height=\"10\" rx=\"2\" fill=\"{fill}\" stroke=\"{stroke}\"{dash}/></svg>"
    )
}

fn legend(items: &[(String, &str)]) -> String {
    let mut s = String::from("<div class=\"legend\">");
    for (swatch, text) in items {
        let _ = write!(s, "<span>{swatch}{}</span>", esc(text));
    }
    s.push_str("</div>\n");
    s
}

fn drawings(out: &mut String, world: &World, summary: &Summary) {
    out.push_str("<section>\n<h2>Platform and parts, step by step</h2>\n");
    let path_swatch = format!(
        "<svg width=\"22\" height=\"12\" aria-hidden=\"true\"><polyline points=\"1,10 8,3 14,8 21,2\" fill=\"none\" stroke=\"{BASE_STROKE}\" stroke-width=\"2\"/></svg>"
    );
    out.push_str(&legend(&[
        (swatch_rect(TABLE_FILL, TABLE_STROKE, false), "table"),
        (swatch_rect(OBSTACLE_FILL, OBSTACLE_STROKE, false), "obstacle"),
        (swatch_rect(PART_FILL, PART_STROKE, false), "part after the step"),
        (swatch_rect(HELD_FILL, HELD_STROKE, true), "part held by the gripper"),
        (swatch_rect("none", "#8a8f96", true), "part before the step (moved)"),
        (path_swatch, "base path"),
        (swatch_rect("none", BASE_STROKE, true), "base at the step's start"),
        (swatch_rect("#dbe7fb", BASE_STROKE, false), "base at the step's end (arrow: heading)"),
    ]));
    let view = View::fit(world.bounds(), 540.0, 500.0);
    out.push_str("<div class=\"grid\">\n");
    for s in &summary.steps {
        let Some((start_s, end_s)) = s.span_s else { continue };
        let _ = writeln!(
            out,
            "<div class=\"card\"><h3>{}</h3><p class=\"sub\">{:.1} s · {} m, {} deg · <span class=\"o-{}\">{}</span></p>",
            esc(&step_title(s)),
            s.duration_s,
            fixed(s.traverse.translation_m, 2),
            fixed(s.traverse.rotation_rad.to_degrees(), 0),
            step_class(s),
            esc(&step_outcome_text(s))
        );
        step_svg(out, world, &view, s, start_s, end_s);
        out.push_str("</div>\n");
    }
    out.push_str("</div>\n");
    let idle: Vec<String> = summary
        .steps
        .iter()
        .filter(|s| s.span_s.is_none())
        .map(|s| format!("<b>{}</b>", esc(&step_title(s))))
        .collect();
    if !idle.is_empty() {
        let _ = writeln!(out, "<p class=\"note idle\">not run: {}</p>", idle.join(", "));
    }
    out.push_str("</section>\n");
}

/// One step from above: the world, the parts before (moved ones, dotted) and after it, and
/// the base's path with its footprint at the start and end.
fn step_svg(out: &mut String, world: &World, view: &View, s: &StepSummary, start_s: f64, end_s: f64) {
    let (w, h) = (view.svg_width(), view.svg_height());
    let _ = writeln!(
        out,
        "<svg viewBox=\"0 0 {w:.0} {h:.0}\" width=\"{w:.0}\" height=\"{h:.0}\" role=\"img\" aria-label=\"{}\">",
        esc(&format!("step {} seen from above", s.number.map(|n| n.to_string()).unwrap_or_else(|| s.text.clone())))
    );
    axes(out, view);
    if let Some(t) = world.table {
        let (x0, y0) = view.px([t.min[0], t.max[1]]);
        let (x1, y1) = view.px([t.max[0], t.min[1]]);
        let _ = writeln!(
            out,
            "<rect x=\"{x0:.1}\" y=\"{y0:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{TABLE_FILL}\" stroke=\"{TABLE_STROKE}\" rx=\"2\"><title>table, top at z = {} m</title></rect>",
            x1 - x0,
            y1 - y0,
            fixed(t.top_z, 3)
        );
    }
    for o in world.obstacles {
        let _ = writeln!(
            out,
            "<polygon points=\"{}\" fill=\"{OBSTACLE_FILL}\" stroke=\"{OBSTACLE_STROKE}\"><title>obstacle</title></polygon>",
            view.points(o)
        );
    }

    let after = world.parts_after(s, end_s).unwrap_or(&[]);
    let before = world.parts_before(start_s).unwrap_or(&[]);
    for p in before {
        let moved = after.iter().find(|q| q.name == p.name).is_none_or(|q| q.footprint != p.footprint);
        if moved {
            let _ = writeln!(
                out,
                "<polygon points=\"{}\" fill=\"none\" stroke=\"#8a8f96\" stroke-dasharray=\"2 2\"><title>{} before the step</title></polygon>",
                view.points(&p.footprint),
                esc(&p.name)
            );
        }
    }

    // The base: path, then the footprints, so the path stays visible through the start one.
    let samples: Vec<[f64; 3]> =
        world.base.iter().filter(|(t, _)| *t >= start_s && *t <= end_s).map(|(_, pose)| *pose).collect();
    let standing = world.base.iter().rev().find(|(t, _)| *t <= start_s).map(|(_, pose)| *pose);
    let (first, last) = match (samples.first(), samples.last()) {
        (Some(a), Some(b)) => (Some(*a), Some(*b)),
        _ => (standing, standing),
    };
    if let (Some(a), Some(b)) = (first, last) {
        let moved = a != b;
        if moved {
            base_footprint(out, world, view, a, true);
        }
        if samples.len() >= 2 {
            let pts: Vec<[f64; 2]> = samples.iter().map(|p| [p[0], p[1]]).collect();
            let _ = writeln!(
                out,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"{BASE_STROKE}\" stroke-width=\"2.2\" stroke-linejoin=\"round\" stroke-linecap=\"round\"><title>base path: {} m, {} deg</title></polyline>",
                view.points(&pts),
                fixed(s.traverse.translation_m, 2),
                fixed(s.traverse.rotation_rad.to_degrees(), 0)
            );
        }
        base_footprint(out, world, view, b, false);
    }

    // Parts over the base so that what lies on the table stays readable.
    let mut labels: Vec<(f64, f64)> = Vec::new();
    for p in after {
        let (fill, stroke, dash) =
            if p.held { (HELD_FILL, HELD_STROKE, " stroke-dasharray=\"3 2\"") } else { (PART_FILL, PART_STROKE, "") };
        let _ = writeln!(
            out,
            "<polygon points=\"{}\" fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"1.2\"{dash}><title>{}</title></polygon>",
            view.points(&p.footprint),
            esc(&format!(
                "{} (node {}){}\nat x {} y {} z {} m",
                p.name,
                p.node,
                if p.held { ", held" } else { "" },
                fixed(p.pose[0], 3),
                fixed(p.pose[1], 3),
                fixed(p.pose[2], 3)
            ))
        );
    }
    for p in after {
        let right = p.footprint.iter().map(|q| view.px(*q).0).fold(f64::NEG_INFINITY, f64::max);
        let (cx, cy) = view.px([p.pose[0], p.pose[1]]);
        let mut at = (if right.is_finite() { right + 4.0 } else { cx + 6.0 }, cy + 3.5);
        // Parts of one node share a place: stack their labels instead of overprinting them.
        while labels.iter().any(|(x, y)| (x - at.0).abs() < 48.0 && (y - at.1).abs() < 11.0) {
            at.1 += 11.0;
        }
        labels.push(at);
        let color = if p.held { HELD_STROKE } else { "#1d4a2c" };
        let _ = writeln!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10.5\" fill=\"{color}\" stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\" stroke-linejoin=\"round\">{}</text>",
            at.0,
            at.1,
            esc(&p.name)
        );
    }
    out.push_str("</svg>\n");
}

/// The base's footprint at `pose` with an arrow along its heading; `at_start` draws it as a
/// dashed outline.
fn base_footprint(out: &mut String, world: &World, view: &View, pose: [f64; 3], at_start: bool) {
    let (fill, dash, opacity) =
        if at_start { ("none", " stroke-dasharray=\"5 3\"", "0.7") } else { ("#dbe7fb", "", "1") };
    let title = format!(
        "base at the step's {}: x {} y {} m, heading {} deg",
        if at_start { "start" } else { "end" },
        fixed(pose[0], 2),
        fixed(pose[1], 2),
        fixed(pose[2].to_degrees(), 0)
    );
    if !world.base_footprint.is_empty() {
        let _ = writeln!(
            out,
            "<polygon points=\"{}\" fill=\"{fill}\" fill-opacity=\"0.8\" stroke=\"{BASE_STROKE}\" stroke-width=\"1.4\" stroke-opacity=\"{opacity}\"{dash}><title>{}</title></polygon>",
            view.points(&world.footprint_at(pose)),
            esc(&title)
        );
    }
    // The arrow reaches the footprint's front edge (or 0.25 m without a footprint).
    let reach = world.base_footprint.iter().map(|p| p[0]).fold(0.0_f64, f64::max);
    let reach = if reach > 0.05 { reach } else { 0.25 };
    let (s, c) = pose[2].sin_cos();
    let tip = [pose[0] + c * reach, pose[1] + s * reach];
    let (x0, y0) = view.px([pose[0], pose[1]]);
    let (x1, y1) = view.px(tip);
    let head = 0.06;
    let back = reach - head;
    let left = view.px([pose[0] + c * back - s * head * 0.6, pose[1] + s * back + c * head * 0.6]);
    let right = view.px([pose[0] + c * back + s * head * 0.6, pose[1] + s * back - c * head * 0.6]);
    let _ = writeln!(
        out,
        "<g stroke-opacity=\"{opacity}\" fill-opacity=\"{opacity}\"><circle cx=\"{x0:.1}\" cy=\"{y0:.1}\" r=\"2.5\" fill=\"{BASE_STROKE}\"/>\
         <line x1=\"{x0:.1}\" y1=\"{y0:.1}\" x2=\"{x1:.1}\" y2=\"{y1:.1}\" stroke=\"{BASE_STROKE}\" stroke-width=\"1.6\"/>\
         <polygon points=\"{x1:.1},{y1:.1} {:.1},{:.1} {:.1},{:.1}\" fill=\"{BASE_STROKE}\"/><title>{}</title></g>",
        left.0,
        left.1,
        right.0,
        right.1,
        esc(&title)
    );
}

/// Grid lines and tick labels in metres on both axes, the same spacing on both.
fn axes(out: &mut String, view: &View) {
    let b = view.bounds;
    let step = nice_step((b.max[0] - b.min[0]).max(b.max[1] - b.min[1]), 6.0);
    let (left, top) = (view.left, view.top);
    let (right, bottom) = (left + view.width, top + view.height);
    let _ = writeln!(
        out,
        "<rect x=\"{left:.1}\" y=\"{top:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#fbfcfd\" stroke=\"#c9ced4\"/>",
        view.width, view.height
    );
    for x in ticks(b.min[0], b.max[0], step) {
        let (px, _) = view.px([x, 0.0]);
        let _ = writeln!(
            out,
            "<line x1=\"{px:.1}\" y1=\"{top:.1}\" x2=\"{px:.1}\" y2=\"{bottom:.1}\" stroke=\"#e9ecef\"/>\
             <text x=\"{px:.1}\" y=\"{:.1}\" font-size=\"10.5\" fill=\"#656d76\" text-anchor=\"middle\">{}</text>",
            bottom + 14.0,
            tick_label(x, step)
        );
    }
    for y in ticks(b.min[1], b.max[1], step) {
        let (_, py) = view.px([0.0, y]);
        let _ = writeln!(
            out,
            "<line x1=\"{left:.1}\" y1=\"{py:.1}\" x2=\"{right:.1}\" y2=\"{py:.1}\" stroke=\"#e9ecef\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10.5\" fill=\"#656d76\" text-anchor=\"end\">{}</text>",
            left - 6.0,
            py + 3.5,
            tick_label(y, step)
        );
    }
    let _ = writeln!(
        out,
        "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" fill=\"#656d76\" text-anchor=\"middle\">x (m)</text>\
         <text x=\"12\" y=\"{:.1}\" font-size=\"11\" fill=\"#656d76\" text-anchor=\"middle\" transform=\"rotate(-90 12 {:.1})\">y (m)</text>",
        0.5 * (left + right),
        bottom + 32.0,
        0.5 * (top + bottom),
        0.5 * (top + bottom)
    );
}

fn states_table(out: &mut String, summary: &Summary) {
    out.push_str("<section>\n<h2>States</h2>\n");
    if summary.states.is_empty() {
        out.push_str("<p class=\"note\">no nested state was entered</p>\n</section>\n");
        return;
    }
    out.push_str(
        "<table>\n<tr><th>state</th><th class=\"n\">entered</th><th class=\"n\">failed</th><th class=\"n\">total</th>\
         <th class=\"n\">mean</th><th>share of the run</th></tr>\n",
    );
    let mut states: Vec<_> = summary.states.iter().collect();
    states.sort_by(|a, b| b.total_s.total_cmp(&a.total_s).then_with(|| a.name.cmp(&b.name)));
    for st in states {
        let failed_class = if st.failures > 0 { " o-bad" } else { "" };
        let _ = write!(
            out,
            "<tr><td><code>{}</code></td><td class=\"n\">{}</td><td class=\"n{failed_class}\">{}</td>\
             <td class=\"n\">{:.1} s</td><td class=\"n\">{:.2} s</td>",
            esc(&st.name),
            st.count,
            st.failures,
            st.total_s,
            st.total_s / st.count.max(1) as f64
        );
        share_bar(out, st.total_s, summary.total_s, STEP_DARK[0]);
        out.push_str("</tr>\n");
    }
    out.push_str(
        "</table>\n<p class=\"note\">states by the last name of their path, summed over every step; nested states overlap their parents, so shares do not add up to 100%</p>\n</section>\n",
    );
}

fn parts_table(out: &mut String, summary: &Summary) {
    out.push_str("<section>\n<h2>Parts at the end</h2>\n");
    if summary.parts.is_empty() {
        out.push_str("<p class=\"note\">the trace has no part positions</p>\n</section>\n");
        return;
    }
    out.push_str(
        "<table>\n<tr><th>part</th><th>node</th><th class=\"n\">x (m)</th><th class=\"n\">y (m)</th>\
         <th class=\"n\">z (m)</th><th>held</th></tr>\n",
    );
    for p in &summary.parts {
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td>{}</td></tr>",
            esc(&p.name),
            esc(&p.node),
            fixed(p.pose[0], 3),
            fixed(p.pose[1], 3),
            fixed(p.pose[2], 3),
            if p.held { "<span class=\"badge warn\" style=\"margin:0\">held</span>" } else { "" }
        );
    }
    out.push_str("</table>\n</section>\n");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::summary::tests::{sample_trace, synthetic};

    fn page(events: &[Event]) -> String {
        let summary = Summary::from_events(events).expect("summary");
        render_html(events, &summary)
    }

    #[test]
    fn strings_from_the_trace_are_escaped() {
        let mut events = synthetic("<b>&");
        if let Some(Event::Leave { outcome, .. }) = events.iter_mut().find(|e| matches!(e, Event::Leave { .. })) {
            *outcome = Outcome::Failed { reason: "a \"quoted\" <script>alert(1)</script>".into() };
        }
        let html = page(&events);
        assert!(!html.contains("<b>&"), "a raw part name");
        assert!(html.contains("&lt;b&gt;&amp;"));
        assert!(!html.contains("<script>"));
        assert!(html.contains("&quot;quoted&quot; &lt;script&gt;"));
        assert_eq!(esc("<a href='x'>&\"</a>"), "&lt;a href=&#39;x&#39;&gt;&amp;&quot;&lt;/a&gt;");
    }

    #[test]
    fn the_page_has_one_drawing_per_step_and_a_timeline() {
        let html = page(&synthetic("a"));
        // One SVG per step, one for the timeline; the legend swatches are small inline SVGs.
        assert_eq!(html.matches("aria-label=\"step ").count(), 2);
        assert_eq!(html.matches("aria-label=\"timeline of states\"").count(), 1);
        assert_eq!(html.matches("<svg viewBox=").count(), 3);
        // Every state entered has a bar with a hover title; the failed one is red.
        assert_eq!(html.matches("</title></rect>").count(), 9 + 2, "9 states entered and a table per drawing");
        assert!(html.contains(&format!("fill=\"{FAILED_FILL}\"")));
        assert!(html.contains("no path within 1.0 s"));
        for section in ["<h2>Steps</h2>", "<h2>Timeline</h2>", "<h2>States</h2>", "<h2>Parts at the end</h2>"] {
            assert!(html.contains(section), "{section}");
        }
    }

    #[test]
    fn the_page_is_self_contained() {
        let html = page(&sample_trace());
        for needle in ["<script", "http:", "https:", "url(", "@import", "<link", "src="] {
            assert!(!html.contains(needle), "{needle}");
        }
        assert!(html.starts_with("<!DOCTYPE html>") && html.ends_with("</html>\n"));
        // Steps not run get no drawing, one line naming them.
        assert_eq!(html.matches("aria-label=\"step ").count(), 3);
        assert!(html.contains("not run: <b>4 · P.I knob_l.shaft into front.hole_l -&gt; front_l</b>, <b>5 · "));
    }

    #[test]
    fn a_cut_trace_still_renders() {
        let events = synthetic("a");
        let html = page(&events[..12]);
        assert!(html.contains("incomplete"));
        assert!(html.contains("stroke-dasharray=\"3 2\"><title>"), "the states not left are dashed");
    }

    /// Writes the sample trace's page to the file SKILLASM_REPORT_HTML names, to look at it.
    #[test]
    fn the_sample_page_is_written_when_asked() {
        let html = page(&sample_trace());
        if let Some(path) = std::env::var_os("SKILLASM_REPORT_HTML") {
            std::fs::write(path, &html).expect("write the sample page");
        }
        assert!(html.contains("MoveToPrePlace"));
    }

    #[test]
    fn tick_spacings_are_round() {
        assert_eq!(nice_step(63.1, 12.0), 5.0);
        assert_eq!(nice_step(2.4, 6.0), 0.5);
        assert_eq!(nice_step(0.0, 6.0), 1.0);
        assert_eq!(ticks(-0.3, 1.1, 0.5), [0.0, 0.5, 1.0]);
        assert_eq!(tick_label(0.5, 0.5), "0.5");
        assert_eq!(tick_label(-0.0, 0.5), "0.0");
    }
}

//! The report of a run as one self-contained HTML page: inline CSS and SVG, no scripts, no
//! fonts or anything else fetched. It shows the header of the run, a table of steps, a
//! timeline (a strip of the whole run, then every step on its own time scale, states too
//! short to see grouped into one mark), two top-down drawings per step (the whole cell with
//! the base's path, and the table close up with the parts after the step) and tables of
//! state times and final part positions. Details are in hover titles (`<title>`).

use super::summary::{
    RunOutcome, StateInterval, StateSummary, StepOutcome, StepSummary, Summary, fixed, step_outcome_text,
};
use super::trace::{Event, Outcome, PartState, Rect};
use crate::html::escape;
use std::fmt::Write;

/// The colour of each step in turn: its segment, bars and share of the run.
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
        escape(&title)
    );
    header(&mut out, summary);
    steps_table(&mut out, summary);
    timeline(&mut out, summary);
    localization(&mut out, summary);
    drawings(&mut out, &world, summary);
    states_table(&mut out, summary);
    parts_table(&mut out, &world, summary);
    out.push_str(
        "<footer>made by skillasm from the run's trace; times are simulated seconds</footer>\n</body>\n</html>\n",
    );
    out
}

const CSS: &str = r#"
:root { --ink: #1f2328; --muted: #656d76; --line: #e3e6ea; --ok: #1a7f37; --bad: #c0362c; --warn: #9a6700; }
* { box-sizing: border-box; }
body { margin: 0 auto; padding: 28px 32px 40px; max-width: 1360px; color: var(--ink); background: #f6f7f9;
  font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; }
h1 { font-size: 24px; margin: 0 0 12px; font-weight: 650; }
h2 { font-size: 17px; margin: 0 0 4px; font-weight: 620; }
h3 { font-size: 14px; margin: 0; font-weight: 620; }
.lead { margin: 0 0 12px; color: var(--muted); font-size: 12.5px; }
section, header { background: #fff; border: 1px solid var(--line); border-radius: 10px; padding: 18px 20px; margin: 0 0 18px; }
code { font: 12.5px ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; background: #f1f3f5; padding: 1px 5px; border-radius: 4px; }
.badge { display: inline-block; font-size: 12.5px; font-weight: 600; padding: 2px 9px; border-radius: 999px; vertical-align: middle; margin-left: 8px; }
.badge.ok { background: #dafbe1; color: var(--ok); }
.badge.bad { background: #ffebe9; color: var(--bad); }
.badge.warn { background: #fff8c5; color: var(--warn); }
.badge.none { background: #eef0f2; color: var(--muted); }
.meta { display: flex; flex-wrap: wrap; gap: 10px 32px; margin: 0; }
.meta div { min-width: 90px; }
.meta dt { font-size: 11.5px; text-transform: uppercase; letter-spacing: .04em; color: var(--muted); }
.meta dd { margin: 0; font-size: 15px; font-weight: 560; font-variant-numeric: tabular-nums; }
.meta dd small { font-size: 12.5px; font-weight: 400; color: var(--muted); }
.failure { margin: 14px 0 0; padding: 8px 12px; background: #fff5f4; border-left: 3px solid var(--bad); border-radius: 4px; }
.failure b { color: var(--bad); }
table { border-collapse: collapse; width: 100%; font-variant-numeric: tabular-nums; margin-top: 8px; }
th { text-align: left; font-weight: 600; font-size: 12px; color: var(--muted); border-bottom: 1px solid var(--line); padding: 5px 10px; white-space: nowrap; }
td { padding: 5px 10px; border-bottom: 1px solid #f0f1f3; vertical-align: middle; }
tr.sum td { border-top: 1px solid var(--line); font-weight: 600; border-bottom: none; }
tr.quiet td { color: var(--muted); }
tr.quiet code { color: var(--muted); background: #f6f7f8; }
td.n, th.n { text-align: right; white-space: nowrap; }
td.num { color: var(--muted); width: 28px; }
td.share { width: 190px; }
.share div { display: flex; align-items: center; gap: 8px; }
.share small { width: 34px; text-align: right; color: var(--muted); font-size: 11.5px; }
.bar { flex: 1; height: 8px; background: #eef1f4; border-radius: 4px; overflow: hidden; }
.bar span { display: block; height: 100%; background: #8db4de; border-radius: 4px; }
.o-ok { color: var(--ok); } .o-bad { color: var(--bad); } .o-warn { color: var(--warn); } .o-none { color: var(--muted); }
tspan.o-ok { fill: var(--ok); } tspan.o-bad { fill: var(--bad); } tspan.o-warn { fill: var(--warn); } tspan.o-none { fill: var(--muted); }
.legend { display: flex; flex-wrap: wrap; gap: 6px 20px; margin: 0 0 12px; font-size: 12.5px; color: var(--muted); }
.legend span { display: inline-flex; align-items: center; gap: 6px; }
.grid { display: grid; grid-template-columns: repeat(auto-fill, minmax(560px, 1fr)); gap: 16px; }
.card { border: 1px solid var(--line); border-radius: 8px; padding: 12px 14px 8px; }
.card .sub { margin: 2px 0 8px; color: var(--muted); font-size: 12.5px; }
.card svg { margin: 0 auto; }
.grid.wide { grid-template-columns: 1fr; }
.panes { display: flex; flex-wrap: wrap; justify-content: space-around; gap: 8px 16px; }
.panes > div { flex: 1 1 540px; max-width: 600px; }
.cap { margin: 0 0 2px; font-size: 11.5px; text-transform: uppercase; letter-spacing: .04em; color: var(--muted); text-align: center; }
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

/// Recovered failures make a step that succeeded read as a warning: it cost time.
fn step_class(s: &StepSummary) -> &'static str {
    match s.outcome {
        StepOutcome::Succeeded if s.failures > 0 => "warn",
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

/// `text` escaped, with `backticked` names (as in failure reasons) set as code.
fn rich(text: &str) -> String {
    let pieces: Vec<&str> = text.split('`').collect();
    // An unpaired backtick stays a backtick.
    if pieces.len().is_multiple_of(2) {
        return escape(text);
    }
    pieces
        .iter()
        .enumerate()
        .map(|(k, piece)| if k % 2 == 1 { format!("<code>{}</code>", escape(piece)) } else { escape(piece) })
        .collect()
}

fn header(out: &mut String, summary: &Summary) {
    let (class, text) = outcome_badge(summary);
    let ran = summary.steps.iter().filter(|s| s.outcome != StepOutcome::NotRun).count();
    let _ = write!(
        out,
        "<header>\n<h1>{} <span class=\"badge {class}\">{}</span></h1>\n<dl class=\"meta\">",
        escape(&summary.program),
        escape(&text)
    );
    let mut items = vec![("total time", escape(&format!("{:.1} s", summary.total_s)))];
    if let Some(moving_s) = summary.moving_s {
        let pct = if summary.total_s > 0.0 { 100.0 * moving_s / summary.total_s } else { 0.0 };
        items.push(("moving", format!("{moving_s:.1} s <small>({pct:.0}%)</small>")));
    }
    items.extend([
        ("platform translation", format!("{} m", fixed(summary.traverse.translation_m, 2))),
        ("platform rotation", format!("{} deg", fixed(summary.traverse.rotation_rad.to_degrees(), 0))),
        ("steps run", format!("{ran} of {}", summary.steps.len())),
        ("mode", escape(&summary.mode)),
        ("seed", summary.seed.to_string()),
        // Spaces after the commas let a long list of faults wrap.
        (
            "faults",
            if summary.faults.is_empty() { "none".to_string() } else { escape(&summary.faults.replace(',', ", ")) },
        ),
    ]);
    if let Some(deepest) = summary.bumps.iter().max_by(|a, b| a.depth_m.total_cmp(&b.depth_m)) {
        // The true base ran into something: odometry drift the robot does not know of.
        let value = format!(
            "{} <small>(deepest {:.0} mm into {} at {:.1} s; odometry drift)</small>",
            summary.bumps.len(),
            deepest.depth_m * 1e3,
            escape(&deepest.into),
            deepest.began_s
        );
        items.push(("base bumps", value));
    }
    for (key, value) in items {
        let _ = write!(out, "<div><dt>{key}</dt><dd>{value}</dd></div>");
    }
    out.push_str("</dl>\n");
    if let Some(f) = &summary.failure {
        let _ = writeln!(
            out,
            "<p class=\"failure\"><b>failed</b> at {:.1} s in <code>{}</code>: {}</p>",
            f.t_s,
            escape(&f.path.join(" › ")),
            rich(&f.reason)
        );
    }
    out.push_str("</header>\n");
}

fn share_bar(out: &mut String, part: f64, whole: f64, color: &str) {
    let pct = if whole > 0.0 { (100.0 * part / whole).clamp(0.0, 100.0) } else { 0.0 };
    let _ = write!(
        out,
        "<td class=\"share\"><div><span class=\"bar\"><span style=\"width:{pct:.1}%;background:{color}\"></span></span><small>{pct:.0}%</small></div></td>"
    );
}

fn steps_table(out: &mut String, summary: &Summary) {
    out.push_str(
        "<section>\n<h2>Steps</h2>\n<table>\n<tr><th></th><th>step</th><th class=\"n\">start</th>\
         <th class=\"n\">time</th><th>share of the run</th><th class=\"n\">translation</th><th class=\"n\">rotation</th>\
         <th>outcome</th></tr>\n",
    );
    for (k, s) in summary.steps.iter().enumerate() {
        let number = s.number.map(|n| n.to_string()).unwrap_or_default();
        let quiet = if s.outcome == StepOutcome::NotRun { " class=\"quiet\"" } else { "" };
        let _ = write!(out, "<tr{quiet}><td class=\"num\">{number}</td><td>{}</td>", escape(&s.text));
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
        let _ = writeln!(out, "<td class=\"o-{}\">{}</td></tr>", step_class(s), rich(&step_outcome_text(s)));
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

/// Horizontal layout of both timeline drawings, in SVG pixels: labels left of `X0`, bars
/// from `X0` to `X1`.
const TL_WIDTH: f64 = 1250.0;
const TL_X0: f64 = 262.0;
const TL_X1: f64 = TL_WIDTH - 22.0;
/// Nested levels drawn as lanes; deeper states share the last lane.
const TL_LANE_H: [f64; 4] = [20.0, 16.0, 12.0, 9.0];
const TL_LANE_GAP: f64 = 2.0;
/// Bars narrower than this are drawn as one mark with their small neighbours.
const TL_MIN_BAR_PX: f64 = 4.0;
const GROUP_FILL: &str = "#57606a";

fn timeline(out: &mut String, summary: &Summary) {
    out.push_str("<section>\n<h2>Timeline</h2>\n");
    let rows: Vec<(usize, &StepSummary, (f64, f64))> =
        summary.steps.iter().enumerate().filter_map(|(k, s)| s.span_s.map(|span| (k, s, span))).collect();
    if rows.is_empty() {
        out.push_str("<p class=\"note\">no state was entered</p>\n</section>\n");
        return;
    }
    out.push_str(
        "<p class=\"lead\">The strip is the whole run; below it every step on its own time scale, \
         nested states as thinner bars under their parents. Hover a bar for its path, times and outcome.</p>\n",
    );
    let failure_mark = "<svg width=\"12\" height=\"12\" aria-hidden=\"true\"><polygon points=\"1,2 11,2 6,10\" fill=\"#e5534b\"/></svg>";
    out.push_str(&legend(&[
        (swatch_rect(STEP_DARK[0], "#ffffff", false), "state (its step's colour)"),
        (swatch_rect(FAILED_FILL, FAILED_STROKE, false), "failed state"),
        (failure_mark.to_string(), "a failure (strip)"),
        (swatch_rect("#ffffff", GROUP_FILL, true), "not left (run ended or trace cut)"),
        (swatch_rect(GROUP_FILL, GROUP_FILL, false), "states too short to draw, grouped"),
    ]));
    overview(out, summary, &rows);
    step_rows(out, summary, &rows);
    out.push_str("</section>\n");
}

/// The base's belief against the truth over the run: a dot per localization (its error in
/// the plane), hollow where the scans gave no estimate and odometry stood.
fn localization(out: &mut String, summary: &Summary) {
    let points: Vec<(f64, f64, bool)> = summary
        .localizations
        .iter()
        .filter_map(|l| l.error().map(|(planar, _)| (l.t_s, planar * 1e3, l.localized)))
        .collect();
    if summary.localizations.is_empty() {
        return;
    }
    out.push_str("<section>\n<h2>Localization</h2>\n");
    if let Some(line) = summary.localization_text() {
        let _ = writeln!(out, "<p class=\"lead\">{}.</p>", escape(&line));
    }
    if points.is_empty() {
        out.push_str("<p class=\"note\">the trace has no ground truth to compare the belief with</p>\n</section>\n");
        return;
    }
    let (w, h, left, bottom, top) = (900.0, 200.0, 48.0, 28.0, 10.0);
    let t_max = summary.total_s.max(points.iter().map(|p| p.0).fold(0.0, f64::max)).max(1e-9);
    let e_max = points.iter().map(|p| p.1).fold(1.0, f64::max);
    let step = nice_step(e_max, 4.0);
    let e_top = (e_max / step).ceil() * step;
    let x_of = |t: f64| left + (w - left - 10.0) * t / t_max;
    let y_of = |e: f64| top + (h - top - bottom) * (1.0 - e / e_top);
    let _ = writeln!(
        out,
        "<svg viewBox=\"0 0 {w} {h}\" width=\"{w}\" role=\"img\" aria-label=\"localization error over time\">"
    );
    for tick in ticks(0.0, e_top, step) {
        let y = y_of(tick);
        let _ = writeln!(
            out,
            "<line x1=\"{left}\" x2=\"{}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#e3e6ea\"/><text x=\"{}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"end\" fill=\"#656d76\">{} mm</text>",
            w - 10.0,
            left - 6.0,
            y + 4.0,
            tick_label(tick, step)
        );
    }
    let t_step = nice_step(t_max, 8.0);
    for tick in ticks(0.0, t_max, t_step) {
        let _ = writeln!(
            out,
            "<text x=\"{:.1}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\" fill=\"#656d76\">{} s</text>",
            x_of(tick),
            h - 8.0,
            tick_label(tick, t_step)
        );
    }
    for (t, e, localized) in points {
        let fill = if localized { "#2f6fb3" } else { "#ffffff" };
        let _ = writeln!(
            out,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"{fill}\" stroke=\"#2f6fb3\"><title>{t:.1} s: {e:.1} mm{}</title></circle>",
            x_of(t),
            y_of(e),
            if localized { "" } else { " (odometry)" }
        );
    }
    out.push_str("</svg>\n<p class=\"note\">distance in the plane between where the base believed it was after each localization and where it truly was; hollow: no estimate, odometry</p>\n</section>\n");
}

/// The whole run on one axis: a segment per step and a mark per failure.
fn overview(out: &mut String, summary: &Summary, rows: &[(usize, &StepSummary, (f64, f64))]) {
    const TRACK_Y: f64 = 16.0;
    const TRACK_H: f64 = 24.0;
    let axis_y = TRACK_Y + TRACK_H + 1.0;
    let height = axis_y + 34.0;
    let t_max = if summary.total_s > 0.0 { summary.total_s } else { 1.0 };
    let x_of = |t: f64| TL_X0 + (TL_X1 - TL_X0) * (t / t_max).clamp(0.0, 1.0);
    let _ = writeln!(
        out,
        "<svg viewBox=\"0 0 {TL_WIDTH} {height:.0}\" width=\"{TL_WIDTH}\" height=\"{height:.0}\" role=\"img\" aria-label=\"run overview\">"
    );
    let _ = writeln!(
        out,
        "<text x=\"10\" y=\"{:.1}\" font-size=\"12.5\" font-weight=\"600\" fill=\"#1f2328\">whole run</text>\
         <text x=\"10\" y=\"{:.1}\" font-size=\"11\" fill=\"#656d76\">{:.1} s · {}</text>\
         <rect x=\"{TL_X0}\" y=\"{TRACK_Y}\" width=\"{:.1}\" height=\"{TRACK_H}\" rx=\"3\" fill=\"#eef1f4\"/>",
        TRACK_Y + 10.0,
        TRACK_Y + 24.0,
        summary.total_s,
        escape(&truncate(&summary.outcome_text(), 26)),
        TL_X1 - TL_X0
    );
    let step = nice_step(t_max, 12.0);
    for t in ticks(0.0, t_max, step) {
        let x = x_of(t);
        let _ = writeln!(
            out,
            "<line x1=\"{x:.1}\" y1=\"{axis_y:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#8a8f96\"/>\
             <text x=\"{x:.1}\" y=\"{:.1}\" font-size=\"11\" fill=\"#656d76\" text-anchor=\"middle\">{}</text>",
            axis_y + 4.0,
            axis_y + 16.0,
            tick_label(t, step)
        );
    }
    let _ = writeln!(
        out,
        "<line x1=\"{TL_X0}\" y1=\"{axis_y:.1}\" x2=\"{TL_X1}\" y2=\"{axis_y:.1}\" stroke=\"#8a8f96\"/>\
         <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" fill=\"#656d76\" text-anchor=\"end\">simulated time (s)</text>",
        TL_X1,
        axis_y + 31.0
    );
    for (k, s, (start_s, end_s)) in rows {
        let x = x_of(*start_s);
        let w = (x_of(*end_s) - x).max(2.0);
        let (fill, stroke, text_color) = match s.outcome {
            StepOutcome::Failed { .. } => (FAILED_FILL, FAILED_STROKE, "#ffffff"),
            _ => (STEP_DARK[k % STEP_DARK.len()], "#ffffff", "#1f2328"),
        };
        let dash = if matches!(s.outcome, StepOutcome::Interrupted | StepOutcome::Unfinished) {
            " stroke-dasharray=\"3 2\""
        } else {
            ""
        };
        let _ = write!(
            out,
            "<rect x=\"{x:.1}\" y=\"{TRACK_Y}\" width=\"{w:.1}\" height=\"{TRACK_H}\" rx=\"3\" fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"1.5\"{dash}><title>{}</title></rect>",
            escape(&format!(
                "{}\n{start_s:.2} – {end_s:.2} s ({:.2} s), {}",
                step_title(s),
                s.duration_s,
                step_outcome_text(s)
            ))
        );
        // The step's number, and its time where that fits too.
        let number = s.number.map(|n| n.to_string()).unwrap_or_else(|| "·".into());
        let long = format!("{number} · {:.1} s", s.duration_s);
        let label = if w > text_px(&long, 11.0) + 10.0 {
            Some(long)
        } else if w > text_px(&number, 11.0) + 6.0 {
            Some(number)
        } else {
            None
        };
        if let Some(label) = label {
            let _ = write!(
                out,
                "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" font-weight=\"600\" fill=\"{text_color}\" text-anchor=\"middle\" pointer-events=\"none\">{}</text>",
                x + 0.5 * w,
                TRACK_Y + 0.5 * TRACK_H + 4.0,
                escape(&label)
            );
        }
        out.push('\n');
    }
    // Failures: a failed chain (a state and the parents it takes down) ends at one moment and
    // gets one mark; its deepest state comes first in the hover text.
    let mut failed: Vec<&StateInterval> =
        summary.timeline.iter().filter(|iv| matches!(iv.outcome, Some(Outcome::Failed { .. }))).collect();
    failed.sort_by(|a, b| a.end_s.total_cmp(&b.end_s).then(b.path.len().cmp(&a.path.len())));
    let mut marks: Vec<(f64, Vec<&StateInterval>)> = Vec::new();
    for iv in failed {
        let x = x_of(iv.end_s);
        match marks.last_mut() {
            Some((mx, group)) if (x - *mx).abs() < 3.0 => group.push(iv),
            _ => marks.push((x, vec![iv])),
        }
    }
    for (x, group) in marks {
        let text: Vec<String> = group.iter().take(4).map(|iv| interval_title(iv)).collect();
        let _ = writeln!(
            out,
            "<g><line x1=\"{x:.1}\" y1=\"{:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"{FAILED_STROKE}\" stroke-width=\"1.2\"/>\
             <polygon points=\"{:.1},2 {:.1},2 {x:.1},{:.1}\" fill=\"{FAILED_FILL}\" stroke=\"#ffffff\" stroke-width=\"0.8\"/><title>{}</title></g>",
            TRACK_Y - 3.0,
            TRACK_Y + TRACK_H,
            x - 5.0,
            x + 5.0,
            TRACK_Y - 3.0,
            escape(&text.join("\n"))
        );
    }
    out.push_str("</svg>\n");
}

/// What the timeline draws as one rectangle: a state, or several short ones side by side.
struct Mark<'a> {
    members: Vec<&'a StateInterval>,
    x0: f64,
    x1: f64,
}

/// The bars of one lane, left to right, with runs of too-short bars merged into marks.
fn marks_of<'a>(intervals: &[&'a StateInterval], x_of: impl Fn(f64) -> f64) -> Vec<Mark<'a>> {
    let mut sorted = intervals.to_vec();
    sorted.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
    let mut marks: Vec<Mark> = Vec::new();
    let mut short_run = false;
    for iv in sorted {
        let (x0, x1) = (x_of(iv.start_s), x_of(iv.end_s));
        let short = x1 - x0 < TL_MIN_BAR_PX;
        match marks.last_mut() {
            Some(m) if short && short_run && x0 - m.x1 < 2.0 => {
                m.members.push(iv);
                m.x1 = m.x1.max(x1);
            }
            _ => marks.push(Mark { members: vec![iv], x0, x1 }),
        }
        short_run = short;
    }
    marks
}

/// Every step that ran, one row each, on the step's own time axis.
fn step_rows(out: &mut String, summary: &Summary, rows: &[(usize, &StepSummary, (f64, f64))]) {
    const PAD: f64 = 9.0;
    const AXIS_H: f64 = 22.0;
    let lane_h = |lane: usize| TL_LANE_H[(lane - 1).min(TL_LANE_H.len() - 1)];
    let lane_top = |lane: usize| (1..lane).map(|l| lane_h(l) + TL_LANE_GAP).sum::<f64>();
    // Per row: the intervals by lane (from 1); a step without nested states shows itself.
    let laid: Vec<Vec<(usize, &StateInterval)>> = rows
        .iter()
        .map(|(_, s, _)| {
            let own: Vec<&StateInterval> =
                summary.timeline.iter().filter(|iv| iv.path.first() == Some(&s.machine)).collect();
            let nested: Vec<(usize, &StateInterval)> = own
                .iter()
                .filter(|iv| iv.path.len() > 1)
                .map(|iv| ((iv.path.len() - 1).min(TL_LANE_H.len()), *iv))
                .collect();
            if nested.is_empty() { own.into_iter().map(|iv| (1, iv)).collect() } else { nested }
        })
        .collect();
    let lanes_of = |ivs: &[(usize, &StateInterval)]| ivs.iter().map(|(l, _)| *l).max().unwrap_or(1);
    let label_h = |s: &StepSummary| 14.0 * wrap(&step_title(s), 34, 2).len() as f64 + 16.0;
    let row_h: Vec<f64> = rows
        .iter()
        .zip(&laid)
        .map(|((_, s, _), ivs)| {
            let lanes = lanes_of(ivs);
            2.0 * PAD + (lane_top(lanes) + lane_h(lanes) + AXIS_H).max(label_h(s))
        })
        .collect();
    let height: f64 = row_h.iter().sum::<f64>() + 4.0;
    let _ = writeln!(
        out,
        "<svg viewBox=\"0 0 {TL_WIDTH} {height:.0}\" width=\"{TL_WIDTH}\" height=\"{height:.0}\" role=\"img\" aria-label=\"timeline of states\" style=\"margin-top:10px\">"
    );
    let mut y = 0.0;
    for (row, (((k, s, (start_s, end_s)), ivs), h)) in rows.iter().zip(&laid).zip(&row_h).enumerate() {
        let dark = STEP_DARK[k % STEP_DARK.len()];
        let span = if end_s - start_s > 1e-9 { end_s - start_s } else { 1.0 };
        let x_of = |t: f64| TL_X0 + (TL_X1 - TL_X0) * ((t - start_s) / span).clamp(0.0, 1.0);
        let lanes = lanes_of(ivs);
        let bars_top = y + PAD;
        let axis_y = bars_top + lane_top(lanes) + lane_h(lanes) + 3.0;
        if row % 2 == 0 {
            let _ = writeln!(
                out,
                "<rect x=\"0\" y=\"{y:.1}\" width=\"{TL_WIDTH}\" height=\"{h:.1}\" rx=\"4\" fill=\"#f7f8fa\"/>"
            );
        }

        // The step: colour chip, title on up to two lines, time and outcome.
        let _ = write!(
            out,
            "<g><title>{}</title><rect x=\"10\" y=\"{:.1}\" width=\"4\" height=\"{:.1}\" rx=\"2\" fill=\"{}\"/>",
            escape(&format!("{}\n{}", step_title(s), step_outcome_text(s))),
            y + PAD + 1.0,
            label_h(s) - 4.0,
            if matches!(s.outcome, StepOutcome::Failed { .. }) { FAILED_FILL } else { dark }
        );
        let lines = wrap(&step_title(s), 34, 2);
        for (i, line) in lines.iter().enumerate() {
            let _ = write!(
                out,
                "<text x=\"22\" y=\"{:.1}\" font-size=\"12.5\" font-weight=\"600\" fill=\"#1f2328\">{}</text>",
                y + PAD + 12.0 + 14.0 * i as f64,
                escape(line)
            );
        }
        let _ = writeln!(
            out,
            "<text x=\"22\" y=\"{:.1}\" font-size=\"11\" fill=\"#656d76\">{:.1} s · <tspan class=\"o-{}\">{}</tspan></text></g>",
            y + PAD + 12.0 + 14.0 * lines.len() as f64 + 1.0,
            s.duration_s,
            step_class(s),
            escape(&truncate(&step_outcome_text(s), 30))
        );

        // The step's own axis: grid lines behind the bars, ticks in run seconds below.
        let step = nice_step(span, 10.0);
        for t in ticks(*start_s, start_s + span, step) {
            let x = x_of(t);
            let _ = write!(
                out,
                "<line x1=\"{x:.1}\" y1=\"{bars_top:.1}\" x2=\"{x:.1}\" y2=\"{axis_y:.1}\" stroke=\"#e6e9ec\"/>\
                 <line x1=\"{x:.1}\" y1=\"{axis_y:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#8a8f96\"/>\
                 <text x=\"{x:.1}\" y=\"{:.1}\" font-size=\"10\" fill=\"#656d76\" text-anchor=\"middle\">{}</text>",
                axis_y + 3.0,
                axis_y + 13.5,
                tick_label(t, step)
            );
        }
        let _ = writeln!(
            out,
            "<line x1=\"{TL_X0}\" y1=\"{axis_y:.1}\" x2=\"{TL_X1}\" y2=\"{axis_y:.1}\" stroke=\"#aab0b6\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" fill=\"#656d76\">s</text>",
            TL_X1 + 12.0,
            axis_y + 13.5
        );

        for lane in 1..=lanes {
            let in_lane: Vec<&StateInterval> = ivs.iter().filter(|(l, _)| *l == lane).map(|(_, iv)| *iv).collect();
            let top = bars_top + lane_top(lane);
            for m in marks_of(&in_lane, x_of) {
                bar(out, &m, lane, top, lane_h(lane), dark);
            }
        }
        y += h;
    }
    out.push_str("</svg>\n");
}

/// One state's bar with its name where it fits, or one mark for a group of short states.
fn bar(out: &mut String, m: &Mark, lane: usize, top: f64, h: f64, dark: &str) {
    let failed = m.members.iter().any(|iv| matches!(iv.outcome, Some(Outcome::Failed { .. })));
    let not_left = m.members.iter().any(|iv| iv.outcome.is_none());
    let dash = if not_left { " stroke-dasharray=\"3 2\"" } else { "" };
    let x = m.x0;
    if let [iv] = m.members[..]
        && m.x1 - m.x0 >= TL_MIN_BAR_PX
    {
        let w = m.x1 - m.x0;
        let (fill, stroke, opacity) = match (failed, not_left) {
            (true, _) => (FAILED_FILL, FAILED_STROKE, 1.0),
            (false, true) => ("#ffffff", GROUP_FILL, 1.0),
            (false, false) => (dark, "#ffffff", [1.0, 0.62, 0.42, 0.3][(lane - 1).min(3)]),
        };
        let _ = write!(
            out,
            "<rect x=\"{x:.1}\" y=\"{top:.1}\" width=\"{w:.1}\" height=\"{h:.1}\" rx=\"2\" fill=\"{fill}\" fill-opacity=\"{opacity}\" stroke=\"{stroke}\" stroke-width=\"1\"{dash}><title>{}</title></rect>",
            escape(&interval_title(iv))
        );
        let name = iv.path.last().cloned().unwrap_or_default();
        let size = [11.0, 10.0, 9.0, 8.5][(lane - 1).min(3)];
        let shown = if w > text_px(&name, size) + 8.0 {
            Some(name)
        } else {
            // A name cut to what fits still says which state this is; under 4 letters it does not.
            let fit = ((w - 8.0) / (size * 0.56)).floor() as usize;
            (fit >= 5).then(|| truncate(&name, fit))
        };
        if let Some(name) = shown {
            let color = if failed { "#ffffff" } else { "#1f2328" };
            let _ = write!(
                out,
                "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"{size}\" fill=\"{color}\" pointer-events=\"none\">{}</text>",
                x + 4.0,
                top + 0.5 * h + size * 0.36,
                escape(&name)
            );
        }
    } else {
        let w = (m.x1 - m.x0).max(2.5);
        let fill = if failed { FAILED_FILL } else { GROUP_FILL };
        let title = match m.members[..] {
            [iv] => interval_title(iv),
            _ => group_title(&m.members),
        };
        let _ = write!(
            out,
            "<rect x=\"{:.1}\" y=\"{top:.1}\" width=\"{w:.1}\" height=\"{h:.1}\" rx=\"1\" fill=\"{fill}\" fill-opacity=\"0.6\"{dash}><title>{}</title></rect>",
            x - 0.5 * (w - (m.x1 - m.x0)),
            escape(&title)
        );
    }
    out.push('\n');
}

/// The hover text of a group of short states: how many, when, and each (the first dozen).
fn group_title(members: &[&StateInterval]) -> String {
    let (a, b) =
        members.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), iv| (a.min(iv.start_s), b.max(iv.end_s)));
    let mut text = format!("{} short states, {a:.2} – {b:.2} s", members.len());
    for iv in members.iter().take(12) {
        let outcome = match &iv.outcome {
            Some(Outcome::Succeeded) => String::new(),
            Some(Outcome::Failed { reason }) => format!(", failed: {reason}"),
            None => ", not left".to_string(),
        };
        let _ =
            write!(text, "\n{} ({:.2} s{outcome})", iv.path.last().map_or("", String::as_str), iv.end_s - iv.start_s);
    }
    if members.len() > 12 {
        let _ = write!(text, "\nand {} more", members.len() - 12);
    }
    text
}

/// About how wide `text` is in the page's sans-serif at `size` pixels.
fn text_px(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * size * 0.56
}

/// `text` broken at spaces into lines of at most `max_chars`, at most `max_lines` of them
/// (the last cut with an ellipsis).
fn wrap(text: &str, max_chars: usize, max_lines: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= max_chars => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    if lines.len() > max_lines {
        let rest = lines[max_lines - 1..].join(" ");
        lines.truncate(max_lines - 1);
        lines.push(rest);
    }
    lines.into_iter().map(|l| truncate(&l, max_chars)).collect()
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

    /// The table and every part the trace places anywhere: the close-up, at one scale for
    /// every step. `None` when there is neither.
    fn table_bounds(&self) -> Option<Bounds> {
        let mut b = Bounds::empty();
        if let Some(t) = self.table {
            b.add(t.min);
            b.add(t.max);
        }
        self.parts.iter().flat_map(|(_, _, parts)| parts.iter()).flat_map(|p| &p.footprint).for_each(|p| b.add(*p));
        b.is_valid().then(|| {
            b.grow(0.06);
            b
        })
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
const BASE_FILL: &str = "#dbe7fb";
const MOVED_STROKE: &str = "#6e7781";

fn swatch_rect(fill: &str, stroke: &str, dashed: bool) -> String {
    let dash = if dashed { " stroke-dasharray=\"3 2\"" } else { "" };
    format!(
        "<svg width=\"18\" height=\"12\" aria-hidden=\"true\"><rect x=\"1\" y=\"1\" width=\"16\" height=\"10\" rx=\"2\" fill=\"{fill}\" stroke=\"{stroke}\"{dash}/></svg>"
    )
}

fn legend(items: &[(String, &str)]) -> String {
    let mut s = String::from("<div class=\"legend\">");
    for (swatch, text) in items {
        let _ = write!(s, "<span>{swatch}{}</span>", escape(text));
    }
    s.push_str("</div>\n");
    s
}

fn drawings(out: &mut String, world: &World, summary: &Summary) {
    out.push_str("<section>\n<h2>Platform and parts, step by step</h2>\n");
    if summary.steps.iter().all(|s| s.span_s.is_none()) {
        out.push_str("<p class=\"note\">no step ran</p>\n</section>\n");
        return;
    }
    out.push_str(
        "<p class=\"lead\">Seen from above: where the base drove during each step and where the parts are \
         after it, each view at one scale for every step. Hover a shape for its name and position.</p>\n",
    );
    let path_swatch = format!(
        "<svg width=\"22\" height=\"12\" aria-hidden=\"true\"><polyline points=\"1,10 8,3 14,8 21,2\" fill=\"none\" stroke=\"{BASE_STROKE}\" stroke-width=\"2\"/></svg>"
    );
    let moved_swatch = format!(
        "<svg width=\"22\" height=\"12\" aria-hidden=\"true\"><line x1=\"1\" y1=\"6\" x2=\"15\" y2=\"6\" stroke=\"{MOVED_STROKE}\" stroke-width=\"1.3\" stroke-dasharray=\"3 2\"/><polygon points=\"21,6 14,2.5 14,9.5\" fill=\"{MOVED_STROKE}\"/></svg>"
    );
    out.push_str(&legend(&[
        (swatch_rect(TABLE_FILL, TABLE_STROKE, false), "table"),
        (swatch_rect(OBSTACLE_FILL, OBSTACLE_STROKE, false), "obstacle"),
        (swatch_rect(PART_FILL, PART_STROKE, false), "part after the step (bold: moved)"),
        (swatch_rect(HELD_FILL, HELD_STROKE, true), "part held by the gripper"),
        (swatch_rect("none", MOVED_STROKE, true), "part before the step"),
        (moved_swatch, "part moved"),
        (path_swatch, "base path"),
        (swatch_rect("none", BASE_STROKE, true), "base at the step's start"),
        (swatch_rect(BASE_FILL, BASE_STROKE, false), "base at the step's end (arrow: heading)"),
    ]));
    let scene = View::fit(world.bounds(), 520.0, 440.0);
    // A close-up of the table only where it is much larger than the table in the scene.
    let close_up = world.table_bounds().map(|b| View::fit(b, 520.0, 440.0)).filter(|v| v.scale > 1.4 * scene.scale);
    let _ = writeln!(out, "<div class=\"grid{}\">", if close_up.is_some() { " wide" } else { "" });
    for s in &summary.steps {
        let Some((start_s, end_s)) = s.span_s else { continue };
        let _ = writeln!(
            out,
            "<div class=\"card\"><h3>{}</h3><p class=\"sub\">{:.1} s · base {} m, {} deg · <span class=\"o-{}\">{}</span></p>",
            escape(&step_title(s)),
            s.duration_s,
            fixed(s.traverse.translation_m, 2),
            fixed(s.traverse.rotation_rad.to_degrees(), 0),
            step_class(s),
            rich(&step_outcome_text(s))
        );
        match &close_up {
            Some(table) => {
                out.push_str("<div class=\"panes\"><div><p class=\"cap\">whole cell</p>\n");
                step_svg(out, world, &scene, s, (start_s, end_s), Pane::Scene { close_up: Some(table.bounds) });
                out.push_str("</div><div><p class=\"cap\">table close-up</p>\n");
                step_svg(out, world, table, s, (start_s, end_s), Pane::CloseUp);
                out.push_str("</div></div>\n");
            }
            None => step_svg(out, world, &scene, s, (start_s, end_s), Pane::Scene { close_up: None }),
        }
        out.push_str("</div>\n");
    }
    out.push_str("</div>\n");
    let idle: Vec<String> = summary
        .steps
        .iter()
        .filter(|s| s.span_s.is_none())
        .map(|s| format!("<b>{}</b>", escape(&step_title(s))))
        .collect();
    if !idle.is_empty() {
        let _ = writeln!(out, "<p class=\"note idle\">not run: {}</p>", idle.join(", "));
    }
    out.push_str("</section>\n");
}

/// A box in SVG pixels: `[left, top, right, bottom]`.
type PxBox = [f64; 4];

fn overlaps(a: &PxBox, b: &PxBox) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// The pixel box around `polygon`.
fn px_box(view: &View, polygon: &[[f64; 2]]) -> Option<PxBox> {
    let pts: Vec<(f64, f64)> = polygon.iter().map(|p| view.px(*p)).collect();
    if pts.is_empty() {
        return None;
    }
    Some(pts.iter().fold([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY], |b, (x, y)| {
        [b[0].min(*x), b[1].min(*y), b[2].max(*x), b[3].max(*y)]
    }))
}

/// Parts of one node that moved together in a step, from and to their centres (world x, y).
struct Move<'a> {
    node: &'a str,
    names: Vec<&'a str>,
    from_m: [f64; 2],
    to_m: [f64; 2],
}

/// Which drawing of a step: the whole cell (with the close-up's outline, when there is
/// one, and part names only without it) or the close-up of the table.
enum Pane {
    Scene { close_up: Option<Bounds> },
    CloseUp,
}

/// One step from above: the world, the parts before (moved ones, dashed) and after it, and
/// the base's path with its footprint at the start and end.
fn step_svg(out: &mut String, world: &World, view: &View, s: &StepSummary, (start_s, end_s): (f64, f64), pane: Pane) {
    let (w, h) = (view.svg_width(), view.svg_height());
    let number = s.number.map(|n| n.to_string()).unwrap_or_else(|| s.text.clone());
    let label = match pane {
        Pane::Scene { .. } => format!("step {number} seen from above"),
        Pane::CloseUp => format!("close-up of the table in step {number}"),
    };
    let _ = writeln!(
        out,
        "<svg viewBox=\"0 0 {w:.0} {h:.0}\" width=\"{w:.0}\" height=\"{h:.0}\" role=\"img\" aria-label=\"{}\">",
        escape(&label)
    );
    axes(out, view);
    // A nested viewport clips what lies outside the plot (the base in the close-up).
    let _ = writeln!(
        out,
        "<svg x=\"{0:.1}\" y=\"{1:.1}\" width=\"{2:.1}\" height=\"{3:.1}\" viewBox=\"{0:.1} {1:.1} {2:.1} {3:.1}\" overflow=\"hidden\">",
        view.left, view.top, view.width, view.height
    );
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
    let earlier = |p: &PartState| before.iter().find(|q| q.name == p.name);
    let moved = |p: &PartState| earlier(p).is_none_or(|q| q.footprint != p.footprint);
    for p in before {
        if after.iter().find(|q| q.name == p.name).is_none_or(|q| q.footprint != p.footprint) {
            let _ = writeln!(
                out,
                "<polygon points=\"{}\" fill=\"none\" stroke=\"{MOVED_STROKE}\" stroke-dasharray=\"2 2\"><title>{} before the step</title></polygon>",
                view.points(&p.footprint),
                escape(&p.name)
            );
        }
    }

    // The base: both footprints, then the path over them, then the headings.
    let samples: Vec<[f64; 3]> =
        world.base.iter().filter(|(t, _)| *t >= start_s && *t <= end_s).map(|(_, pose)| *pose).collect();
    let standing = world.base.iter().rev().find(|(t, _)| *t <= start_s).map(|(_, pose)| *pose);
    let ends = match (samples.first(), samples.last()) {
        (Some(a), Some(b)) => Some((*a, *b)),
        _ => standing.map(|p| (p, p)),
    };
    if let Some((a, b)) = ends {
        let drove = a != b;
        if drove {
            base_footprint(out, world, view, a, BaseAt::Start);
        }
        base_footprint(out, world, view, b, BaseAt::End);
        if samples.len() >= 2 {
            let pts: Vec<[f64; 2]> = samples.iter().map(|p| [p[0], p[1]]).collect();
            let _ = writeln!(
                out,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"#ffffff\" stroke-width=\"4.5\" stroke-linejoin=\"round\" stroke-linecap=\"round\" stroke-opacity=\"0.8\"/>\
                 <polyline points=\"{}\" fill=\"none\" stroke=\"{BASE_STROKE}\" stroke-width=\"2.2\" stroke-linejoin=\"round\" stroke-linecap=\"round\"><title>base path: {} m, {} deg</title></polyline>",
                view.points(&pts),
                view.points(&pts),
                fixed(s.traverse.translation_m, 2),
                fixed(s.traverse.rotation_rad.to_degrees(), 0)
            );
        }
        if drove {
            heading(out, world, view, a, BaseAt::Start);
        }
        heading(out, world, view, b, BaseAt::End);
    }

    // Where the moved parts went, from their centres before to their centres after: one
    // arrow for the parts of a node that moved together. Labels keep off these lines, so
    // their pixels are kept as small boxes.
    let mut moves: Vec<Move> = Vec::new();
    for p in after {
        let Some(q) = earlier(p) else { continue };
        let (from, to) = ([q.pose[0], q.pose[1]], [p.pose[0], p.pose[1]]);
        let shift = [to[0] - from[0], to[1] - from[1]];
        let together = moves.iter_mut().find(|m| {
            m.node == p.node
                && ((m.to_m[0] - m.from_m[0]) - shift[0]).hypot((m.to_m[1] - m.from_m[1]) - shift[1]) < 0.02
        });
        match together {
            Some(m) => m.names.push(&p.name),
            None => moves.push(Move { node: &p.node, names: vec![&p.name], from_m: from, to_m: to }),
        }
    }
    let mut arrow_boxes: Vec<PxBox> = Vec::new();
    for Move { names, from_m, to_m, .. } in &moves {
        let (from, to) = (view.px(*from_m), view.px(*to_m));
        let (dx, dy) = (to.0 - from.0, to.1 - from.1);
        let len = dx.hypot(dy);
        if len < 10.0 {
            continue;
        }
        let (ux, uy) = (dx / len, dy / len);
        // From clear of the part it starts at to clear of the one it ends at.
        for k in 2..(len / 5.0) as usize - 1 {
            let (x, y) = (from.0 + ux * 5.0 * k as f64, from.1 + uy * 5.0 * k as f64);
            arrow_boxes.push([x - 1.5, y - 1.5, x + 1.5, y + 1.5]);
        }
        let tip = (to.0 - ux * 3.0, to.1 - uy * 3.0);
        let back = (tip.0 - ux * 7.0, tip.1 - uy * 7.0);
        let _ = writeln!(
            out,
            "<g><line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"{MOVED_STROKE}\" stroke-width=\"1.3\" stroke-dasharray=\"4 3\"/>\
             <polygon points=\"{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}\" fill=\"{MOVED_STROKE}\"/><title>{} moved {} m</title></g>",
            from.0,
            from.1,
            back.0,
            back.1,
            tip.0,
            tip.1,
            back.0 - uy * 3.5,
            back.1 + ux * 3.5,
            back.0 + uy * 3.5,
            back.1 - ux * 3.5,
            escape(&names.join(", ")),
            fixed((to_m[0] - from_m[0]).hypot(to_m[1] - from_m[1]), 2)
        );
    }

    // Parts over the base so that what lies on the table stays readable.
    for p in after {
        let (fill, stroke, dash) =
            if p.held { (HELD_FILL, HELD_STROKE, " stroke-dasharray=\"3 2\"") } else { (PART_FILL, PART_STROKE, "") };
        let _ = writeln!(
            out,
            "<polygon points=\"{}\" fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"1.2\"{dash}><title>{}</title></polygon>",
            view.points(&p.footprint),
            escape(&format!(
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
    match pane {
        Pane::Scene { close_up: Some(b) } => {
            let (x0, y0) = view.px([b.min[0], b.max[1]]);
            let (x1, y1) = view.px([b.max[0], b.min[1]]);
            let _ = writeln!(
                out,
                "<rect x=\"{x0:.1}\" y=\"{y0:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"#8a8f96\" stroke-dasharray=\"1 3\" stroke-linecap=\"round\"><title>the close-up</title></rect>",
                x1 - x0,
                y1 - y0
            );
        }
        _ => part_labels(out, view, after, &moved, &arrow_boxes),
    }
    out.push_str("</svg>\n</svg>\n");
}

/// Names of the parts next to them: one block of lines per node (the parts of an assembly
/// lie on one another), put right, left, below or above it, wherever it covers no other
/// label, part or one of the `lines` (boxes along the arrows of moved parts).
fn part_labels(
    out: &mut String,
    view: &View,
    parts: &[PartState],
    moved: &dyn Fn(&PartState) -> bool,
    lines: &[PxBox],
) {
    const SIZE: f64 = 10.5;
    const LINE: f64 = 12.0;
    let mut nodes: Vec<(&str, Vec<&PartState>)> = Vec::new();
    for p in parts {
        match nodes.iter_mut().find(|(n, _)| *n == p.node) {
            Some((_, members)) => members.push(p),
            None => nodes.push((&p.node, vec![p])),
        }
    }
    let boxes: Vec<PxBox> = parts.iter().filter_map(|p| px_box(view, &p.footprint)).collect();
    let plot = [view.left, view.top, view.left + view.width, view.top + view.height];
    let mut placed: Vec<PxBox> = Vec::new();
    for (_, members) in nodes {
        let outline: Vec<[f64; 2]> = members.iter().flat_map(|p| p.footprint.iter().copied()).collect();
        let Some(b) = px_box(view, &outline) else { continue };
        let w = members.iter().map(|p| text_px(&p.name, SIZE)).fold(0.0, f64::max) + 4.0;
        let h = LINE * members.len() as f64;
        let (cx, cy) = (0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3]));
        let mut candidates = vec![
            [b[2] + 4.0, cy - 0.5 * h],
            [b[0] - 4.0 - w, cy - 0.5 * h],
            [cx - 0.5 * w, b[3] + 2.0],
            [cx - 0.5 * w, b[1] - 2.0 - h],
        ];
        for k in 1..=6 {
            let dy = LINE * k as f64;
            candidates.extend([[b[2] + 4.0, cy - 0.5 * h + dy], [b[2] + 4.0, cy - 0.5 * h - dy]]);
        }
        let inside = |c: &PxBox| c[0] >= plot[0] && c[1] >= plot[1] && c[2] <= plot[2] && c[3] <= plot[3];
        let free = |c: &PxBox, parts_too: bool| {
            !placed.iter().any(|q| overlaps(c, q))
                && (!parts_too
                    || !(boxes.iter().any(|q| !overlaps(q, &b) && overlaps(c, q))
                        || lines.iter().any(|q| overlaps(c, q))))
        };
        let boxed = |[x, y]: [f64; 2]| [x, y, x + w, y + h];
        let chosen = candidates
            .iter()
            .map(|c| boxed(*c))
            .find(|c| inside(c) && free(c, true))
            .or_else(|| candidates.iter().map(|c| boxed(*c)).find(|c| free(c, false)))
            .unwrap_or_else(|| boxed(candidates[0]));
        placed.push(chosen);
        // A label pushed off its part's side gets a leader line back to it.
        let (lx, ly) = (0.5 * (chosen[0] + chosen[2]), 0.5 * (chosen[1] + chosen[3]));
        let gap_x = (b[0] - chosen[2]).max(chosen[0] - b[2]).max(0.0);
        let gap_y = (b[1] - chosen[3]).max(chosen[1] - b[3]).max(0.0);
        if gap_x.max(gap_y) > 6.0 || (gap_x > 0.0 && (ly - cy).abs() > h) {
            let from_x = if lx > cx { chosen[0] } else { chosen[2] };
            let _ = writeln!(
                out,
                "<line x1=\"{from_x:.1}\" y1=\"{ly:.1}\" x2=\"{:.1}\" y2=\"{cy:.1}\" stroke=\"#8a8f96\" stroke-width=\"0.8\"/>",
                if lx > cx { b[2] } else { b[0] }
            );
        }
        for (i, p) in members.iter().enumerate() {
            let color = if p.held { HELD_STROKE } else { "#1d4a2c" };
            let weight = if moved(p) { " font-weight=\"700\"" } else { "" };
            let _ = writeln!(
                out,
                "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"{SIZE}\"{weight} fill=\"{color}\" stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\" stroke-linejoin=\"round\">{}</text>",
                chosen[0] + 2.0,
                chosen[1] + LINE * i as f64 + 9.5,
                escape(&p.name)
            );
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
enum BaseAt {
    Start,
    End,
}

/// The base's footprint at `pose`: dashed at the step's start, filled at its end.
fn base_footprint(out: &mut String, world: &World, view: &View, pose: [f64; 3], at: BaseAt) {
    if world.base_footprint.is_empty() {
        return;
    }
    let (fill, dash) = match at {
        BaseAt::Start => ("none", " stroke-dasharray=\"5 3\" stroke-opacity=\"0.7\""),
        BaseAt::End => (BASE_FILL, ""),
    };
    let _ = writeln!(
        out,
        "<polygon points=\"{}\" fill=\"{fill}\" fill-opacity=\"0.75\" stroke=\"{BASE_STROKE}\" stroke-width=\"1.4\"{dash}><title>{}</title></polygon>",
        view.points(&world.footprint_at(pose)),
        escape(&base_title(pose, at))
    );
}

fn base_title(pose: [f64; 3], at: BaseAt) -> String {
    format!(
        "base at the step's {}: x {} y {} m, heading {} deg",
        if at == BaseAt::Start { "start" } else { "end" },
        fixed(pose[0], 2),
        fixed(pose[1], 2),
        fixed(pose[2].to_degrees(), 0)
    )
}

/// The base's centre and an arrow along its heading to the footprint's front edge (or
/// 0.25 m without a footprint); faint at the step's start.
fn heading(out: &mut String, world: &World, view: &View, pose: [f64; 3], at: BaseAt) {
    let opacity = if at == BaseAt::Start { "0.55" } else { "1" };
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
        "<g opacity=\"{opacity}\"><circle cx=\"{x0:.1}\" cy=\"{y0:.1}\" r=\"2.5\" fill=\"{BASE_STROKE}\"/>\
         <line x1=\"{x0:.1}\" y1=\"{y0:.1}\" x2=\"{x1:.1}\" y2=\"{y1:.1}\" stroke=\"{BASE_STROKE}\" stroke-width=\"1.6\"/>\
         <polygon points=\"{x1:.1},{y1:.1} {:.1},{:.1} {:.1},{:.1}\" fill=\"{BASE_STROKE}\"/><title>{}</title></g>",
        left.0,
        left.1,
        right.0,
        right.1,
        escape(&base_title(pose, at))
    );
}

/// Grid lines and tick labels in metres on both axes, the same spacing on both, and a scale
/// bar of one grid spacing under the plot's right end.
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
    let bar_px = step * view.scale;
    let bar_y = bottom + 29.0;
    let _ = writeln!(
        out,
        "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" fill=\"#656d76\" text-anchor=\"middle\">x (m)</text>\
         <text x=\"12\" y=\"{:.1}\" font-size=\"11\" fill=\"#656d76\" text-anchor=\"middle\" transform=\"rotate(-90 12 {:.1})\">y (m)</text>\
         <path d=\"M{:.1},{:.1} v4 h{bar_px:.1} v-4\" fill=\"none\" stroke=\"#57606a\" stroke-width=\"1.3\"/>\
         <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10.5\" fill=\"#57606a\" text-anchor=\"end\">{} m</text>",
        0.5 * (left + right),
        bottom + 32.0,
        0.5 * (top + bottom),
        0.5 * (top + bottom),
        right - bar_px,
        bar_y - 4.0,
        right - bar_px - 5.0,
        bar_y + 3.5,
        tick_label(step, step)
    );
}

fn states_table(out: &mut String, summary: &Summary) {
    out.push_str("<section>\n<h2>States</h2>\n");
    if summary.states.is_empty() {
        out.push_str("<p class=\"note\">no nested state was entered</p>\n</section>\n");
        return;
    }
    // States that took no simulated time (planning, bookkeeping) and never failed go on one
    // line under the table, so that the table holds what the time went to.
    let instant = |st: &&StateSummary| st.total_s < 5e-4 && st.failures == 0;
    let mut states: Vec<&StateSummary> = summary.states.iter().filter(|st| !instant(st)).collect();
    states.sort_by(|a, b| b.total_s.total_cmp(&a.total_s).then_with(|| a.name.cmp(&b.name)));
    out.push_str(
        "<p class=\"lead\">Each state by its own name, summed over every step; nested states overlap their parents, so the shares add up to more than 100%.</p>\n",
    );
    if !states.is_empty() {
        out.push_str(
            "<table>\n<tr><th>state</th><th class=\"n\">entered</th><th class=\"n\">failed</th><th class=\"n\">total</th>\
             <th class=\"n\">mean</th><th>share of the run</th></tr>\n",
        );
    }
    for st in &states {
        let failed_class = if st.failures > 0 { " o-bad" } else { "" };
        let _ = write!(
            out,
            "<tr><td><code>{}</code></td><td class=\"n\">{}</td><td class=\"n{failed_class}\">{}</td>\
             <td class=\"n\">{:.1} s</td><td class=\"n\">{:.2} s</td>",
            escape(&st.name),
            st.count,
            st.failures,
            st.total_s,
            st.total_s / st.count.max(1) as f64
        );
        share_bar(out, st.total_s, summary.total_s, STEP_DARK[0]);
        out.push_str("</tr>\n");
    }
    if !states.is_empty() {
        out.push_str("</table>\n");
    }
    let mut instants: Vec<&StateSummary> = summary.states.iter().filter(instant).collect();
    instants.sort_by(|a, b| a.name.cmp(&b.name));
    if !instants.is_empty() {
        let names: Vec<String> =
            instants.iter().map(|st| format!("<code>{}</code>&nbsp;×{}", escape(&st.name), st.count)).collect();
        let _ = writeln!(out, "<p class=\"note\">no simulated time: {}</p>", names.join(", "));
    }
    out.push_str("</section>\n");
}

fn parts_table(out: &mut String, world: &World, summary: &Summary) {
    out.push_str("<section>\n<h2>Parts at the end</h2>\n");
    if summary.parts.is_empty() {
        out.push_str("<p class=\"note\">the trace has no part positions</p>\n</section>\n");
        return;
    }
    let first = world.parts.first().map_or(&[][..], |(_, _, parts)| *parts);
    out.push_str(
        "<table>\n<tr><th>part</th><th>node</th><th class=\"n\">x (m)</th><th class=\"n\">y (m)</th>\
         <th class=\"n\">z (m)</th><th class=\"n\">moved from its start (m)</th><th>held</th></tr>\n",
    );
    for p in &summary.parts {
        let moved = first
            .iter()
            .find(|q| q.name == p.name)
            .map(|q| (0..3).map(|i| (p.pose[i] - q.pose[i]).powi(2)).sum::<f64>().sqrt());
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td>{}</td></tr>",
            escape(&p.name),
            escape(&p.node),
            fixed(p.pose[0], 3),
            fixed(p.pose[1], 3),
            fixed(p.pose[2], 3),
            moved.map_or("-".to_string(), |d| fixed(d, 3)),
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
    }

    #[test]
    fn the_page_has_two_drawings_per_step_and_a_timeline() {
        let events = synthetic("a");
        let html = page(&events);
        // Per step the cell and the table's close-up; the overview strip and the step rows.
        assert_eq!(html.matches("aria-label=\"step ").count(), 2);
        assert_eq!(html.matches("aria-label=\"close-up of the table in step ").count(), 2);
        assert_eq!(html.matches("aria-label=\"run overview\"").count(), 1);
        assert_eq!(html.matches("aria-label=\"timeline of states\"").count(), 1);
        // Every nested state entered has a bar with its hover text; the failed one is red.
        let summary = Summary::from_events(&events).expect("summary");
        for iv in summary.timeline.iter().filter(|iv| iv.path.len() > 1) {
            assert!(html.contains(&format!("{}</title></rect>", escape(&interval_title(iv)))), "{:?}", iv.path);
        }
        assert!(html.contains(&format!("fill=\"{FAILED_FILL}\"")));
        assert!(html.contains("no path within 1.0 s"));
        for section in ["<h2>Steps</h2>", "<h2>Timeline</h2>", "<h2>States</h2>", "<h2>Parts at the end</h2>"] {
            assert!(html.contains(section), "{section}");
        }
    }

    #[test]
    fn states_too_short_to_see_are_grouped_into_one_mark() {
        let mut events = synthetic("a");
        // Three instant states at the start of step 2, which lasts 3 s of a 1000 px axis.
        let at = events
            .iter()
            .position(|e| matches!(e, Event::Enter { path, .. } if path.len() == 2 && path[1] == "LocateObject"))
            .expect("LocateObject");
        let machine = "step 2 P.I b".to_string();
        let instants = ["PlanA", "PlanB", "PlanC"].iter().flat_map(|name| {
            let path = vec![machine.clone(), name.to_string()];
            [
                Event::Enter { t_s: 7.0, path: path.clone() },
                Event::Leave { t_s: 7.0, path, outcome: Outcome::Succeeded },
            ]
        });
        events.splice(at..at, instants);
        let html = page(&events);
        assert!(
            html.contains(
                "3 short states, 7.00 – 7.00 s\nPlanA (0.00 s)\nPlanB (0.00 s)\nPlanC (0.00 s)</title></rect>"
            )
        );
        assert!(!html.contains("PlanB\n"), "no bar of its own");
    }

    #[test]
    fn every_prefix_of_a_trace_renders() {
        for events in [synthetic("a"), sample_trace()] {
            for n in 1..=events.len() {
                let html = page(&events[..n]);
                for bad in ["NaN", "inf"] {
                    assert!(!html.contains(bad), "{bad} in the page of the first {n} events");
                }
                assert!(html.ends_with("</html>\n"));
            }
        }
        // Nothing but the start: no timeline, no drawing.
        let html = page(&synthetic("a")[..1]);
        assert!(html.contains("no state was entered"));
        assert_eq!(html.matches("aria-label=\"step ").count(), 0);
    }

    #[test]
    fn a_step_of_no_time_gets_an_axis_of_one_second() {
        let mut events = synthetic("a")[..4].to_vec();
        let path = vec!["step 1 P.R a".to_string(), "Plan".to_string()];
        events.push(Event::Enter { t_s: 0.0, path: path.clone() });
        events.push(Event::Leave { t_s: 0.0, path, outcome: Outcome::Failed { reason: "no `a`".into() } });
        events.push(Event::End { t_s: 0.0, moving_s: Some(0.0), outcome: Outcome::Succeeded, interrupted: false });
        let html = page(&events);
        assert!(!html.contains("NaN"));
        assert!(html.contains(">1.0</text>"), "a tick at 1 s");
        assert!(html.contains("Plan\n0.00 – 0.00 s (0.00 s), failed: no `a`</title></rect>"));
    }

    #[test]
    fn backticked_names_are_code_and_titles_wrap() {
        assert_eq!(rich("no `case` <here>"), "no <code>case</code> &lt;here&gt;");
        assert_eq!(rich("odd ` tick"), "odd ` tick");
        assert_eq!(
            wrap("P.I speaker.base into case.speaker_slot -> body", 20, 2),
            ["P.I speaker.base", "into case.speaker_s…"]
        );
        assert_eq!(wrap("short", 20, 2), ["short"]);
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

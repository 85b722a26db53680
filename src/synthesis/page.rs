//! The page `grasp-unknown --report` writes: one self-contained HTML file with slices of the
//! fused p-SDF (the mean, eq. 4.10's mu, and its sigma) through the chosen grasp, the contacts
//! and fingertips drawn on them, and the grasp's numbers.

use super::unknown::UnknownReport;
use crate::geom::{Pt3, Vec3};
use crate::html::escape;
use std::fmt::Write;

/// The page for `report`; `title` names the object.
pub fn render(report: &UnknownReport, title: &str) -> String {
    let best = &report.synthesis.best;
    let at = Pt3::from(best.world_from_tool.translation.vector);
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>grasp-unknown: {}</title>\
         <style>body{{font-family:system-ui,sans-serif;margin:2em;color:#222;max-width:1100px}}\
         h1{{font-size:1.4em}}table{{border-collapse:collapse}}td,th{{padding:2px 10px;text-align:left;border-bottom:1px solid #ddd}}\
         .slices{{display:flex;flex-wrap:wrap;gap:18px}}figure{{margin:0}}figcaption{{font-size:.85em;color:#555}}</style></head><body>",
        escape(title)
    );
    let verdict = report.evaluation.verdict.to_string();
    let _ = write!(out, "<h1>Grasping an unknown object: {}</h1><table>", escape(title));
    let rows = [
        ("views", report.views.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", ")),
        ("voxels observed", format!("{} of {}", report.model.observed(), report.model.dims.iter().product::<usize>())),
        ("P(S) (eq. 4.9)", format!("{:.3}", best.probability)),
        ("candidates scored", report.synthesis.evaluated.to_string()),
        ("best after coarse, fine, annealing, posture", format!("{:.3?}", report.synthesis.stages)),
        ("opening", format!("{:.1} mm", best.width_m * 1e3)),
        ("oracle on the true shape", verdict),
        (
            "object moved",
            format!(
                "{:.1} mm, {:.1} deg",
                report.evaluation.displacement_m * 1e3,
                report.evaluation.rotation_rad.to_degrees()
            ),
        ),
    ];
    for (k, v) in rows {
        let _ = write!(out, "<tr><th>{}</th><td>{}</td></tr>", escape(k), escape(&v));
    }
    out.push_str("</table><h2>Slices through the grasp</h2><div class=\"slices\">");
    let marks: Vec<Pt3> = best.contacts.iter().map(|c| c.point).collect();
    for (plane, caption) in
        [(Plane::Xz, "vertical slice (x, z) at the grasp's y"), (Plane::Xy, "horizontal slice (x, y) at the grasp's z")]
    {
        for (what, label) in [(Field::Mean, "mean signed distance mu"), (Field::Sigma, "sigma")] {
            out.push_str("<figure>");
            out.push_str(&slice_svg(report, plane, what, &at, &marks));
            let _ = write!(out, "<figcaption>{label}, {caption}; contacts in magenta</figcaption></figure>");
        }
    }
    out.push_str(
        "</div><p>Blue: outside the surface, red: inside, white: on it; grey: never observed. Sigma from white (certain) \
         to dark green. The p-SDF is the fused model, not the true shape.</p></body></html>\n",
    );
    out
}

#[derive(Clone, Copy)]
enum Plane {
    Xz,
    Xy,
}

#[derive(Clone, Copy)]
enum Field {
    Mean,
    Sigma,
}

fn slice_svg(report: &UnknownReport, plane: Plane, field: Field, at: &Pt3, marks: &[Pt3]) -> String {
    let m = &report.model;
    let [nx, ny, nz] = m.dims;
    let (cols, rows) = match plane {
        Plane::Xz => (nx, nz),
        Plane::Xy => (nx, ny),
    };
    let cell = (360.0 / cols.max(rows) as f64).max(1.0);
    let (w, h) = (cols as f64 * cell, rows as f64 * cell);
    let index =
        |v: f64, axis: usize| (((v - m.origin[axis]) / m.voxel_m).floor().max(0.0) as usize).min(m.dims[axis] - 1);
    let (fixed_y, fixed_z) = (index(at.y, 1), index(at.z, 2));
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\">"
    );
    let max_sigma = 0.02f64;
    for r in 0..rows {
        for c in 0..cols {
            let (i, j, k) = match plane {
                Plane::Xz => (c, fixed_y, r),
                Plane::Xy => (c, r, fixed_z),
            };
            let colour = match (m.voxel(i, j, k), field) {
                (None, _) => "#bbbbbb".to_string(),
                (Some((mu, _)), Field::Mean) => {
                    let t = (mu / m.truncation_m).clamp(-1.0, 1.0);
                    let (r, g, b) = if t >= 0.0 {
                        (255.0 * (1.0 - t), 255.0 * (1.0 - 0.6 * t), 255.0)
                    } else {
                        (255.0, 255.0 * (1.0 + 0.8 * t), 255.0 * (1.0 + t))
                    };
                    format!("#{:02x}{:02x}{:02x}", r as u8, g as u8, b as u8)
                }
                (Some((_, sigma)), Field::Sigma) => {
                    let t = (sigma / max_sigma).clamp(0.0, 1.0);
                    format!(
                        "#{:02x}{:02x}{:02x}",
                        (255.0 * (1.0 - t)) as u8,
                        (255.0 - 120.0 * t) as u8,
                        (255.0 * (1.0 - t)) as u8
                    )
                }
            };
            // Rows run up the page: the higher z (or y), the nearer the top.
            let y = h - (r as f64 + 1.0) * cell;
            let _ = write!(
                svg,
                "<rect x=\"{:.1}\" y=\"{y:.1}\" width=\"{cell:.2}\" height=\"{cell:.2}\" fill=\"{colour}\"/>",
                c as f64 * cell
            );
        }
    }
    for p in marks {
        let d: Vec3 = (p - m.origin) / m.voxel_m;
        let (u, v) = match plane {
            Plane::Xz => (d.x, d.z),
            Plane::Xy => (d.x, d.y),
        };
        let _ = write!(
            svg,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"4\" fill=\"#d0f\" stroke=\"#000\"/>",
            u * cell,
            h - v * cell
        );
    }
    svg.push_str("</svg>");
    svg
}

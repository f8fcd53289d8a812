//! The cohort's QA report: one static page (`report.html`: no server, no network) with a row
//! per subject-hemisphere — its thumbnail linking to the subject's page, its figures, its
//! flag and why — sortable by any column; and a page per subject, as fMRIPrep writes one,
//! with both hemispheres' full QA pages, flat maps, errors and provenance.

use crate::group::{
    distance, Flag, Row, Rules, Spread, MIN_ROWS_FOR_SPREAD, RELATIVE_FLOOR, SPREADS,
};
use std::fmt::Write;
use std::path::Path;

/// Text as HTML. (Five characters: no crate needed for that.)
fn esc(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&#39;")
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:1.5em;color:#222}\
h1{font-size:1.5em;margin:0 0 .3em}h2{font-size:1.15em;margin:1.2em 0 .4em}\
table{border-collapse:collapse;font-size:.9em}th,td{border-bottom:1px solid #ddd;padding:.3em .55em;text-align:right;vertical-align:middle}\
th{background:#f3f3f3;position:sticky;top:0;cursor:pointer;user-select:none}th:hover{background:#e4e4e4}\
td.t,th.t{text-align:left}.pass{background:#d9f2d9}.warn{background:#fff0c2}.fail{background:#f8d0d0}\
.flag{font-weight:600;text-align:center}.rules{background:#f7f7f7;border-left:4px solid #888;padding:.5em 1em;max-width:60em}\
img.thumb{display:block;width:240px;height:auto;border:1px solid #ccc}.why{max-width:28em;text-align:left;font-size:.85em}\
.muted{color:#666}dl{display:grid;grid-template-columns:max-content auto;gap:.2em 1em}dt{font-weight:600}\
img.page{max-width:100%;border:1px solid #ccc}code{font-size:.85em}";

/// Sorts the table by a clicked header (numbers as numbers, `n/a` last; a second click
/// reverses), and records for tests how the images loaded.
const SCRIPT: &str = r#"
function sortBy(th){const table=th.closest('table'),k=[...th.parentNode.children].indexOf(th);
const rows=[...table.tBodies[0].rows],up=th.dataset.dir!=='up';
const key=r=>{const c=r.cells[k];const v=c.dataset.v!==undefined?c.dataset.v:c.textContent.trim();
const n=parseFloat(v);return isNaN(n)?v:n};
rows.sort((a,b)=>{const x=key(a),y=key(b);const xs=typeof x==='string',ys=typeof y==='string';
if(x==='n/a'&&y!=='n/a')return 1;if(y==='n/a'&&x!=='n/a')return -1;
const c=xs||ys?String(x).localeCompare(String(y)):x-y;return up?c:-c});
for(const h of th.parentNode.children)delete h.dataset.dir;th.dataset.dir=up?'up':'down';
for(const r of rows)table.tBodies[0].appendChild(r)}
document.querySelectorAll('th').forEach(th=>th.addEventListener('click',()=>sortBy(th)));
window.addEventListener('load',()=>{const imgs=[...document.images];
const ok=imgs.filter(i=>i.complete&&i.naturalWidth>0).length;
document.body.dataset.imagesLoaded=ok;document.body.dataset.imagesBroken=imgs.length-ok;
document.body.dataset.loadMs=Math.round(performance.now());
document.getElementById('loaded').textContent=ok+' of '+imgs.length+' images loaded in '+Math.round(performance.now())+' ms'});
"#;

/// `report.html`: every row, the rules, the counts.
pub fn report_page(
    rows: &[Row],
    rules: &Rules,
    subjects_dir: &Path,
    group_figure: Option<&str>,
) -> String {
    let count = |f: Flag| rows.iter().filter(|r| r.flag == f).count();
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>bhf-stitch cohort report</title><style>{STYLE}</style></head><body>\n\
<h1>bhf-stitch cohort report</h1>\n<p>{} subject-hemispheres of <code>{}</code>: <span class=\"pass\">&nbsp;{} pass&nbsp;</span> <span class=\"warn\">&nbsp;{} warn&nbsp;</span> <span class=\"fail\">&nbsp;{} fail&nbsp;</span>. Figures of each final map against its white surface. Worst first; click a header to sort; a thumbnail opens the subject's page. bhf-stitch {}.</p>\n",
        rows.len(),
        esc(&subjects_dir.display().to_string()),
        count(Flag::Pass),
        count(Flag::Warn),
        count(Flag::Fail),
        env!("CARGO_PKG_VERSION"),
    );
    html += &rules_box(rules);
    html += "<table id=\"cohort\"><thead><tr><th class=\"t\">QA page</th><th class=\"t\">subject</th><th class=\"t\">hemi</th><th>flag</th><th class=\"t\">status</th><th>vertices</th><th>mean |&mu;|</th><th>max |&mu;|</th><th>mean |ln area ratio|</th><th>folded faces</th><th>landmark error</th><th>seconds</th><th>peak MB</th><th class=\"t\">why</th></tr></thead><tbody>\n";
    // Worst first: what a person has to look at is at the top.
    let mut order: Vec<&Row> = rows.iter().collect();
    order.sort_by(|a, b| b.flag.cmp(&a.flag).then(a.name.cmp(&b.name)));
    for r in order {
        html += &table_row(r);
    }
    html += "</tbody></table>\n";
    if let Some(figure) = group_figure {
        let _ = write!(
            html,
            "<h2>The cohort on the template</h2>\n<p>Each good subject's sulcal depth sampled at the template's vertices through the two disk maps, then its mean and standard deviation per vertex (<code>group/</code>; the medial wall blank).</p>\n<p><img src=\"{0}\" alt=\"group maps\" style=\"max-width:100%\"></p>\n",
            esc(figure)
        );
    }
    html += "<p class=\"muted\" id=\"loaded\"></p>\n<script>";
    html += SCRIPT;
    html += "</script></body></html>\n";
    html
}

/// The rules, with the cohort's thresholds.
fn rules_box(rules: &Rules) -> String {
    let spread = |s: Option<Spread>, what: &str, hemi: &str| {
        match s {
        Some(s) => format!(
            "<li><b>warn</b> ({hemi}): {what} above {:.4}: the {hemi} median {:.4} plus {SPREADS} &times; its robust SD {:.4} (1.4826 &times; median absolute deviation), or plus {:.0} % of the median if that is more</li>",
            s.above, s.median, s.scale, 100.0 * RELATIVE_FLOOR
        ),
        None => format!(
            "<li>{what} ({hemi}): no cohort rule with fewer than {MIN_ROWS_FOR_SPREAD} hemispheres that ran</li>"
        ),
    }
    };
    let mut items = String::new();
    for (hemi, r) in &rules.hemis {
        items += &spread(r.mean_abs_mu, "mean |&mu;|", hemi);
        items += &spread(r.mean_abs_log_area, "mean |ln area ratio|", hemi);
    }
    format!(
        "<div class=\"rules\"><b>Rules</b> (each hemisphere against its own kind: a mirrored right one sent to the left targets moves its curves farther)<ul><li><b>fail</b>: the job failed or has not run; any folded face; a landmark more than {:.0e} from its target</li>{items}<li><b>pass</b>: none of these</li></ul></div>\n",
        rules.max_landmark_error
    )
}

fn table_row(r: &Row) -> String {
    let na = || "n/a".to_string();
    let num = |x: Option<f64>| x.map_or_else(na, |x| x.to_string());
    let thumb = match &r.thumbnail {
        Some(t) => format!(
            "<a href=\"{}#{}\"><img class=\"thumb\" src=\"{}\" width=\"240\" alt=\"QA page of {}\"></a>",
            esc(&r.page),
            esc(&r.name),
            esc(t),
            esc(&r.name)
        ),
        None => format!("<a href=\"{}#{}\">page</a>", esc(&r.page), esc(&r.name)),
    };
    let why: Vec<String> = r.reasons.iter().chain(&r.error).map(|s| esc(s)).collect();
    // The flag sorts by severity, not alphabetically.
    let rank = r.flag as u8;
    format!(
        "<tr id=\"{}\"><td class=\"t\">{thumb}</td><td class=\"t\">sub-{}</td><td class=\"t\">{}</td><td class=\"flag {}\" data-v=\"{rank}\">{}</td><td class=\"t\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"why\">{}</td></tr>\n",
        esc(&r.name),
        esc(&r.subject),
        r.hemi,
        r.flag.word(),
        r.flag.word(),
        r.status,
        r.vertices.map_or_else(na, |x| x.to_string()),
        num(r.mean_abs_mu),
        num(r.max_abs_mu),
        num(r.mean_abs_log_area),
        r.folded_faces.map_or_else(na, |x| x.to_string()),
        r.landmark_error.map_or_else(na, distance),
        num(r.seconds),
        num(r.peak_mb),
        why.join("<br>")
    )
}

/// `sub-<label>.html`: each hemisphere's flag, figures, full QA page and flat map, error and
/// provenance.
pub fn subject_page(label: &str, rows: &[&Row]) -> String {
    let mut html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>sub-{0}: bhf-stitch</title><style>{STYLE}</style></head><body>\n<p><a href=\"report.html\">&larr; cohort report</a></p><h1>sub-{0}</h1>\n",
        esc(label)
    );
    for r in rows {
        let _ = write!(
            html,
            "<h2 id=\"{}\">{} <span class=\"flag {}\">&nbsp;{}&nbsp;</span></h2>\n<dl><dt>status</dt><dd>{}</dd>",
            esc(&r.name),
            esc(&r.name),
            r.flag.word(),
            r.flag.word(),
            r.status
        );
        let mut item = |name: &str, value: String| {
            let _ = write!(html, "<dt>{name}</dt><dd>{}</dd>", esc(&value));
        };
        for reason in r.reasons.iter().chain(&r.error) {
            item("why", reason.clone());
        }
        if let Some(v) = r.vertices {
            item("vertices", v.to_string());
        }
        for (name, value) in [
            ("mean |μ| vs white", r.mean_abs_mu),
            ("max |μ| vs white", r.max_abs_mu),
            ("mean |ln area ratio| vs white", r.mean_abs_log_area),
            ("seconds", r.seconds),
            ("peak MB", r.peak_mb),
        ] {
            if let Some(v) = value {
                item(name, v.to_string());
            }
        }
        if let Some(p) = &r.provenance {
            provenance(&mut html, p);
        }
        html += "</dl>\n";
        for (what, path) in [("QA page", &r.qa), ("flat map", &r.flat)] {
            if let Some(path) = path {
                let _ = writeln!(
                    html,
                    "<p><a href=\"{0}\"><img class=\"page\" src=\"{0}\" alt=\"{1} of {2}\"></a></p>",
                    esc(path),
                    what,
                    esc(&r.name)
                );
            }
        }
    }
    html += "</body></html>\n";
    html
}

/// The summary's provenance as definition-list items.
fn provenance(html: &mut String, p: &serde_json::Value) {
    let text = |key: &str| p[key].as_str().map(str::to_string);
    for (name, key) in [
        ("program", "version"),
        ("config", "config"),
        ("created", "created"),
    ] {
        if let Some(value) = text(key) {
            let _ = write!(html, "<dt>{name}</dt><dd><code>{}</code></dd>", esc(&value));
        }
    }
    for input in p["inputs"].as_array().into_iter().flatten() {
        let _ = write!(
            html,
            "<dt>input</dt><dd><code>{}</code> <span class=\"muted\">sha256 {}</span></dd>",
            esc(input["path"].as_str().unwrap_or("?")),
            esc(input["sha256"].as_str().unwrap_or("?"))
        );
    }
}

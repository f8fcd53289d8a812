//! The group level: a row per subject-hemisphere from its summary (or its error), flagged by
//! stated rules against the cohort, written as a table (TSV, JSON), thumbnails and the
//! report pages.

use crate::entries::{prepare_entries, Cohort, Entry};
use crate::group_maps::write_group_maps;
use crate::report::{report_page, subject_page};
use crate::shipped::write_if_changed;
use crate::thumbnail::thumbnail;
use anyhow::{Context, Result};
use serde::Serialize;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A row's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Flag {
    Pass,
    Warn,
    Fail,
}

impl Flag {
    pub fn word(self) -> &'static str {
        match self {
            Self::Pass => "pass",
            Self::Warn => "warn",
            Self::Fail => "fail",
        }
    }
}

/// One subject-hemisphere of the table; figures against the white surface, rounded to what a
/// person reads.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub subject: String,
    pub hemi: &'static str,
    pub name: String,
    /// `ok` (its summary is there), `failed` (its error is), `missing` (neither).
    pub status: &'static str,
    pub flag: Flag,
    /// Why it is flagged, one rule each.
    pub reasons: Vec<String>,
    pub vertices: Option<u64>,
    pub mean_abs_mu: Option<f64>,
    pub max_abs_mu: Option<f64>,
    pub mean_abs_log_area: Option<f64>,
    pub folded_faces: Option<u64>,
    pub landmark_error: Option<f64>,
    /// The flattening fell back to its convex-combination map (a real subject's mesh).
    pub convex_fallback: Option<bool>,
    pub seconds: Option<f64>,
    pub peak_mb: Option<f64>,
    /// Paths relative to the output folder.
    pub qa: Option<String>,
    pub flat: Option<String>,
    pub thumbnail: Option<String>,
    pub page: String,
    pub error: Option<String>,
    /// The summary's provenance, for the subject's page.
    #[serde(skip)]
    pub provenance: Option<Value>,
}

/// What the group level wrote and found.
#[derive(Debug, Clone)]
pub struct GroupOutcome {
    pub rows: Vec<Row>,
    pub rules: Rules,
    pub files: Vec<PathBuf>,
}

/// The flags' thresholds, from the cohort's own figures, per hemisphere (a mirrored right
/// hemisphere sent to a left one's targets moves its curves farther: its figures are another
/// population).
#[derive(Debug, Clone, Serialize)]
pub struct Rules {
    pub max_landmark_error: f64,
    /// By hemisphere (`lh`, `rh`).
    pub hemis: std::collections::BTreeMap<&'static str, HemiRules>,
}

/// The robust spread of mean |μ| and of mean |ln area ratio| over one hemisphere's rows that
/// ran: median and median absolute deviation (× 1.4826, the standard deviation of a normal
/// sample); a row above median + [`SPREADS`] × that (and at least [`RELATIVE_FLOOR`] × the
/// median above it) is flagged `warn`. Absent with fewer than [`MIN_ROWS_FOR_SPREAD`] rows.
#[derive(Debug, Clone, Serialize)]
pub struct HemiRules {
    pub mean_abs_mu: Option<Spread>,
    pub mean_abs_log_area: Option<Spread>,
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct Spread {
    pub median: f64,
    pub scale: f64,
    pub above: f64,
}

/// How many robust standard deviations above the cohort's median flag a row.
pub const SPREADS: f64 = 3.0;
/// ... and at least this fraction of the median above it: in a cohort of near-copies the
/// spread is tiny, and a difference in the fourth digit is no reason to look.
pub const RELATIVE_FLOOR: f64 = 0.2;
/// Fewer rows than this that ran: no cohort rule (a median of two says little).
pub const MIN_ROWS_FOR_SPREAD: usize = 4;
/// A landmark farther than this from its target fails the row.
pub const MAX_LANDMARK_ERROR: f64 = 1e-6;

/// The group level of `cohort`: reads every entry's summary or error, writes `cohort.tsv`,
/// `cohort.json`, the cohort's mean and deviation maps on the template (`group/`), the
/// thumbnails (`sub-<label>/figures/`), `report.html` and one `sub-<label>.html` per subject
/// into the output folder.
pub fn group(cohort: &Cohort) -> Result<GroupOutcome> {
    let entries = prepare_entries(cohort)?;
    let output_dir = std::path::absolute(&cohort.output_dir)?;
    let mut rows: Vec<Row> = entries.iter().map(|e| row(e, &output_dir)).collect();
    let rules = rules(&rows);
    for row in &mut rows {
        flag(row, &rules);
    }
    let mut files = write_group_maps(&entries, &rows, &output_dir)?;
    // The group figure, if any, is the last file written there; the report shows it.
    let figure = files
        .last()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .and_then(|p| p.strip_prefix(&output_dir).ok())
        .map(|p| p.display().to_string());
    for row in &mut rows {
        if let (Some(qa), Some(thumb)) = (&row.qa, &row.thumbnail) {
            let written = thumbnail(&output_dir.join(qa), &output_dir.join(thumb));
            if let Err(err) = written {
                row.thumbnail = None;
                row.reasons.push(format!("no thumbnail: {err:#}"));
            } else {
                files.push(output_dir.join(thumb));
            }
        }
    }
    let mut put = |name: &str, text: String| -> Result<()> {
        let path = output_dir.join(name);
        write_if_changed(&path, text.as_bytes())?;
        files.push(path);
        Ok(())
    };
    put("cohort.tsv", tsv(&rows))?;
    put(
        "cohort.json",
        serde_json::to_string_pretty(&serde_json::json!({ "rules": rules, "rows": rows }))? + "\n",
    )?;
    let mut subjects: Vec<&str> = rows.iter().map(|r| r.subject.as_str()).collect();
    subjects.dedup();
    for subject in &subjects {
        let mine: Vec<&Row> = rows.iter().filter(|r| r.subject == *subject).collect();
        put(&format!("sub-{subject}.html"), subject_page(subject, &mine))?;
    }
    put(
        "report.html",
        report_page(&rows, &rules, &cohort.subjects_dir, figure.as_deref()),
    )?;
    Ok(GroupOutcome { rows, rules, files })
}

/// An entry's row, from its summary if it has one, else its error.
fn row(entry: &Entry, output_dir: &Path) -> Row {
    let relative = |p: &str| {
        Path::new(p)
            .strip_prefix(output_dir)
            .map_or_else(|_| p.to_string(), |r| r.display().to_string())
    };
    let mut row = Row {
        subject: entry.subject.clone(),
        hemi: entry.hemi,
        name: entry.name.clone(),
        status: "missing",
        flag: Flag::Fail,
        reasons: Vec::new(),
        vertices: None,
        mean_abs_mu: None,
        max_abs_mu: None,
        mean_abs_log_area: None,
        folded_faces: None,
        landmark_error: None,
        convex_fallback: None,
        seconds: None,
        peak_mb: None,
        qa: None,
        flat: None,
        thumbnail: None,
        page: format!("sub-{}.html", entry.subject),
        error: None,
        provenance: None,
    };
    match read_summary(&entry.summary) {
        Ok(Some(s)) => {
            row.status = "ok";
            fill(&mut row, &s);
            let output = |end: &str| entry.outputs.iter().find(|o| o.ends_with(end));
            row.qa = output("_qa.png").map(|o| relative(o));
            row.flat = output("_flat.png").map(|o| relative(o));
            row.thumbnail = Some(format!(
                "sub-{}/figures/{}_qa_thumbnail.png",
                entry.subject, entry.name
            ));
        }
        Ok(None) => {
            if let Ok(text) = std::fs::read_to_string(&entry.error_file) {
                row.status = "failed";
                row.error = Some(text.trim().to_string());
            } else if let Some(error) = &entry.error {
                row.status = "failed";
                row.error = Some(error.clone());
            }
        }
        Err(err) => {
            row.status = "failed";
            row.error = Some(format!("{err:#}"));
        }
    }
    row
}

fn read_summary(path: &str) -> Result<Option<Value>> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("{path}: cannot read the summary")),
    };
    let value = serde_json::from_str(&text).with_context(|| format!("{path}: not a summary"))?;
    Ok(Some(value))
}

/// The row's figures from its summary: the map against white; the run's seconds (its stages)
/// and peak memory.
fn fill(row: &mut Row, s: &Value) {
    let white = &s["map"]["distortion"]["white"];
    row.vertices = s["surface_vertices"].as_u64();
    row.mean_abs_mu = white["mean_abs_mu"].as_f64().map(|x| round(x, 4));
    row.max_abs_mu = white["max_abs_mu"].as_f64().map(|x| round(x, 3));
    row.mean_abs_log_area = white["mean_abs_log_area_ratio"]
        .as_f64()
        .map(|x| round(x, 3));
    row.folded_faces = white["flipped_faces"].as_u64();
    row.landmark_error = s["map"]["landmark_max_error"].as_f64();
    row.convex_fallback = s["flattening"]["repair"]["convex_fallback"].as_bool();
    let stages = s["stages"].as_array().cloned().unwrap_or_default();
    // Sub-stages (`assemble.flow`) are parts of their stage, not more time.
    let top = stages
        .iter()
        .filter(|st| !st["name"].as_str().unwrap_or("").contains('.'));
    row.seconds = Some(round(
        top.clone().filter_map(|st| st["seconds"].as_f64()).sum(),
        1,
    ));
    row.peak_mb = top
        .filter_map(|st| st["peak_mb"].as_f64())
        .reduce(f64::max)
        .map(|x| x.round());
    row.provenance = Some(s["provenance"].clone());
}

fn round(x: f64, digits: i32) -> f64 {
    let scale = 10f64.powi(digits);
    (x * scale).round() / scale
}

/// The cohort's thresholds.
fn rules(rows: &[Row]) -> Rules {
    let spread = |hemi: &str, pick: fn(&Row) -> Option<f64>| {
        let mut values: Vec<f64> = rows
            .iter()
            .filter(|r| r.hemi == hemi)
            .filter_map(pick)
            .collect();
        if values.len() < MIN_ROWS_FOR_SPREAD {
            return None;
        }
        let median = median_of(&mut values);
        let mut deviations: Vec<f64> = values.iter().map(|v| (v - median).abs()).collect();
        let scale = 1.4826 * median_of(&mut deviations);
        Some(Spread {
            median,
            scale,
            above: median + (SPREADS * scale).max(RELATIVE_FLOOR * median.abs()),
        })
    };
    Rules {
        max_landmark_error: MAX_LANDMARK_ERROR,
        hemis: ["lh", "rh"]
            .into_iter()
            .filter(|h| rows.iter().any(|r| r.hemi == *h))
            .map(|h| {
                let rules = HemiRules {
                    mean_abs_mu: spread(h, |r| r.mean_abs_mu),
                    mean_abs_log_area: spread(h, |r| r.mean_abs_log_area),
                };
                (h, rules)
            })
            .collect(),
    }
}

fn median_of(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// The row's flag and its reasons, by the rules.
fn flag(row: &mut Row, rules: &Rules) {
    let mut worst = Flag::Pass;
    let mut say = |flag: Flag, why: String, reasons: &mut Vec<String>| {
        worst = worst.max(flag);
        reasons.push(why);
    };
    let mut reasons = std::mem::take(&mut row.reasons);
    match row.status {
        "failed" => say(Flag::Fail, "the job failed".into(), &mut reasons),
        "missing" => say(
            Flag::Fail,
            "not run (no summary, no error)".into(),
            &mut reasons,
        ),
        _ => {}
    }
    if let Some(n) = row.folded_faces.filter(|&n| n > 0) {
        say(Flag::Fail, format!("{n} folded faces"), &mut reasons);
    }
    if let Some(e) = row.landmark_error.filter(|&e| e > rules.max_landmark_error) {
        say(
            Flag::Fail,
            format!("a landmark {e:.1e} from its target"),
            &mut reasons,
        );
    }
    let hemi = rules.hemis.get(row.hemi);
    for (value, spread, what) in [
        (
            row.mean_abs_mu,
            hemi.and_then(|h| h.mean_abs_mu),
            "mean |mu|",
        ),
        (
            row.mean_abs_log_area,
            hemi.and_then(|h| h.mean_abs_log_area),
            "mean |ln area ratio|",
        ),
    ] {
        if let (Some(v), Some(s)) = (value, spread) {
            if v > s.above {
                say(
                    Flag::Warn,
                    format!(
                        "{what} {v} above the cohort's {} threshold {:.4}",
                        row.hemi, s.above
                    ),
                    &mut reasons,
                );
            }
        }
    }
    row.flag = worst;
    row.reasons = reasons;
}

/// The table as tab-separated values, `n/a` where there is no value (as BIDS tables do).
fn tsv(rows: &[Row]) -> String {
    let columns = [
        "subject",
        "hemi",
        "status",
        "flag",
        "vertices",
        "mean_abs_mu",
        "max_abs_mu",
        "mean_abs_log_area",
        "folded_faces",
        "landmark_error",
        "convex_fallback",
        "seconds",
        "peak_mb",
        "qa",
        "reasons",
    ];
    let mut out = columns.join("\t") + "\n";
    for r in rows {
        let na = || "n/a".to_string();
        let num = |x: Option<f64>| x.map_or_else(na, |x| x.to_string());
        let cells = [
            r.subject.clone(),
            r.hemi.to_string(),
            r.status.to_string(),
            r.flag.word().to_string(),
            r.vertices.map_or_else(na, |x| x.to_string()),
            num(r.mean_abs_mu),
            num(r.max_abs_mu),
            num(r.mean_abs_log_area),
            r.folded_faces.map_or_else(na, |x| x.to_string()),
            r.landmark_error.map_or_else(na, distance),
            r.convex_fallback.map_or_else(na, |x| x.to_string()),
            num(r.seconds),
            num(r.peak_mb),
            r.qa.clone().unwrap_or_else(na),
            one_cell(
                &r.reasons
                    .iter()
                    .chain(&r.error)
                    .cloned()
                    .collect::<Vec<_>>()
                    .join("; "),
            ),
        ];
        out += &(cells.join("\t") + "\n");
    }
    out
}

/// A landmark's distance from its target as a person reads it: `0`, or two digits.
pub fn distance(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else {
        format!("{x:.1e}")
    }
}

/// Text safe in one TSV cell.
fn one_cell(text: &str) -> String {
    let cell: String = text
        .chars()
        .map(|c| if c == '\t' || c == '\n' { ' ' } else { c })
        .collect();
    if cell.is_empty() {
        "n/a".into()
    } else {
        cell
    }
}

//! Each subject-hemisphere of a cohort as an entry: its config (a template's options, the
//! subject's files, the shipped landmark set and targets unless the template names its own,
//! a right hemisphere mirrored), the files it reads and the files it writes.

use crate::discover::{discover, Found, HemiName};
use crate::shipped::{write_if_changed, write_shipped};
use anyhow::{bail, Context, Result};
use bhf_cortex::{
    files, output_files, output_name, read_landmark_set, targets_header, CortexJob, Flatmap, Hemi,
    MedialWall, SurfaceKind,
};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What `bhf cohort` is asked to do it on.
#[derive(Debug, Clone)]
pub struct Cohort {
    pub subjects_dir: PathBuf,
    pub output_dir: PathBuf,
    /// Participant labels; empty: every subject found.
    pub labels: Vec<String>,
    pub hemis: Vec<HemiName>,
    /// A cortex config whose options every subject takes (no file keys).
    pub template: Option<PathBuf>,
}

/// Whether an entry can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Ready,
    Failed,
}

/// One subject-hemisphere (absolute paths), as `bhf cohort … configs` prints it.
#[derive(Debug, Clone, Serialize)]
pub struct Entry {
    pub subject: String,
    pub hemi: &'static str,
    /// `sub-<label>_hemi-<L|R>`.
    pub name: String,
    pub status: Status,
    pub error: Option<String>,
    pub config: Option<String>,
    /// Every file its job reads.
    pub inputs: Vec<String>,
    /// Its outputs, the summary last.
    pub outputs: Vec<String>,
    pub summary: String,
    pub error_file: String,
    #[serde(skip)]
    pub log_file: PathBuf,
}

/// Keys a template must not set: `bhf cohort` sets them for each subject-hemisphere.
const PER_SUBJECT: [&str; 11] = [
    "output_dir",
    "participant",
    "subject",
    "white",
    "pial",
    "inflated",
    "sphere",
    "sulc",
    "medial_wall",
    "hemi",
    "mirror",
];

/// Finds the cohort's subject-hemispheres and writes what their jobs need, each file only if
/// its content changed: `dataset_description.json`, the shipped template's files when used,
/// one config per subject-hemisphere (`sub-<label>/log/sub-<label>_hemi-<L|R>_config.toml`).
/// A subject-hemisphere that cannot run (no such folder, a missing surface) is an entry with
/// status failed; a bad template or subjects folder is an error.
pub fn prepare_entries(cohort: &Cohort) -> Result<Vec<Entry>> {
    let subjects_dir = absolute(&cohort.subjects_dir)?;
    let output_dir = absolute(&cohort.output_dir)?;
    let found = discover(&subjects_dir, &cohort.labels)?;
    let template = template_table(cohort.template.as_deref(), &output_dir)?;
    let space = match template.get("targets") {
        Some(toml::Value::String(path)) => {
            let header = targets_header(Path::new(path))?;
            check_flatmap(&template, path, header.flatmap, cohort.template.as_deref())?;
            header.space
        }
        _ => None,
    };
    let description = dataset_description(&subjects_dir);
    write_if_changed(
        &output_dir.join("dataset_description.json"),
        description.as_bytes(),
    )?;
    let mut hemis = cohort.hemis.clone();
    hemis.sort();
    hemis.dedup();
    let mut entries = Vec::new();
    for subject in &found {
        for &hemi in &hemis {
            entries.push(entry(
                subject,
                hemi,
                &template,
                space.as_deref(),
                &output_dir,
                cohort,
            )?);
        }
    }
    Ok(entries)
}

/// The BIDS-derivatives description of the output folder.
fn dataset_description(subjects_dir: &Path) -> String {
    let description = serde_json::json!({
        "Name": "bhf-stitch landmark-matching disk maps",
        "BIDSVersion": "1.9.0",
        "DatasetType": "derivative",
        "GeneratedBy": [{
            "Name": "bhf-stitch",
            "Version": env!("CARGO_PKG_VERSION"),
            "Description": "bhf cohort: each hemisphere's landmark curves sent to the same places of one disk"
        }],
        "SourceDatasets": [{ "URL": format!("file://{}", subjects_dir.display()) }]
    });
    serde_json::to_string_pretty(&description).expect("plain JSON") + "\n"
}

/// Refuses, once for the cohort, targets in another kind of disk than the template's
/// `flatmap` (every job would refuse them).
fn check_flatmap(
    template: &toml::Table,
    targets: &str,
    theirs: Flatmap,
    template_path: Option<&Path>,
) -> Result<()> {
    let asked: Flatmap = match template.get("flatmap") {
        None => Flatmap::Conformal,
        // A bad value is the jobs' to name, with the rest of the config.
        Some(value) => match value.clone().try_into() {
            Ok(kind) => kind,
            Err(_) => return Ok(()),
        },
    };
    if asked != theirs {
        let named = template_path.map_or("the cohort".to_string(), |p| p.display().to_string());
        bail!(
            "{named}: the targets {targets} are in a {} disk and the template's is {}: set `flatmap = \"{}\"`, or give targets made with `flatmap = \"{}\"`",
            theirs.name(),
            asked.name(),
            theirs.name(),
            asked.name()
        );
    }
    Ok(())
}

/// The template's table, checked, its paths made absolute, the shipped landmark set and
/// targets added unless it names its own curves.
fn template_table(path: Option<&Path>, output_dir: &Path) -> Result<toml::Table> {
    let mut table = match path {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("{}: cannot read the template", path.display()))?;
            let table: toml::Table = toml::from_str(&text)
                .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.message().trim_end()))?;
            if let Some(key) = PER_SUBJECT.iter().find(|k| table.contains_key(**k)) {
                bail!(
                    "{}: `{key}` is set for each subject by bhf cohort; remove it from the template",
                    path.display()
                );
            }
            if let Some(toml::Value::Table(_)) = table.get("measures") {
                bail!(
                    "{}: `measures` of a cohort template names each subject's own files: measures = [\"curv\", \"thickness\"] (surf/?h.curv, surf/?h.thickness), not files",
                    path.display()
                );
            }
            match table.get("job") {
                None => {}
                Some(toml::Value::String(kind)) if kind == "cortex" => {}
                Some(other) => bail!(
                    "{}: a cohort template is a cortex config (job = \"cortex\"), not job = {other}",
                    path.display()
                ),
            }
            table
        }
        None => toml::Table::new(),
    };
    for key in ["landmarks", "targets"] {
        if let Some(toml::Value::String(p)) = table.get(key) {
            let p = absolute(Path::new(p))?;
            table.insert(key.into(), toml::Value::String(p.display().to_string()));
        }
    }
    if !table.contains_key("landmarks") && !table.contains_key("curves") {
        let shipped = write_shipped(output_dir)?;
        let put = |p: &Path| toml::Value::String(p.display().to_string());
        table.insert("landmarks".into(), put(&shipped.landmarks));
        // The targets in the kind of disk the template asks for.
        let balanced = table.get("flatmap").and_then(toml::Value::as_str) == Some("balanced");
        table.entry("targets").or_insert_with(|| {
            put(if balanced {
                &shipped.targets_balanced
            } else {
                &shipped.targets
            })
        });
        // As the shipped targets were made (configs/cortex_fsaverage5_named.toml): the white
        // surface flattened, so that the template itself lands on them as it is.
        table
            .entry("flatten")
            .or_insert_with(|| toml::Value::String("white".into()));
    }
    table.insert("job".into(), toml::Value::String("cortex".into()));
    Ok(table)
}

/// One subject-hemisphere's entry; its config written when it can run.
fn entry(
    subject: &Found,
    hemi: HemiName,
    template: &toml::Table,
    space: Option<&str>,
    output_dir: &Path,
    cohort: &Cohort,
) -> Result<Entry> {
    let label = &subject.label;
    let name = format!("sub-{label}_hemi-{}", hemi.bids());
    let anat = output_dir.join(format!("sub-{label}")).join("anat");
    let log = output_dir.join(format!("sub-{label}")).join("log");
    let side = match hemi {
        HemiName::Lh => Hemi::Lh,
        HemiName::Rh => Hemi::Rh,
    };
    let outputs_of = |measures: &[String], surfaces: &[SurfaceKind]| -> Vec<String> {
        output_files(space, measures, surfaces)
            .iter()
            .map(|f| shown(&anat.join(output_name(f, Some(label), Some(side)))))
            .collect()
    };
    let outputs = outputs_of(&[], &CortexJob::default_template_surfaces());
    let mut entry = Entry {
        subject: label.clone(),
        hemi: hemi.freesurfer(),
        name: name.clone(),
        status: Status::Failed,
        error: None,
        config: None,
        inputs: Vec::new(),
        summary: outputs.last().expect("the summary is an output").clone(),
        outputs,
        error_file: shown(&log.join(format!("{name}_error.txt"))),
        log_file: log.join(format!("{name}_run.log")),
    };
    let folder = match &subject.folder {
        Ok(folder) => folder,
        Err(why) => {
            entry.error = Some(why.clone());
            return Ok(entry);
        }
    };
    let mut table = template.clone();
    let put = |p: &Path| toml::Value::String(p.display().to_string());
    table.insert("output_dir".into(), put(&anat));
    table.insert("participant".into(), toml::Value::String(label.clone()));
    let mut files_of = toml::Table::new();
    files_of.insert("freesurfer".into(), put(folder));
    files_of.insert("hemi".into(), toml::Value::String(hemi.freesurfer().into()));
    table.insert("subject".into(), toml::Value::Table(files_of));
    // Every disk shows a left hemisphere: the shipped targets are a left one's, and one
    // orientation serves every subject.
    table.insert("mirror".into(), toml::Value::Boolean(hemi == HemiName::Rh));
    let own = match own_curves(&table, folder, hemi.freesurfer()) {
        Ok(own) => own,
        Err(err) => {
            entry.error = Some(format!("{err:#}"));
            return Ok(entry);
        }
    };
    if let Some((curves, _)) = &own {
        table.remove("landmarks");
        table.insert("curves".into(), curves.clone());
    }
    let job = parsed(&table).with_context(|| match &cohort.template {
        Some(t) => format!("{}: the template", t.display()),
        None => "the cohort's default config".into(),
    })?;
    entry.outputs = outputs_of(&job.measures.names(), &job.template_surfaces);
    match inputs_of(&job, side) {
        Ok(inputs) => {
            entry.inputs = inputs;
            if let Some((_, labels)) = &own {
                entry.inputs.extend(labels.iter().map(|p| shown(p)));
            }
        }
        Err(err) => {
            entry.error = Some(format!("{err:#}"));
            return Ok(entry);
        }
    }
    let text = format!(
        "# Written by bhf cohort for sub-{label}, hemisphere {}: `bhf run` this file reruns it alone.\n{}",
        hemi.freesurfer(),
        toml::to_string(&table).context("the subject's config")?
    );
    let config = log.join(format!("{name}_config.toml"));
    write_if_changed(&config, text.as_bytes())?;
    entry.config = Some(shown(&config));
    entry.status = Status::Ready;
    Ok(entry)
}

/// A subject's own curves for the landmark set of `table`, when its folder has them: a
/// FreeSurfer label `label/<hemi>.<curve>.label` for every curve of the set (a path drawn in
/// Freeview, say), its first and last vertices the curve's end points, traced along the
/// subject's own fundus between them. Then the subject needs no `sphere.reg`. `None` when it
/// has none of them; an error naming the missing ones when it has some.
fn own_curves(
    table: &toml::Table,
    folder: &Path,
    hemi: &str,
) -> Result<Option<(toml::Value, Vec<PathBuf>)>> {
    let Some(toml::Value::String(set)) = table.get("landmarks") else {
        return Ok(None);
    };
    let names: Vec<String> = read_landmark_set(Path::new(set))?
        .curves
        .into_iter()
        .map(|c| c.name)
        .collect();
    let paths: Vec<PathBuf> = names
        .iter()
        .map(|name| folder.join("label").join(format!("{hemi}.{name}.label")))
        .collect();
    let missing: Vec<String> = paths
        .iter()
        .filter(|p| !p.is_file())
        .map(|p| shown(p))
        .collect();
    if missing.len() == paths.len() {
        return Ok(None);
    }
    if !missing.is_empty() {
        bail!(
            "{}: has curve labels for some curves of the landmark set but not {} (give every curve, or none to reach them through sphere.reg)",
            shown(folder),
            missing.join(", ")
        );
    }
    let mut curves = Vec::new();
    for (name, path) in names.iter().zip(&paths) {
        let label = bhf_io::read_label(path)?;
        let (Some(&first), Some(&last)) = (label.vertices.first(), label.vertices.last()) else {
            bail!("{}: the label has no vertex", shown(path));
        };
        if first == last {
            bail!(
                "{}: the label starts and ends at vertex {first}; a curve's label runs from one end to the other",
                shown(path)
            );
        }
        let mut curve = toml::Table::new();
        curve.insert("name".into(), toml::Value::String(name.clone()));
        curve.insert(
            "trace".into(),
            toml::Value::Array(vec![
                toml::Value::Integer(first as i64),
                toml::Value::Integer(last as i64),
            ]),
        );
        curves.push(toml::Value::Table(curve));
    }
    Ok(Some((toml::Value::Array(curves), paths)))
}

/// The cortex job of a config table, checked as `bhf run` checks it.
fn parsed(table: &toml::Table) -> Result<CortexJob> {
    let mut table = table.clone();
    table.remove("job");
    let job: CortexJob = table
        .try_into()
        .map_err(|e: toml::de::Error| anyhow::anyhow!("{}", e.message().trim_end()))?;
    job.check().map_err(anyhow::Error::msg)?;
    Ok(job)
}

/// Every file `job` reads: the subject's, the landmark set's (with the template sphere of
/// `hemi`) and the targets.
fn inputs_of(job: &CortexJob, hemi: Hemi) -> Result<Vec<String>> {
    let f = files(job)?;
    let wall = match &f.medial_wall {
        MedialWall::Thickness(p)
        | MedialWall::Mask(p)
        | MedialWall::Cortex(p)
        | MedialWall::Patch(p) => p.clone(),
    };
    let mut inputs: Vec<PathBuf> = [
        Some(f.white),
        f.pial,
        f.inflated,
        f.sphere,
        f.sulc,
        Some(wall),
    ]
    .into_iter()
    .flatten()
    .chain(f.measures.into_iter().map(|(_, path)| path))
    .collect();
    if let Some(set) = &job.landmarks {
        inputs.push(set.clone());
        inputs.push(read_landmark_set(set)?.spheres.of(hemi));
    }
    inputs.extend(job.targets.clone());
    Ok(inputs.iter().map(|p| shown(p)).collect())
}

fn absolute(path: &Path) -> Result<PathBuf> {
    std::path::absolute(path).with_context(|| format!("{}: no absolute path", path.display()))
}

fn shown(path: &Path) -> String {
    path.display().to_string()
}

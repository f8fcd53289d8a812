//! Which files a cortex job reads: given one by one, or found by convention in a FreeSurfer
//! subject folder or an HCP-style GIFTI set.

use crate::inputs::shown;
use crate::job::{CortexJob, Hemi, Measures, MedialWall, Subject, SurfaceKind};
use anyhow::{bail, Result};
use std::path::{Path, PathBuf};

/// The hemisphere's files.
#[derive(Debug, Clone)]
pub struct Files {
    pub white: PathBuf,
    pub pial: Option<PathBuf>,
    pub inflated: Option<PathBuf>,
    pub sphere: Option<PathBuf>,
    /// Sulcal depth; without it, computed from the inflated surface.
    pub sulc: Option<PathBuf>,
    pub medial_wall: MedialWall,
    pub hemi: Option<Hemi>,
    /// The config's `measures`, each with its file, in the order they are read.
    pub measures: Vec<(String, PathBuf)>,
}

/// The files of `job`: from its `subject`, or its single-file keys (not both).
pub fn files(job: &CortexJob) -> Result<Files> {
    let single = [
        ("white", job.white.is_some()),
        ("pial", job.pial.is_some()),
        ("inflated", job.inflated.is_some()),
        ("sphere", job.sphere.is_some()),
        ("sulc", job.sulc.is_some()),
        ("medial_wall", job.medial_wall.is_some()),
    ];
    if let Some(subject) = &job.subject {
        if let Some((key, _)) = single.iter().find(|(_, given)| *given) {
            bail!("`{key}` and `subject` are both given: name the hemisphere's files one way");
        }
        let mut files = of_subject(subject)?;
        if let (Some(a), Some(b)) = (files.hemi, job.hemi) {
            if a != b {
                bail!(
                    "`hemi = \"{}\"` but the subject's is \"{}\"",
                    b.name(),
                    a.name()
                );
            }
        }
        files.hemi = files.hemi.or(job.hemi);
        files.measures = match (&job.measures, &subject.freesurfer, files.hemi) {
            (Measures::InFolder(names), Some(dir), Some(hemi)) => names
                .iter()
                .map(|name| Ok((name.clone(), in_folder(dir, hemi, name)?)))
                .collect::<Result<_>>()?,
            (measures, _, _) => by_file(measures)?,
        };
        let missing = |kind: SurfaceKind| match (&subject.freesurfer, files.hemi) {
            (Some(dir), Some(hemi)) => {
                shown(
                    &dir.join("surf")
                        .join(format!("{}.{}", hemi.name(), kind.input_key())),
                ) + ": missing"
            }
            _ => format!("the subject's `{}` is not given", kind.input_key()),
        };
        template_surfaces_given(job, &files, missing)?;
        return Ok(files);
    }
    let need = |key: &str, value: &Option<PathBuf>| -> Result<PathBuf> {
        value
            .clone()
            .ok_or_else(|| anyhow::anyhow!("the config needs `{key}` (or a `subject`)"))
    };
    let files = Files {
        white: need("white", &job.white)?,
        pial: job.pial.clone(),
        inflated: job.inflated.clone(),
        sphere: job.sphere.clone(),
        sulc: job.sulc.clone(),
        medial_wall: job
            .medial_wall
            .clone()
            .ok_or_else(|| anyhow::anyhow!("the config needs `medial_wall` (or a `subject`)"))?,
        hemi: job.hemi,
        measures: by_file(&job.measures)?,
    };
    let missing = |kind: SurfaceKind| format!("the config needs `{}`", kind.input_key());
    template_surfaces_given(job, &files, missing)?;
    Ok(files)
}

/// Every surface of `template_surfaces` can be made from `files`; else the first that cannot,
/// `missing` saying which input it lacks.
fn template_surfaces_given(
    job: &CortexJob,
    files: &Files,
    missing: impl Fn(SurfaceKind) -> String,
) -> Result<()> {
    let given = |kind: SurfaceKind| match kind {
        SurfaceKind::White => true,
        SurfaceKind::Pial | SurfaceKind::Midthickness => files.pial.is_some(),
        SurfaceKind::Inflated => files.inflated.is_some(),
    };
    match job.template_surfaces.iter().find(|&&k| !given(k)) {
        Some(&kind) => bail!(
            "{} (the config's `template_surfaces` names `{}`)",
            missing(kind),
            kind.name()
        ),
        None => Ok(()),
    }
}

/// The measures given as files by name (none given is none).
fn by_file(measures: &Measures) -> Result<Vec<(String, PathBuf)>> {
    match measures {
        Measures::Files(files) => Ok(files.clone().into_iter().collect()),
        Measures::InFolder(names) if names.is_empty() => Ok(Vec::new()),
        Measures::InFolder(names) => bail!(
            "measures = {names:?} names files of a FreeSurfer `subject` folder; without one, give each file by name: measures = {{ {} = FILE }}",
            names[0]
        ),
    }
}

/// `surf/<hemi>.<name>` of the FreeSurfer subject folder `dir`, which must be there.
fn in_folder(dir: &Path, hemi: Hemi, name: &str) -> Result<PathBuf> {
    let path = dir.join("surf").join(format!("{}.{name}", hemi.name()));
    if !path.is_file() {
        bail!(
            "{}: missing (the config's `measures` names `{name}`)",
            shown(&path)
        );
    }
    Ok(path)
}

fn of_subject(subject: &Subject) -> Result<Files> {
    match (&subject.freesurfer, &subject.gifti) {
        (Some(dir), None) => {
            let Some(hemi) = subject.hemi else {
                bail!("subject = {{ freesurfer = ... }} needs `hemi` (\"lh\" or \"rh\")");
            };
            freesurfer(dir, hemi)
        }
        (None, Some(g)) => {
            if subject.hemi.is_none() {
                Ok(Files {
                    white: g.white.clone(),
                    pial: g.pial.clone(),
                    inflated: g.inflated.clone(),
                    sphere: g.sphere.clone(),
                    sulc: Some(g.sulc.clone()),
                    medial_wall: MedialWall::Mask(g.medial_wall.clone()),
                    hemi: None,
                    measures: Vec::new(),
                })
            } else {
                bail!("subject = {{ gifti = ... }} takes no `hemi`: give it as the job's `hemi`")
            }
        }
        _ => bail!("`subject` needs exactly one of `freesurfer = DIR` and `gifti = {{ ... }}`"),
    }
}

/// A FreeSurfer subject: `surf/?h.white` and `?h.sulc` (or `?h.inflated`); `?h.pial`, `?h.inflated`,
/// `?h.sphere.reg` (else `?h.sphere`) when there; the medial wall outside
/// `label/?h.cortex.label`, else where `surf/?h.thickness` is 0.
fn freesurfer(dir: &Path, hemi: Hemi) -> Result<Files> {
    if !dir.is_dir() {
        bail!("{}: no such FreeSurfer subject folder", shown(dir));
    }
    let surf = |name: &str| dir.join("surf").join(format!("{}.{name}", hemi.name()));
    let required = |path: PathBuf| -> Result<PathBuf> {
        if path.is_file() {
            Ok(path)
        } else {
            bail!(
                "{}: missing (a FreeSurfer subject has surf/{h}.white, surf/{h}.sulc or surf/{h}.inflated, and label/{h}.cortex.label or surf/{h}.thickness)",
                shown(&path),
                h = hemi.name()
            )
        }
    };
    let white = required(surf("white"))?;
    let optional = |path: PathBuf| path.is_file().then_some(path);
    let label = dir
        .join("label")
        .join(format!("{}.cortex.label", hemi.name()));
    let medial_wall = if label.is_file() {
        MedialWall::Cortex(label)
    } else {
        MedialWall::Thickness(required(surf("thickness"))?)
    };
    Ok(Files {
        white,
        pial: optional(surf("pial")),
        inflated: optional(surf("inflated")),
        sphere: optional(surf("sphere.reg")).or_else(|| optional(surf("sphere"))),
        sulc: match optional(surf("sulc")) {
            None if surf("inflated").is_file() => None,
            sulc => Some(sulc.map_or_else(|| required(surf("sulc")), Ok)?),
        },
        medial_wall,
        hemi: Some(hemi),
        measures: Vec::new(),
    })
}

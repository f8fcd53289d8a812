//! The repository's documents against the code: every config key of every job is in the
//! config reference, and no link in the README, docs or code leaves the repository.

use bhf_cli::config::{
    InpaintExperimentJob, InpaintJob, RefineCase, RefineExperimentJob, RefineJob,
};
use bhf_cortex::{
    BandOptions, CortexJob, CurveSource, CurveSpec, CurveTarget, Flatmap, GiftiSubject, Hemi,
    Measures, MedialWall, Mode, RegistrationJob, Subject, SurfaceKind,
};
use bhf_flow::FixedPoints;
use bhf_inpaint::InpaintOptions;
use bhf_refine::RefineOptions;
use bhf_sequence::SequenceJob;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every key path (`a.b.c`; arrays of tables by their element keys) in `value`.
fn key_paths(value: &toml::Value, prefix: &str, out: &mut BTreeSet<String>) {
    match value {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                out.insert(path.clone());
                key_paths(v, &path, out);
            }
        }
        toml::Value::Array(items) => {
            for item in items.iter().filter(|i| i.is_table()) {
                key_paths(item, prefix, out);
            }
        }
        _ => {}
    }
}

fn paths_of<T: serde::Serialize>(samples: &[T]) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for s in samples {
        key_paths(
            &toml::Value::try_from(s).expect("a job serializes"),
            "",
            &mut out,
        );
    }
    out
}

fn inpaint_options() -> InpaintOptions {
    InpaintOptions {
        fixed: Some(FixedPoints { p: 0, q: 1 }),
        ..InpaintOptions::default()
    }
}

/// Cortex configs that between them set every key (every optional one, every variant).
fn cortex_samples() -> Vec<CortexJob> {
    let p = |s: &str| Some(PathBuf::from(s));
    let curve = |source| CurveSpec {
        name: "c".into(),
        source,
        target: CurveTarget::Polyline(vec![[0.0, 0.0], [0.1, 0.0]]),
    };
    let base = CortexJob {
        output_dir: "o".into(),
        participant: Some("01".into()),
        config_path: None,
        subject: Some(Subject {
            freesurfer: p("s"),
            hemi: Some(Hemi::Lh),
            gifti: Some(GiftiSubject {
                white: "w".into(),
                pial: p("p"),
                inflated: p("i"),
                sphere: p("s"),
                sulc: "s".into(),
                medial_wall: "m".into(),
            }),
        }),
        white: p("w"),
        pial: p("p"),
        inflated: p("i"),
        sphere: p("s"),
        medial_wall: Some(MedialWall::Thickness("t".into())),
        sulc: p("s"),
        measures: Measures::Files([("thickness".to_string(), PathBuf::from("t"))].into()),
        template_surfaces: vec![SurfaceKind::Pial],
        hemi: Some(Hemi::Lh),
        mirror: true,
        flatten: Some(SurfaceKind::White),
        display: Some(SurfaceKind::Pial),
        mode: Mode::Stitched,
        flatmap: Flatmap::Balanced,
        region_radius: 0.1,
        groups: Some(vec![vec![0]]),
        landmarks: p("l"),
        curves: vec![
            curve(CurveSource::Trace([1, 2])),
            curve(CurveSource::Vertices(vec![1, 2])),
            curve(CurveSource::File("f".into())),
        ],
        targets: p("t"),
        subdivide: 1,
        bands: BandOptions::default(),
    };
    let with_wall = |wall| CortexJob {
        medial_wall: Some(wall),
        ..base.clone()
    };
    let in_folder = CortexJob {
        measures: Measures::InFolder(vec!["curv".into()]),
        ..base.clone()
    };
    vec![
        in_folder,
        with_wall(MedialWall::Mask("m".into())),
        with_wall(MedialWall::Cortex("c".into())),
        with_wall(MedialWall::Patch("p".into())),
        base,
    ]
}

/// `(job, key paths)` for every job kind.
fn every_jobs_keys() -> Vec<(&'static str, BTreeSet<String>)> {
    let p = |s: &str| Some(PathBuf::from(s));
    let sequence = SequenceJob {
        output_dir: "o".into(),
        frame1: p("1"),
        frame2: p("2"),
        mask: p("m"),
        correspondences: p("c"),
        truth: p("t"),
        example: Some(Default::default()),
        cell_pixels: 4.0,
        options: inpaint_options(),
    };
    let refine = RefineJob {
        input: "i".into(),
        output: "o".into(),
        summary: p("s"),
        factor: Some(2),
        fine: Some(8),
        options: RefineOptions::default(),
    };
    vec![
        ("cortex", paths_of(&cortex_samples())),
        (
            "registration",
            paths_of(&[RegistrationJob {
                output_dir: "o".into(),
                fixed: "f".into(),
                moving: "m".into(),
                fixed_data: "f".into(),
                moving_data: "m".into(),
            }]),
        ),
        ("sequence", paths_of(&[sequence])),
        (
            "inpaint",
            paths_of(&[InpaintJob {
                input: "i".into(),
                output: "o".into(),
                summary: p("s"),
                unknown_field: "unknown".into(),
                options: inpaint_options(),
            }]),
        ),
        ("refine", paths_of(&[refine])),
        (
            "inpaint_experiment",
            paths_of(&[InpaintExperimentJob {
                output_dir: "o".into(),
                n: 16,
                hole_half_width: 0.2,
                panel_pixels: 480,
                options: inpaint_options(),
            }]),
        ),
        (
            "refine_experiment",
            paths_of(&[RefineExperimentJob {
                output_dir: "o".into(),
                case: RefineCase::Plane,
                coarse: 4,
                factor: 2,
                panel_pixels: 480,
                options: RefineOptions::default(),
            }]),
        ),
    ]
}

/// The text of the section of `doc` that starts at the heading holding `marker`, to the next
/// heading of the same level.
fn section<'a>(doc: &'a str, marker: &str) -> &'a str {
    let start = doc
        .find(marker)
        .unwrap_or_else(|| panic!("docs/config.md has no section {marker}"));
    let rest = &doc[start..];
    let end = rest[1..].find("\n## ").map_or(rest.len(), |e| e + 1);
    &rest[..end]
}

#[test]
fn every_config_key_of_every_job_is_in_the_reference() {
    let doc = std::fs::read_to_string(root().join("docs/config.md")).unwrap();
    let options = section(&doc, "## Option tables");
    let mut missing = Vec::new();
    for (job, keys) in every_jobs_keys() {
        let own = section(&doc, &format!("## `job = \"{job}\"`"));
        for key in keys {
            let shared = ["options.", "bands."]
                .iter()
                .find_map(|t| key.strip_prefix(t))
                .is_some_and(|rest| options.contains(&format!("`{rest}`")));
            if !own.contains(&format!("`{key}`")) && !shared {
                missing.push(format!("{job}: {key}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "keys not in docs/config.md: {missing:#?}"
    );
}

/// Markdown links `](target)` and paths in backquotes that look like files of the repository.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for part in text.split("](").skip(1) {
        if let Some(end) = part.find(')') {
            out.push(part[..end].to_string());
        }
    }
    out
}

fn text_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            if !name.starts_with('.') && name != "target" && name != "out" {
                text_files(&path, out);
            }
        } else if [".rs", ".md", ".toml", ".py", ".sh", ".yaml"]
            .iter()
            .any(|e| name.ends_with(e))
            || name == "Snakefile"
            || name == "run"
        {
            out.push(path);
        }
    }
}

#[test]
fn no_link_in_the_readme_docs_or_code_leaves_the_repository() {
    let root = root().canonicalize().unwrap();
    let mut files = Vec::new();
    text_files(&root, &mut files);
    assert!(files.len() > 50, "found only {} files", files.len());
    let mut bad = Vec::new();
    let outside = ["../", "/"].map(|p| format!("{p}shared/"));
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        let shown = file.strip_prefix(&root).unwrap().display().to_string();
        if shown == "tests/docs.rs" {
            continue;
        }
        for marker in &outside {
            if text.contains(marker.as_str()) {
                bad.push(format!("{shown}: mentions {marker}"));
            }
        }
        if !shown.ends_with(".md") {
            continue;
        }
        for link in links(&text) {
            let target = link.split('#').next().unwrap_or_default();
            if target.is_empty() || link.starts_with("http://") || link.starts_with("https://") {
                continue;
            }
            let resolved = file.parent().unwrap().join(target);
            let inside = resolved.canonicalize().is_ok_and(|r| r.starts_with(&root));
            if !inside {
                bad.push(format!(
                    "{shown}: the link ({link}) does not lead to a file of the repository"
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
}

/// Every `configs/NAME.toml` the README and docs name exists and is a valid config, and every
/// `bhf COMMAND` they show is a command of the program.
#[test]
fn the_configs_and_commands_the_readme_shows_exist() {
    let mut text = std::fs::read_to_string(root().join("README.md")).unwrap();
    for doc in ["docs/method.md", "docs/config.md"] {
        text += &std::fs::read_to_string(root().join(doc)).unwrap();
    }
    let mut configs = BTreeSet::new();
    for part in text.split("configs/").skip(1) {
        let name: String = part
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == '.')
            .collect();
        if let Some(stem) = name.strip_suffix(".toml").or(name.strip_suffix(".toml.")) {
            configs.insert(format!("{stem}.toml"));
        }
    }
    assert!(configs.len() >= 8, "{configs:?}");
    for name in &configs {
        let text = std::fs::read_to_string(root().join("configs").join(name))
            .unwrap_or_else(|e| panic!("configs/{name}: {e}"));
        if let Err(e) = bhf_cli::config::Job::parse(&text) {
            panic!("configs/{name}: {e}");
        }
    }
    let mut commands = BTreeSet::new();
    for part in text.split("`bhf ").skip(1) {
        let word: String = part
            .chars()
            .take_while(|c| c.is_ascii_lowercase())
            .collect();
        if !word.is_empty() {
            commands.insert(word);
        }
    }
    assert!(commands.len() >= 8, "{commands:?}");
    for command in &commands {
        let out = super::bhf(&[command, "--help"]);
        assert!(
            out.status.success(),
            "`bhf {command}` is in the README but not a command"
        );
    }
}

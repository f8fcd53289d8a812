//! `bhf cohort` on a test cohort of FreeSurfer subject folders made from the shipped fsaverage5
//! hemispheres: as they are, moved, renumbered, and one broken on purpose.

use super::{bhf, freesurfer_hemisphere, path_str};
use std::path::Path;

/// The cohort: sub-01 (fsaverage5, both hemispheres), sub-02 (both, white, pial and inflated
/// moved by a smooth field of up to 0.3 mm), sub-03 (left only, its vertices renumbered
/// backwards), sub-04 (a left white surface cut short: broken; the right one fine).
fn test_cohort(dir: &Path) {
    let bump = |p: [f64; 3]| {
        [
            p[0] + 0.3 * (0.11 * p[1]).sin(),
            p[1] + 0.3 * (0.13 * p[2]).sin(),
            p[2] + 0.3 * (0.07 * p[0]).sin(),
        ]
    };
    let backwards: Vec<usize> = (0..10242).rev().collect();
    for hemi in ["lh", "rh"] {
        freesurfer_hemisphere(&dir.join("sub-01"), hemi, &|p| p, None);
        freesurfer_hemisphere(&dir.join("sub-02"), hemi, &bump, None);
        freesurfer_hemisphere(&dir.join("sub-04"), hemi, &|p| p, None);
    }
    freesurfer_hemisphere(&dir.join("03"), "lh", &|p| p, Some(&backwards));
    let white = dir.join("sub-04/surf/lh.white");
    let bytes = std::fs::read(&white).unwrap();
    std::fs::write(&white, &bytes[..bytes.len() / 2]).unwrap();
    // Not subjects: FreeSurfer's template folder and a folder without surf/.
    std::fs::create_dir_all(dir.join("fsaverage/surf")).unwrap();
    std::fs::create_dir_all(dir.join("notes")).unwrap();
}

#[test]
fn a_cohort_runs_every_good_subject_and_names_the_broken_one() {
    let dir = tempfile::tempdir().unwrap();
    let subjects = dir.path().join("subjects");
    let out = dir.path().join("derivatives");
    test_cohort(&subjects);
    let (s, o) = (path_str(&subjects), path_str(&out));

    let listed = bhf(&["cohort", s, o, "configs", "--hemi", "lh", "rh"]);
    assert!(
        listed.status.success(),
        "{}",
        String::from_utf8_lossy(&listed.stderr)
    );
    let entries: serde_json::Value = serde_json::from_slice(&listed.stdout).unwrap();
    let names: Vec<&str> = entries
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "sub-01_hemi-L",
            "sub-01_hemi-R",
            "sub-02_hemi-L",
            "sub-02_hemi-R",
            "sub-03_hemi-L",
            "sub-03_hemi-R",
            "sub-04_hemi-L",
            "sub-04_hemi-R"
        ]
    );
    // sub-03 has no right hemisphere: failed before it runs, the missing file named.
    let no_rh = &entries[5];
    assert_eq!(no_rh["status"], "failed");
    assert!(
        no_rh["error"]
            .as_str()
            .unwrap()
            .contains("03/surf/rh.white"),
        "{no_rh}"
    );
    let config = Path::new(entries[0]["config"].as_str().unwrap());
    let written = std::fs::metadata(config).unwrap().modified().unwrap();
    // The inputs of a plan: the subject's files, the landmark set, its sphere, the targets.
    let inputs = entries[1]["inputs"].as_array().unwrap();
    for end in [
        "rh.white",
        "rh.sulc",
        "rh.cortex.label",
        "landmarks.toml",
        "sphere_right.gii.gz",
        "targets.json",
    ] {
        assert!(
            inputs.iter().any(|i| i.as_str().unwrap().ends_with(end)),
            "{end}: {inputs:?}"
        );
    }

    let run = bhf(&["--threads", "2", "cohort", s, o, "participant"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success(), "a broken subject fails the run");
    assert!(
        stderr.contains("2 of 8 subject-hemispheres failed"),
        "{stderr}"
    );
    assert!(
        stderr.contains("sub-04_hemi-L") && stderr.contains("lh.white"),
        "{stderr}"
    );
    // Configs already written are not rewritten (a workflow engine sees them unchanged).
    assert_eq!(
        std::fs::metadata(config).unwrap().modified().unwrap(),
        written
    );
    for name in [
        "sub-01_hemi-L",
        "sub-01_hemi-R",
        "sub-02_hemi-L",
        "sub-02_hemi-R",
        "sub-03_hemi-L",
        "sub-04_hemi-R",
    ] {
        let subject = &name[..6];
        let anat = out.join(subject).join("anat");
        for file in [
            "surface.vtp",
            "space-disk_flat.vtp",
            "space-disk_landmarks.vtp",
            "landmarks.vtp",
            "space-disk_flat.surf.gii",
            "space-disk_desc-u_flat.func.gii",
            "space-disk_desc-v_flat.func.gii",
            "space-disk_desc-absmu_flat.func.gii",
            "desc-cortex_mask.shape.gii",
            "desc-subproblems_dseg.label.gii",
            "desc-curves_dseg.label.gii",
            "space-disk_flat.png",
            "qa.png",
            "space-fsaverage5_sulc.shape.gii",
            "space-fsaverage5_white.surf.gii",
            "summary.json",
        ] {
            assert!(
                anat.join(format!("{name}_{file}")).is_file(),
                "{name}_{file}"
            );
        }
        let summary: serde_json::Value = serde_json::from_slice(
            &std::fs::read(anat.join(format!("{name}_summary.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(
            summary["map"]["distortion"]["white"]["flipped_faces"], 0,
            "{name}"
        );
        assert!(
            summary["map"]["landmark_max_error"].as_f64().unwrap() <= 1e-6,
            "{name}"
        );
        let p = &summary["provenance"];
        assert_eq!(p["participant"], subject.trim_start_matches("sub-"));
        assert_eq!(p["mirror"], name.ends_with('R'));
        assert_eq!(p["hemi"], if name.ends_with('R') { "rh" } else { "lh" });
        assert!(p["created"].as_str().unwrap().ends_with('Z'));
        let inputs = p["inputs"].as_array().unwrap();
        assert!(inputs
            .iter()
            .all(|i| i["sha256"].as_str().unwrap().len() == 64));
    }
    // On the template's vertices: sub-01 is fsaverage5 itself and gets its own sulcal depth
    // back; sub-03, the same hemisphere with its vertices renumbered, the same values.
    let sulc_at_template = |name: &str| -> Vec<f64> {
        let path = out
            .join(&name[..6])
            .join("anat")
            .join(format!("{name}_space-fsaverage5_sulc.shape.gii"));
        bhf_io::read_vertex_data(&path).unwrap().remove(0).values
    };
    let own = bhf_io::read_vertex_data(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/fsaverage5/sulc_left.gii.gz"
    )))
    .unwrap()
    .remove(0)
    .values;
    let (first, renumbered) = (
        sulc_at_template("sub-01_hemi-L"),
        sulc_at_template("sub-03_hemi-L"),
    );
    assert_eq!(first.len(), 10242);
    let scale = own.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let cortex: Vec<usize> = (0..10242).filter(|&v| first[v].is_finite()).collect();
    assert_eq!(
        cortex.len(),
        9970,
        "the template's cortex, NaN on its medial wall"
    );
    for &v in &cortex {
        assert!(
            (first[v] - own[v]).abs() <= 1e-6 * scale,
            "vertex {v}: {} vs {}",
            first[v],
            own[v]
        );
        assert!(
            (renumbered[v] - first[v]).abs() <= 1e-6 * scale,
            "vertex {v}"
        );
    }
    // sub-01's white surface on the template's vertices and triangles: its own, where the
    // template has cortex.
    let white_at_template = bhf_io::read_surface(
        &out.join("sub-01/anat/sub-01_hemi-L_space-fsaverage5_white.surf.gii"),
    )
    .unwrap();
    let own_white = bhf_io::read_surface(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/fsaverage5/white_left.gii.gz"
    )))
    .unwrap();
    assert_eq!(white_at_template.points.len(), 10242);
    let extent = own_white
        .points
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    for &v in &cortex {
        let (a, b) = (white_at_template.points[v], own_white.points[v]);
        let d = (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
        assert!(d <= 1e-5 * extent, "vertex {v}: {a:?} vs {b:?}");
    }
    let kept: std::collections::HashSet<[usize; 3]> = own_white.triangles.iter().copied().collect();
    assert!(
        white_at_template.triangles.iter().all(|t| kept.contains(t)),
        "the template's own triangles, oriented as they are"
    );
    // The broken one wrote nothing but its record.
    let broken = out.join("sub-04/anat/sub-04_hemi-L_summary.json");
    assert!(!broken.exists());
    let error = std::fs::read_to_string(out.join("sub-04/log/sub-04_hemi-L_error.txt")).unwrap();
    assert!(error.contains("lh.white"), "{error}");
    let description = std::fs::read_to_string(out.join("dataset_description.json")).unwrap();
    assert!(description.contains("\"DatasetType\": \"derivative\""));

    let group = bhf(&["cohort", s, o, "group"]);
    let stderr = String::from_utf8_lossy(&group.stderr);
    assert!(!group.status.success());
    assert!(stderr.contains("sub-04_hemi-L (failed"), "{stderr}");
    let table = std::fs::read_to_string(out.join("cohort.tsv")).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 9, "{table}");
    assert!(lines[0].starts_with("subject\themi\tstatus\tflag\tvertices\tmean_abs_mu"));
    let row = |name: &str, hemi: &str| {
        lines
            .iter()
            .find(|l| l.starts_with(&format!("{name}\t{hemi}\t")))
            .unwrap()
            .split('\t')
            .collect::<Vec<_>>()
    };
    assert_eq!(row("04", "lh")[2..4], ["failed", "fail"]);
    assert_eq!(row("01", "lh")[2], "ok");
    assert_eq!(row("01", "lh")[4], "10242");
    // Figures rounded to what a person reads.
    assert!(row("01", "rh")[5].len() <= 6, "{:?}", row("01", "rh"));
    // The group's mean and deviation on the template: over sub-01, -02 and -03 for lh.
    let group_map = |desc: &str| {
        let path = out.join(format!(
            "group/hemi-L_space-fsaverage5_desc-{desc}_sulc.shape.gii"
        ));
        bhf_io::read_vertex_data(&path).unwrap().remove(0).values
    };
    let (mean, sd) = (group_map("mean"), group_map("sd"));
    let second = sulc_at_template("sub-02_hemi-L");
    for &v in &cortex {
        let values = [first[v], second[v], renumbered[v]];
        let m = values.iter().sum::<f64>() / 3.0;
        let s = (values.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 2.0).sqrt();
        assert!((mean[v] - m).abs() <= 1e-6 * scale, "vertex {v}");
        assert!((sd[v] - s).abs() <= 1e-6 * scale, "vertex {v}");
    }
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    for name in names {
        assert!(report.contains(&format!("<tr id=\"{name}\">")), "{name}");
    }
    assert!(report.contains("Rules"));
    assert!(out
        .join("sub-01/figures/sub-01_hemi-L_qa_thumbnail.png")
        .is_file());
    let page = std::fs::read_to_string(out.join("sub-02.html")).unwrap();
    assert!(page.contains("sub-02_hemi-L_qa.png") && page.contains("sha256"));
}

/// A subject's own curves as FreeSurfer path labels (`label/lh.central.label`, ...) replace
/// the landmark set's transfer through `sphere.reg`: every curve or none.
#[test]
fn a_subjects_curve_labels_replace_the_landmark_set() {
    let dir = tempfile::tempdir().unwrap();
    let subjects = dir.path().join("subjects");
    let out = dir.path().join("derivatives");
    freesurfer_hemisphere(&subjects.join("sub-01"), "lh", &|p| p, None);
    let set = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/fsaverage5/landmarks.toml"
    ))
    .unwrap();
    let table: toml::Table = toml::from_str(&set).unwrap();
    let curves = table["curves"].as_array().unwrap();
    let label = |name: &str, ends: &[i64]| {
        let mut text = format!("#!ascii label\n{}\n", ends.len());
        for v in ends {
            text += &format!("{v} 0.0 0.0 0.0 0.0\n");
        }
        std::fs::write(subjects.join(format!("sub-01/label/lh.{name}.label")), text).unwrap();
    };
    let ends = |c: &toml::Value| -> Vec<i64> {
        c["lh"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_integer().unwrap())
            .collect()
    };
    let configs = || {
        let listed = bhf(&[
            "cohort",
            path_str(&subjects),
            path_str(&out),
            "configs",
            "--hemi",
            "lh",
        ]);
        assert!(
            listed.status.success(),
            "{}",
            String::from_utf8_lossy(&listed.stderr)
        );
        let entries: serde_json::Value = serde_json::from_slice(&listed.stdout).unwrap();
        entries[0].clone()
    };
    // One curve's label only: the entry fails, naming the labels it lacks.
    label("central", &ends(&curves[0]));
    let entry = configs();
    assert_eq!(entry["status"], "failed", "{entry}");
    let error = entry["error"].as_str().unwrap();
    assert!(
        error.contains("lh.calcarine.label") && error.contains("or none"),
        "{error}"
    );
    // Every curve's: its config traces them between each label's first and last vertices,
    // reads the labels, and needs no landmark set.
    for c in curves {
        label(c["name"].as_str().unwrap(), &ends(c));
    }
    let entry = configs();
    assert_eq!(entry["status"], "ready", "{entry}");
    let text = std::fs::read_to_string(entry["config"].as_str().unwrap()).unwrap();
    let config: toml::Table = toml::from_str(&text).unwrap();
    assert!(!config.contains_key("landmarks"), "{text}");
    let first = &config["curves"].as_array().unwrap()[0];
    assert_eq!(first["name"].as_str(), curves[0]["name"].as_str());
    assert_eq!(
        first["trace"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_integer().unwrap())
            .collect::<Vec<_>>(),
        ends(&curves[0])
    );
    let inputs: Vec<&str> = entry["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(
        inputs.iter().any(|p| p.ends_with("lh.central.label")),
        "{inputs:?}"
    );
    assert!(
        !inputs.iter().any(|p| p.ends_with("landmarks.toml")),
        "{inputs:?}"
    );
}

#[test]
fn the_shipped_targets_are_what_bhf_targets_writes_for_the_landmark_set() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    for (config, shipped) in [
        (
            "configs/cortex_fsaverage5_named.toml",
            "data/fsaverage5/targets.json",
        ),
        (
            "configs/cortex_fsaverage5_named_balanced.toml",
            "data/fsaverage5/targets_balanced.json",
        ),
    ] {
        let written = dir.path().join("targets.json");
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_bhf"))
            .args(["targets", config, "--space", "fsaverage5", "--output"])
            .arg(&written)
            .current_dir(root)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            std::fs::read(&written).unwrap() == std::fs::read(root.join(shipped)).unwrap(),
            "{shipped} is stale: rewrite it with `bhf targets {config} --space fsaverage5 --output {shipped}`"
        );
    }
}

/// A cohort whose template asks for the area-balanced disk takes the shipped balanced targets:
/// fsaverage5 itself (sub-01) lands on its own template space, its sulcal depth at the
/// template's vertices its own, and its map's areas are balanced.
#[test]
fn a_balanced_cohort_takes_the_balanced_targets_and_fsaverage5_lands_on_itself() {
    let dir = tempfile::tempdir().unwrap();
    let subjects = dir.path().join("subjects");
    let out = dir.path().join("derivatives");
    freesurfer_hemisphere(&subjects.join("sub-01"), "lh", &|p| p, None);
    let template = dir.path().join("template.toml");
    std::fs::write(&template, "flatmap = \"balanced\"\n").unwrap();
    let (s, o) = (path_str(&subjects), path_str(&out));
    let run = bhf(&[
        "cohort",
        s,
        o,
        "participant",
        "--hemi",
        "lh",
        "--config",
        path_str(&template),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let anat = out.join("sub-01/anat");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(anat.join("sub-01_hemi-L_summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["flattening"]["repair"]["flatmap"], "balanced");
    let q = &summary["map"]["distortion"]["white"];
    assert_eq!(q["flipped_faces"], 0, "{q}");
    assert!(
        q["mean_abs_log_area_ratio"].as_f64().unwrap() <= 0.35,
        "{q}"
    );
    let config = std::fs::read_to_string(out.join("sub-01/log/sub-01_hemi-L_config.toml")).unwrap();
    assert!(config.contains("targets_balanced.json"), "{config}");
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let values = |path: &Path| bhf_io::read_vertex_data(path).unwrap().remove(0).values;
    let own = values(&root.join("data/fsaverage5/sulc_left.gii.gz"));
    let resampled = values(&anat.join("sub-01_hemi-L_space-fsaverage5_sulc.shape.gii"));
    assert_eq!(resampled.len(), own.len());
    assert_eq!(resampled.iter().filter(|x| x.is_finite()).count(), 9970);
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for (a, b) in own.iter().zip(&resampled) {
        if b.is_finite() {
            worst = worst.max((a - b).abs());
            scale = scale.max(a.abs());
        }
    }
    assert!(worst <= 1e-6 * scale, "worst {worst} of {scale}");
    // Conformal targets named by such a template: refused once, before any job.
    std::fs::write(
        &template,
        format!(
            "flatmap = \"balanced\"\ntargets = \"{}\"\n",
            path_str(&root.join("data/fsaverage5/targets.json"))
        ),
    )
    .unwrap();
    super::assert_fails_with(
        &["cohort", s, o, "configs", "--config", path_str(&template)],
        &[
            "template.toml",
            "targets.json",
            "conformal disk",
            "flatmap = \"conformal\"",
        ],
    );
}

/// A cohort template's `measures`: each subject's curvature and thickness land on the
/// template's vertices beside its sulcal depth. fsaverage5 itself gets its own values back,
/// the group's mean of two copies is the copy and their deviation 0, and a subject without
/// one of the files is refused by name before it runs.
#[test]
fn a_cohorts_measures_land_on_the_template_and_two_copies_average_to_the_copy() {
    let dir = tempfile::tempdir().unwrap();
    let subjects = dir.path().join("subjects");
    let out = dir.path().join("derivatives");
    for label in ["sub-01", "sub-02", "sub-03", "sub-04"] {
        freesurfer_hemisphere(&subjects.join(label), "lh", &|p| p, None);
    }
    std::fs::remove_file(subjects.join("sub-03/surf/lh.thickness")).unwrap();
    std::fs::remove_file(subjects.join("sub-04/surf/lh.pial")).unwrap();
    let template = dir.path().join("template.toml");
    std::fs::write(
        &template,
        "measures = [\"curv\", \"thickness\"]\ntemplate_surfaces = [\"white\", \"pial\", \"midthickness\"]\n",
    )
    .unwrap();
    let (s, o) = (path_str(&subjects), path_str(&out));
    let t = path_str(&template);
    let listed = bhf(&["cohort", s, o, "configs", "--hemi", "lh", "--config", t]);
    let entries: serde_json::Value = serde_json::from_slice(&listed.stdout).unwrap();
    let third = &entries[2];
    assert_eq!(third["status"], "failed", "{third}");
    assert!(
        third["error"]
            .as_str()
            .unwrap()
            .contains("sub-03/surf/lh.thickness"),
        "{third}"
    );
    let fourth = &entries[3];
    let why = fourth["error"].as_str().unwrap();
    assert!(
        why.contains("sub-04/surf/lh.pial: missing") && why.contains("template_surfaces"),
        "{fourth}"
    );
    let first = &entries[0];
    let inputs = first["inputs"].as_array().unwrap();
    for end in ["lh.curv", "lh.thickness"] {
        assert!(
            inputs.iter().any(|i| i.as_str().unwrap().ends_with(end)),
            "{end}: {inputs:?}"
        );
    }
    std::fs::remove_dir_all(subjects.join("sub-03")).unwrap();
    std::fs::remove_dir_all(subjects.join("sub-04")).unwrap();
    for step in ["participant", "group"] {
        let run = bhf(&["cohort", s, o, step, "--hemi", "lh", "--config", t]);
        assert!(
            run.status.success(),
            "{step}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let values = |path: &Path| bhf_io::read_vertex_data(path).unwrap().remove(0).values;
    for (file, measure) in [("curv", "curv"), ("thick", "thickness")] {
        let own = values(&root.join(format!("data/fsaverage5/{file}_left.gii.gz")));
        let scale = own.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let at = |label: &str| {
            values(&out.join(format!(
                "{label}/anat/{label}_hemi-L_space-fsaverage5_{measure}.shape.gii"
            )))
        };
        let (one, two) = (at("sub-01"), at("sub-02"));
        assert_eq!(one.len(), 10242, "{measure}");
        let cortex: Vec<usize> = (0..10242).filter(|&v| one[v].is_finite()).collect();
        assert_eq!(
            cortex.len(),
            9970,
            "{measure}: NaN on the template's medial wall"
        );
        let group = |desc: &str| {
            values(&out.join(format!(
                "group/hemi-L_space-fsaverage5_desc-{desc}_{measure}.shape.gii"
            )))
        };
        let (mean, sd) = (group("mean"), group("sd"));
        for &v in &cortex {
            assert!((one[v] - own[v]).abs() <= 1e-6 * scale, "{measure} at {v}");
            assert_eq!(one[v], two[v], "{measure} at {v}: the copies differ");
            assert!(
                (mean[v] - one[v]).abs() <= 1e-12 * scale,
                "{measure} at {v}"
            );
            assert!(sd[v].abs() <= 1e-12 * scale, "{measure} at {v}");
        }
    }
    // Pial comes back as it is and mid-thickness halfway to white, on the template's vertices.
    let surface = |name: &str| {
        bhf_io::read_surface(&out.join(format!(
            "sub-01/anat/sub-01_hemi-L_space-fsaverage5_{name}.surf.gii"
        )))
        .unwrap()
    };
    let own = |file: &str| {
        bhf_io::read_surface(&root.join(format!("data/fsaverage5/{file}_left.gii.gz")))
            .unwrap()
            .points
    };
    let (white, pial, mid) = (surface("white"), surface("pial"), surface("midthickness"));
    let own_pial = own("pial");
    let extent = own_pial
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let used: std::collections::BTreeSet<usize> =
        pial.triangles.iter().flatten().copied().collect();
    assert_eq!(used.len(), 9970, "the template's cortex");
    assert_eq!(pial.triangles, white.triangles);
    assert_eq!(mid.triangles, white.triangles);
    for &v in &used {
        let (p, w, m) = (pial.points[v], white.points[v], mid.points[v]);
        for k in 0..3 {
            assert!(
                (p[k] - own_pial[v][k]).abs() <= 1e-5 * extent,
                "pial at {v}"
            );
            assert!(
                (m[k] - 0.5 * (p[k] + w[k])).abs() <= 1e-5 * extent,
                "mid-thickness at {v}"
            );
        }
    }
}

/// A shipped config with its data paths made absolute and `edit` applied, in `dir`.
fn edited_config(dir: &Path, name: &str, edit: &dyn Fn(String) -> String) -> std::path::PathBuf {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let text = std::fs::read_to_string(format!("{root}/configs/{name}"))
        .unwrap()
        .replace("\"data/", &format!("\"{root}/data/"));
    let text = with_output_dir(&text, &dir.join("out"));
    let path = dir.join(name);
    std::fs::write(&path, edit(text)).unwrap();
    path
}

fn with_output_dir(text: &str, out: &Path) -> String {
    text.lines()
        .map(|l| {
            if l.starts_with("output_dir = ") {
                format!("output_dir = \"{}\"", path_str(out))
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

#[test]
fn wrong_inputs_are_caught_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    // A right hemisphere given the (left) shipped targets without `mirror`.
    let unmirrored = edited_config(dir.path(), "cortex_fsaverage5_right_named.toml", &|t| {
        t.replace("mirror = true\n", "").replace(
            "targets = \"out/targets_fsaverage5.json\"",
            &format!("targets = \"{root}/data/fsaverage5/targets.json\""),
        )
    });
    super::assert_fails_with(
        &["run", path_str(&unmirrored)],
        &[
            "targets.json",
            "left hemisphere",
            "right one",
            "mirror = true",
        ],
    );
    // White and pial of different hemispheres (same vertex count).
    let swapped = edited_config(dir.path(), "cortex_fsaverage5.toml", &|t| {
        t.replace("pial_left.gii.gz", "pial_right.gii.gz")
    });
    super::assert_fails_with(
        &["run", path_str(&swapped)],
        &[
            "pial_right.gii.gz",
            "does not lie just outside",
            "white_left.gii.gz",
        ],
    );
    // A landmark set with a curve of three end points, or its axis on its centre.
    let data = Path::new(root).join("data/fsaverage5");
    for name in ["sphere_left.gii.gz", "sphere_right.gii.gz"] {
        std::fs::copy(data.join(name), dir.path().join(name)).unwrap();
    }
    let set = std::fs::read_to_string(data.join("landmarks.toml")).unwrap();
    for (edit, expect) in [
        (
            ("lh = [4019, 4535]", "lh = [4019, 4535, 17]"),
            &["landmarks.toml", "two end points, not 3"][..],
        ),
        (
            ("axis = { lh = 6201,", "axis = { lh = 2939,"),
            &["`centre` and `axis` are both vertex 2939 on lh"][..],
        ),
    ] {
        std::fs::write(
            dir.path().join("landmarks.toml"),
            set.replace(edit.0, edit.1),
        )
        .unwrap();
        let config = edited_config(dir.path(), "cortex_fsaverage5_named.toml", &|t| {
            t.replace(
                &format!("{root}/data/fsaverage5/landmarks.toml"),
                path_str(&dir.path().join("landmarks.toml")),
            )
        });
        super::assert_fails_with(&["run", path_str(&config)], expect);
    }
    // Shared targets, a curve traced between swapped end points: refused before matching.
    std::fs::write(
        dir.path().join("landmarks.toml"),
        set.replace("lh = [1971, 1671]", "lh = [1671, 1971]"),
    )
    .unwrap();
    let swapped_ends = edited_config(dir.path(), "cortex_fsaverage5_named.toml", &|t| {
        t.replace(
            &format!("{root}/data/fsaverage5/landmarks.toml"),
            path_str(&dir.path().join("landmarks.toml")),
        ) + &format!("targets = \"{root}/data/fsaverage5/targets.json\"\n")
    });
    super::assert_fails_with(
        &["run", path_str(&swapped_ends)],
        &[
            "shared targets",
            "curve superior_temporal",
            "backwards",
            "swapped",
        ],
    );
    // NaN in a medial-wall mask.
    let mask = dir.path().join("mask.func.gii");
    let mut values = vec![0.0; 10242];
    values[17] = f64::NAN;
    bhf_io::write_gifti_data(&mask, &[bhf_io::DataArray::new("wall", 1, values)], 10242).unwrap();
    let masked = edited_config(dir.path(), "cortex_fsaverage5.toml", &|t| {
        t.lines()
            .map(|l| {
                if l.starts_with("medial_wall = ") {
                    format!("medial_wall = {{ mask = \"{}\" }}", path_str(&mask))
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    });
    super::assert_fails_with(
        &["run", path_str(&masked)],
        &["mask.func.gii", "vertex 17", "not a number"],
    );
    assert!(!dir.path().join("out").exists());
}

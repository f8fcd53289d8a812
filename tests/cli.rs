//! End-to-end tests of the `bhf` binary: what a user types, what lands on disk, and how bad
//! input is refused (non-zero exit, a message naming the file and the problem, no output).

mod bad_input;
mod cohort;
mod docs;
mod fuzz;
mod inspect;
mod sequence;

use bhf_io::read_mesh;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bhf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bhf"))
        .arg("--json")
        .args(args)
        .output()
        .expect("bhf runs")
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

fn json(text: &[u8]) -> serde_json::Value {
    serde_json::from_slice(text).expect("stdout is the JSON summary")
}

/// Runs `bhf`, requires success, and returns its JSON summary.
fn bhf_ok(args: &[&str]) -> serde_json::Value {
    let out = bhf(args);
    assert!(
        out.status.success(),
        "bhf {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    json(&out.stdout)
}

/// Without `--json` a run ends with a few lines for a person, naming its figures and files.
#[test]
fn a_run_without_json_ends_with_its_brief() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("mu.vtp");
    let summary = dir.path().join("summary.json");
    bhf(&[
        "grid",
        "--n",
        "16",
        "--mu-of",
        "bump",
        "--output",
        path_str(&input),
    ]);
    let out = Command::new(env!("CARGO_BIN_EXE_bhf"))
        .args(["reconstruct", "--input", path_str(&input), "--output"])
        .arg(dir.path().join("map.vtp"))
        .args(["--summary", path_str(&summary)])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let s = json(&std::fs::read(&summary).unwrap());
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "reconstruct: done", "{text}");
    assert!(
        lines[1].starts_with(&format!(
            "  iterations {}, mu residual (L2) ",
            s["iterations"]
        )),
        "{text}"
    );
    assert!(
        text.contains(&format!("wrote 2 files in {}", dir.path().display())),
        "{text}"
    );
    assert!(lines.len() <= 5, "a brief, not the JSON: {text}");
}

#[test]
fn grid_then_reconstruct_recovers_the_bump_map() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("bump_mu.vtp");
    let output = dir.path().join("bump_map.vtp");
    let summary = dir.path().join("summary.json");
    let out = bhf(&[
        "grid",
        "--n",
        "64",
        "--mu-of",
        "bump",
        "--output",
        path_str(&input),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = bhf(&[
        "reconstruct",
        "--input",
        path_str(&input),
        "--output",
        path_str(&output),
        "--summary",
        path_str(&summary),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = json(&std::fs::read(&summary).unwrap());
    assert_eq!(s, json(&out.stdout), "the summary file and stdout agree");
    let (start, end) = (
        s["mu_residual_l2_initial"].as_f64().unwrap(),
        s["mu_residual_l2"].as_f64().unwrap(),
    );
    assert!(end < start / 100.0, "{start} -> {end}");
    assert_eq!(s["flipped_faces"], 0);
    assert!(s["iterations"].as_u64().unwrap() >= 1 && s["seconds"].as_f64().unwrap() > 0.0);
    assert!(s["max_abs_mu"].as_f64().unwrap() > 0.4);

    let map = read_mesh(&output).unwrap();
    assert_eq!(map.points.len(), 65 * 65);
    let f = map.point_array("f").expect("point array f");
    let truth = read_mesh(&input).unwrap();
    let f_true = truth.point_array("f_true").unwrap();
    let err = (0..f.len())
        .map(|i| (f.tuple(i)[0] - f_true.tuple(i)[0]).hypot(f.tuple(i)[1] - f_true.tuple(i)[1]))
        .fold(0.0, f64::max);
    assert!(err < 1e-4, "max |f - f_true| = {err}");
    assert_map_arrays(&map, &["mu", "abs_mu", "jacobian", "mu_target"]);
}

/// A map file holds the cell arrays `names`, and its Jacobian is positive on every face.
fn assert_map_arrays(map: &bhf_io::MeshData, names: &[&str]) {
    for name in names {
        assert!(map.cell_array(name).is_some(), "cell array {name}");
    }
    let jacobian = &map.cell_array("jacobian").expect("jacobian").values;
    assert!(jacobian.iter().all(|&j| j > 0.0), "a face folds");
}

/// A legacy ASCII file: the unit square as two triangles (or whatever `cells` says), with a
/// cell field `mu` of the given values.
fn legacy_square(points: &str, cells: &str, mu: &str) -> String {
    format!(
        "# vtk DataFile Version 3.0\nsquare\nASCII\nDATASET POLYDATA\nPOINTS 4 double\n{points}\n{cells}\n{mu}"
    )
}

const POINTS: &str = "0 0 0  1 0 0  1 1 0  0 1 0";
const TRIANGLES: &str = "POLYGONS 2 8\n3 0 1 2\n3 0 2 3";
const MU_OK: &str = "CELL_DATA 2\nFIELD FieldData 1\nmu 2 2 double\n0.1 0 0 0.2\n";

/// An ASCII XML PolyData file: the square of [`legacy_square`] with the given points and a
/// valid `mu`.
fn xml_square(points: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">
  <PolyData>
    <Piece NumberOfPoints="4" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="2">
      <CellData>
        <DataArray type="Float64" Name="mu" NumberOfComponents="2" format="ascii">0.1 0 0 0.2</DataArray>
      </CellData>
      <Points>
        <DataArray type="Float64" NumberOfComponents="3" format="ascii">{points}</DataArray>
      </Points>
      <Polys>
        <DataArray type="Int64" Name="connectivity" format="ascii">0 1 2 0 2 3</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">3 6</DataArray>
      </Polys>
    </Piece>
  </PolyData>
</VTKFile>
"#
    )
}

fn refuse(name: &str, contents: Option<&[u8]>, expect: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let input: PathBuf = dir.path().join(name);
    if let Some(bytes) = contents {
        std::fs::write(&input, bytes).unwrap();
    }
    let output = dir.path().join("out.vtp");
    let out = bhf(&[
        "reconstruct",
        "--input",
        path_str(&input),
        "--output",
        path_str(&output),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{name}: accepted");
    assert_eq!(
        out.status.code(),
        Some(1),
        "{name}: exit code (a panic exits 101)"
    );
    assert!(
        stderr.contains(name),
        "{name}: message does not name the file: {stderr}"
    );
    for word in expect {
        assert!(
            stderr.contains(word),
            "{name}: message lacks '{word}': {stderr}"
        );
    }
    assert!(!output.exists(), "{name}: an output was written");
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.len() <= 1, "{name}: stray files {left:?}");
}

#[test]
fn bad_inputs_are_refused_with_a_clear_message_and_no_output() {
    let quad = legacy_square(POINTS, "POLYGONS 1 5\n0 1 2 3", "")
        .replace("POLYGONS 1 5\n0", "POLYGONS 1 5\n4 0");
    refuse("quad.vtk", Some(quad.as_bytes()), &["quad"]);
    refuse(
        "nan.vtp",
        Some(xml_square("0 0 0 1 0 0 NaN 1 0 0 1 0").as_bytes()),
        &["non-finite"],
    );
    let short = legacy_square(
        POINTS,
        TRIANGLES,
        "CELL_DATA 2\nFIELD FieldData 1\nmu 2 1 double\n0.1 0\n",
    );
    refuse("short_mu.vtk", Some(short.as_bytes()), &["mu"]);
    let big = legacy_square(
        POINTS,
        TRIANGLES,
        "CELL_DATA 2\nFIELD FieldData 1\nmu 2 2 double\n0.1 0 1.0 0.2\n",
    );
    refuse("big_mu.vtk", Some(big.as_bytes()), &["|mu|", "face 1"]);
    let no_mu = legacy_square(POINTS, TRIANGLES, "");
    refuse("no_mu.vtk", Some(no_mu.as_bytes()), &["no cell array 'mu'"]);
    refuse("missing.vtp", None, &[]);
    let good = legacy_square(POINTS, TRIANGLES, MU_OK);
    refuse(
        "truncated.vtk",
        Some(&good.as_bytes()[..good.len() / 2]),
        &[],
    );
    let clockwise = legacy_square(POINTS, "POLYGONS 2 8\n3 0 2 1\n3 0 3 2", MU_OK);
    refuse("clockwise.vtk", Some(clockwise.as_bytes()), &["clockwise"]);
}

#[test]
fn reconstruct_of_a_tiny_valid_file_succeeds() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("ok.vtk");
    std::fs::write(&input, legacy_square(POINTS, TRIANGLES, MU_OK)).unwrap();
    let output = dir.path().join("out.vtk");
    let out = bhf(&[
        "reconstruct",
        "--input",
        path_str(&input),
        "--output",
        path_str(&output),
        "--fixed",
        "0,1",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(json(&out.stdout)["flipped_faces"], 0);
    assert_eq!(read_mesh(&output).unwrap().triangles.len(), 2);
}

#[test]
fn output_bytes_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.vtp");
    assert!(bhf(&[
        "grid",
        "--n",
        "16",
        "--mu-of",
        "quadratic",
        "--output",
        path_str(&input)
    ])
    .status
    .success());
    let run = |threads: &str| {
        let output = dir.path().join(format!("out_{threads}.vtp"));
        let out = bhf(&[
            "--threads",
            threads,
            "reconstruct",
            "--input",
            path_str(&input),
            "--output",
            path_str(&output),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read(output).unwrap()
    };
    assert_eq!(run("1"), run("2"));
}

#[test]
fn inpaint_restores_a_hole_and_refuses_bad_masks() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("experiment.toml");
    let out_dir = dir.path().join("exp");
    std::fs::write(
        &config,
        format!("job = \"inpaint_experiment\"\noutput_dir = \"{}\"\nn = 32\nhole_half_width = 0.2\npanel_pixels = 64\n", path_str(&out_dir)),
    )
    .unwrap();
    let s = bhf_ok(&["run", path_str(&config)]);
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows[0]["method"], "bhf");
    assert_eq!(rows[0]["flipped_faces"], 0);
    assert_eq!(rows[0]["known_max_deviation"], 0.0);
    assert_eq!(rows[1]["method"], "lbs");
    assert_eq!(rows[1]["known_max_deviation"], 0.0);
    assert_lbs_row_and_file(&rows[1], &out_dir);
    for name in [
        "input.vtp",
        "bhf.vtp",
        "linear.vtp",
        "cubic.vtp",
        "comparison.png",
        "comparison.md",
        "summary.json",
    ] {
        assert!(out_dir.join(name).exists(), "{name} missing");
    }

    // The experiment's input is a map file with `f` and `unknown`: `bhf inpaint` takes it.
    let input = out_dir.join("input.vtp");
    let output = dir.path().join("inpainted.vtp");
    let out = bhf(&[
        "inpaint",
        "--input",
        path_str(&input),
        "--output",
        path_str(&output),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = json(&out.stdout);
    assert_eq!(s["known_max_deviation"], 0.0);
    assert_eq!(s["flipped_faces"], 0);
    assert!(s["iterations"].as_u64().unwrap() < 25);

    // A mask that marks nothing: clear error, no output.
    let mut data = read_mesh(&input).unwrap();
    for value in &mut data
        .point_data
        .iter_mut()
        .find(|a| a.name == "unknown")
        .unwrap()
        .values
    {
        *value = 0.0;
    }
    let nothing = dir.path().join("nothing.vtp");
    bhf_io::write_mesh(&nothing, &data).unwrap();
    let refused = dir.path().join("refused.vtp");
    let out = bhf(&[
        "inpaint",
        "--input",
        path_str(&nothing),
        "--output",
        path_str(&refused),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr.contains("nothing.vtp") && stderr.contains("nothing to inpaint"),
        "{stderr}"
    );
    assert!(!refused.exists());
}

/// Runs `bhf` on bad input and checks the refusal: exit `code` (a panic would be 101), every
/// word of `expect` in the message, no `output` written.
fn assert_refused(args: &[&str], code: i32, output: &Path, expect: &[&str]) {
    let out = bhf(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
    for word in expect {
        assert!(
            stderr.contains(word),
            "{args:?}: message lacks '{word}': {stderr}"
        );
    }
    assert!(!output.exists(), "{args:?}: an output was written");
}

/// An experiment's `lbs` row has the μ residual, and its map file exists exactly when it
/// folds nothing.
fn assert_lbs_row_and_file(row: &serde_json::Value, out_dir: &Path) {
    assert!(row["mu_residual_l2"].as_f64().unwrap() >= 0.0, "{row}");
    let flipped = row["flipped_faces"].as_u64().unwrap();
    assert_eq!(out_dir.join("lbs.vtp").exists(), flipped == 0, "{row}");
}

#[test]
fn a_config_with_an_unknown_key_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("typo.toml");
    std::fs::write(
        &config,
        "job = \"inpaint\"\ninput = \"a.vtp\"\noutput = \"b.vtp\"\n[options]\nmax_iteration = 3\n",
    )
    .unwrap();
    let out = bhf(&["run", path_str(&config)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr.contains("typo.toml") && stderr.contains("max_iteration"),
        "{stderr}"
    );
}

#[test]
fn refine_reproduces_the_coarse_nodes_and_refuses_a_size_that_does_not_divide() {
    let dir = tempfile::tempdir().unwrap();
    // A coarse map file: the distorted map on the 9×9 grid.
    let coarse = dir.path().join("coarse.vtp");
    assert!(bhf(&[
        "grid",
        "--n",
        "8",
        "--mu-of",
        "distorted",
        "--output",
        path_str(&coarse)
    ])
    .status
    .success());
    let mut data = read_mesh(&coarse).unwrap();
    let f_true = data.point_array("f_true").unwrap().clone();
    data.point_data
        .push(bhf_io::DataArray::new("f", 3, f_true.values.clone()));
    bhf_io::write_mesh(&coarse, &data).unwrap();

    let fine = dir.path().join("fine.vtp");
    let out = bhf(&[
        "refine",
        "--input",
        path_str(&coarse),
        "--factor",
        "4",
        "--output",
        path_str(&fine),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = json(&out.stdout);
    assert_eq!(s["flipped_faces"], 0);
    assert_eq!(s["coarse_max_deviation"], 0.0);
    let refined = read_mesh(&fine).unwrap();
    assert_eq!(refined.points.len(), 33 * 33);
    let f = refined.point_array("f").unwrap();
    for j in 0..=8 {
        for i in 0..=8 {
            assert_eq!(
                f.tuple(4 * j * 33 + 4 * i)[..2],
                f_true.tuple(j * 9 + i)[..2]
            );
        }
    }

    let refused = dir.path().join("refused.vtp");
    assert_refused(
        &[
            "refine",
            "--input",
            path_str(&coarse),
            "--fine",
            "30",
            "--output",
            path_str(&refused),
        ],
        1,
        &refused,
        &["coarse.vtp", "not a multiple of 8"],
    );
}

#[test]
fn texture_refinement_writes_tcoords_and_a_figure() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("texture.toml");
    let out_dir = dir.path().join("tex");
    std::fs::write(
        &config,
        format!("job = \"refine_experiment\"\noutput_dir = \"{}\"\ncase = \"texture\"\ncoarse = 8\nfactor = 2\npanel_pixels = 64\n", path_str(&out_dir)),
    )
    .unwrap();
    let s = bhf_ok(&["run", path_str(&config)]);
    assert_eq!(s["rows"][0]["method"], "bhf");
    assert_eq!(s["rows"][0]["flipped_faces"], 0);
    assert_eq!(s["rows"][1]["method"], "lbs");
    assert_lbs_row_and_file(&s["rows"][1], &out_dir);
    assert_eq!(s["coarse_max_deviation"], 0.0);
    for name in ["coarse.vtp", "bhf.vtp", "truth.vtp"] {
        let m = read_mesh(&out_dir.join(name)).unwrap();
        assert_eq!(m.tcoords.as_deref(), Some("uv"), "{name}");
        assert!(
            m.points.iter().any(|p| p[2] != 0.0),
            "{name} is a curved surface"
        );
    }
    assert!(out_dir.join("comparison.png").exists());
}

/// The shipped cortex config with its paths made absolute and its output in `out`, edited by
/// `edit` (plain text replacements).
fn cortex_config(dir: &Path, edit: &[(&str, &str)]) -> PathBuf {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let mut text =
        std::fs::read_to_string(format!("{root}/configs/cortex_fsaverage5.toml")).unwrap();
    text = text.replace("\"data/", &format!("\"{root}/data/"));
    text = text.replace(
        "output_dir = \"out/cortex_fsaverage5\"",
        &format!("output_dir = \"{}\"", path_str(&dir.join("out"))),
    );
    for (from, to) in edit {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    let path = dir.join("cortex.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The summary of `configs/cortex_s1_lh.toml` run in `dir` with `extra` added at its top
/// level.
fn s1_run(dir: &Path, extra: &str) -> serde_json::Value {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let text = std::fs::read_to_string(format!("{root}/configs/cortex_s1_lh.toml"))
        .unwrap()
        .replace("\"data/", &format!("\"{root}/data/"))
        .replace(
            "output_dir = \"out/cortex_s1_lh\"",
            &format!("output_dir = \"{}\"\n{extra}", path_str(&dir.join("out"))),
        );
    let config = dir.join("s1.toml");
    std::fs::write(&config, text).unwrap();
    bhf_ok(&["run", path_str(&config)])
}

/// A real individual subject (pycortex's S1, data/s1), its files as the package ships them:
/// the relaxation cuts of its flat patch are given back to the cortex, the cotangent map
/// folds at its creases, the convex-combination map takes over, and the map keeps every
/// promise, near-conformal against the white surface it flattens.
#[test]
fn a_real_subjects_white_surface_flattens_and_matches_without_folds() {
    let dir = tempfile::tempdir().unwrap();
    let s = s1_run(dir.path(), "");
    let repair = &s["flattening"]["repair"];
    assert_eq!(repair["convex_fallback"], true, "{repair}");
    assert!(
        repair["mean_value_vertices"].as_u64().unwrap() > 10_000,
        "{repair}"
    );
    assert_eq!(s["medial_wall_vertices"], 6433 - 605);
    assert_eq!(s["closed_cut_vertices"], 605);
    for part in [&s["flattening"], &s["map"]] {
        let q = &part["distortion"]["white"];
        assert_eq!(q["flipped_faces"], 0, "{q}");
        assert!(q["min_jacobian_ratio"].as_f64().unwrap() >= 1e-6, "{q}");
        assert!(q["max_abs_mu"].as_f64().unwrap() <= 0.95, "{q}");
        assert!(q["mean_abs_mu"].as_f64().unwrap() <= 0.06, "{q}");
    }
    assert!(s["map"]["landmark_max_error"].as_f64().unwrap() <= 1e-9);
    assert_eq!(s["curves"].as_array().unwrap().len(), 5);
}

/// `flatmap = "balanced"` on the real subject S1: the conformal disk (mean |ln area ratio|
/// 1.60 against white) evened out to below 0.28 at mean |μ| below 0.30 (0.274 and 0.298;
/// FreeSurfer's `mris_flatten` map of the same subject: 0.277 and 0.229, with 30 folded
/// faces); no fold, every landmark on its target.
#[test]
fn a_real_subjects_balanced_disk_evens_out_the_areas_without_folds() {
    let dir = tempfile::tempdir().unwrap();
    let s = s1_run(dir.path(), "flatmap = \"balanced\"");
    assert_eq!(s["flattening"]["repair"]["flatmap"], "balanced");
    for part in [&s["flattening"], &s["map"]] {
        let q = &part["distortion"]["white"];
        assert_eq!(q["flipped_faces"], 0, "{q}");
        assert!(q["min_jacobian_ratio"].as_f64().unwrap() >= 1e-6, "{q}");
        assert!(q["max_abs_mu"].as_f64().unwrap() <= 0.95, "{q}");
        assert!(
            q["mean_abs_log_area_ratio"].as_f64().unwrap() <= 0.28,
            "{q}"
        );
        assert!(q["mean_abs_mu"].as_f64().unwrap() <= 0.30, "{q}");
    }
    assert!(s["map"]["landmark_max_error"].as_f64().unwrap() <= 1e-9);
}

/// pycortex's S1 with curves of its own named as the landmark set's (each end point the S1
/// white vertex nearest the fsaverage5 end point once both surfaces are centred and scaled to
/// unit spread per axis) and fsaverage5's shared targets, without a landmark set: another
/// mesh, its own medial wall, so another conformal disk. After the disk automorphism the
/// curves are still 0.075 (rms) from their targets (0.37 with the relaxation cuts left as
/// slits), beyond the local matchings' reach; the coarse matching of the whole disk brings
/// them there first, and the map reaches every target without a fold.
#[test]
fn another_subjects_own_curves_reach_the_templates_shared_targets() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(format!("{root}/configs/cortex_s1_lh.toml")).unwrap();
    let head = &text[..text.find("[[curves]]").unwrap()];
    let mut config_text = head.replace("\"data/", &format!("\"{root}/data/")).replace(
        "output_dir = \"out/cortex_s1_lh\"",
        &format!("output_dir = \"{}\"", path_str(&dir.path().join("out"))),
    );
    config_text += &format!("targets = \"{root}/data/fsaverage5/targets.json\"\n");
    for (name, [a, b]) in [
        ("central", [64189, 92323]),
        ("superior_temporal", [103306, 43121]),
        ("intraparietal", [60771, 14828]),
        ("superior_frontal", [142783, 108258]),
        ("calcarine", [32014, 197]),
    ] {
        config_text += &format!("\n[[curves]]\nname = \"{name}\"\ntrace = [{a}, {b}]\n");
    }
    let config = dir.path().join("s1_shared.toml");
    std::fs::write(&config, config_text).unwrap();
    let s = bhf_ok(&["run", path_str(&config)]);
    let alignment = &s["alignment"];
    assert!(
        alignment["rms_after"].as_f64().unwrap() > 0.06,
        "{alignment}"
    );
    let coarse = &alignment["coarse"];
    assert!(coarse["samples"].as_u64().unwrap() >= 5 * 2, "{coarse}");
    assert!(coarse["rms_after"].as_f64().unwrap() < 0.01, "{coarse}");
    let q = &s["map"]["distortion"]["white"];
    assert_eq!(q["flipped_faces"], 0, "{q}");
    assert!(q["max_abs_mu"].as_f64().unwrap() <= 0.95, "{q}");
    assert!(s["map"]["landmark_max_error"].as_f64().unwrap() <= 1e-9);
}

/// `flatmap = "balanced"` on fsaverage5: the conformal disk's areas (mean |ln area ratio|
/// 1.65 against white) evened out to below 0.28, at mean |μ| below 0.30 (FreeSurfer's
/// `mris_flatten` map of pycortex's S1: 0.277 and 0.229, with folds); no fold, every landmark
/// on its target, the landmark set's curves too (its calcarine runs by the rim, where the
/// balanced disk is most anisotropic). Targets made on it record the balanced disk, and a
/// conformal job refuses them by name.
#[test]
fn a_balanced_disk_evens_out_the_areas_and_keeps_its_own_targets() {
    let dir = tempfile::tempdir().unwrap();
    let balanced = [(
        "mode = \"stitched\"",
        "mode = \"stitched\"\nflatmap = \"balanced\"",
    )];
    let config = cortex_config(dir.path(), &balanced);
    let s = bhf_ok(&["run", path_str(&config)]);
    let repair = &s["flattening"]["repair"];
    assert_eq!(repair["flatmap"], "balanced", "{repair}");
    assert!(
        repair["balance"]["rounds"].as_u64().unwrap() >= 5,
        "{repair}"
    );
    for part in [&s["flattening"], &s["map"]] {
        let q = &part["distortion"]["white"];
        assert_eq!(q["flipped_faces"], 0, "{q}");
        assert!(q["max_abs_mu"].as_f64().unwrap() <= 0.95, "{q}");
        assert!(q["min_jacobian_ratio"].as_f64().unwrap() >= 1e-6, "{q}");
        assert!(
            q["mean_abs_log_area_ratio"].as_f64().unwrap() <= 0.28,
            "{q}"
        );
        assert!(q["mean_abs_mu"].as_f64().unwrap() <= 0.30, "{q}");
    }
    assert!(s["map"]["landmark_max_error"].as_f64().unwrap() <= 1e-9);

    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let named = std::fs::read_to_string(format!("{root}/configs/cortex_fsaverage5_named.toml"))
        .unwrap()
        .replace("\"data/", &format!("\"{root}/data/"))
        .replace(
            "output_dir = \"out/cortex_fsaverage5_named\"",
            &format!(
                "output_dir = \"{}\"\nflatmap = \"balanced\"",
                path_str(&dir.path().join("named"))
            ),
        );
    let named_config = dir.path().join("named.toml");
    std::fs::write(&named_config, named).unwrap();
    let n = bhf_ok(&["run", path_str(&named_config)]);
    let q = &n["map"]["distortion"]["white"];
    assert_eq!(q["flipped_faces"], 0, "{q}");
    assert!(
        q["mean_abs_log_area_ratio"].as_f64().unwrap() <= 0.31,
        "{q}"
    );
    assert!(q["mean_abs_mu"].as_f64().unwrap() <= 0.31, "{q}");
    assert!(n["map"]["landmark_max_error"].as_f64().unwrap() <= 1e-9);

    let targets = dir.path().join("targets.json");
    bhf_ok(&["targets", path_str(&config), "--output", path_str(&targets)]);
    assert_eq!(
        json(&std::fs::read(&targets).unwrap())["flatmap"],
        "balanced"
    );
    let target_line = format!("mode = \"stitched\"\ntargets = \"{}\"", path_str(&targets));
    let on_targets = cortex_config(dir.path(), &[("mode = \"stitched\"", &target_line)]);
    assert_fails_with(
        &["run", path_str(&on_targets)],
        &["targets.json", "balanced disk", "flatmap = \"balanced\""],
    );
}

/// The 24 fundus curves on a balanced disk: `fundus_07`, by the medial wall, lies along the
/// rim there, where the balancing squeezes the disk radially; its chord on the balanced disk
/// is out of the matching's reach (it stopped 30 % of the way). Straightened on the conformal
/// disk and carried by the balancing (docs/method.md §7.2.1), every curve reaches its target,
/// with no fold.
#[test]
fn on_a_balanced_disk_a_curve_along_the_rim_reaches_its_straightened_target() {
    let dir = tempfile::tempdir().unwrap();
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let many = std::fs::read_to_string(format!("{root}/configs/cortex_fsaverage5_many.toml"))
        .unwrap()
        .replace("\"data/", &format!("\"{root}/data/"))
        .replace(
            "output_dir = \"out/cortex_fsaverage5_many\"",
            &format!(
                "output_dir = \"{}\"\nflatmap = \"balanced\"",
                path_str(&dir.path().join("out"))
            ),
        );
    let config = dir.path().join("many.toml");
    std::fs::write(&config, many).unwrap();
    let s = bhf_ok(&["run", path_str(&config)]);
    assert_eq!(s["curves"].as_array().unwrap().len(), 24);
    let q = &s["map"]["distortion"]["white"];
    assert_eq!(q["flipped_faces"], 0, "{q}");
    assert!(q["max_abs_mu"].as_f64().unwrap() <= 0.95, "{q}");
    assert!(s["map"]["landmark_max_error"].as_f64().unwrap() <= 1e-9);
}

#[test]
fn the_main_job_matches_every_landmark_without_folding_in_both_modes() {
    let mut mean_abs_mu = Vec::new();
    for mode in ["stitched", "single"] {
        let dir = tempfile::tempdir().unwrap();
        let config = cortex_config(
            dir.path(),
            &[("mode = \"stitched\"", &format!("mode = \"{mode}\""))],
        );
        let out = bhf(&["run", path_str(&config)]);
        assert!(
            out.status.success(),
            "{mode}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let s = json(&out.stdout);
        let map = &s["map"];
        assert!(
            map["landmark_max_error"].as_f64().unwrap() <= 1e-9,
            "{mode}"
        );
        assert_eq!(s["curves"].as_array().unwrap().len(), 5);
        assert_eq!(
            s["subproblems"].as_array().unwrap().len(),
            if mode == "stitched" { 2 } else { 1 }
        );
        // Every surface given is measured, for the flattening and for the map; no face is
        // folded or nearly degenerate against the flattened surface.
        for part in [&s["flattening"], map] {
            for surface in ["white", "pial", "midthickness", "inflated"] {
                let q = &part["distortion"][surface];
                assert_eq!(q["flipped_faces"], 0, "{mode} {surface}");
                assert!(q["mean_abs_mu"].as_f64().unwrap() > 0.0, "{mode} {surface}");
            }
        }
        // Each band's flow starts from the local solution and leaves the band faces' mean
        // |mu| lower, and its residual toward mu = 0 too.
        for band in s["bands"].as_array().unwrap() {
            let f = |k: &str| band[k].as_f64().unwrap();
            assert_eq!(band["start"], "local_solution", "{band}");
            assert_eq!(band["stopped"], "stalled", "{band}");
            assert!(f("mean_abs_mu_after") < f("mean_abs_mu_before"), "{band}");
            assert!(f("mu_residual") < f("initial_mu_residual"), "{band}");
            assert!(f("max_abs_mu_after") <= 0.95, "{band}");
        }
        assert_eq!(
            s["bands"].as_array().unwrap().len(),
            if mode == "stitched" { 2 } else { 0 }
        );
        // fsaverage5's flattening has faces to mend: the local rebuilds ran, and what they
        // left keeps every promise below.
        let repair = &s["flattening"]["repair"];
        assert!(repair["bad_faces"].as_u64().unwrap() > 0, "{repair}");
        assert!(repair["rebuilds"].as_u64().unwrap() > 0, "{repair}");
        let stages: Vec<&str> = s["stages"]
            .as_array()
            .unwrap()
            .iter()
            .map(|stage| stage["name"].as_str().unwrap())
            .collect();
        assert_eq!(
            stages,
            [
                "read",
                "cut",
                "flatten",
                "trace",
                "plan",
                "solve",
                "assemble",
                "assemble.fill_mu",
                "assemble.flow",
                "assemble.restore",
                "measure",
                "write"
            ]
        );
        let flattened = &map["distortion"][s["flattened_surface"].as_str().unwrap()];
        assert!(flattened["max_abs_mu"].as_f64().unwrap() <= 0.95, "{mode}");
        assert!(
            flattened["min_jacobian_ratio"].as_f64().unwrap() >= 1e-6,
            "{mode}"
        );
        mean_abs_mu.push(flattened["mean_abs_mu"].as_f64().unwrap());
        for name in bhf_cortex::OUTPUTS {
            assert!(dir.path().join("out").join(name).exists(), "{mode}: {name}");
        }
        let surface = read_mesh(&dir.path().join("out/surface.vtp")).unwrap();
        assert_eq!(surface.tcoords.as_deref(), Some("tcoords"));
        // The texture coordinates are the disk's, moved into [0, 1]².
        let uv = surface.point_array("uv").unwrap();
        let tcoords = surface.point_array("tcoords").unwrap();
        for (d, t) in uv.values.iter().zip(&tcoords.values) {
            assert!((0.5 * (d + 1.0) - t).abs() < 1e-15 && (0.0..=1.0).contains(t));
        }
        // The GIFTI files hold every vertex of the hemisphere (10,242), the cut's on the rim
        // with no triangle.
        let flat = bhf_io::read_surface(&dir.path().join("out/flat.surf.gii")).unwrap();
        assert_eq!(flat.points.len(), 10242);
        assert_eq!(flat.triangles.len(), surface.triangles.len());
        let surface_vertex = surface.point_array("surface_vertex").unwrap();
        let mut kept = vec![false; 10242];
        for (i, &v) in surface_vertex.values.iter().enumerate() {
            kept[v as usize] = true;
            let [x, y, _] = flat.points[v as usize];
            let d = uv.tuple(i);
            assert!((x - d[0]).abs() < 1e-6 && (y - d[1]).abs() < 1e-6);
        }
        qa_page_shows_every_curve(&dir.path().join("out/qa.png"), 5);
        // One measure a file, each finite everywhere (viewers' statistics need it), the cut's
        // vertices on the rim, outside the cortex mask, of no subproblem or curve.
        let one = |name: &str| {
            let mut arrays = bhf_io::read_vertex_data(&dir.path().join("out").join(name)).unwrap();
            assert_eq!(arrays.len(), 1, "{name}");
            let array = arrays.remove(0);
            assert!(array.values.iter().all(|x| x.is_finite()), "{name}");
            array.values
        };
        let (u, v) = (one("flat_u.func.gii"), one("flat_v.func.gii"));
        let (abs_mu, cortex) = (one("flat_abs_mu.func.gii"), one("cortex.shape.gii"));
        let (regions, curves) = (one("subproblems.label.gii"), one("curves.label.gii"));
        for (k, p) in flat.points.iter().enumerate() {
            assert_eq!([u[k], v[k]], [p[0], p[1]].map(|x| x as f32 as f64), "{k}");
            assert_eq!(cortex[k], if kept[k] { 1.0 } else { 0.0 });
            if !kept[k] {
                assert!(
                    ((p[0].hypot(p[1])) - 1.0).abs() < 1e-6,
                    "vertex {k} off the rim"
                );
                assert_eq!([abs_mu[k], regions[k], curves[k]], [0.0; 3]);
            }
        }
        assert_eq!(
            curves.iter().filter(|&&c| c > 0.0).count(),
            s["curves"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c["vertices"].as_u64().unwrap() as usize)
                .sum::<usize>()
        );
    }
    // Stitching costs at most 0.005 of mean |mu| over solving all curves at once.
    assert!(
        mean_abs_mu[0] <= mean_abs_mu[1] + 0.005,
        "stitched {} vs single {}",
        mean_abs_mu[0],
        mean_abs_mu[1]
    );
}

#[test]
fn the_main_jobs_files_do_not_depend_on_the_thread_count() {
    // One output folder for both runs: the QA page's title names it.
    let dir = tempfile::tempdir().unwrap();
    let config = cortex_config(dir.path(), &[]);
    let run = |threads: &str| {
        let out = bhf(&["--threads", threads, "run", path_str(&config)]);
        assert!(
            out.status.success(),
            "{threads} threads: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut summary = json(&out.stdout);
        summary.as_object_mut().unwrap().remove("stages");
        summary["provenance"]
            .as_object_mut()
            .unwrap()
            .remove("created");
        for sub in summary["subproblems"].as_array_mut().unwrap() {
            sub.as_object_mut().unwrap().remove("seconds");
        }
        let files: Vec<(&str, Vec<u8>)> = bhf_cortex::OUTPUTS
            .iter()
            .filter(|&&name| name != "summary.json")
            .map(|&name| {
                (
                    name,
                    std::fs::read(dir.path().join("out").join(name)).unwrap(),
                )
            })
            .collect();
        (summary, files)
    };
    let (one, three) = (run("1"), run("3"));
    assert_eq!(one.0, three.0, "the summaries beyond their timings");
    for ((name, a), (_, b)) in one.1.iter().zip(&three.1) {
        assert!(a == b, "{name} differs between 1 and 3 threads");
    }
}

/// The QA page is a large RGB image with each curve's colour in its four curve panels (flat
/// map, before/after, the two views of the brain: at least two show each curve).
fn qa_page_shows_every_curve(path: &Path, curves: usize) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert!(
        info.width >= 1800 && info.height >= 1200,
        "{}×{}",
        info.width,
        info.height
    );
    let pixels: Vec<[u8; 3]> = buf.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let third = info.width as usize / 3;
    for c in 0..curves {
        let color = bhf_render::category_color(c);
        // Columns of the page's three panel columns that hold the curve's exact colour.
        let panels = (0..3)
            .filter(|&k| {
                pixels
                    .iter()
                    .enumerate()
                    .any(|(i, &p)| p == color && (i % info.width as usize) / third == k)
            })
            .count();
        assert!(panels >= 2, "curve {c} shows in {panels} panel columns");
    }
}

#[test]
fn the_main_job_refuses_bad_landmarks_and_groups() {
    let cases: [(&[(&str, &str)], &str); 3] = [
        (
            &[("trace = [7692, 8268]", "trace = [7692, 99999]")],
            "out of range",
        ),
        (
            &[(
                "groups = [[0, 1, 2], [3, 4]]",
                "groups = [[0, 1, 2], [2, 3, 4]]",
            )],
            "groups must not overlap",
        ),
        (
            &[(
                "mode = \"stitched\"",
                "mode = \"stitched\"\nregion_radiu = 1",
            )],
            "region_radiu",
        ),
    ];
    for (edit, expect) in cases {
        let dir = tempfile::tempdir().unwrap();
        let config = cortex_config(dir.path(), edit);
        let out = bhf(&["run", path_str(&config)]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{expect}: {stderr}");
        assert!(stderr.contains(expect), "{expect}: {stderr}");
        assert!(!dir.path().join("out/summary.json").exists());
    }
}

/// Asserts that `args` exits with 1 and one error line holding every one of `expect`.
fn assert_fails_with(args: &[&str], expect: &[&str]) {
    let out = bhf(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    for e in expect {
        assert!(errors[0].contains(e), "{e}: {stderr}");
    }
}

/// With shared targets (their alignment, their template disk) the main job in stages, `bhf
/// plan`, `solve` of each unit, `assemble`, writes the bytes of `bhf run`: the plan file
/// carries the alignment and the template's disk through.
#[test]
fn a_job_on_shared_targets_in_stages_writes_the_bytes_of_one_run() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let dir = tempfile::tempdir().unwrap();
    let text =
        std::fs::read_to_string(format!("{root}/configs/cortex_fsaverage5_right_named.toml"))
            .unwrap()
            .replace("\"data/", &format!("\"{root}/data/"))
            .replace(
                "\"out/targets_fsaverage5.json\"",
                &format!("\"{root}/data/fsaverage5/targets.json\""),
            );
    let config = dir.path().join("right.toml");
    let one = dir.path().join("one");
    let staged = dir.path().join("staged");
    let with_output = |out: &Path| {
        let body: String = text
            .lines()
            .map(|l| {
                if l.starts_with("output_dir") {
                    format!("output_dir = \"{}\"", path_str(out))
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        std::fs::write(&config, body + "\n").unwrap();
    };
    with_output(&one);
    let s = bhf_ok(&["run", path_str(&config)]);
    assert!(
        s["alignment"]["rms_after"].as_f64().unwrap() > 0.0,
        "{}",
        s["alignment"]
    );
    let work = dir.path().join("work");
    bhf_ok(&["plan", path_str(&config), "--work", path_str(&work)]);
    let manifest = json(&std::fs::read(work.join("manifest.json")).unwrap());
    for k in 0..manifest["units"].as_array().unwrap().len() {
        let unit = work.join(format!("units/{k}.bin"));
        let solution = work.join(format!("solutions/{k}.bin"));
        bhf_ok(&["solve", path_str(&unit), "--output", path_str(&solution)]);
    }
    bhf_ok(&[
        "assemble",
        path_str(&work),
        "--output-dir",
        path_str(&staged),
    ]);
    let mut names: Vec<String> = std::fs::read_dir(&one)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(
        names.contains(&"space-fsaverage5_sulc.shape.gii".to_string()),
        "{names:?}"
    );
    for name in names.iter().filter(|n| *n != "summary.json") {
        assert!(
            std::fs::read(one.join(name)).unwrap() == std::fs::read(staged.join(name)).unwrap(),
            "{name} differs"
        );
    }
}

#[test]
fn plan_solve_assemble_refuse_bad_work_files_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let config = cortex_config(dir.path(), &[]);
    let work = dir.path().join("work");
    let ok = bhf(&["plan", path_str(&config), "--work", path_str(&work)]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let manifest = json(&std::fs::read(work.join("manifest.json")).unwrap());
    assert_eq!(manifest["units"].as_array().unwrap().len(), 2);
    let unit = work.join("units/0.bin");
    let bytes = std::fs::read(&unit).unwrap();
    assert_eq!(manifest["units"][0]["bytes"], bytes.len());
    let solution = dir.path().join("solution.bin");
    let bad = dir.path().join("bad.bin");
    // A version this program does not know: the one after its own.
    let newer = u32::from_le_bytes(bytes[4..8].try_into().unwrap()) + 1;
    let newer_named = format!("format version {newer}");
    let cases: [(Vec<u8>, &str); 4] = [
        (bytes[..bytes.len() / 2].to_vec(), "truncated"),
        (
            [&bytes[..4], &newer.to_le_bytes(), &bytes[8..]].concat(),
            &newer_named,
        ),
        (
            {
                let mut b = bytes.clone();
                let last = b.len() - 1;
                b[last] ^= 0x40;
                b
            },
            "checksum",
        ),
        (b"not a unit at all".to_vec(), "bad magic"),
    ];
    for (content, expect) in cases {
        std::fs::write(&bad, content).unwrap();
        assert_fails_with(
            &["solve", path_str(&bad), "--output", path_str(&solution)],
            &["bad.bin", expect],
        );
        assert!(!solution.exists(), "{expect}");
    }
    // A plan file where a unit is expected.
    assert_fails_with(
        &[
            "solve",
            path_str(&work.join("plan.bin")),
            "--output",
            path_str(&solution),
        ],
        &["plan.bin", "a plan file where a unit file was expected"],
    );
    // A missing solution, then one of another plan (another config: one curve fewer).
    let out = dir.path().join("assembled");
    for k in [0, 1] {
        let unit = work.join(format!("units/{k}.bin"));
        let sol = work.join(format!("solutions/{k}.bin"));
        if k == 0 {
            assert!(bhf(&["solve", path_str(&unit), "--output", path_str(&sol)])
                .status
                .success());
        }
    }
    assert_fails_with(
        &["assemble", path_str(&work), "--output-dir", path_str(&out)],
        &["solutions/1.bin", "missing", "subproblem 1"],
    );
    let other_dir = tempfile::tempdir().unwrap();
    let other = cortex_config(
        other_dir.path(),
        &[(
            "groups = [[0, 1, 2], [3, 4]]",
            "groups = [[0, 1], [2, 3, 4]]",
        )],
    );
    let other_work = other_dir.path().join("work");
    assert!(
        bhf(&["plan", path_str(&other), "--work", path_str(&other_work)])
            .status
            .success()
    );
    assert!(bhf(&[
        "solve",
        path_str(&other_work.join("units/1.bin")),
        "--output",
        path_str(&work.join("solutions/1.bin")),
    ])
    .status
    .success());
    assert_fails_with(
        &["assemble", path_str(&work), "--output-dir", path_str(&out)],
        &["solutions/1.bin", "another plan"],
    );
    // Solutions of the right plan, checksums valid, contents wrong: a vertex far out of
    // range, a vertex left out.
    assert!(bhf(&[
        "solve",
        path_str(&work.join("units/1.bin")),
        "--output",
        path_str(&work.join("solutions/1.bin")),
    ])
    .status
    .success());
    let good = std::fs::read(work.join("solutions/0.bin")).unwrap();
    let (id, solution): (_, bhf_stitch::LocalSolution) =
        bhf_stitch::codec::decode(&good, bhf_stitch::codec::Kind::Solution).unwrap();
    let far = {
        let mut s = solution.clone();
        s.values[0].0 = 1_000_000_000;
        s
    };
    let short = {
        let mut s = solution.clone();
        s.values.pop();
        s
    };
    for (altered, expect) in [
        (far, "gives vertex 1000000000, which is not in its region"),
        (short, "of its region's"),
    ] {
        let bytes = bhf_stitch::codec::encode(bhf_stitch::codec::Kind::Solution, &id, &altered);
        std::fs::write(work.join("solutions/0.bin"), bytes).unwrap();
        assert_fails_with(
            &["assemble", path_str(&work), "--output-dir", path_str(&out)],
            &["subproblem 0", expect],
        );
    }
    assert!(!out.exists(), "nothing written");
}

/// The fsaverage5 white surface's triangles and the medial-wall flags (thickness 0).
fn fsaverage5() -> (Vec<[usize; 3]>, Vec<bool>) {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/fsaverage5");
    let white = bhf_io::read_surface(Path::new(&format!("{root}/white_left.gii.gz"))).unwrap();
    let thick = bhf_io::read_vertex_data(Path::new(&format!("{root}/thick_left.gii.gz"))).unwrap();
    let wall = thick[0].values.iter().map(|&t| t == 0.0).collect();
    (white.triangles, wall)
}

/// The fewest-edges path from `a` to `b` (breadth first, lowest ids first).
fn edge_path(triangles: &[[usize; 3]], a: usize, b: usize) -> Vec<usize> {
    let n = triangles.iter().flatten().max().unwrap() + 1;
    let mut next = vec![Vec::new(); n];
    for t in triangles {
        for k in 0..3 {
            next[t[k]].push(t[(k + 1) % 3]);
            next[t[(k + 1) % 3]].push(t[k]);
        }
    }
    let mut previous = vec![usize::MAX; n];
    let mut queue = std::collections::VecDeque::from([a]);
    previous[a] = a;
    while let Some(v) = queue.pop_front() {
        let mut around = next[v].clone();
        around.sort_unstable();
        for u in around {
            if previous[u] == usize::MAX {
                previous[u] = v;
                queue.push_back(u);
            }
        }
    }
    let mut path = vec![b];
    while *path.last().unwrap() != a {
        path.push(previous[*path.last().unwrap()]);
    }
    path.reverse();
    path
}

#[test]
fn vertex_list_curves_follow_the_subdivided_edges() {
    let (triangles, _) = fsaverage5();
    let path = edge_path(&triangles, 7692, 8268);
    let dir = tempfile::tempdir().unwrap();
    let list = format!("vertices = {path:?}");
    let config = cortex_config(
        dir.path(),
        &[
            ("trace = [7692, 8268]", &list),
            ("mode = \"stitched\"", "mode = \"stitched\"\nsubdivide = 1"),
        ],
    );
    let s = bhf_ok(&["run", path_str(&config)]);
    assert!(s["map"]["landmark_max_error"].as_f64().unwrap() <= 1e-9);
    // Each edge of the list gains its midpoint.
    assert_eq!(s["curves"][0]["vertices"], 2 * path.len() - 1);
    assert_eq!(s["map"]["distortion"]["white"]["flipped_faces"], 0);
}

#[test]
fn a_curve_around_one_triangle_is_refused_by_name() {
    let (triangles, wall) = fsaverage5();
    let t = triangles
        .iter()
        .find(|t| t.iter().all(|&v| !wall[v]) && t[0] > 3000)
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let list = format!("vertices = [{}, {}, {}]", t[0], t[1], t[2]);
    let config = cortex_config(dir.path(), &[("trace = [7692, 8268]", &list)]);
    let out = bhf(&["run", path_str(&config)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("curve sulcus_a") && stderr.contains("corners of one triangle"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().filter(|l| l.starts_with("error")).count(), 1);
    assert!(!dir.path().join("out").exists());
}

#[test]
fn a_curve_next_to_the_cut_maps_without_folds_or_is_refused_by_name() {
    // Curves starting one edge from the medial wall, at a few places along it.
    let (triangles, wall) = fsaverage5();
    let mut starts: Vec<usize> = triangles
        .iter()
        .filter(|t| t.iter().any(|&v| wall[v]))
        .flat_map(|t| t.iter().copied().filter(|&v| !wall[v]))
        .collect();
    starts.sort_unstable();
    starts.dedup();
    for &start in starts.iter().step_by(starts.len() / 3).take(3) {
        // Six edges away from the wall-side start, inward.
        let end = (0..triangles.len())
            .flat_map(|t| triangles[t])
            .filter(|&v| !wall[v])
            .find(|&v| edge_path(&triangles, start, v).len() == 7)
            .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let trace = format!("trace = [{start}, {end}]");
        let config = cortex_config(dir.path(), &[("trace = [7692, 8268]", &trace)]);
        let out = bhf(&["run", path_str(&config)]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if out.status.success() {
            let s = json(&out.stdout);
            assert_eq!(
                s["map"]["distortion"]["white"]["flipped_faces"], 0,
                "{start}"
            );
            assert!(s["map"]["landmark_max_error"].as_f64().unwrap() <= 1e-9);
        } else {
            assert_eq!(out.status.code(), Some(1), "{start}: {stderr}");
            assert!(stderr.contains("curve sulcus_a"), "{start}: {stderr}");
            assert_eq!(stderr.lines().filter(|l| l.starts_with("error")).count(), 1);
        }
    }
}

/// A map file on the regular grid of `n` cells: the point arrays `f` (the map of each point
/// `[x, y]`) and `unknown` (1 where `hole` holds).
fn grid_map_file(
    path: &Path,
    n: usize,
    map: impl Fn([f64; 2]) -> [f64; 2],
    hole: impl Fn([f64; 2]) -> bool,
) {
    let mesh = bhf_mesh::grid(n);
    let xy: Vec<[f64; 2]> = mesh.positions().iter().map(|p| [p[0], p[1]]).collect();
    let f = xy.iter().flat_map(|&p| {
        let w = map(p);
        [w[0], w[1], 0.0]
    });
    let unknown = xy.iter().map(|&p| f64::from(u8::from(hole(p))));
    let data = bhf_io::MeshData {
        points: mesh.positions().to_vec(),
        triangles: mesh.faces().to_vec(),
        point_data: vec![
            bhf_io::DataArray::new("f", 3, f.collect()),
            bhf_io::DataArray::new("unknown", 1, unknown.collect()),
        ],
        ..Default::default()
    };
    bhf_io::write_mesh(path, &data).unwrap();
}

/// Writes the config of a `job` from `input` to `output`, `rest` (keys, tables) after.
fn job_config(path: &Path, job: &str, input: &Path, output: &Path, rest: &str) {
    let head = format!(
        "job = \"{job}\"\ninput = \"{}\"\noutput = \"{}\"\n",
        path_str(input),
        path_str(output)
    );
    std::fs::write(path, head + rest).unwrap();
}

#[test]
fn lbs_inpainting_runs_from_a_config_and_a_folding_one_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("smooth.vtp");
    let output = dir.path().join("smooth_lbs.vtp");
    grid_map_file(
        &input,
        16,
        |[x, y]| [x + 0.1 * x * y, y + 0.05 * x * x],
        |[x, y]| x.hypot(y) < 0.4,
    );
    let config = dir.path().join("lbs.toml");
    job_config(
        &config,
        "inpaint",
        &input,
        &output,
        "[options]\nsolver = \"lbs\"\n",
    );
    let s = bhf_ok(&["run", path_str(&config)]);
    assert_eq!(s["solver"], "lbs");
    assert_eq!(s["iterations"], 0);
    assert_eq!(s["flipped_faces"], 0);
    assert_eq!(s["known_max_deviation"], 0.0);
    assert!(read_mesh(&output).is_ok());

    // The identity outside, a half turn inside, both conformal: the linear Beltrami solution
    // is the harmonic map between them, which folds the ring.
    let sup = |x: f64, y: f64| x.abs().max(y.abs());
    let twist = dir.path().join("twist.vtp");
    grid_map_file(
        &twist,
        16,
        |[x, y]| if sup(x, y) < 0.5 { [-x, -y] } else { [x, y] },
        |[x, y]| (0.3..=0.7).contains(&sup(x, y)),
    );
    let refused = dir.path().join("twist_lbs.vtp");
    assert_refused(
        &[
            "inpaint",
            "--solver",
            "lbs",
            "--input",
            path_str(&twist),
            "--output",
            path_str(&refused),
        ],
        1,
        &refused,
        &[
            "twist.vtp",
            "linear Beltrami solution folds",
            "use solver = \"bhf\"",
        ],
    );
}

#[test]
fn lbs_refinement_keeps_the_coarse_nodes_and_a_bad_solver_name_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let coarse = dir.path().join("coarse.vtp");
    let distorted = |[x, y]: [f64; 2]| {
        let w = bhf_mesh::AnalyticMap::Distorted.eval(bhf_mesh::C64::new(x, y));
        [w.re, w.im]
    };
    grid_map_file(&coarse, 8, distorted, |_| false);
    let fine = dir.path().join("fine.vtp");
    let s = bhf_ok(&[
        "refine",
        "--solver",
        "lbs",
        "--input",
        path_str(&coarse),
        "--factor",
        "4",
        "--output",
        path_str(&fine),
    ]);
    assert_eq!(s["solver"], "lbs");
    assert_eq!(s["iterations"], 0);
    assert_eq!(s["flipped_faces"], 0);
    let f = read_mesh(&fine).unwrap().point_array("f").unwrap().clone();
    let f0 = read_mesh(&coarse)
        .unwrap()
        .point_array("f")
        .unwrap()
        .clone();
    for j in 0..=8 {
        for i in 0..=8 {
            assert_eq!(f.tuple(4 * j * 33 + 4 * i), f0.tuple(j * 9 + i));
        }
    }

    let config = dir.path().join("bad.toml");
    let refused = dir.path().join("refused.vtp");
    job_config(
        &config,
        "refine",
        &coarse,
        &refused,
        "factor = 2\n[options]\nsolver = \"flow\"\n",
    );
    assert_refused(
        &["run", path_str(&config)],
        1,
        &refused,
        &["bad.toml", "options.solver", "flow", "`lbs`"],
    );
    // A bad flag value is a usage error (clap's exit code 2) naming the flag.
    assert_refused(
        &[
            "refine",
            "--solver",
            "flow",
            "--input",
            path_str(&coarse),
            "--factor",
            "2",
            "--output",
            path_str(&refused),
        ],
        2,
        &refused,
        &["--solver", "flow"],
    );
}

#[test]
fn the_cauchy_evaluation_is_set_from_a_config_and_fast_agrees_with_dense() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("swirl.vtp");
    grid_map_file(
        &input,
        32,
        |[x, y]| [x + 0.1 * x * y, y + 0.05 * x * x],
        |[x, y]| x.hypot(y) < 0.45,
    );
    let run = |method: &str| {
        let output = dir.path().join(format!("{method}.vtp"));
        let config = dir.path().join(format!("{method}.toml"));
        let cauchy = format!(
            "[options.step.cauchy]\nmethod = \"{method}\"\nfast = {{ tolerance = 1e-12 }}\n"
        );
        job_config(&config, "inpaint", &input, &output, &cauchy);
        let s = bhf_ok(&["run", path_str(&config)]);
        assert_eq!(s["flipped_faces"], 0);
        read_mesh(&output)
            .unwrap()
            .point_array("f")
            .unwrap()
            .clone()
    };
    let (dense, fast) = (run("dense"), run("fast"));
    let scale = dense.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = dense
        .values
        .iter()
        .zip(&fast.values)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff <= 1e-8 * scale, "fast vs dense map: {diff:e}");

    let typo = dir.path().join("typo.toml");
    let output = dir.path().join("typo.vtp");
    job_config(
        &typo,
        "inpaint",
        &input,
        &output,
        "[options.step.cauchy]\nmethd = \"fast\"\n",
    );
    let out = bhf(&["run", path_str(&typo)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("typo.toml") && stderr.contains("methd"),
        "{stderr}"
    );
    assert!(!output.exists());

    let zero = dir.path().join("zero_tolerance.toml");
    job_config(
        &zero,
        "inpaint",
        &input,
        &output,
        "[options.step.cauchy]\nfast = { tolerance = 0.0 }\n",
    );
    let out = bhf(&["run", path_str(&zero)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("zero_tolerance.toml") && stderr.contains("tolerance 0 is not in"),
        "{stderr}"
    );
    assert!(!output.exists());
}

#[test]
fn bench_json_rows_carry_the_fields_scripts_compare() {
    let dir = tempfile::tempdir().unwrap();
    let figure = dir.path().join("plots").join("bench.png");
    let out = bhf(&[
        "bench",
        "--figure",
        path_str(&figure),
        "--json",
        "--sizes",
        "17",
        "--refine",
        "5:17",
        "--min-seconds",
        "0",
        "--thread-counts",
        "1,2",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect();
    assert_eq!(
        rows.len(),
        8,
        "dense and fast × direction and refine × 2 thread counts"
    );
    for row in &rows {
        for key in [
            "case",
            "vertices",
            "faces",
            "method",
            "threads",
            "seconds",
            "max_rel_diff",
        ] {
            assert!(!row[key].is_null(), "{key} missing in {row}");
        }
        assert_eq!(row["vertices"], 289);
        let diff = row["max_rel_diff"].as_f64().unwrap();
        match row["method"].as_str().unwrap() {
            "dense" => assert_eq!(diff, 0.0),
            "fast" => assert!(diff <= 1e-10, "{row}"),
            other => panic!("method {other}"),
        }
    }
}

#[test]
fn reconstruct_with_dense_and_fast_sums_gives_the_same_map() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("bump_mu.vtp");
    let grid = bhf(&[
        "grid",
        "--n",
        "32",
        "--mu-of",
        "bump",
        "--output",
        path_str(&input),
    ]);
    assert!(grid.status.success());
    let run = |method: &str| {
        let output = dir.path().join(format!("{method}.vtp"));
        let s = bhf_ok(&[
            "reconstruct",
            "--cauchy",
            method,
            "--input",
            path_str(&input),
            "--output",
            path_str(&output),
        ]);
        assert_eq!(s["cauchy"]["method"], method);
        assert_eq!(s["flipped_faces"], 0);
        read_mesh(&output)
            .unwrap()
            .point_array("f")
            .unwrap()
            .values
            .clone()
    };
    let (dense, fast) = (run("dense"), run("fast"));
    let diff = dense
        .iter()
        .zip(&fast)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff < 1e-9, "{diff:e}");
}

/// The shipped data's directory.
fn data_dir() -> PathBuf {
    Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/fsaverage5"
    ))
    .to_path_buf()
}

/// A FreeSurfer triangle surface file (big-endian: magic, comment, counts, float32, int32).
fn freesurfer_surface(path: &Path, surface: &bhf_io::MeshData) {
    let mut b = vec![0xFF, 0xFF, 0xFE];
    b.extend_from_slice(b"created by the bhf tests\n\n");
    b.extend_from_slice(&(surface.points.len() as i32).to_be_bytes());
    b.extend_from_slice(&(surface.triangles.len() as i32).to_be_bytes());
    for p in &surface.points {
        for &c in p {
            b.extend_from_slice(&(c as f32).to_be_bytes());
        }
    }
    for t in &surface.triangles {
        for &i in t {
            b.extend_from_slice(&(i as i32).to_be_bytes());
        }
    }
    std::fs::write(path, b).unwrap();
}

/// A FreeSurfer subject folder (surf/, label/) made from the shipped left hemisphere, in
/// FreeSurfer's binary formats; the cortex label holds the vertices of positive thickness.
fn freesurfer_subject(dir: &Path) {
    freesurfer_hemisphere(dir, "lh", &|p| p, None);
}

/// One hemisphere (`lh` or `rh`) of the shipped fsaverage5 as a FreeSurfer subject's files
/// in `dir` (surf/, label/): its white, pial and inflated surfaces moved by `moved`, its
/// vertices renumbered (new vertex `k` is old `order[k]`) when `order` is given.
fn freesurfer_hemisphere(
    dir: &Path,
    hemi: &str,
    moved: &dyn Fn([f64; 3]) -> [f64; 3],
    order: Option<&[usize]>,
) {
    let data = data_dir();
    let side = if hemi == "lh" { "left" } else { "right" };
    std::fs::create_dir_all(dir.join("surf")).unwrap();
    std::fs::create_dir_all(dir.join("label")).unwrap();
    let n = bhf_io::read_surface(&data.join(format!("white_{side}.gii.gz")))
        .unwrap()
        .points
        .len();
    let identity: Vec<usize> = (0..n).collect();
    let order = order.unwrap_or(&identity);
    let mut new_id = vec![0; n];
    for (k, &old) in order.iter().enumerate() {
        new_id[old] = k;
    }
    for (file, name, move_it) in [
        ("white", "white", true),
        ("pial", "pial", true),
        ("infl", "inflated", true),
        ("sphere", "sphere.reg", false),
    ] {
        let mut s = bhf_io::read_surface(&data.join(format!("{file}_{side}.gii.gz"))).unwrap();
        s.points = order
            .iter()
            .map(|&v| {
                if move_it {
                    moved(s.points[v])
                } else {
                    s.points[v]
                }
            })
            .collect();
        for t in &mut s.triangles {
            *t = t.map(|v| new_id[v]);
        }
        freesurfer_surface(&dir.join("surf").join(format!("{hemi}.{name}")), &s);
    }
    let sulc = bhf_io::read_vertex_data(&data.join(format!("sulc_{side}.gii.gz"))).unwrap();
    let sulc: Vec<f64> = order.iter().map(|&v| sulc[0].values[v]).collect();
    bhf_io::write_curv(&dir.join(format!("surf/{hemi}.sulc")), &sulc, 20480).unwrap();
    let thick = bhf_io::read_vertex_data(&data.join(format!("thick_{side}.gii.gz"))).unwrap();
    for (file, name) in [("curv", "curv"), ("thick", "thickness")] {
        let values = bhf_io::read_vertex_data(&data.join(format!("{file}_{side}.gii.gz"))).unwrap();
        let values: Vec<f64> = order.iter().map(|&v| values[0].values[v]).collect();
        bhf_io::write_curv(&dir.join(format!("surf/{hemi}.{name}")), &values, 20480).unwrap();
    }
    let cortex: Vec<usize> = (0..n)
        .filter(|&k| thick[0].values[order[k]] != 0.0)
        .collect();
    let mut label = format!("#!ascii label, from the bhf tests\n{}\n", cortex.len());
    for v in cortex {
        label.push_str(&format!("{v} 0.0 0.0 0.0 0.0\n"));
    }
    std::fs::write(dir.join(format!("label/{hemi}.cortex.label")), label).unwrap();
}

/// A cortex config with the named landmarks, its hemisphere's files given by `files`.
fn named_config(dir: &Path, name: &str, files: &str, extra: &str) -> PathBuf {
    let landmarks = data_dir().join("landmarks.toml");
    let text = format!(
        "job = \"cortex\"\noutput_dir = \"{}\"\n{files}\nflatten = \"white\"\nlandmarks = \"{}\"\n{extra}\n",
        path_str(&dir.join(name)),
        path_str(&landmarks)
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_freesurfer_subject_and_its_gifti_files_give_the_same_map() {
    let dir = tempfile::tempdir().unwrap();
    let subject = dir.path().join("bert");
    freesurfer_subject(&subject);
    let fs = named_config(
        dir.path(),
        "freesurfer",
        &format!(
            "subject = {{ freesurfer = \"{}\", hemi = \"lh\" }}",
            path_str(&subject)
        ),
        "",
    );
    let s = bhf_ok(&["run", path_str(&fs)]);
    assert!(s["map"]["landmark_max_error"].as_f64().unwrap() <= 1e-9);
    assert_eq!(s["curves"].as_array().unwrap().len(), 5);
    assert_eq!(s["curves"][0]["name"], "central");
    // The same hemisphere as HCP-style GIFTI files, the medial wall as a mask.
    let data = data_dir();
    let thick = bhf_io::read_vertex_data(&data.join("thick_left.gii.gz")).unwrap();
    let mask: Vec<f64> = thick[0]
        .values
        .iter()
        .map(|&t| f64::from(t == 0.0))
        .collect();
    let wall = dir.path().join("wall.shape.gii");
    bhf_io::write_gifti_data(&wall, &[bhf_io::DataArray::new("wall", 1, mask)], 10242).unwrap();
    let d = |f: &str| path_str(&data.join(f)).to_string();
    let gifti = named_config(
        dir.path(),
        "gifti",
        &format!(
            "hemi = \"lh\"\nsubject = {{ gifti = {{ white = \"{}\", pial = \"{}\", inflated = \"{}\", sphere = \"{}\", sulc = \"{}\", medial_wall = \"{}\" }} }}",
            d("white_left.gii.gz"),
            d("pial_left.gii.gz"),
            d("infl_left.gii.gz"),
            d("sphere_left.gii.gz"),
            d("sulc_left.gii.gz"),
            path_str(&wall)
        ),
        "",
    );
    bhf_ok(&["run", path_str(&gifti)]);
    // Every mesh and data file; the figures and the summary name their config.
    let data_files = bhf_cortex::OUTPUTS
        .iter()
        .filter(|f| !f.ends_with(".png") && !f.ends_with(".json"));
    for f in data_files {
        assert_eq!(
            std::fs::read(dir.path().join("freesurfer").join(f)).unwrap(),
            std::fs::read(dir.path().join("gifti").join(f)).unwrap(),
            "{f}"
        );
    }
    // A subject folder without its white surface is refused by the missing file's name.
    std::fs::remove_file(subject.join("surf/lh.white")).unwrap();
    assert_fails_with(&["run", path_str(&fs)], &["surf/lh.white", "missing"]);
    // Both a subject and single files: refused.
    let both = named_config(
        dir.path(),
        "both",
        &format!(
            "subject = {{ freesurfer = \"{}\", hemi = \"lh\" }}\nwhite = \"x.gii\"",
            path_str(&subject)
        ),
        "",
    );
    assert_fails_with(&["run", path_str(&both)], &["`white` and `subject`"]);
}

#[test]
fn shared_targets_put_both_hemispheres_curves_at_the_same_places() {
    let dir = tempfile::tempdir().unwrap();
    let data = data_dir();
    let d = |f: &str| path_str(&data.join(f)).to_string();
    let hemisphere = |side: &str, hemi: &str| {
        format!(
            "white = \"{}\"\nsphere = \"{}\"\nsulc = \"{}\"\nmedial_wall = {{ thickness = \"{}\" }}\nhemi = \"{hemi}\"",
            d(&format!("white_{side}.gii.gz")),
            d(&format!("sphere_{side}.gii.gz")),
            d(&format!("sulc_{side}.gii.gz")),
            d(&format!("thick_{side}.gii.gz"))
        )
    };
    let left = named_config(dir.path(), "left", &hemisphere("left", "lh"), "");
    let targets = dir.path().join("targets.json");
    let t = bhf_ok(&["targets", path_str(&left), "--output", path_str(&targets)]);
    assert_eq!(t["curves"].as_object().unwrap().len(), 5);
    let extra = format!("mirror = true\ntargets = \"{}\"", path_str(&targets));
    let right = named_config(dir.path(), "right", &hemisphere("right", "rh"), &extra);
    let left_extra = format!("targets = \"{}\"", path_str(&targets));
    let left = named_config(dir.path(), "left", &hemisphere("left", "lh"), &left_extra);
    for config in [&left, &right] {
        let s = bhf_ok(&["run", path_str(config)]);
        assert!(s["map"]["landmark_max_error"].as_f64().unwrap() <= 1e-9);
        assert_eq!(s["map"]["distortion"]["white"]["flipped_faces"], 0);
    }
    // Each curve's target polyline is the template's on both hemispheres.
    let polylines = |name: &str| {
        let m = read_mesh(&dir.path().join(name).join("landmarks.vtp")).unwrap();
        let is_target = m.point_array("is_target").unwrap().values.clone();
        m.lines
            .iter()
            .filter(|l| is_target[l[0]] == 1.0)
            .map(|l| [m.points[l[0]], m.points[*l.last().unwrap()]])
            .collect::<Vec<_>>()
    };
    assert_eq!(polylines("left"), polylines("right"));
    // Resampling the left hemisphere onto itself gives its data back on every patch vertex.
    let back = dir.path().join("back.func.gii");
    let curv = data.join("curv_left.gii.gz");
    let (a, b) = (dir.path().join("left"), dir.path().join("right"));
    bhf_ok(&[
        "resample",
        "--from",
        path_str(&a),
        "--to",
        path_str(&a),
        "--data",
        path_str(&curv),
        "--output",
        path_str(&back),
    ]);
    let original = bhf_io::read_vertex_data(&curv).unwrap()[0].values.clone();
    let same = bhf_io::read_vertex_data(&back).unwrap()[0].values.clone();
    let flat = read_mesh(&a.join("flat.vtp")).unwrap();
    let mut on_patch = vec![false; original.len()];
    for &v in &flat.point_array("surface_vertex").unwrap().values {
        on_patch[v as usize] = true;
    }
    let mut compared = 0;
    for v in 0..original.len() {
        if same[v].is_nan() {
            assert!(
                !on_patch[v],
                "vertex {v}: NaN only where the cut took it away"
            );
        } else {
            assert!(
                (same[v] - original[v] as f32 as f64).abs() <= 1e-9,
                "vertex {v}"
            );
            compared += 1;
        }
    }
    assert!(compared > 9900);
    // Left → right → left: the round trip's error.
    let there = dir.path().join("there.func.gii");
    bhf_ok(&[
        "resample",
        "--from",
        path_str(&a),
        "--to",
        path_str(&b),
        "--data",
        path_str(&curv),
        "--output",
        path_str(&there),
    ]);
    bhf_ok(&[
        "resample",
        "--from",
        path_str(&b),
        "--to",
        path_str(&a),
        "--data",
        path_str(&there),
        "--output",
        path_str(&back),
    ]);
    let round = bhf_io::read_vertex_data(&back).unwrap()[0].values.clone();
    let errors: Vec<f64> = (0..original.len())
        .filter(|&v| round[v].is_finite())
        .map(|v| (round[v] - original[v]).abs())
        .collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    eprintln!(
        "left -> right -> left curvature: mean |error| {mean:.4} over {} vertices",
        errors.len()
    );
    assert!(mean < 0.05, "{mean}");
    // Bad inputs: data of another hemisphere's size, a targets file without a curve.
    let short = dir.path().join("short.func.gii");
    bhf_io::write_gifti_data(
        &short,
        &[bhf_io::DataArray::new("x", 1, vec![0.0; 100])],
        100,
    )
    .unwrap();
    assert_fails_with(
        &[
            "resample",
            "--from",
            path_str(&a),
            "--to",
            path_str(&b),
            "--data",
            path_str(&short),
            "--output",
            path_str(&there),
        ],
        &["short.func.gii", "100 values", "10242"],
    );
    // A summary that claims 10^13 surface vertices: refused before anything is allocated.
    let huge = dir.path().join("huge");
    std::fs::create_dir_all(&huge).unwrap();
    std::fs::copy(a.join("flat.vtp"), huge.join("flat.vtp")).unwrap();
    let mut summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    summary["surface_vertices"] = serde_json::json!(10_000_000_000_000u64);
    std::fs::write(huge.join("summary.json"), summary.to_string()).unwrap();
    assert_fails_with(
        &[
            "resample",
            "--from",
            path_str(&a),
            "--to",
            path_str(&huge),
            "--data",
            path_str(&curv),
            "--output",
            path_str(&there),
        ],
        &["huge/summary.json", "10000000000000", "does not fit"],
    );
    // NaN in the data is told apart from the medial wall.
    let holes = dir.path().join("holes.func.gii");
    let with_nan: Vec<f64> = original
        .iter()
        .enumerate()
        .map(|(v, &x)| if v % 7 == 0 { f64::NAN } else { x })
        .collect();
    bhf_io::write_gifti_data(&holes, &[bhf_io::DataArray::new("x", 1, with_nan)], 10242).unwrap();
    let told = bhf_ok(&[
        "resample",
        "--from",
        path_str(&a),
        "--to",
        path_str(&a),
        "--data",
        path_str(&holes),
        "--output",
        path_str(&there),
    ]);
    assert_eq!(told["medial_wall_vertices"], 10242 - 9970);
    assert!(told["not_a_number_vertices"].as_u64().unwrap() >= 9970 / 7);
    let partial = dir.path().join("partial.json");
    let mut t: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&targets).unwrap()).unwrap();
    t["curves"].as_object_mut().unwrap().remove("calcarine");
    std::fs::write(&partial, t.to_string()).unwrap();
    let missing = named_config(
        dir.path(),
        "missing",
        &hemisphere("left", "lh"),
        &format!("targets = \"{}\"", path_str(&partial)),
    );
    assert_fails_with(&["run", path_str(&missing)], &["partial.json", "calcarine"]);
}

#[test]
fn the_registration_job_tables_both_alignments_and_draws_them() {
    let dir = tempfile::tempdir().unwrap();
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    // The shipped configs, their paths made absolute.
    let copy = |name: &str| {
        let text = std::fs::read_to_string(format!("{root}/configs/{name}"))
            .unwrap()
            .replace("\"data/", &format!("\"{root}/data/"));
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path
    };
    let (fixed, moving) = (
        copy("cortex_fsaverage5_named.toml"),
        copy("cortex_fsaverage5_right_named.toml"),
    );
    let config = dir.path().join("registration.toml");
    std::fs::write(
        &config,
        format!(
            "job = \"registration\"\noutput_dir = \"{}\"\nfixed = \"{}\"\nmoving = \"{}\"\nfixed_data = \"{root}/data/fsaverage5/curv_left.gii.gz\"\nmoving_data = \"{root}/data/fsaverage5/curv_right.gii.gz\"\n",
            path_str(&dir.path().join("out")),
            path_str(&fixed),
            path_str(&moving)
        ),
    )
    .unwrap();
    let s = bhf_ok(&["run", path_str(&config)]);
    let rows = s["alignment"].as_array().unwrap();
    assert_eq!(rows[0]["maps"], "conformal");
    assert_eq!(rows[1]["maps"], "landmarks");
    // With the landmarks every named curve lies on the shared target: no distance left (but
    // for the chords of a curve whose target is an arc cutting its corners: 1.6e-5 here); and
    // the curvature lines up better than through the conformal maps alone.
    assert!(rows[1]["mean_curve_distance"].as_f64().unwrap() <= 1e-4);
    assert!(rows[0]["mean_curve_distance"].as_f64().unwrap() > 0.01);
    assert!(rows[1]["data_correlation"].as_f64() > rows[0]["data_correlation"].as_f64());
    for f in [
        "registration.png",
        "targets.json",
        "summary.json",
        "fixed/flat.vtp",
        "moving/flat.vtp",
    ] {
        assert!(dir.path().join("out").join(f).exists(), "{f}");
    }
}

/// Every disk shows anterior to the left and dorsal up on a left hemisphere and a mirrored
/// right one, anterior to the right on a right one seen as it is, with or without a landmark
/// set: the surface's most anterior and most dorsal cortex vertices land there.
#[test]
fn every_disk_shows_anterior_left_and_dorsal_up() {
    let dir = tempfile::tempdir().unwrap();
    let data = data_dir();
    let d = |f: &str| path_str(&data.join(f)).to_string();
    let hemisphere = |side: &str, hemi: &str| {
        format!(
            "white = \"{}\"\nsphere = \"{}\"\nsulc = \"{}\"\nmedial_wall = {{ thickness = \"{}\" }}\nhemi = \"{hemi}\"",
            d(&format!("white_{side}.gii.gz")),
            d(&format!("sphere_{side}.gii.gz")),
            d(&format!("sulc_{side}.gii.gz")),
            d(&format!("thick_{side}.gii.gz"))
        )
    };
    let cases = [
        ("left", "lh", "", -1.0),
        ("right", "rh", "mirror = true", -1.0),
        ("right", "rh", "", 1.0),
    ];
    for (side, hemi, extra, anterior_x) in cases {
        let name = format!("{side}{}", if extra.is_empty() { "" } else { "_mirrored" });
        let config = named_config(dir.path(), &name, &hemisphere(side, hemi), extra);
        bhf_ok(&["run", path_str(&config)]);
        let white = bhf_io::read_surface(&data.join(format!("white_{side}.gii.gz"))).unwrap();
        let thick = bhf_io::read_vertex_data(&data.join(format!("thick_{side}.gii.gz"))).unwrap();
        let flat = bhf_io::read_surface(&dir.path().join(&name).join("flat.surf.gii")).unwrap();
        // The mean disk position of the 5 % most anterior (RAS y) and most dorsal (RAS z)
        // cortex vertices.
        let toward = |axis: usize| {
            let mut cortex: Vec<usize> = (0..white.points.len())
                .filter(|&v| thick[0].values[v] > 0.0)
                .collect();
            cortex.sort_by(|&a, &b| white.points[b][axis].total_cmp(&white.points[a][axis]));
            let top = &cortex[..cortex.len() / 20];
            let sum = top.iter().fold([0.0, 0.0], |s, &v| {
                [s[0] + flat.points[v][0], s[1] + flat.points[v][1]]
            });
            sum.map(|x| x / top.len() as f64)
        };
        let (anterior, dorsal) = (toward(1), toward(2));
        eprintln!("{name}: anterior at {anterior:?}, dorsal at {dorsal:?}");
        // The crushed conformal disk keeps them near its centre: their directions count.
        let ok =
            anterior[0] * anterior_x > 2.0 * anterior[1].abs() && dorsal[1] > 2.0 * dorsal[0].abs();
        assert!(ok, "{name}: anterior at {anterior:?}, dorsal at {dorsal:?}");
    }
}

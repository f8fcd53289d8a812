//! The bad inputs, files and interruptions real batch jobs meet: each is refused on one line
//! naming the file and the problem, with exit code 1 (130/143 for signals), no panic, no abort,
//! and nothing left behind.

use super::{bhf, cortex_config, path_str};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Every entry under `dir`, hidden ones too, as paths relative to it.
fn tree(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            found.push(path.strip_prefix(dir).unwrap().display().to_string());
            if path.is_dir() {
                stack.push(path);
            }
        }
    }
    found.sort();
    found
}

/// Asserts exit code 1 and exactly one line on stderr, holding each of `expect`.
fn assert_one_line(out: &std::process::Output, expect: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.contains("INFO")).collect();
    assert_eq!(lines.len(), 1, "not one line: {stderr}");
    for e in expect {
        assert!(lines[0].contains(e), "lacks '{e}': {stderr}");
    }
}

#[test]
fn an_output_in_the_way_leaves_no_partial_set() {
    let dir = tempfile::tempdir().unwrap();
    let config = cortex_config(dir.path(), &[]);
    std::fs::create_dir_all(dir.path().join("out/flat.png")).unwrap();
    let out = bhf(&["run", path_str(&config)]);
    assert_one_line(&out, &["flat.png", "is a folder"]);
    assert_eq!(tree(&dir.path().join("out")), ["flat.png"]);
}

/// Starts the main job with `edit`, waits until `ready` says so of the output folder, sends
/// `signal`, and checks the exit code, the message and that nothing is left.
fn interrupt(signal: &str, code: i32, edit: &[(&str, &str)], ready: impl Fn(&Path) -> bool) {
    let dir = tempfile::tempdir().unwrap();
    let config = cortex_config(dir.path(), edit);
    let child = Command::new(env!("CARGO_BIN_EXE_bhf"))
        .args(["run", path_str(&config)])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !ready(dir.path()) {
        assert!(start.elapsed() < Duration::from_secs(300), "never ready");
        std::thread::sleep(Duration::from_millis(1));
    }
    let kill = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(code),
        "{signal}: {:?} {stderr}",
        out.status
    );
    assert!(
        stderr.contains(&format!("interrupted by SIG{signal}")),
        "{stderr}"
    );
    assert_eq!(tree(dir.path()), ["cortex.toml"], "{signal}: left behind");
}

#[test]
fn an_interrupt_while_solving_or_writing_leaves_nothing_and_says_so() {
    // While solving: the run has read its config and is working (no folder yet).
    let started = Instant::now();
    // Subdivided once, so it is still solving well after 300 ms.
    let finer = [("mode = \"stitched\"", "mode = \"stitched\"\nsubdivide = 1")];
    interrupt("INT", 130, &finer, |_| {
        started.elapsed() > Duration::from_millis(300)
    });
    // While writing: the staging folder exists beside the output folder's files.
    let staging = |d: &Path| {
        std::fs::read_dir(d.join("out")).is_ok_and(|mut e| {
            e.any(|f| {
                f.unwrap()
                    .file_name()
                    .to_string_lossy()
                    .starts_with(".bhf-output-")
            })
        })
    };
    interrupt("TERM", 143, &[], staging);
}

/// Runs `bhf args` in `dir` and asserts the one-line refusal and that `dir` holds only `keep`.
fn refused_in(dir: &Path, args: &[&str], expect: &[&str], keep: &[&str]) {
    let out = bhf(args);
    assert_one_line(&out, expect);
    let mut keep: Vec<String> = keep.iter().map(|s| s.to_string()).collect();
    keep.sort();
    assert_eq!(tree(dir), keep, "{args:?}: left behind");
}

#[test]
fn sizes_and_counts_that_cannot_work_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let input = d.join("in.vtp");
    super::grid_map_file(&input, 8, |p| p, |p| p[0].abs() < 0.3 && p[1].abs() < 0.3);
    let out = d.join("out/o.vtp");
    let (i, o) = (path_str(&input), path_str(&out));
    let cases: [(&[&str], &[&str]); 7] = [
        (
            &[
                "inpaint",
                "--input",
                i,
                "--output",
                o,
                "--max-iterations",
                "0",
            ],
            &["in.vtp", "max_iterations is 0"],
        ),
        (
            &[
                "refine",
                "--input",
                i,
                "--output",
                o,
                "--factor",
                "2",
                "--max-iterations",
                "0",
            ],
            &["in.vtp", "max_iterations is 0"],
        ),
        (
            &["refine", "--input", i, "--output", o, "--fine", "0"],
            &["fine grid", "between 1 and 4096", "got 0"],
        ),
        (
            &["refine", "--input", i, "--output", o, "--factor", "100000"],
            &["fine grid", "got 800000"],
        ),
        (
            &["refine", "--input", i, "--output", o, "--fine", "600000"],
            &["fine grid", "got 600000"],
        ),
        (
            &["--threads", "100000", "grid", "--n", "4", "--output", o],
            &["--threads", "between 1 and 1024"],
        ),
        (&["grid", "--n", "0", "--output", o], &["--n", "got 0"]),
    ];
    for (args, expect) in cases {
        refused_in(d, args, expect, &["in.vtp"]);
    }
}

/// The shipped cortex config in `dir`, edited, and its refusal: one line naming the config
/// and holding `expect`; no output folder.
fn cortex_refuses(edit: &[(&str, &str)], expect: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let config = cortex_config(dir.path(), edit);
    let out = bhf(&["run", path_str(&config)]);
    let mut expect = expect.to_vec();
    expect.push("cortex.toml");
    assert_one_line(&out, &expect);
    assert_eq!(tree(dir.path()), ["cortex.toml"], "{expect:?}: left behind");
}

#[test]
fn a_cortex_config_with_values_that_cannot_work_is_refused_by_key() {
    let groups = "groups = [[0, 1, 2], [3, 4]]";
    let with = |extra: &str| format!("{groups}\n{extra}");
    let cases: [(String, &[&str]); 13] = [
        (
            "groups = [[0, 1, 2, 3, 4], []]".into(),
            &["group 1 is empty"],
        ),
        (with("region_radius = 0"), &["region_radius", "got 0"]),
        (with("region_radius = -0.1"), &["region_radius", "got -0.1"]),
        (with("region_radius = nan"), &["region_radius", "got NaN"]),
        (
            with("subdivide = 30"),
            &["subdivide", "at most 4", "got 30"],
        ),
        (
            with("[bands]\nmax_iterations = 0"),
            &["bands.max_iterations"],
        ),
        (
            with("[bands]\nstep.max_abs_mu = 1.5"),
            &["bands.step.max_abs_mu"],
        ),
        (
            with("[bands]\ntv.penalty = 0"),
            &["bands.tv.penalty must be positive"],
        ),
        (
            with("[bands]\nstall_tolerance = nan"),
            &["bands.stall_tolerance"],
        ),
        (
            with("measures = { \"cortical thickness\" = \"t.gii\" }"),
            &["measures", "letters and digits", "cortical thickness"],
        ),
        (
            with("measures = [\"sulc\"]"),
            &["measures", "`sulc`", "already"],
        ),
        (
            with("measures = [\"thickness\"]"),
            &["measures", "FreeSurfer `subject`", "thickness = FILE"],
        ),
        (
            with("template_surfaces = [\"white\", \"pial\", \"white\"]"),
            &["template_surfaces", "\"white\" is named twice"],
        ),
    ];
    for (edit, expect) in cases {
        cortex_refuses(&[(groups, &edit)], expect);
    }
    cortex_refuses(
        &[
            ("inflated = ", "# inflated = "),
            (groups, &with("template_surfaces = [\"inflated\"]")),
        ],
        &["needs `inflated`", "`template_surfaces` names `inflated`"],
    );
}

#[test]
fn targets_that_cannot_be_reached_are_refused_before_solving() {
    let a = "trace = [7692, 8268]";
    let b = "trace = [867, 7455]";
    let target = |t: &str| format!("{a}\ntarget = {t}");
    let cases: [(String, &[&str]); 4] = [
        (target("[[0.1, 0.2]]"), &["sulcus_a", "1 point"]),
        (
            target("[[0.1, nan], [0.2, 0.3]]"),
            &["sulcus_a", "point 0 is not finite"],
        ),
        (
            target("[[0.1, 0.2], [1.5, 0.3]]"),
            &["sulcus_a", "point 1", "outside the open unit disk"],
        ),
        (
            target("[[0.1, 0.2], [0.3, 0.2], [0.3, 0.4], [0.2, 0.1]]"),
            &["sulcus_a", "crosses itself"],
        ),
    ];
    for (edit, expect) in cases {
        cortex_refuses(&[(a, &edit)], expect);
    }
    let across = [
        (a, target("[[-0.9, 0.0], [0.9, 0.0]]")),
        (b, format!("{b}\ntarget = [[0.0, -0.9], [0.0, 0.9]]")),
    ];
    let edit: Vec<(&str, &str)> = across.iter().map(|(k, v)| (*k, v.as_str())).collect();
    cortex_refuses(&edit, &["sulcus_a and sulcus_b cross"]);
}

#[test]
fn a_curve_that_turns_back_is_refused_by_name_and_surface_vertex() {
    // 1650 is a neighbour of 7692 on fsaverage5.
    cortex_refuses(
        &[("trace = [7692, 8268]", "vertices = [7692, 1650, 7692]")],
        &["sulcus_a visits vertex 7692 twice"],
    );
}

#[test]
fn config_and_usage_errors_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "job = \"refine\"\ninput = \"a.vtp\n").unwrap();
    assert_one_line(
        &bhf(&["run", path_str(&bad)]),
        &["bad.toml", "line 2, column 15", "invalid basic string"],
    );
    std::fs::write(
        &bad,
        "job = \"refine\"\ninput = \"a\"\noutput = \"b\"\n[options]\nsolver = \"flow\"\n",
    )
    .unwrap();
    assert_one_line(
        &bhf(&["run", path_str(&bad)]),
        &["bad.toml", "in `options.solver`", "unknown variant `flow`"],
    );
    std::fs::write(
        &bad,
        "job = \"inpaint_experiment\"\noutput_dir = \"o\"\nn = 16\nhole_half_width = 0.2\n[options]\nsolver = \"lbs\"\n",
    )
    .unwrap();
    assert_one_line(
        &bhf(&["run", path_str(&bad)]),
        &["bad.toml", "options.solver", "runs both solvers"],
    );
    for args in [
        &["refine", "--bogus", "3"][..],
        &["frobnicate"],
        &["refine", "--input"],
    ] {
        let out = bhf(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains("see bhf --help"), "{stderr}");
    }
    // The one line still names what is missing or what was meant.
    for (args, expect) in [
        (&["run"][..], "<CONFIG>"),
        (&["plan", "x.toml"], "--work"),
        (&["runn"], "a similar subcommand exists: 'run'"),
    ] {
        let out = bhf(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains(expect), "{args:?}: {stderr}");
    }
}

#[test]
fn logs_redirected_to_a_file_carry_no_colour_escapes() {
    let dir = tempfile::tempdir().unwrap();
    let config = cortex_config(dir.path(), &[]);
    let out = bhf(&["run", path_str(&config)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("INFO"), "{stderr}");
    assert!(
        !stderr.contains('\u{1b}'),
        "colour escapes in a redirected log: {stderr:?}"
    );
}

#[test]
fn a_map_is_written_as_gifti_and_an_unwritable_name_is_refused_by_its_own_path() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let grid = d.join("g.vtp");
    let g = path_str(&grid);
    let made = bhf(&["grid", "--n", "8", "--mu-of", "bump", "--output", g]);
    assert!(made.status.success());
    let gii = d.join("map.gii");
    let out = bhf(&["reconstruct", "--input", g, "--output", path_str(&gii)]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let map = bhf_io::read_surface(&gii).unwrap();
    assert_eq!((map.points.len(), map.triangles.len()), (81, 128));
    assert_eq!(map.point_array("f").unwrap().components, 3);
    assert_eq!(map.cell_array("mu").unwrap().components, 2);
    super::assert_map_arrays(&map, &["mu", "abs_mu", "jacobian"]);
    for (name, expect) in [
        (
            "map.vtu",
            "writing .vtu is not supported; write .vtp, .vtk or .gii",
        ),
        ("sub/map.obj", "it must end in .vtp, .vtk or .gii"),
    ] {
        let path = d.join(name);
        let out = bhf(&["reconstruct", "--input", g, "--output", path_str(&path)]);
        assert_one_line(&out, &[path_str(&path), expect]);
    }
    assert_eq!(tree(d), ["g.vtp", "map.gii"]);
}

#[test]
fn a_nan_in_the_sulcal_depth_or_a_surface_of_another_mesh_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/fsaverage5");
    let mut sulc =
        bhf_io::read_vertex_data(Path::new(&format!("{data}/sulc_left.gii.gz"))).unwrap();
    sulc[0].values[100] = f64::NAN;
    let nan = d.join("sulc_nan.func.gii");
    bhf_io::write_gifti_data(&nan, &sulc, 10242).unwrap();
    let grid = d.join("grid.vtp");
    let g = bhf_mesh::grid(4);
    let mesh = bhf_io::MeshData {
        points: g.positions().to_vec(),
        triangles: g.faces().to_vec(),
        ..Default::default()
    };
    bhf_io::write_mesh(&grid, &mesh).unwrap();
    let cases = [
        (
            format!("{data}/sulc_left.gii.gz"),
            nan,
            "the value at vertex 100 is not a number",
        ),
        (format!("{data}/pial_left.gii.gz"), grid, "25 vertices, but"),
    ];
    for (from, to, expect) in cases {
        let config = cortex_config(d, &[(from.as_str(), path_str(&to))]);
        let out = bhf(&["run", path_str(&config)]);
        assert_one_line(&out, &[path_str(&to), expect]);
        assert!(
            !d.join("out").exists(),
            "{expect}: an output folder was made"
        );
    }
}

/// A FreeSurfer subject's mistakes are named by the file at fault, not by `?h.white`.
#[test]
fn a_subjects_wrong_sphere_or_medial_wall_is_named_by_its_own_file() {
    let dir = tempfile::tempdir().unwrap();
    let subject = dir.path().join("bert");
    super::freesurfer_subject(&subject);
    let files = format!(
        "subject = {{ freesurfer = \"{}\", hemi = \"lh\" }}",
        path_str(&subject)
    );
    let config = super::named_config(dir.path(), "bert", &files, "");
    let run = || bhf(&["run", path_str(&config)]);
    // A sphere with every vertex at the origin.
    let sphere = subject.join("surf/lh.sphere.reg");
    let mut s = bhf_io::read_surface(&sphere).unwrap();
    s.points.iter_mut().for_each(|p| *p = [0.0; 3]);
    super::freesurfer_surface(&sphere, &s);
    assert_one_line(
        &run(),
        &["lh.sphere.reg", "not a sphere centred at the origin"],
    );
    // No sphere at all: where it was looked for.
    std::fs::remove_file(&sphere).unwrap();
    assert_one_line(
        &run(),
        &["has neither surf/lh.sphere.reg nor surf/lh.sphere"],
    );
    // No cortex label, and a thickness of 0 everywhere.
    std::fs::remove_file(subject.join("label/lh.cortex.label")).unwrap();
    let thickness = subject.join("surf/lh.thickness");
    bhf_io::write_curv(&thickness, &vec![0.0; 10242], 20480).unwrap();
    assert_one_line(
        &run(),
        &["lh.thickness", "every vertex is on the medial wall"],
    );
    assert!(!dir.path().join("bert").join("flat.vtp").exists());
}

#[test]
fn a_left_hemisphere_said_to_be_right_is_warned_of() {
    let dir = tempfile::tempdir().unwrap();
    let config = cortex_config(dir.path(), &[("hemi = \"lh\"", "hemi = \"rh\"")]);
    let work = dir.path().join("work");
    let out = bhf(&["plan", path_str(&config), "--work", path_str(&work)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("as on a left hemisphere, but hemi = \"rh\""),
        "{stderr}"
    );
    let right = cortex_config(dir.path(), &[]);
    let out = bhf(&["plan", path_str(&right), "--work", path_str(&work)]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("WARN"));
}

#[test]
fn messages_name_what_the_user_gave() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let grid = d.join("g.vtp");
    bhf(&[
        "grid",
        "--n",
        "16",
        "--mu-of",
        "bump",
        "--output",
        path_str(&grid),
    ]);
    // An output under a file: that file named, not the hidden staging folder.
    std::fs::write(d.join("afile"), "x").unwrap();
    let under = d.join("afile/map.vtp");
    let out = bhf(&[
        "reconstruct",
        "--input",
        path_str(&grid),
        "--output",
        path_str(&under),
    ]);
    assert_one_line(&out, &["afile is a file, not a folder"]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains(".bhf-output"));
    // --factor as given, beside the fine size it asks for.
    let fine = d.join("fine.vtp");
    let out = bhf(&[
        "refine",
        "--input",
        path_str(&grid),
        "--factor",
        "1000",
        "--output",
        path_str(&fine),
    ]);
    assert_one_line(&out, &["--factor 1000 on the 16-cell grid", "got 16000"]);
    // An absolute path that does not exist is not told about relative paths.
    let config = cortex_config(d, &[("sulc = \"", "sulc = \"/no/such")]);
    let out = bhf(&["run", path_str(&config)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("/no/such/"), "{stderr}");
    assert!(!stderr.contains("relative paths"), "{stderr}");
}

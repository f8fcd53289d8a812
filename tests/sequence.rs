//! End-to-end tests of `bhf run` with `job = "sequence"` (the paper's §5.2): the worked
//! example, the same inputs given as files, and bad inputs refused by name with nothing
//! written.

use super::{bhf, json, path_str};
use bhf_render::Image;
use std::path::{Path, PathBuf};

/// Writes a config: `job = "sequence"`, `output_dir`, then `rest`.
fn config(dir: &Path, name: &str, output_dir: &Path, rest: &str) -> PathBuf {
    let path = dir.join(name);
    let text = format!(
        "job = \"sequence\"\noutput_dir = \"{}\"\n{rest}",
        path_str(output_dir)
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// The shipped example's config with its output folder moved to `out`.
fn example_config(dir: &Path, out: &Path) -> PathBuf {
    let shipped =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/sequence_gingerbread.toml");
    let text = std::fs::read_to_string(shipped).unwrap();
    let moved: String = text
        .lines()
        .map(|l| {
            if l.starts_with("output_dir") {
                format!("output_dir = \"{}\"\n", path_str(out))
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let path = dir.join("example.toml");
    std::fs::write(&path, moved).unwrap();
    path
}

fn run_ok(config: &Path) -> serde_json::Value {
    let out = bhf(&["run", path_str(config)]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    json(&out.stdout)
}

fn row<'a>(s: &'a serde_json::Value, method: &str) -> &'a serde_json::Value {
    s["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["method"] == method)
        .unwrap_or_else(|| panic!("row {method}"))
}

#[test]
fn the_gingerbread_example_fills_the_bar_better_than_no_map_without_folds() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let s = run_ok(&example_config(dir.path(), &out));
    assert_eq!(s, json(&std::fs::read(out.join("summary.json")).unwrap()));
    let bhf_row = row(&s, "bhf");
    assert_eq!(bhf_row["flipped_faces"], 0);
    assert_eq!(bhf_row["visible_max_deviation_pixels"], 0.0);
    assert_eq!(s["inpainting"]["flipped_faces"], 0);
    assert!(s["inpainting"]["visible_max_deviation"].as_f64().unwrap() <= 1e-9);
    let rms = |m: &str| row(&s, m)["rms_error"].as_f64().unwrap();
    assert!(rms("bhf") < rms("naive"), "{s}");
    for m in ["linear", "cubic", "lbs"] {
        assert!(
            rms(m).is_finite() && row(&s, m)["flipped_faces"].is_u64(),
            "{m}"
        );
    }
    assert!(s["registration"]["correspondences"].as_u64().unwrap() >= 25);
    for name in [
        "map.vtp",
        "filled.png",
        "comparison.png",
        "summary.json",
        "frame1.png",
        "frame2.png",
        "mask.png",
        "correspondences.csv",
        "frame2_true.png",
    ] {
        assert!(out.join(name).is_file(), "{name}");
    }
    let map = bhf_io::read_mesh(&out.join("map.vtp")).unwrap();
    super::assert_map_arrays(&map, &["mu", "abs_mu", "jacobian"]);
}

#[test]
fn the_example_inputs_given_as_files_give_the_same_run() {
    let dir = tempfile::tempdir().unwrap();
    let example = dir.path().join("example");
    let first = run_ok(&example_config(dir.path(), &example));
    let files = inputs_of(&example, "");
    let again = run_ok(&config(
        dir.path(),
        "files.toml",
        &dir.path().join("again"),
        &format!("{files}[options]\nmu_fill = \"harmonic\"\n"),
    ));
    assert_eq!(first["rows"].as_array().unwrap().len(), 5);
    for (a, b) in first["rows"]
        .as_array()
        .unwrap()
        .iter()
        .zip(again["rows"].as_array().unwrap())
    {
        assert_eq!(a["method"], b["method"]);
        assert_eq!(a["rms_error"], b["rms_error"], "{}", a["method"]);
        assert_eq!(a["flipped_faces"], b["flipped_faces"]);
    }
    // Without the true frame 2 there is nothing to measure the fills against.
    let untruthful = inputs_of(&example, "").replace("truth = ", "# truth = ");
    let blind = run_ok(&config(
        dir.path(),
        "blind.toml",
        &dir.path().join("blind"),
        &untruthful,
    ));
    assert!(row(&blind, "bhf")["rms_error"].is_null());
    assert_eq!(row(&blind, "bhf")["flipped_faces"], 0);
}

/// Config lines naming the example's files in `dir`, with `name` (if any) replaced by
/// `bad.*` beside them.
fn inputs_of(dir: &Path, bad: &str) -> String {
    let key = |k: &str, file: &str| {
        let path = if k == bad {
            dir.join(format!("bad.{}", file.rsplit('.').next().unwrap()))
        } else {
            dir.join(file)
        };
        format!("{k} = \"{}\"\n", path_str(&path))
    };
    [
        key("frame1", "frame1.png"),
        key("frame2", "frame2.png"),
        key("mask", "mask.png"),
        key("correspondences", "correspondences.csv"),
        key("truth", "frame2_true.png"),
    ]
    .concat()
}

/// Runs with input `key` replaced by `bytes`; requires exit 1, one stderr line naming the
/// bad file and holding every word of `expect`, and no output folder.
fn refuse(dir: &Path, example: &Path, key: &str, bytes: &[u8], expect: &[&str]) {
    let ext = if key == "correspondences" {
        "csv"
    } else {
        "png"
    };
    let bad = example.join(format!("bad.{ext}"));
    std::fs::write(&bad, bytes).unwrap();
    let out_dir = dir.join(format!("out_{key}"));
    let cfg = config(dir, "bad.toml", &out_dir, &inputs_of(example, key));
    let out = bhf(&["run", path_str(&cfg)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{key}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{key}: {stderr}");
    assert!(stderr.contains(path_str(&bad)), "{key}: {stderr}");
    for word in expect {
        assert!(stderr.contains(word), "{key}: lacks {word:?}: {stderr}");
    }
    assert!(!out_dir.exists(), "{key}: an output was written");
}

#[test]
fn bad_inputs_are_refused_by_file_with_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let example = dir.path().join("example");
    run_ok(&example_config(dir.path(), &example));
    let (d, e) = (dir.path(), example.as_path());
    let png = |w: usize, h: usize, fill: [u8; 3]| Image::new(w, h, fill).to_png();
    refuse(
        d,
        e,
        "frame2",
        &png(100, 192, [0; 3]),
        &["100×192", "same size"],
    );
    refuse(d, e, "mask", &png(192, 190, [255; 3]), &["mask", "192×190"]);
    refuse(d, e, "mask", &png(192, 192, [0; 3]), &["occludes no pixel"]);
    refuse(
        d,
        e,
        "mask",
        &png(192, 192, [255; 3]),
        &["occludes every pixel"],
    );
    refuse(
        d,
        e,
        "truth",
        &png(10, 10, [0; 3]),
        &["true frame 2", "10×10"],
    );
    refuse(d, e, "frame1", b"not a png", &["not a readable PNG"]);
    // A small file that declares 10^10 pixels: refused before its buffer is allocated.
    let mut huge = png(1, 1, [0; 3]);
    huge[16..20].copy_from_slice(&100_000u32.to_be_bytes());
    huge[20..24].copy_from_slice(&100_000u32.to_be_bytes());
    let crc = crc32fast::hash(&huge[12..29]);
    huge[29..33].copy_from_slice(&crc.to_be_bytes());
    refuse(d, e, "frame1", &huge, &["100000 × 100000 pixels"]);
    refuse(
        d,
        e,
        "correspondences",
        b"x1,y1,x2,y2\n20,20,20,20\n30,30,200,30\n",
        &["line 3", "(200, 30)", "outside"],
    );
    refuse(
        d,
        e,
        "correspondences",
        b"20,20,20,20\n30,96,30,96\n",
        &["line 2", "inside the occlusion"],
    );
    refuse(
        d,
        e,
        "correspondences",
        b"20,20,20,20\n30;40;30;40\n",
        &["line 2", "4 comma-separated"],
    );
    refuse(d, e, "correspondences", b"", &["no correspondences"]);
}

#[test]
fn config_mistakes_are_refused_by_key() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let cases = [
        (
            "frame1 = \"a.png\"\n[example]\n",
            "`frame1` and `[example]`",
        ),
        ("cell_pixels = 0.5\n[example]\n", "`cell_pixels`"),
        ("[example]\nsize = 8\n", "`example.size`"),
        (
            "[example]\n[options]\nsolver = \"lbs\"\n",
            "`options.solver`",
        ),
        ("frame1 = \"a.png\"\n", "missing key `frame2`"),
    ];
    for (rest, expect) in cases {
        let cfg = config(dir.path(), "c.toml", &out, rest);
        let o = bhf(&["run", path_str(&cfg)]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{rest}: {stderr}");
        assert!(stderr.contains(expect), "{rest}: {stderr}");
        assert!(!out.exists(), "{rest}");
    }
    let missing = config(
        dir.path(),
        "m.toml",
        &out,
        "frame1 = \"nowhere/f1.png\"\nframe2 = \"f2.png\"\nmask = \"m.png\"\ncorrespondences = \"c.csv\"\n",
    );
    let o = bhf(&["run", path_str(&missing)]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("nowhere/f1.png: cannot read it"));
}

#[test]
fn outputs_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let files = ["map.vtp", "filled.png", "comparison.png"];
    let mut runs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("t{threads}"));
        let cfg = example_config(dir.path(), &out);
        let o = bhf(&["--threads", threads, "run", path_str(&cfg)]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        runs.push(files.map(|f| std::fs::read(out.join(f)).unwrap()));
    }
    for (k, name) in files.iter().enumerate() {
        assert!(
            runs[0][k] == runs[1][k],
            "{name} differs between 1 and 2 threads"
        );
    }
}

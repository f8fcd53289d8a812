//! The job's inputs: two frames and an occlusion mask (PNG), the marked correspondences
//! (CSV), and optionally the true frame 2; read from bytes and checked against each other so
//! that every problem is one line naming the file.

use anyhow::{bail, Context, Result};
use bhf_render::Image;
use std::path::Path;

/// One input file's name (as the user gave it, for messages) and contents.
#[derive(Debug, Clone)]
pub struct Source {
    pub name: String,
    pub bytes: Vec<u8>,
}

impl Source {
    pub fn read(path: &Path) -> Result<Self> {
        let name = path.display().to_string();
        let bytes = std::fs::read(path).with_context(|| format!("{name}: cannot read it"))?;
        Ok(Self { name, bytes })
    }
}

/// The input files of one run, unread.
#[derive(Debug, Clone)]
pub struct Sources {
    pub frame1: Source,
    pub frame2: Source,
    pub mask: Source,
    pub correspondences: Source,
    pub truth: Option<Source>,
}

/// A point marked in both frames, in pixel coordinates (see [`crate::ImageGrid`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correspondence {
    /// Its line in the CSV file (1-based), for messages.
    pub line: usize,
    pub frame1: [f64; 2],
    pub frame2: [f64; 2],
}

/// The checked inputs.
#[derive(Debug, Clone)]
pub struct Inputs {
    pub frame1: Image,
    /// Frame 2 as given: occluded where `occluded`.
    pub frame2: Image,
    /// `width × height` flags, row-major: the pixels of frame 2 the foreground hides.
    pub occluded: Vec<bool>,
    pub correspondences: Vec<Correspondence>,
    pub truth: Option<Image>,
    /// The correspondences file's name, for the registration's messages.
    pub correspondences_name: String,
}

/// Decodes and checks `sources`: equal sizes, a mask that hides some but not all pixels,
/// correspondences inside both images and visible in frame 2.
pub fn load(sources: &Sources) -> Result<Inputs> {
    let frame1 = decode_png(&sources.frame1)?;
    let frame2 = decode_png(&sources.frame2)?;
    let size = |img: &Image| format!("{}×{} pixels", img.width, img.height);
    if (frame2.width, frame2.height) != (frame1.width, frame1.height) {
        bail!(
            "{}: is {} but frame 1 ({}) is {}; the frames must have the same size",
            sources.frame2.name,
            size(&frame2),
            sources.frame1.name,
            size(&frame1)
        );
    }
    let same_size = |source: &Source, img: &Image, what: &str| -> Result<()> {
        if (img.width, img.height) != (frame1.width, frame1.height) {
            bail!(
                "{}: the {what} is {} but the frames are {}",
                source.name,
                size(img),
                size(&frame1)
            );
        }
        Ok(())
    };
    let mask_image = decode_png(&sources.mask)?;
    same_size(&sources.mask, &mask_image, "mask")?;
    let occluded = occlusion(&mask_image);
    let hidden = occluded.iter().filter(|&&o| o).count();
    if hidden == 0 {
        bail!(
            "{}: the mask occludes no pixel (occluded pixels are the bright ones); nothing to inpaint",
            sources.mask.name
        );
    }
    if hidden == occluded.len() {
        bail!(
            "{}: the mask occludes every pixel; nothing of frame 2 is visible to register",
            sources.mask.name
        );
    }
    let truth = match &sources.truth {
        Some(source) => {
            let img = decode_png(source)?;
            same_size(source, &img, "true frame 2")?;
            Some(img)
        }
        None => None,
    };
    let text = std::str::from_utf8(&sources.correspondences.bytes).map_err(|_| {
        anyhow::anyhow!(
            "{}: not a text file (expected CSV lines x1,y1,x2,y2)",
            sources.correspondences.name
        )
    })?;
    let correspondences = parse_correspondences(text)
        .map_err(|e| anyhow::anyhow!("{}: {e}", sources.correspondences.name))?;
    check_correspondences(&correspondences, &frame1, &occluded)
        .map_err(|e| anyhow::anyhow!("{}: {e}", sources.correspondences.name))?;
    Ok(Inputs {
        frame1,
        frame2,
        occluded,
        correspondences,
        truth,
        correspondences_name: sources.correspondences.name.clone(),
    })
}

/// The most pixels a frame may have (10,000 × 10,000): its buffer is allocated before the
/// pixels are read, and a 74-byte file may declare 10^10 of them.
const MAX_PIXELS: u64 = 100_000_000;

/// Decodes a PNG of any colour type and bit depth to 8-bit RGB (grey is repeated, alpha
/// ignored, 16-bit samples keep their high byte).
pub fn decode_png(source: &Source) -> Result<Image> {
    let fail = |e: png::DecodingError| anyhow::anyhow!("{}: not a readable PNG: {e}", source.name);
    let mut decoder = png::Decoder::new(std::io::Cursor::new(&source.bytes));
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder.read_info().map_err(fail)?;
    let (w, h) = (reader.info().width as u64, reader.info().height as u64);
    if w * h > MAX_PIXELS {
        bail!(
            "{}: the PNG declares {w} × {h} pixels; a frame may have at most {MAX_PIXELS}",
            source.name
        );
    }
    let mut buffer = vec![
        0;
        reader
            .output_buffer_size()
            .with_context(|| format!("{}: the PNG is too large", source.name))?
    ];
    let info = reader.next_frame(&mut buffer).map_err(fail)?;
    let (width, height) = (info.width as usize, info.height as usize);
    let channels = info.color_type.samples();
    let mut image = Image::new(width, height, [0, 0, 0]);
    for y in 0..height {
        let row = &buffer[y * info.line_size..][..width * channels];
        for x in 0..width {
            let px = &row[x * channels..][..channels];
            let rgb = if channels >= 3 {
                [px[0], px[1], px[2]]
            } else {
                [px[0]; 3]
            };
            image.set(x, y, rgb);
        }
    }
    Ok(image)
}

/// The occluded pixels of a mask image: those whose mean channel value is at least 128.
fn occlusion(mask: &Image) -> Vec<bool> {
    mask.pixels
        .iter()
        .map(|p| p.iter().map(|&c| u32::from(c)).sum::<u32>() >= 3 * 128)
        .collect()
}

/// Lines of four numbers `x1,y1,x2,y2`; an optional header line naming them, blank lines and
/// lines starting with `#` are skipped. Hand-written: the format has no quoting or escapes,
/// so a CSV crate would only add a dependency.
pub fn parse_correspondences(text: &str) -> Result<Vec<Correspondence>, String> {
    let mut out = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let (line, content) = (k + 1, raw.trim());
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = content.split(',').map(str::trim).collect();
        if out.is_empty() && fields == ["x1", "y1", "x2", "y2"] {
            continue;
        }
        if fields.len() != 4 {
            return Err(format!(
                "line {line}: expected 4 comma-separated numbers x1,y1,x2,y2, found {} field(s)",
                fields.len()
            ));
        }
        let mut numbers = [0.0; 4];
        for (slot, field) in numbers.iter_mut().zip(&fields) {
            *slot = field
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("line {line}: '{field}' is not a finite number"))?;
        }
        out.push(Correspondence {
            line,
            frame1: [numbers[0], numbers[1]],
            frame2: [numbers[2], numbers[3]],
        });
    }
    if out.is_empty() {
        return Err("no correspondences (expected CSV lines x1,y1,x2,y2)".into());
    }
    Ok(out)
}

/// Each point inside its image, and frame 2's point on a visible pixel.
fn check_correspondences(
    correspondences: &[Correspondence],
    frame: &Image,
    occluded: &[bool],
) -> Result<(), String> {
    let (w, h) = (frame.width as f64, frame.height as f64);
    let inside = |[x, y]: [f64; 2]| (-0.5..=w - 0.5).contains(&x) && (-0.5..=h - 0.5).contains(&y);
    for c in correspondences {
        for (point, which) in [(c.frame1, 1), (c.frame2, 2)] {
            if !inside(point) {
                return Err(format!(
                    "line {}: the frame-{which} point ({}, {}) is outside the {}×{} image (x in [-0.5, {}], y in [-0.5, {}])",
                    c.line, point[0], point[1], frame.width, frame.height, w - 0.5, h - 0.5
                ));
            }
        }
        let [x, y] = c.frame2.map(|v| v.round().max(0.0) as usize);
        let pixel = y.min(frame.height - 1) * frame.width + x.min(frame.width - 1);
        if occluded[pixel] {
            return Err(format!(
                "line {}: the frame-2 point ({}, {}) is inside the occlusion; correspondences must be visible in both frames",
                c.line, c.frame2[0], c.frame2[1]
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png_source(name: &str, img: &Image) -> Source {
        Source {
            name: name.into(),
            bytes: img.to_png(),
        }
    }

    fn sources(frame2: Image, mask: Image, csv: &str) -> Sources {
        Sources {
            frame1: png_source("f1.png", &Image::new(20, 10, [9, 9, 9])),
            frame2: png_source("f2.png", &frame2),
            mask: png_source("mask.png", &mask),
            correspondences: Source {
                name: "points.csv".into(),
                bytes: csv.as_bytes().to_vec(),
            },
            truth: None,
        }
    }

    fn bar_mask(w: usize, h: usize) -> Image {
        let mut m = Image::new(w, h, [0, 0, 0]);
        m.fill_rect(0, 4, w, 2, [255, 255, 255]);
        m
    }

    const CSV: &str = "x1,y1,x2,y2\n1,1,2,1.5\n\n# a comment\n15,8,14.5,8\n";

    fn error(s: &Sources) -> String {
        format!("{:#}", load(s).unwrap_err())
    }

    #[test]
    fn good_inputs_load_and_the_mask_is_its_bright_pixels() {
        let s = sources(Image::new(20, 10, [1, 2, 3]), bar_mask(20, 10), CSV);
        let inputs = load(&s).unwrap();
        assert_eq!(inputs.occluded.iter().filter(|&&o| o).count(), 40);
        assert!(inputs.occluded[4 * 20] && !inputs.occluded[3 * 20]);
        assert_eq!(inputs.correspondences.len(), 2);
        assert_eq!(inputs.correspondences[1].line, 5);
        assert_eq!(inputs.correspondences[1].frame2, [14.5, 8.0]);
        assert_eq!(inputs.frame2.get(3, 3), Some([1, 2, 3]));
    }

    #[test]
    fn every_bad_input_names_its_file_and_the_problem() {
        let ok_frame = || Image::new(20, 10, [1, 2, 3]);
        let cases: Vec<(Sources, &[&str])> = vec![
            (
                sources(Image::new(21, 10, [0; 3]), bar_mask(20, 10), CSV),
                &["f2.png", "21×10", "20×10", "same size"],
            ),
            (
                sources(ok_frame(), bar_mask(20, 11), CSV),
                &["mask.png", "20×11", "20×10"],
            ),
            (
                sources(ok_frame(), Image::new(20, 10, [0; 3]), CSV),
                &["mask.png", "no pixel"],
            ),
            (
                sources(ok_frame(), Image::new(20, 10, [255; 3]), CSV),
                &["mask.png", "every pixel"],
            ),
            (
                sources(ok_frame(), bar_mask(20, 10), "1,1,2,1.5\n1,1,20,3\n"),
                &["points.csv", "line 2", "frame-2 point (20, 3)", "outside"],
            ),
            (
                sources(ok_frame(), bar_mask(20, 10), "-1,1,2,1.5\n"),
                &["points.csv", "line 1", "frame-1 point (-1, 1)", "outside"],
            ),
            (
                sources(ok_frame(), bar_mask(20, 10), "1,1,2,1.5\n1,1,3,4.2\n"),
                &["points.csv", "line 2", "inside the occlusion"],
            ),
            (
                sources(ok_frame(), bar_mask(20, 10), "1,1,2\n"),
                &["points.csv", "line 1", "4 comma-separated", "3 field"],
            ),
            (
                sources(ok_frame(), bar_mask(20, 10), "1,1,2,nan\n"),
                &["points.csv", "line 1", "'nan'"],
            ),
            (
                sources(ok_frame(), bar_mask(20, 10), "x1,y1,x2,y2\n"),
                &["points.csv", "no correspondences"],
            ),
        ];
        for (s, expect) in cases {
            let e = error(&s);
            assert!(!e.contains('\n'), "one line: {e}");
            for word in expect {
                assert!(e.contains(word), "{e:?} lacks {word:?}");
            }
        }
        let mut s = sources(ok_frame(), bar_mask(20, 10), CSV);
        s.frame1.bytes.truncate(30);
        let e = error(&s);
        assert!(e.starts_with("f1.png: not a readable PNG"), "{e}");
    }

    #[test]
    fn grey_and_alpha_pngs_decode_to_rgb() {
        let mut bytes = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut bytes, 2, 1);
            encoder.set_color(png::ColorType::GrayscaleAlpha);
            let mut writer = encoder.write_header().unwrap();
            writer.write_image_data(&[10, 255, 200, 0]).unwrap();
        }
        let img = decode_png(&Source {
            name: "g.png".into(),
            bytes,
        })
        .unwrap();
        assert_eq!(img.pixels, vec![[10; 3], [200; 3]]);
    }
}

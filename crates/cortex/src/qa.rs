//! The main job's figures: `flat.png` (the flat map and its curves, simple) and `qa.png`, the
//! page a reader checks a subject by: the flat map with names, regions, cut and orientation;
//! the distortion (|μ|, area); each curve before and after matching; the curves on the brain
//! in lateral and medial views; the summary's key figures.

use crate::assemble::{Distortion, Outcome};
use crate::job::{Flatmap, Hemi, SurfaceKind};
use crate::orient::anterior_left;
use crate::prepare::Prepared;
use bhf_mesh::{TriMesh, C64};
use bhf_render::{
    category_color, colorbar, draw_face_field, draw_polyline, draw_scalar_field, draw_segments,
    hstack, mix, render_surface, text_size, titled, vstack, Camera, Colormap, Image, Rgb,
    SurfaceImage, View2, BLACK, WHITE,
};
use rayon::prelude::*;

/// Side of each map panel, pixels.
const PANEL: usize = 560;
const BAR_WIDTH: usize = 120;
const GAP: usize = 16;
/// Outline of the subproblem regions on the flat map.
const REGION_INK: Rgb = [255, 200, 0];
/// The inner side of the surface, seen through the hole of the medial wall.
const INSIDE: Rgb = [75, 75, 85];
/// Light tints of the regions on the 3D views (the curves keep the strong category colours).
const REGION_TINTS: [Rgb; 4] = [
    [255, 214, 90],
    [120, 200, 255],
    [255, 150, 190],
    [150, 235, 150],
];

/// The flat map by sulcal depth in the QA page's greys (dark = deep), each curve in its
/// colour over its target (a pale band) with its name, the orientation at the rim.
pub fn flat_figure(prepared: &Prepared, mesh: &TriMesh, map: &[C64]) -> Image {
    let points = plane(map);
    let view = View2::fit(&points, 900, 900, 0.02);
    let mut img = Image::new(900, 900, WHITE);
    let range = sulc_range(&prepared.sulc);
    draw_scalar_field(
        &mut img,
        &view,
        &prepared.faces,
        &points,
        &prepared.sulc,
        range,
        Colormap::Greys,
    );
    // The cut (the disk's rim, where the medial wall was), drawn as the QA page does.
    for rim in mesh.topology().boundary_loops() {
        let mut line: Vec<[f64; 2]> = rim.iter().map(|&v| points[v]).collect();
        line.push(points[rim[0]]);
        draw_polyline(&mut img, &view, &line, BLACK, 2.5);
    }
    let mut labels = Labels::default();
    orientation_marks(&mut img, &view, &mut labels, prepared);
    for (c, curve) in prepared.curves.iter().enumerate() {
        let pale = mix(category_color(c), WHITE, 0.6);
        draw_polyline(&mut img, &view, &curve.targets, pale, 9.0);
        let line: Vec<[f64; 2]> = curve.vertices.iter().map(|&v| points[v]).collect();
        draw_polyline(&mut img, &view, &line, category_color(c), 2.5);
        let mid = line[line.len() / 2];
        labels.place(
            &mut img,
            offset(view.to_pixel(mid), 0.0, -16.0),
            &curve.name,
            category_color(c),
        );
    }
    let bar = colorbar(BAR_WIDTH, 900, range, Colormap::Greys, "sulc");
    titled(
        &hstack(&[img, bar], GAP, WHITE),
        &format!(
            "{}: sulcal depth (dark = deep); curves on their targets (pale bands); black: the cut",
            who(prepared)
        ),
        BLACK,
        WHITE,
        2,
    )
}

/// The QA page; `abs_mu` and `log_area` are the map's per-face |μ| and log area ratio.
pub fn qa_figure(
    prepared: &Prepared,
    mesh: &TriMesh,
    outcome: &Outcome,
    distortion: &Distortion,
    abs_mu: &[f64],
    log_area: &[f64],
) -> Image {
    let page = Page::new(prepared, mesh, outcome);
    // Each panel draws every face of the surface on its own: drawn side by side, a row at a
    // time (a page's panels all held at once raised the peak by 15 MB at 10k vertices), the
    // page takes about as long as the other outputs together instead of twice as long.
    let row = |panels: [&(dyn Fn() -> Image + Sync); 3]| {
        let drawn: Vec<Image> = panels.into_par_iter().map(|draw| draw()).collect();
        hstack(&drawn, GAP, WHITE)
    };
    let top = row([&|| page.sulc_panel(), &|| page.mu_panel(abs_mu), &|| {
        page.area_panel(log_area)
    }]);
    let bottom = row([
        &|| page.before_after_panel(),
        &|| page.brain_panel(true),
        &|| page.brain_panel(false),
    ]);
    let figures = text_block(&key_figures(prepared, outcome, distortion), 2);
    let body = vstack(&[top, bottom, figures], GAP, WHITE);
    let hemi = match prepared.hemi {
        Some(Hemi::Lh) => "left hemisphere",
        Some(Hemi::Rh) => "right hemisphere",
        None => "hemisphere (no `hemi` given)",
    };
    let hemi = if prepared.mirror {
        format!("{hemi}, mirrored (x → −x)")
    } else {
        hemi.to_string()
    };
    let title = format!(
        "{}, {hemi}: landmark-matching map, {}, {}",
        who(prepared),
        counted(prepared.curves.len(), "curve"),
        counted(prepared.plan.subproblems.len(), "subproblem")
    );
    let page = titled(&body, &title, BLACK, WHITE, 3);
    pad(&page, GAP)
}

/// The four directions at the disk's rim, where the disk's orientation puts them
/// (`crate::orient`): anterior left and dorsal up, anterior right on a right hemisphere seen
/// as it is.
fn orientation_marks(img: &mut Image, view: &View2, labels: &mut Labels, prepared: &Prepared) {
    let ahead = if anterior_left(prepared.hemi, prepared.mirror) {
        -1.0
    } else {
        1.0
    };
    let marks = [
        ([0.88 * ahead, 0.0], "anterior"),
        ([-0.88 * ahead, 0.0], "posterior"),
        ([0.0, 0.93], "dorsal"),
        ([0.0, -0.93], "ventral"),
    ];
    for (at, word) in marks {
        labels.place(img, view.to_pixel(at), word, BLACK);
    }
}

/// Whose map the page shows: the BIDS participant, else the config's name, else the output
/// folder.
fn who(prepared: &Prepared) -> String {
    let p = &prepared.provenance;
    match (&p.participant, &p.config) {
        (Some(label), _) => format!("sub-{label}"),
        (None, Some(config)) => std::path::Path::new(config)
            .file_stem()
            .map_or_else(|| config.clone(), |s| s.to_string_lossy().into_owned()),
        (None, None) => prepared.output_dir.clone(),
    }
}

/// `n` things, in the singular for one.
fn counted(n: usize, thing: &str) -> String {
    format!("{n} {thing}{}", if n == 1 { "" } else { "s" })
}

/// What every panel of the page shares.
struct Page<'a> {
    prepared: &'a Prepared,
    /// The patch ([`Prepared::mesh`]): its edges and their faces.
    mesh: &'a TriMesh,
    points: Vec<[f64; 2]>,
    /// Region (subproblem) of each face, if any.
    face_region: Vec<Option<usize>>,
}

impl<'a> Page<'a> {
    fn new(prepared: &'a Prepared, mesh: &'a TriMesh, outcome: &Outcome) -> Self {
        let mut face_region = vec![None; prepared.faces.len()];
        for s in &prepared.plan.subproblems {
            for &f in &s.region_faces {
                if let Some(slot) = face_region.get_mut(f) {
                    *slot = Some(s.id);
                }
            }
        }
        Page {
            prepared,
            mesh,
            points: plane(&outcome.map),
            face_region,
        }
    }

    /// Segments of the edges `keep(faces of the edge)` selects, in the disk.
    fn segments(&self, keep: impl Fn(&[usize]) -> bool) -> Vec<[[f64; 2]; 2]> {
        let topology = self.mesh.topology();
        topology
            .edges()
            .iter()
            .zip(topology.edge_faces())
            .filter_map(|(&[a, b], sides)| {
                let (mut faces, mut count) = ([0; 2], 0);
                for &f in sides.iter().flatten() {
                    faces[count] = f;
                    count += 1;
                }
                keep(&faces[..count]).then(|| [self.points[a], self.points[b]])
            })
            .collect()
    }

    fn cut(&self) -> Vec<[[f64; 2]; 2]> {
        self.segments(|faces| faces.len() == 1)
    }

    fn disk_view(&self) -> View2 {
        View2::fit(&self.points, PANEL, PANEL, 0.05)
    }

    fn sulc_panel(&self) -> Image {
        let mut labels = Labels::default();
        let p = self.prepared;
        let view = self.disk_view();
        let mut img = Image::new(PANEL, PANEL, WHITE);
        let range = sulc_range(&p.sulc);
        let (faces, points) = (&p.faces, &self.points);
        draw_scalar_field(
            &mut img,
            &view,
            faces,
            points,
            &p.sulc,
            range,
            Colormap::Greys,
        );
        for s in &p.plan.subproblems {
            let outline = self.segments(|faces| {
                let inside = faces.iter().filter(|&&f| self.face_region[f] == Some(s.id));
                inside.count() == 1
            });
            draw_segments(&mut img, &view, &outline, REGION_INK, 2.5);
        }
        draw_segments(&mut img, &view, &self.cut(), BLACK, 2.5);
        for (c, curve) in p.curves.iter().enumerate() {
            let line: Vec<[f64; 2]> = curve.vertices.iter().map(|&v| points[v]).collect();
            draw_polyline(&mut img, &view, &line, WHITE, 6.0);
            draw_polyline(&mut img, &view, &line, category_color(c), 3.0);
        }
        orientation_marks(&mut img, &view, &mut labels, p);
        for (c, curve) in p.curves.iter().enumerate() {
            let mid = points[curve.vertices[curve.vertices.len() / 2]];
            labels.place(
                &mut img,
                offset(view.to_pixel(mid), 0.0, -14.0),
                &curve.name,
                category_color(c),
            );
        }
        for s in &p.plan.subproblems {
            // Below the region, clear of the curves' names inside it.
            let corners = s
                .region_faces
                .iter()
                .flat_map(|&f| faces[f].map(|v| points[v]));
            let lowest = corners.min_by(|a, b| a[1].total_cmp(&b[1]));
            if let Some(low) = lowest {
                let at = offset(view.to_pixel(low), 0.0, 12.0);
                labels.place(&mut img, at, &format!("region {}", s.id), [120, 90, 0]);
            }
        }
        let bar = colorbar(BAR_WIDTH, PANEL, range, Colormap::Greys, "sulc");
        let panel = hstack(&[img, bar], 4, WHITE);
        captioned(
            &panel,
            "flat map: sulcal depth",
            "dark = deep; black: the cut (medial wall); yellow: subproblem regions;\n\
             at the rim: where the disk is turned to put the surface's RAS y and z axes",
        )
    }

    fn mu_panel(&self, abs_mu: &[f64]) -> Image {
        let mut labels = Labels::default();
        let view = self.disk_view();
        let mut img = Image::new(PANEL, PANEL, WHITE);
        // The range holds 99 % of the faces, so the few worse ones stand out at its top colour.
        let range = [0.0, round_up(percentile_abs(abs_mu, 0.99).max(0.05), 0.05)];
        let (faces, points) = (&self.prepared.faces, &self.points);
        draw_face_field(
            &mut img,
            &view,
            faces,
            points,
            abs_mu,
            range,
            Colormap::Viridis,
        );
        draw_segments(&mut img, &view, &self.cut(), BLACK, 1.5);
        if let Some(worst) = (0..abs_mu.len()).max_by(|&a, &b| abs_mu[a].total_cmp(&abs_mu[b])) {
            let centre = mean(faces[worst].iter().map(|&v| points[v]));
            let ring = circle(centre, 10.0 / view.scale());
            draw_polyline(&mut img, &view, &ring, [255, 40, 40], 2.5);
            let text = format!("max |μ| {:.3}", abs_mu[worst]);
            labels.place(
                &mut img,
                offset(view.to_pixel(centre), 0.0, -24.0),
                &text,
                [200, 0, 0],
            );
        }
        let bar = colorbar(BAR_WIDTH, PANEL, range, Colormap::Viridis, "|μ|");
        captioned(
            &hstack(&[img, bar], 4, WHITE),
            "angle distortion |μ| per face",
            "map vs the flattened surface; 0: conformal; the top colour holds every face\n\
             above the range (1 % of them); the red ring marks the face of largest |μ|",
        )
    }

    fn area_panel(&self, log_area: &[f64]) -> Image {
        let view = self.disk_view();
        let mut img = Image::new(PANEL, PANEL, WHITE);
        let r = percentile_abs(log_area, 0.99).max(0.1);
        let range = [-round_up(r, 0.25), round_up(r, 0.25)];
        let (faces, points) = (&self.prepared.faces, &self.points);
        draw_face_field(
            &mut img,
            &view,
            faces,
            points,
            log_area,
            range,
            Colormap::CoolWarm,
        );
        draw_segments(&mut img, &view, &self.cut(), BLACK, 1.5);
        let bar = colorbar(BAR_WIDTH, PANEL, range, Colormap::CoolWarm, "ln ratio");
        captioned(
            &hstack(&[img, bar], 4, WHITE),
            "area distortion per face",
            "ln(disk area / surface area), over the whole map's ratio:\n\
             red = enlarged on the disk, blue = shrunk",
        )
    }

    /// Each curve after the flattening (before matching), its target, and where the map puts
    /// it.
    fn before_after_panel(&self) -> Image {
        let mut labels = Labels::default();
        let p = self.prepared;
        let before =
            |c: usize| -> Vec<[f64; 2]> { p.curves[c].vertices.iter().map(|&v| p.uv[v]).collect() };
        let after = |c: usize| -> Vec<[f64; 2]> {
            p.curves[c]
                .vertices
                .iter()
                .map(|&v| self.points[v])
                .collect()
        };
        let mut extent: Vec<[f64; 2]> = Vec::new();
        for (c, curve) in p.curves.iter().enumerate() {
            extent.extend(before(c));
            extent.extend(curve.targets.iter().copied());
        }
        let view = View2::fit(&extent, PANEL + BAR_WIDTH, PANEL, 0.08);
        let mut img = Image::new(PANEL + BAR_WIDTH, PANEL, WHITE);
        draw_segments(&mut img, &view, &self.cut(), [160, 160, 160], 1.5);
        for (c, curve) in p.curves.iter().enumerate() {
            let color = category_color(c);
            draw_polyline(&mut img, &view, &curve.targets, mix(color, WHITE, 0.6), 9.0);
            draw_polyline(&mut img, &view, &before(c), color, 2.5);
            draw_polyline(&mut img, &view, &after(c), BLACK, 1.2);
            let b = before(c);
            labels.place(
                &mut img,
                offset(view.to_pixel(b[b.len() / 2]), 0.0, -16.0),
                &curve.name,
                color,
            );
        }
        captioned(
            &img,
            "each curve before and after matching",
            &format!(
                "coloured: after the {} flattening; pale band: its target;\n\
                 black: after landmark matching (on the target); grey: the cut",
                flattening_word(self.prepared)
            ),
        )
    }

    /// The inflated surface (else the display one) from the lateral (or medial) side,
    /// coloured by sulcal depth and region, with the curves and their names.
    fn brain_panel(&self, lateral: bool) -> Image {
        let p = self.prepared;
        // The inflated surface shows the fundi the curves follow, which pial folds hide.
        let kind = [SurfaceKind::Inflated, p.display]
            .into_iter()
            .find(|&k| p.surface(k).is_some())
            .unwrap_or(p.display);
        let Some(surface) = p.surface(kind) else {
            return Image::new(PANEL + BAR_WIDTH, PANEL, WHITE);
        };
        let outward = self.lateral_sign(surface);
        let toward = if lateral { outward } else { -outward };
        let camera = Camera {
            azimuth_deg: if toward > 0.0 { 0.0 } else { 180.0 },
            elevation_deg: 0.0,
        };
        let (facing, front_vertex) = facing(surface, &p.faces, camera);
        let range = sulc_range(&p.sulc);
        let vertex_color: Vec<Rgb> = p
            .sulc
            .iter()
            .map(|&s| mix(Colormap::Greys.map(s, range), WHITE, 0.35))
            .collect();
        let shade = |f: usize, w: [f64; 3]| {
            if !facing[f] {
                return Some(INSIDE);
            }
            let c = interpolate(p.faces[f].map(|v| vertex_color[v]), w);
            Some(match self.face_region[f] {
                Some(s) => mix(c, REGION_TINTS[s % REGION_TINTS.len()], 0.45),
                None => c,
            })
        };
        let mut view = render_surface(PANEL + BAR_WIDTH, PANEL, surface, &p.faces, &shade, camera);
        self.draw_curves_on(&mut view, surface, &front_vertex);
        let mut img = view.image;
        side_words(&mut img, camera);
        let side = if lateral { "lateral" } else { "medial" };
        captioned(
            &img,
            &format!("{side} view ({} surface)", kind.name()),
            "tints: subproblem regions (yellow 0, blue 1, pink 2, green 3); shading: sulcal\n\
             depth (darker = deeper); dark grey: the far side seen through the cut medial wall",
        )
    }

    /// Each curve where it is in sight on a front face, named at its visible vertex nearest
    /// its middle.
    fn draw_curves_on(&self, view: &mut SurfaceImage, surface: &[[f64; 3]], front: &[bool]) {
        let mut labels = Labels::default();
        for (c, curve) in self.prepared.curves.iter().enumerate() {
            let line: Vec<[f64; 3]> = curve
                .vertices
                .iter()
                .map(|&v| if front[v] { surface[v] } else { [f64::NAN; 3] })
                .collect();
            view.draw_polyline(&line, WHITE, 6.0);
            view.draw_polyline(&line, category_color(c), 3.5);
        }
        for (c, curve) in self.prepared.curves.iter().enumerate() {
            let mid = curve.vertices.len() / 2;
            let in_sight = |k: &usize| {
                let v = curve.vertices[*k];
                front[v] && view.visible(surface[v])
            };
            let shown = (0..curve.vertices.len())
                .filter(in_sight)
                .min_by_key(|&k| k.abs_diff(mid));
            if let Some(k) = shown {
                let at = offset(view.to_pixel(surface[curve.vertices[k]]), 0.0, -16.0);
                labels.place(&mut view.image, at, &curve.name, category_color(c));
            }
        }
    }

    /// +1 if the lateral side of the hemisphere faces +x, -1 if -x: the cut (around the
    /// medial wall) lies on the medial side of the centroid.
    fn lateral_sign(&self, surface: &[[f64; 3]]) -> f64 {
        let cut: Vec<usize> = self.cut_vertices();
        let mean_x = |vs: &mut dyn Iterator<Item = usize>| {
            let (sum, n) = vs.fold((0.0, 0usize), |(s, n), v| (s + surface[v][0], n + 1));
            sum / n.max(1) as f64
        };
        let all = mean_x(&mut (0..surface.len()));
        let wall = mean_x(&mut cut.into_iter());
        if all >= wall {
            1.0
        } else {
            -1.0
        }
    }

    fn cut_vertices(&self) -> Vec<usize> {
        let mut vs: Vec<usize> = self.mesh.topology().boundary_loops().concat();
        vs.sort_unstable();
        vs.dedup();
        vs
    }
}

/// The summary's key figures, a line each.
fn key_figures(prepared: &Prepared, outcome: &Outcome, distortion: &Distortion) -> Vec<String> {
    let against = prepared.flattened;
    let find = |list: &[(SurfaceKind, bhf_mesh::MapQuality)]| {
        list.iter().find(|(k, _)| *k == against).map(|(_, q)| *q)
    };
    let mut lines = vec![format!(
        "vertices: {} on the disk of {} ({} in the medial wall); {} faces",
        prepared.original.len(),
        prepared.surface_vertices,
        prepared.medial_wall_vertices,
        prepared.faces.len()
    )];
    if let (Some(map), Some(flat)) = (find(&distortion.map), find(&distortion.flattening)) {
        lines.push(format!(
            "map vs {}: mean |μ| {:.4}, 90th percentile {:.4}, max {:.3}; mean |ln area ratio| {:.3}; \
             min Jacobian / median {:.2e}; folded faces {}",
            against.name(),
            map.mean_abs_mu,
            map.p90_abs_mu,
            map.max_abs_mu,
            map.mean_abs_log_area_ratio,
            map.min_jacobian_ratio,
            map.flipped_faces
        ));
        lines.push(format!(
            "{} flattening alone: mean |μ| {:.4}, max {:.3}; mean |ln area ratio| {:.3}",
            flattening_word(prepared),
            flat.mean_abs_mu,
            flat.max_abs_mu,
            flat.mean_abs_log_area_ratio
        ));
    }
    lines.push(format!(
        "landmarks: largest distance of a curve vertex from its target {:.1e} (disk units, radius 1)",
        outcome.landmark_max_error
    ));
    let curves: Vec<String> = prepared
        .curves
        .iter()
        .map(|c| {
            let moved = c
                .vertices
                .iter()
                .zip(&c.targets)
                .map(|(&v, t)| (prepared.uv[v][0] - t[0]).hypot(prepared.uv[v][1] - t[1]))
                .fold(0.0, f64::max);
            format!(
                "{} ({} vertices, moved ≤ {:.3})",
                c.name,
                c.vertices.len(),
                moved
            )
        })
        .collect();
    // Three curves a line, so the block stays within the panels' width.
    for (k, chunk) in curves.chunks(3).enumerate() {
        let head = if k == 0 { "curves: " } else { "        " };
        lines.push(format!("{head}{}", chunk.join(", ")));
    }
    lines
}

/// Which faces (and so which vertices) face the camera. The cut leaves a hole where the
/// medial wall was: through it the far side's inner face shows, which is drawn flat and
/// without curves so it does not pass for cortex.
fn facing(surface: &[[f64; 3]], faces: &[[usize; 3]], camera: Camera) -> (Vec<bool>, Vec<bool>) {
    let forward = camera.axes()[2];
    let facing: Vec<bool> = faces
        .iter()
        .map(|t| dot(face_normal(surface, t), forward) < 0.0)
        .collect();
    let mut front_vertex = vec![false; surface.len()];
    for (t, &f) in faces.iter().zip(&facing) {
        for &v in t {
            front_vertex[v] |= f;
        }
    }
    (facing, front_vertex)
}

/// Anterior/posterior in the lower corners and dorsal at the top of a view from the side.
fn side_words(img: &mut Image, camera: Camera) {
    // Screen right is (-sin a, cos a, 0): +y (anterior) for azimuth 0.
    let (left, right) = if camera.azimuth_deg == 0.0 {
        ("← posterior", "anterior →")
    } else {
        ("← anterior", "posterior →")
    };
    let h = img.height;
    img.draw_text(8, h - 20, left, BLACK, 1);
    let w = text_size(right, 1).0;
    img.draw_text(img.width - w - 8, h - 20, right, BLACK, 1);
    img.draw_text(8, 6, "dorsal ↑", BLACK, 1);
}

/// The colour at barycentric `w` between three corner colours.
fn interpolate(c: [Rgb; 3], w: [f64; 3]) -> Rgb {
    [0, 1, 2].map(|i| (0..3).map(|k| w[k] * c[k][i] as f64).sum::<f64>().round() as u8)
}

/// The (unnormalized) normal of triangle `t`, outward for a surface oriented as FreeSurfer's.
fn face_normal(p: &[[f64; 3]], t: &[usize; 3]) -> [f64; 3] {
    let (a, b, c) = (p[t[0]], p[t[1]], p[t[2]]);
    let (u, v) = (
        [0, 1, 2].map(|i| b[i] - a[i]),
        [0, 1, 2].map(|i| c[i] - a[i]),
    );
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn plane(map: &[C64]) -> Vec<[f64; 2]> {
    map.iter().map(|z| [z.re, z.im]).collect()
}

/// A symmetric range holding 98 % of the values.
fn sulc_range(sulc: &[f64]) -> [f64; 2] {
    let r = round_up(percentile_abs(sulc, 0.98).max(0.1), 0.25);
    [-r, r]
}

/// The `q` quantile of the finite values' magnitudes (0 if there are none).
fn percentile_abs(values: &[f64], q: f64) -> f64 {
    let mut a: Vec<f64> = values
        .iter()
        .filter(|x| x.is_finite())
        .map(|x| x.abs())
        .collect();
    if a.is_empty() {
        return 0.0;
    }
    a.sort_by(f64::total_cmp);
    a[((a.len() - 1) as f64 * q) as usize]
}

fn round_up(x: f64, step: f64) -> f64 {
    (x / step).ceil() * step
}

fn mean(points: impl Iterator<Item = [f64; 2]>) -> [f64; 2] {
    let (s, n) = points.fold(([0.0, 0.0], 0usize), |(s, n), p| {
        ([s[0] + p[0], s[1] + p[1]], n + 1)
    });
    [s[0] / n.max(1) as f64, s[1] / n.max(1) as f64]
}

fn offset(p: [f64; 2], dx: f64, dy: f64) -> [f64; 2] {
    [p[0] + dx, p[1] + dy]
}

fn circle(centre: [f64; 2], radius: f64) -> Vec<[f64; 2]> {
    (0..=48)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 48.0;
            [centre[0] + radius * a.cos(), centre[1] + radius * a.sin()]
        })
        .collect()
}

/// The boxes of the labels placed on one panel, so that later ones step aside.
#[derive(Default)]
struct Labels(Vec<[usize; 4]>);

impl Labels {
    /// `text` on a light box centred at pixel `at`, kept inside the image, moved up or down
    /// by whole lines when it would cover a label placed before.
    fn place(&mut self, img: &mut Image, at: [f64; 2], text: &str, color: Rgb) {
        let (w, h) = text_size(text, 1);
        let x = (at[0] - 0.5 * w as f64).clamp(2.0, img.width.saturating_sub(w + 3) as f64);
        let y0 = at[1] - 0.5 * h as f64;
        let step = (h + 4) as f64;
        let clamp_y = |y: f64| y.clamp(2.0, img.height.saturating_sub(h + 2) as f64);
        let free = |y: f64| {
            let r = [x as usize, y as usize, w + 4, h + 2];
            !self.0.iter().any(|q| overlaps(&r, q))
        };
        let y = [0.0, -1.0, 1.0, -2.0, 2.0, -3.0, 3.0]
            .into_iter()
            .map(|k| clamp_y(y0 + k * step))
            .find(|&y| free(y))
            .unwrap_or(clamp_y(y0));
        img.draw_label(x as usize, y as usize, text, color, WHITE, 1);
        self.0.push([x as usize, y as usize, w + 4, h + 2]);
    }
}

fn overlaps(a: &[usize; 4], b: &[usize; 4]) -> bool {
    a[0] < b[0] + b[2] && b[0] < a[0] + a[2] && a[1] < b[1] + b[3] && b[1] < a[1] + a[3]
}

/// `panel` with a title above (scale 2) and a caption below (scale 1).
fn captioned(panel: &Image, title: &str, caption: &str) -> Image {
    let with_title = titled(panel, title, BLACK, WHITE, 2);
    vstack(&[with_title, text_block_lines(caption, 1)], 4, WHITE)
}

fn text_block(lines: &[String], scale: usize) -> Image {
    text_block_lines(&lines.join("\n"), scale)
}

fn text_block_lines(text: &str, scale: usize) -> Image {
    let (w, h) = text_size(text, scale);
    let mut img = Image::new(w + 8, h + 8, WHITE);
    img.draw_text(4, 4, text, BLACK, scale);
    img
}

fn pad(img: &Image, margin: usize) -> Image {
    let mut out = Image::new(img.width + 2 * margin, img.height + 2 * margin, WHITE);
    out.blit(img, margin, margin);
    out
}

/// The flattening's kind as the page names it.
fn flattening_word(prepared: &Prepared) -> &'static str {
    match prepared.flattening.flatmap {
        Flatmap::Conformal => "conformal",
        Flatmap::Balanced => "area-balanced",
    }
}

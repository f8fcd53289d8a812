//! The first stage of the main job: everything before the local solves. The hemisphere is cut
//! to a disk, flattened, its curves traced and checked, given targets, and split into
//! subproblems; the result is plain data (what assembly needs) and one unit per subproblem.

use crate::carried::straightened_targets;
use crate::inputs::{shown, CurveInput, InputCurve, Inputs};
use crate::job::{CortexJob, CurveTarget, Flatmap, Hemi, Mode, SurfaceKind};
use crate::orient::{anterior_left, orientation_turn};
use crate::subdivision::Subdivision;
use crate::summary::{peak_resident_mb, Provenance, Stage, StageClock};
use crate::targets::TemplateDisk;
use anyhow::{bail, Context, Result};
use bhf_inpaint::InpaintOptions;
use bhf_landmarks::{
    align_to_targets, balance_areas, check_curves, check_targets, disk_faces, flatten_to_disk,
    match_coarsely, mend_bad_faces, patch_of_faces, target_positions, target_positions_at,
    target_positions_in_disk, BalanceReport, Curve, FundusTracer, LandmarkError, Patch,
};
use bhf_mesh::{reindexed, TriMesh, C64};
use bhf_stitch::{plan, Plan, Subproblem, Unit};
use rstar::primitives::GeomWithData;
use rstar::RTree;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::time::Instant;

/// What assembly needs of the first stage, as plain data (stored as `plan.bin`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prepared {
    /// SHA-256 of the config and the inputs: the plan's id.
    pub digest: [u8; 32],
    /// The config's output folder, where `bhf assemble` writes by default.
    pub output_dir: String,
    pub mode: Mode,
    pub flattened: SurfaceKind,
    pub display: SurfaceKind,
    /// Vertices of the input surface, and of the (subdivided) surface the job ran on.
    pub input_vertices: usize,
    pub surface_vertices: usize,
    pub medial_wall_vertices: usize,
    /// Of a cut patch's wall, the relaxation cuts' vertices given back to the cortex.
    pub closed_cut_vertices: usize,
    pub trimmed: TrimmedFaces,
    /// Surface id of every patch vertex.
    pub original: Vec<usize>,
    /// Each surface vertex the cut dropped (medial wall, trimmed faces), with the patch vertex
    /// nearest to it on the flattened surface: where the full-surface outputs place it.
    pub dropped: Vec<[usize; 2]>,
    pub hemi: Option<Hemi>,
    /// Every surface was mirrored (x → −x): a right hemisphere seen as a left one.
    pub mirror: bool,
    pub faces: Vec<[usize; 3]>,
    /// Positions of the patch vertices on each surface given.
    pub surfaces: Vec<(SurfaceKind, Vec<[f64; 3]>)>,
    pub uv: Vec<[f64; 2]>,
    pub flattening: FlatteningReport,
    pub sulc: Vec<f64>,
    /// The config's `measures` by name, on the patch vertices.
    pub measures: Vec<(String, Vec<f64>)>,
    pub curves: Vec<PlannedCurve>,
    pub plan: Plan,
    pub options: InpaintOptions,
    /// Seconds and peak memory of each step of this stage.
    pub stages: Vec<Stage>,
    pub provenance: Provenance,
    /// With shared targets: the disk automorphism applied to the flattening first.
    pub alignment: Option<AlignmentReport>,
    /// The shared targets' template disk, when they carry one: the `space-<template>` outputs.
    pub template: Option<TemplateDisk>,
    /// The config's `template_surfaces`.
    pub template_surfaces: Vec<SurfaceKind>,
}

/// The automorphism `z ↦ e^{iθ} (z − a) / (1 − ā z)` that brought the curves closest to their
/// shared targets, and their root mean square distance from them before and after.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlignmentReport {
    pub a: [f64; 2],
    pub theta: f64,
    pub rms_before: f64,
    pub rms_after: f64,
    /// When the curves stayed farther than the local matchings reach: the coarse matching of
    /// the whole disk that moved them next. (Never skipped when `None`: the plan file's
    /// bincode has no field names, and a skipped field would shift every one after it.)
    #[serde(default)]
    pub coarse: Option<CoarseReport>,
    /// Faces the alignment left above the `|μ|` cap, mended.
    #[serde(default)]
    pub mended_faces: usize,
}

/// The coarse matching of the whole disk (docs/method.md §7.3): its triangulation's vertices,
/// the curve vertices it held on their targets, its solves and stages, the faces of the patch
/// it mended, and the curves' rms distance from their targets after it; or, when it could not
/// reach them, why (the flattening then left as the alignment put it, the counts 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoarseReport {
    pub vertices: usize,
    pub samples: usize,
    pub solves: usize,
    pub stages: usize,
    pub mended_faces: usize,
    pub rms_after: f64,
    #[serde(default)]
    pub unreachable: Option<String>,
}

/// Faces of the input surface the cut dropped besides the medial wall's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TrimmedFaces {
    pub component_faces: usize,
    pub pinch_faces: usize,
    pub ear_faces: usize,
    pub peninsula_faces: usize,
}

/// What the flattening did beyond the harmonic-measure map with cotangent weights (see
/// `bhf_landmarks::FlatteningRepair`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlatteningReport {
    /// The kind of disk map asked for (`flatmap` in the config).
    pub flatmap: Flatmap,
    /// With `flatmap = "balanced"`: what the area balancing did after the conformal map.
    pub balance: Option<BalanceFigures>,
    /// The cotangent map folded beyond local repair and the convex-combination map replaced it.
    pub convex_fallback: bool,
    pub mean_value_vertices: usize,
    pub spread_vertices: usize,
    pub floored_boundary_vertices: usize,
    pub bad_faces: usize,
    pub rebuilds: usize,
    pub respaced_boundary_vertices: usize,
}

/// What the area balancing did (see `bhf_landmarks::BalanceReport`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BalanceFigures {
    pub rounds: usize,
    /// Rounds taken after those and undone, their map beyond repair.
    pub rounds_undone: usize,
    pub folded_after_rounds: usize,
    pub rebuild_abs_mu: Option<f64>,
    pub mended_faces: usize,
}

impl From<BalanceReport> for BalanceFigures {
    fn from(r: BalanceReport) -> Self {
        Self {
            rounds: r.rounds,
            rounds_undone: r.rounds_undone,
            folded_after_rounds: r.folded_after_rounds,
            rebuild_abs_mu: r.rebuild_abs_mu,
            mended_faces: r.mended_faces,
        }
    }
}

/// The file (or files) of the surface `kind`, as messages show it.
fn surface_named(inputs: &Inputs, kind: SurfaceKind) -> String {
    let or_white = |file: &Option<String>| file.clone().unwrap_or_else(|| inputs.surface.clone());
    match kind {
        SurfaceKind::White => inputs.surface.clone(),
        SurfaceKind::Pial => or_white(&inputs.pial_file),
        SurfaceKind::Inflated => or_white(&inputs.inflated_file),
        SurfaceKind::Midthickness => format!(
            "the mid-thickness of {} and {}",
            inputs.surface,
            or_white(&inputs.pial_file)
        ),
    }
}

/// A landmark curve on the patch and where each of its vertices goes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedCurve {
    pub name: String,
    pub vertices: Vec<usize>,
    pub targets: Vec<[f64; 2]>,
    /// The target polyline the vertices are spread along by arc length.
    pub polyline: Vec<[f64; 2]>,
}

impl Prepared {
    /// The positions of the patch on `kind`, if that surface was given.
    pub fn surface(&self, kind: SurfaceKind) -> Option<&[[f64; 3]]> {
        self.surfaces
            .iter()
            .find(|(k, _)| *k == kind)
            .map(|(_, p)| p.as_slice())
    }

    /// The patch as a mesh on the flattened surface.
    pub fn mesh(&self) -> Result<TriMesh> {
        let positions = self
            .surface(self.flattened)
            .context("the flattened surface")?;
        Ok(TriMesh::new(positions.to_vec(), self.faces.clone())?)
    }

    pub fn uv(&self) -> Vec<C64> {
        self.uv.iter().map(|&[x, y]| C64::new(x, y)).collect()
    }
}

/// Cuts, flattens, traces, checks, targets and plans; returns the plain data, the units and
/// the patch on the flattened surface (what [`Prepared::mesh`] rebuilds from the data).
pub fn prepare(job: &CortexJob, inputs: &Inputs) -> Result<(Prepared, Vec<Unit>, TriMesh)> {
    let mut clock = StageClock::new();
    let flattened = job.flattened();
    let display = job.display.unwrap_or(flattened);
    for kind in [flattened, display] {
        if positions_of(inputs, kind).is_none() {
            bail!(
                "the {} surface needs the `{}` key of the config",
                kind.name(),
                kind.input_key()
            );
        }
    }
    let positions = positions_of(inputs, flattened).expect("checked");
    let named = surface_named(inputs, flattened);
    let (patch, dropped) = cut(&positions, inputs)
        .with_context(|| format!("{named}: cannot cut the surface to a disk"))?;
    clock.lap("cut");
    let anchors = inputs
        .anchors
        .map(|[c, a]| -> Result<[usize; 2]> {
            let local = |v: usize| {
                patch.local[v].with_context(|| {
                    format!(
                        "the landmark set's centre or axis vertex ({}) was cut away with the medial wall",
                        inputs.subdivision.ancestor(v)
                    )
                })
            };
            Ok([local(c)?, local(a)?])
        })
        .transpose()?;
    // The curves and their checks need the patch but not its flattening: they are made on
    // another thread while it is computed.
    let (flat, beside) = rayon::join(
        || flatten_to_disk(&patch.mesh, anchors),
        || {
            let clock = Instant::now();
            let sulc: Vec<f64> = patch.original.iter().map(|&v| inputs.sulc[v]).collect();
            let curves = checked_curves(inputs, &patch, &sulc, flattened);
            (sulc, curves, clock.elapsed().as_secs_f64())
        },
    );
    let mut flat = flat.with_context(|| format!("{named}: cannot flatten"))?;
    tracing::info!(
        "flattened {} vertices ({}) onto the disk: mean |mu| {:.4}, max |mu| {:.3}, {} faces repaired",
        patch.mesh.num_vertices(),
        flattened.name(),
        flat.quality.mean_abs_mu,
        flat.quality.max_abs_mu,
        flat.repair.bad_faces
    );
    // One orientation for every job (anterior left, dorsal up on a left hemisphere), also
    // after a landmark set's centre and axis: the targets are made in it.
    let points: Vec<[f64; 3]> = patch.original.iter().map(|&v| positions[v]).collect();
    let turn = orientation_turn(&flat.uv, &points, anterior_left(inputs.hemi, job.mirror));
    flat.uv.iter_mut().for_each(|w| *w *= turn);
    clock.lap("flatten");
    // Straightened targets are made on the conformal disk (crate::carried).
    let conformal_uv = (job.flatmap == Flatmap::Balanced).then(|| flat.uv.clone());
    let balance = match job.flatmap {
        Flatmap::Conformal => None,
        Flatmap::Balanced => {
            let balanced = balance_areas(&patch.mesh, &flat.uv).with_context(|| {
                format!("{named}: cannot balance the flattening's areas (`flatmap = \"conformal\"` does without)")
            })?;
            flat.uv = balanced.uv;
            tracing::info!(
                "balanced the areas in {} rounds ({} faces mended)",
                balanced.report.rounds,
                balanced.report.mended_faces
            );
            if balanced.report.rounds_undone > 0 {
                tracing::warn!(
                    "the balancing's last {} rounds were undone: their map could not be repaired (summary: flattening.repair.balance)",
                    balanced.report.rounds_undone
                );
            }
            clock.lap("balance");
            Some(balanced.report.into())
        }
    };
    let (sulc, curves, trace_seconds) = beside;
    let curves = curves?;
    clock.stages.push(Stage {
        name: "trace".into(),
        seconds: trace_seconds,
        peak_mb: peak_resident_mb(),
    });
    let straightened: Vec<&[usize]> = inputs
        .curves
        .iter()
        .zip(&curves)
        .filter(|(input, _)| matches!(input.target, CurveTarget::Straighten))
        .map(|(_, curve)| curve.vertices.as_slice())
        .collect();
    let mut straightened = straightened_targets(
        patch.mesh.faces(),
        conformal_uv.as_deref(),
        &flat.uv,
        &straightened,
        job.region_radius,
    )?
    .into_iter();
    let polylines: Vec<Vec<C64>> = inputs
        .curves
        .iter()
        .map(|input| match &input.target {
            CurveTarget::Straighten => straightened.next().expect("one per such curve"),
            CurveTarget::Polyline(points) => points.iter().map(|&[x, y]| C64::new(x, y)).collect(),
        })
        .collect();
    let named: Vec<(&str, &[C64])> = curves
        .iter()
        .zip(&polylines)
        .map(|(c, p)| (c.name.as_str(), p.as_slice()))
        .collect();
    check_targets(&named).context("the landmark targets")?;
    let alignment = align_to_shared(
        &patch.mesh,
        &mut flat.uv,
        &curves,
        &polylines,
        &inputs.curves,
        job.flatmap,
    )?;
    let planned: Vec<PlannedCurve> = curves
        .iter()
        .zip(&polylines)
        .zip(&inputs.curves)
        .map(|((curve, polyline), input)| PlannedCurve {
            name: curve.name.clone(),
            vertices: curve.vertices.clone(),
            targets: placed(&patch.mesh, &flat.uv, curve, polyline, input)
                .iter()
                .map(|z| [z.re, z.im])
                .collect(),
            polyline: polyline.iter().map(|z| [z.re, z.im]).collect(),
        })
        .collect();
    let split = match job.mode {
        Mode::Single => Plan {
            subproblems: vec![Subproblem {
                id: 0,
                curves: (0..curves.len()).collect(),
                region_faces: (0..patch.mesh.num_faces()).collect(),
                band_vertices: Vec::new(),
            }],
        },
        Mode::Stitched => {
            let displacements: Vec<f64> = planned
                .iter()
                .map(|c| {
                    c.vertices
                        .iter()
                        .zip(&c.targets)
                        .map(|(&v, &[x, y])| (flat.uv[v] - C64::new(x, y)).norm())
                        .fold(0.0, f64::max)
                })
                .collect();
            plan(
                &patch.mesh,
                &flat.uv,
                &curves,
                &displacements,
                job.groups.as_deref(),
                job.region_radius,
            )?
        }
    };
    let units = split
        .subproblems
        .iter()
        .map(|s| {
            let members: Vec<(String, Vec<usize>, Vec<C64>)> = s
                .curves
                .iter()
                .map(|&c| {
                    let p = &planned[c];
                    let targets = p.targets.iter().map(|&[x, y]| C64::new(x, y)).collect();
                    (p.name.clone(), p.vertices.clone(), targets)
                })
                .collect();
            Unit::new(&patch.mesh, &flat.uv, s, &members)
        })
        .collect();
    clock.lap("plan");
    let prepared = Prepared {
        digest: inputs.digest,
        output_dir: shown(&job.output_dir),
        mode: job.mode,
        flattened,
        display,
        input_vertices: inputs.subdivision.original_count(),
        surface_vertices: inputs.white.len(),
        medial_wall_vertices: inputs.medial_wall.iter().filter(|&&w| w).count(),
        closed_cut_vertices: inputs.closed_cut_vertices,
        trimmed: TrimmedFaces {
            component_faces: patch.trimmed.component_faces,
            pinch_faces: patch.trimmed.pinch_faces,
            ear_faces: patch.trimmed.ear_faces,
            peninsula_faces: patch.trimmed.peninsula_faces,
        },
        faces: patch.mesh.faces().to_vec(),
        surfaces: patch_surfaces(inputs, &patch.original),
        original: patch.original.clone(),
        dropped,
        hemi: inputs.hemi,
        mirror: job.mirror,
        provenance: Provenance::of(job, inputs),
        alignment,
        template: inputs.template.clone(),
        template_surfaces: job.template_surfaces.clone(),
        uv: flat.uv.iter().map(|z| [z.re, z.im]).collect(),
        flattening: FlatteningReport {
            flatmap: job.flatmap,
            balance,
            convex_fallback: flat.repair.convex_fallback,
            mean_value_vertices: flat.repair.mean_value_vertices,
            spread_vertices: flat.repair.spread_vertices,
            floored_boundary_vertices: flat.repair.floored_boundary_vertices,
            bad_faces: flat.repair.bad_faces,
            rebuilds: flat.repair.rebuilds,
            respaced_boundary_vertices: flat.repair.respaced_boundary_vertices,
        },
        sulc,
        measures: inputs
            .measures
            .iter()
            .map(|(name, values)| {
                let on_patch = patch.original.iter().map(|&v| values[v]).collect();
                (name.clone(), on_patch)
            })
            .collect(),
        curves: planned,
        plan: split,
        options: job.bands.inpaint_options(),
        stages: clock.stages,
    };
    Ok((prepared, units, patch.mesh))
}

/// Each vertex of `positions` not in `kept`, with the index in `kept` of the kept vertex
/// nearest to it. `kept` lists the patch's vertices in its order ([`Patch::original`]).
fn dropped_vertices(positions: &[[f64; 3]], kept: &[usize]) -> Vec<[usize; 2]> {
    let mut is_kept = vec![false; positions.len()];
    for &v in kept {
        is_kept[v] = true;
    }
    let tree: RTree<GeomWithData<[f64; 3], usize>> = RTree::bulk_load(
        kept.iter()
            .enumerate()
            .map(|(i, &v)| GeomWithData::new(positions[v], i))
            .collect(),
    );
    (0..positions.len())
        .filter(|&v| !is_kept[v])
        .filter_map(|v| tree.nearest_neighbor(positions[v]).map(|n| [v, n.data]))
        .collect()
}

/// The disk: cut on the input surface (where the medial wall and the slivers the cut would
/// leave are defined), then the subdivided triangles of the faces it keeps.
fn cut(positions: &[[f64; 3]], inputs: &Inputs) -> Result<(Patch, Vec<[usize; 2]>), LandmarkError> {
    let count = inputs.subdivision.original_count();
    let (coarse, trimmed) = disk_faces(&inputs.input_triangles, &inputs.medial_wall, count);
    let (triangles, kept) = match inputs.subdivision.steps() {
        0 => (&inputs.input_triangles, coarse),
        steps => {
            let children = 4usize.pow(steps as u32);
            let kept = coarse
                .iter()
                .flat_map(|&t| t * children..(t + 1) * children)
                .collect();
            (&inputs.triangles, kept)
        }
    };
    // The vertices cut away are matched to their nearest kept ones while the patch's mesh is
    // built: its topology is one long task that leaves the other threads idle.
    let (patch, dropped) = rayon::join(
        || patch_of_faces(positions, triangles, &kept),
        || {
            let (_, original) = reindexed(triangles, &kept, positions.len());
            dropped_vertices(positions, &original)
        },
    );
    let mut patch = patch?;
    patch.trimmed = trimmed;
    Ok((patch, dropped))
}

/// The positions of `kind` on every surface vertex, if the inputs give that surface
/// (mid-thickness: both white and pial).
fn positions_of(inputs: &Inputs, kind: SurfaceKind) -> Option<Cow<'_, [[f64; 3]]>> {
    match kind {
        SurfaceKind::White => Some(Cow::Borrowed(&inputs.white)),
        SurfaceKind::Pial => inputs.pial.as_deref().map(Cow::Borrowed),
        SurfaceKind::Midthickness => inputs.pial.as_ref().map(|pial| {
            let mid = inputs.white.iter().zip(pial).map(|(w, p)| midpoint(w, p));
            Cow::Owned(mid.collect())
        }),
        SurfaceKind::Inflated => inputs.inflated.as_deref().map(Cow::Borrowed),
    }
}

fn midpoint(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|k| 0.5 * (a[k] + b[k]))
}

/// Every surface given on the patch vertices `kept`, mid-thickness with pial.
fn patch_surfaces(inputs: &Inputs, kept: &[usize]) -> Vec<(SurfaceKind, Vec<[f64; 3]>)> {
    let on_patch = |p: &[[f64; 3]]| kept.iter().map(|&v| p[v]).collect();
    let mut surfaces = vec![(SurfaceKind::White, on_patch(&inputs.white))];
    if let Some(pial) = &inputs.pial {
        let mid = kept.iter().map(|&v| midpoint(&inputs.white[v], &pial[v]));
        surfaces.push((SurfaceKind::Pial, on_patch(pial)));
        surfaces.push((SurfaceKind::Midthickness, mid.collect()));
    }
    if let Some(inflated) = &inputs.inflated {
        surfaces.push((SurfaceKind::Inflated, on_patch(inflated)));
    }
    surfaces
}

/// The input curves as patch vertex paths, checked.
fn checked_curves(
    inputs: &Inputs,
    patch: &Patch,
    depth: &[f64],
    flattened: SurfaceKind,
) -> Result<Vec<Curve>> {
    let curves = curves_on_patch(inputs, patch, depth, flattened)?;
    check_curves(&patch.mesh, &curves).map_err(|e| {
        anyhow::anyhow!(
            "the landmark curves: {}",
            on_surface(e, patch, &inputs.subdivision)
        )
    })?;
    Ok(curves)
}

/// The input curves as patch vertex paths, traced along the fundi of the white surface
/// whatever surface is flattened: a fundus is where the white surface folds deepest, and on
/// an inflated surface the same end points give another, longer path.
fn curves_on_patch(
    inputs: &Inputs,
    patch: &Patch,
    depth: &[f64],
    flattened: SurfaceKind,
) -> Result<Vec<Curve>> {
    let white =
        match flattened {
            SurfaceKind::White => None,
            _ => {
                let points = patch.original.iter().map(|&v| inputs.white[v]).collect();
                Some(patch.mesh.with_positions(points).with_context(|| {
                    format!("{}: cannot trace the curves on it", inputs.surface)
                })?)
            }
        };
    let tracer = FundusTracer::new(white.as_ref().unwrap_or(&patch.mesh), depth);
    inputs
        .curves
        .iter()
        .map(|input| {
            let name = &input.name;
            let to_patch = |v: usize| -> Result<usize> {
                patch.local[v].with_context(|| {
                    format!(
                        "curve {name}: vertex {} was cut away with the medial wall",
                        inputs.subdivision.ancestor(v)
                    )
                })
            };
            Ok(match &input.vertices {
                CurveInput::Trace([a, b]) => tracer
                    .trace(to_patch(*a)?, to_patch(*b)?, name)
                    .map_err(|e| anyhow::anyhow!(on_surface(e, patch, &inputs.subdivision)))?,
                CurveInput::Path(ids) => Curve {
                    name: name.clone(),
                    vertices: ids.iter().map(|&v| to_patch(v)).collect::<Result<_>>()?,
                },
            })
        })
        .collect()
}

/// A landmark error with its patch vertex ids as the user's surface ids (the nearest input
/// vertex for one that subdivision added).
fn on_surface(e: LandmarkError, patch: &Patch, subdivision: &Subdivision) -> String {
    let id = |v: usize| subdivision.ancestor(patch.original[v]);
    match e {
        LandmarkError::NotAPath { curve, a, b } => LandmarkError::NotAPath {
            curve,
            a: id(a),
            b: id(b),
        },
        LandmarkError::Crossing(a, b, v) => LandmarkError::Crossing(a, b, id(v)),
        LandmarkError::OnBoundary(c, v) => LandmarkError::OnBoundary(c, id(v)),
        LandmarkError::RevisitsVertex(c, v) => LandmarkError::RevisitsVertex(c, id(v)),
        LandmarkError::TriangleOnCurve { curve, a, b, c } => LandmarkError::TriangleOnCurve {
            curve,
            a: id(a),
            b: id(b),
            c: id(c),
        },
        other => other,
    }
    .to_string()
}

/// Where `curve`'s vertices go on their target `polyline`: at the fractions of their arc
/// length in the disk when the curve is straightened (it keeps its spacing); when the target
/// is given, at the fractions of their arc length on the surface, matched to the fractions
/// shared targets carry (the template curve's own spacing) or else to the polyline's length.
fn placed(
    mesh: &TriMesh,
    uv: &[C64],
    curve: &Curve,
    polyline: &[C64],
    input: &InputCurve,
) -> Vec<C64> {
    match (&input.target, &input.fractions) {
        (CurveTarget::Straighten, _) => target_positions_in_disk(uv, curve, polyline),
        (CurveTarget::Polyline(_), Some(fractions)) => {
            target_positions_at(mesh, curve, polyline, fractions)
        }
        (CurveTarget::Polyline(_), None) => target_positions(mesh, curve, polyline),
    }
}

/// The root mean square distance of a curve from its shared target, after the alignment, up
/// to which the local matchings close it alone: 1.25 × the farthest curve of fsaverage5's
/// mirrored right hemisphere (central, 0.040), which they do. Farther (another mesh's
/// flattening: Conte69 0.26, pycortex's S1 0.47 with its relaxation cuts as slits), the coarse matching of the whole disk moves
/// the curves first.
const LOCAL_REACH: f64 = 0.05;

/// Past this rms distance after the alignment (half the radius), a curve is taken for another
/// anatomy than its target's, and the job refused before any matching.
const MAX_ALIGNED_CURVE_RMS: f64 = 0.5;

/// A curve whose reversed target is this much closer than its own (rms) was traced between
/// swapped end points.
const SWAPPED_ENDS_RATIO: f64 = 0.5;

/// With shared targets (every curve's target carries the template's fractions): moves the
/// flattening `uv` by the disk automorphism that brings the curves' vertices closest to where
/// they go (docs/method.md §7.3), then, when a curve stays farther than [`LOCAL_REACH`], by
/// the coarse matching of the whole disk (§7.3), and reports both; else leaves `uv` alone.
/// Refuses, naming the curves, a curve whose ends look swapped and curves farther than
/// [`MAX_ALIGNED_CURVE_RMS`] after the alignment.
fn align_to_shared(
    mesh: &TriMesh,
    uv: &mut [C64],
    curves: &[Curve],
    polylines: &[Vec<C64>],
    inputs: &[InputCurve],
    flatmap: Flatmap,
) -> Result<Option<AlignmentReport>> {
    if inputs.is_empty() || inputs.iter().any(|c| c.fractions.is_none()) {
        return Ok(None);
    }
    let (mut points, mut targets) = (Vec::new(), Vec::new());
    let mut spans = Vec::new();
    for ((curve, polyline), input) in curves.iter().zip(polylines).zip(inputs) {
        let start = points.len();
        points.extend(curve.vertices.iter().map(|&v| uv[v]));
        targets.extend(placed(mesh, uv, curve, polyline, input));
        spans.push((curve.name.as_str(), start..points.len()));
    }
    let fit = align_to_targets(&points, &targets);
    let moved: Vec<C64> = points.iter().map(|&z| fit.mobius.apply(z)).collect();
    let rms_of = |span: std::ops::Range<usize>, reversed: bool| {
        let n = span.len().max(1);
        let sum: f64 = span
            .clone()
            .map(|k| {
                let goal = if reversed {
                    span.end - 1 - (k - span.start)
                } else {
                    k
                };
                (moved[k] - targets[goal]).norm_sqr()
            })
            .sum();
        (sum / n as f64).sqrt()
    };
    for (name, span) in &spans {
        let (own, reversed) = (rms_of(span.clone(), false), rms_of(span.clone(), true));
        if reversed < SWAPPED_ENDS_RATIO * own {
            bail!(
                "the shared targets: curve {name} lies along its target backwards ({own:.3} from it, {reversed:.3} from it reversed, rms): its end points are swapped; give them in the other order"
            );
        }
    }
    let mut far: Vec<(&str, f64)> = spans
        .iter()
        .map(|(name, span)| (*name, rms_of(span.clone(), false)))
        .collect();
    far.sort_by(|a, b| b.1.total_cmp(&a.1));
    let named: Vec<String> = far
        .iter()
        .take(3)
        .map(|(name, d)| format!("{name} {d:.3}"))
        .collect();
    tracing::info!(
        "moved the flattening to the shared targets: the curves' rms distance {:.4} -> {:.4} (farthest: {}; a = {:.4}{:+.4}i, theta = {:.4})",
        fit.rms_before,
        fit.rms_after,
        named.join(", "),
        fit.mobius.a.re,
        fit.mobius.a.im,
        fit.mobius.theta
    );
    if far[0].1 > MAX_ALIGNED_CURVE_RMS {
        bail!(
            "the shared targets: even the disk automorphism closest to them leaves the curves {:.3} from their targets (rms; farthest: {}; at most {MAX_ALIGNED_CURVE_RMS} a curve): the other hemisphere without `mirror`, a wrong curve file, or a sphere not registered to the targets' template?",
            fit.rms_after,
            named.join(", ")
        );
    }
    for z in uv.iter_mut() {
        *z = fit.mobius.apply(*z);
    }
    // The automorphism is conformal, but on a piecewise-linear map only up to the size of its
    // faces: a face just under the cap (the rim of a balanced disk) can end just above it.
    let mended_faces = mend_bad_faces(mesh, uv, &mesh.topology().boundary_vertex_mask())
        .context("the faces the alignment to the shared targets left above the |mu| cap")?;
    let coarse = if far[0].1 > LOCAL_REACH {
        let goals: Vec<Vec<(usize, C64)>> = curves
            .iter()
            .zip(&spans)
            .map(|(curve, (_, span))| {
                curve
                    .vertices
                    .iter()
                    .copied()
                    .zip(targets[span.clone()].iter().copied())
                    .collect()
            })
            .collect();
        match match_coarsely(mesh, uv, &goals) {
            Ok(coarse) => {
                uv.copy_from_slice(&coarse.uv);
                let rms_after = rms_between(&points_of(curves, uv), &targets);
                tracing::info!(
                    "coarse matching of the whole disk ({} vertices, {} curve samples): {} solves, {} faces mended; the curves' rms distance {:.4} -> {:.4}",
                    coarse.vertices,
                    coarse.samples,
                    coarse.solves,
                    coarse.mended_faces,
                    fit.rms_after,
                    rms_after
                );
                Some(CoarseReport {
                    vertices: coarse.vertices,
                    samples: coarse.samples,
                    solves: coarse.solves,
                    stages: coarse.stages,
                    mended_faces: coarse.mended_faces,
                    rms_after,
                    unreachable: None,
                })
            }
            // A helper, not a gate: the local matchings, in their larger regions, may still
            // close what the coarse one could not (a strongly bent curve sent to its chord).
            Err(err) => {
                // Conformal disks of surfaces whose medial walls differ crowd the cortex into
                // the middle differently (docs/method.md §7.3).
                let other_disk = match flatmap {
                    Flatmap::Conformal => " Or a medial wall unlike the template's: the area-balanced disk aligns such surfaces better (`flatmap = \"balanced\"` with balanced targets).",
                    Flatmap::Balanced => "",
                };
                tracing::warn!(
                    "the coarse matching of the whole disk cannot bring the curves to the shared targets ({err}; farthest after the alignment: {}): the local matchings start from the alignment. If they fail too: a wrong curve file, curves in another order than their targets', or a sphere not registered to the targets' template?{other_disk}",
                    named.join(", ")
                );
                Some(CoarseReport {
                    vertices: 0,
                    samples: 0,
                    solves: 0,
                    stages: 0,
                    mended_faces: 0,
                    rms_after: fit.rms_after,
                    unreachable: Some(err.to_string()),
                })
            }
        }
    } else {
        None
    };
    Ok(Some(AlignmentReport {
        a: [fit.mobius.a.re, fit.mobius.a.im],
        theta: fit.mobius.theta,
        rms_before: fit.rms_before,
        rms_after: fit.rms_after,
        coarse,
        mended_faces,
    }))
}

/// The disk positions of every curve's vertices, curve after curve.
fn points_of(curves: &[Curve], uv: &[C64]) -> Vec<C64> {
    curves
        .iter()
        .flat_map(|c| c.vertices.iter().map(|&v| uv[v]))
        .collect()
}

fn rms_between(points: &[C64], targets: &[C64]) -> f64 {
    let sum: f64 = points
        .iter()
        .zip(targets)
        .map(|(p, t)| (p - t).norm_sqr())
        .sum();
    (sum / points.len().max(1) as f64).sqrt()
}

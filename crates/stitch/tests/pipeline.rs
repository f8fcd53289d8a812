//! plan → units → solve (parallel, streamed) → assemble, on a synthetic disk.

use bhf_inpaint::InpaintOptions;
use bhf_landmarks::{target_positions, trace_curve};
use bhf_mesh::{count_flipped, grid, C64};
use bhf_stitch::{
    assemble, assemble_with, codec, plan, set_up_bands, solve_units, solve_units_beside,
    LocalSolution, Subproblem, Unit,
};

#[test]
fn two_subproblems_stitch_into_one_fold_free_map_with_exact_landmarks() {
    let mesh = grid(32);
    let uv = mesh.source_points();
    let flat = vec![0.0; mesh.num_vertices()];
    let v = |x: f64, y: f64| mesh.nearest_vertex(C64::new(x, y));
    let curves = vec![
        trace_curve(&mesh, &flat, v(-0.7, 0.4), v(-0.2, 0.5), "a").unwrap(),
        trace_curve(&mesh, &flat, v(-0.7, 0.1), v(-0.2, 0.2), "b").unwrap(),
        trace_curve(&mesh, &flat, v(0.2, -0.5), v(0.6, -0.2), "c").unwrap(),
    ];
    let p = plan(
        &mesh,
        &uv,
        &curves,
        &[0.0; 3],
        Some(&[vec![0, 1], vec![2]]),
        0.15,
    )
    .unwrap();
    let units: Vec<Unit> = p
        .subproblems
        .iter()
        .map(|s| {
            let lifted: Vec<_> = s
                .curves
                .iter()
                .map(|&c| {
                    let (a, b) = (
                        uv[curves[c].vertices[0]],
                        uv[*curves[c].vertices.last().unwrap()],
                    );
                    // Straighten and lift each curve a little.
                    let t = target_positions(
                        &mesh,
                        &curves[c],
                        &[a + C64::new(0.0, 0.05), b + C64::new(0.0, 0.05)],
                    );
                    (curves[c].name.clone(), curves[c].vertices.clone(), t)
                })
                .collect();
            Unit::new(&mesh, &uv, s, &lifted)
        })
        .collect();
    // Units survive the trip through the codec unchanged.
    for unit in &units {
        let bytes = codec::encode(codec::Kind::Unit, &[1; 32], unit);
        assert_eq!(
            codec::decode::<Unit>(&bytes, codec::Kind::Unit).unwrap(),
            ([1; 32], unit.clone())
        );
    }
    let mut streamed = 0;
    let options = InpaintOptions::default();
    // The bands need no solution: set up beside the solves, they assemble the same map.
    let (solutions, bands) = solve_units_beside(
        &units,
        |_| streamed += 1,
        || set_up_bands(&mesh, &p, &options),
    );
    let (solutions, bands) = (solutions.unwrap(), bands.unwrap());
    assert_eq!(streamed, 2);
    let values = |s: &[LocalSolution]| s.iter().map(|x| x.values.clone()).collect::<Vec<_>>();
    assert_eq!(
        values(&solutions),
        values(&solve_units(&units, |_| {}).unwrap())
    );
    let assembly = assemble(&mesh, &uv, &p, &solutions, &options).unwrap();
    let beside = assemble_with(&uv, &p, &solutions, &bands).unwrap();
    assert_eq!(beside.map, assembly.map);
    assert_eq!(count_flipped(&mesh, &assembly.map), 0);
    for unit in &units {
        for (v, target) in unit.landmarks() {
            assert_eq!(assembly.map[unit.vertices[v]], target, "landmark {v}");
        }
    }
    let boundary = mesh.topology().boundary_vertex_mask();
    assert!((0..mesh.num_vertices())
        .filter(|&v| boundary[v])
        .all(|v| assembly.map[v] == uv[v]));
    // Outside every region the map is the flattening, bit for bit.
    assert!((0..mesh.num_vertices())
        .filter(|&v| assembly.subproblem[v].is_none())
        .all(|v| assembly.map[v] == uv[v]));
    // Each band was inpainted, and moved: its vertices are no longer the local solution's.
    for (band, solution) in assembly.bands.iter().zip(&solutions) {
        assert!(band.is_some(), "both regions have a band");
        let moved = solution
            .values
            .iter()
            .filter(|&&(v, [x, y])| assembly.map[v] != C64::new(x, y))
            .count();
        assert!(moved > 0, "subproblem {}", solution.id);
    }
}

#[test]
fn solving_is_the_same_on_one_thread_and_many() {
    let mesh = grid(16);
    let uv = mesh.source_points();
    let flat = vec![0.0; mesh.num_vertices()];
    let v = |x: f64, y: f64| mesh.nearest_vertex(C64::new(x, y));
    let curve = trace_curve(&mesh, &flat, v(-0.5, 0.0), v(0.5, 0.0), "a").unwrap();
    let t = target_positions(&mesh, &curve, &[C64::new(-0.5, 0.1), C64::new(0.5, -0.1)]);
    let region_faces: Vec<usize> = (0..mesh.num_faces())
        .filter(|&f| mesh.faces()[f].iter().all(|&x| uv[x].norm() < 0.9))
        .collect();
    let subproblem = Subproblem {
        id: 0,
        curves: vec![0],
        region_faces,
        band_vertices: Vec::new(),
    };
    let unit = Unit::new(
        &mesh,
        &uv,
        &subproblem,
        &[("a".into(), curve.vertices.clone(), t)],
    );
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| solve_units(&[unit.clone(), unit.clone()], |_| {}).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(
        one.iter().map(|s| s.values.clone()).collect::<Vec<_>>(),
        two.iter().map(|s| s.values.clone()).collect::<Vec<_>>()
    );
}

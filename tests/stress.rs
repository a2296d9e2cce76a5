//! The short stress campaign: 1.2 x 10^4 structured random inputs through every public entry point,
//! with no panic and no call over the stated bound (the long run is recorded in docs/testing.md).
#[path = "../examples/common/mod.rs"]
mod tools;

#[test]
fn ten_thousand_inputs_without_a_panic_or_a_hang() {
    let counts = match tools::stress::campaign(12_000, 20261215) {
        Ok(c) => c,
        Err(f) => panic!("iteration {} ({}): {}", f.iteration, f.generator, f.what),
    };
    // Every generator ran its share, and the campaign reached the interesting outcomes (not
    // only the input errors).
    for g in tools::stress::GENERATORS {
        assert_eq!(counts[&format!("{g}: inputs")], 2000, "{g}");
    }
    for k in [
        "structured: bounded",
        "structured: infeasible",
        "structured: unbounded",
        "structured: projection:bounded",
        "shapes: posture:verdict",
        "snapshot_text: phi_extremes:exit0",
        "snapshot_text: phi_extremes:exit2",
        "mesh_bytes: mesh:ok",
        "urdf: urdf:hand",
        "urdf: urdf:error:UnsupportedJoint",
        "urdf: urdf:error:Urdf",
        "urdf: urdf:posture_at",
        "grasp_cli: grasp:exit_0",
        "grasp_cli: grasp:exit_2",
    ] {
        assert!(
            counts.get(k).copied().unwrap_or(0) > 0,
            "{k} never reached: {counts:?}"
        );
    }
}

#[test]
fn inputs_past_the_size_limits_are_refused_before_they_are_read() {
    use forceflow::limits::*;
    use forceflow::Error;
    // A pyramid of 2^40 edges would allocate terabytes.
    assert!(matches!(
        forceflow::friction::FrictionModel::inscribed(0.2, 1 << 40),
        Err(Error::TooLarge { limit, .. }) if limit == MAX_EDGES as u64
    ));
    // Snapshot text past its limit: refused before parsing.
    let big = " ".repeat(MAX_SNAPSHOT_BYTES + 1);
    assert!(matches!(
        forceflow::snapshot::Snapshot::from_json(&big),
        Err(Error::TooLarge { .. })
    ));
    // A mesh file past its limit (a sparse file: nothing is written, nothing is read).
    let path = std::env::temp_dir().join(format!("forceflow-big-{}.stl", std::process::id()));
    let f = std::fs::File::create(&path).unwrap();
    f.set_len(MAX_MESH_BYTES + 1).unwrap();
    let r = forceflow::geometry::Shape::from_stl(&path);
    std::fs::remove_file(&path).ok();
    assert!(matches!(r, Err(Error::TooLarge { limit, .. }) if limit == MAX_MESH_BYTES));
    // A diagram grid and a pipe sampling past theirs.
    let fig = forceflow::paper::figure("fig8b").unwrap();
    let grid = fig.grid(1 << 20);
    assert!(matches!(
        forceflow::diagram::force_flow(&fig.valid_scene(), &grid, &fig.axes()),
        Err(Error::TooLarge { .. })
    ));
    let sampling = forceflow::pipe::PipeSampling {
        sections: 1 << 20,
        rings: 1 << 20,
        angles: 1 << 20,
    };
    assert!(matches!(sampling.validate(), Err(Error::TooLarge { .. })));
}

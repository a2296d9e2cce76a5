//! STL, OBJ and COLLADA bytes into the mesh readers (through a temporary file: the readers
//! take paths).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("forceflow-fuzz-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    for name in ["m.stl", "m.obj", "m.dae"] {
        let path = dir.join(name);
        if std::fs::write(&path, data).is_ok() {
            let _ = forceflow::geometry::Shape::from_mesh_file(&path);
        }
    }
});

//! STL and OBJ bytes into the mesh loaders (through a temporary file: the loaders read paths).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("forceflow-fuzz-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    for (name, stl) in [("m.stl", true), ("m.obj", false)] {
        let path = dir.join(name);
        if std::fs::write(&path, data).is_ok() {
            let _ = if stl {
                forceflow::geometry::Shape::from_stl(&path)
            } else {
                forceflow::geometry::Shape::from_obj(&path)
            };
        }
    }
});

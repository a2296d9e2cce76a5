//! The collision geometry a URDF names: primitives, and mesh files resolved against the
//! caller's directory, each read once per load, within one budget per URDF.

use super::UrdfOptions;
use crate::error::{check_size, Error, Result, Subject};
use crate::kinematics::Primitive;
use crate::math::{Real, Vector3};
use parry3d_f64::shape::SharedShape;
#[cfg(feature = "mesh-io")]
use std::collections::HashMap;
#[cfg(feature = "mesh-io")]
use std::path::{Path, PathBuf};
#[cfg(feature = "mesh-io")]
use std::sync::Arc;

/// The meshes one load has read (by the path of the file opened), and what it has spent of
/// [`crate::limits::MAX_URDF_MESH_BYTES`] and [`crate::limits::MAX_URDF_MESH_TRIANGLES`].
pub(super) struct MeshCache<'a> {
    options: &'a UrdfOptions,
    #[cfg(feature = "mesh-io")]
    read: HashMap<PathBuf, Arc<crate::geometry::shapes::mesh_io::RawMesh>>,
    /// Each mesh at each scale, with its parry shape built once.
    #[cfg(feature = "mesh-io")]
    built: HashMap<(PathBuf, [u64; 3]), (Primitive, SharedShape)>,
    #[cfg(feature = "mesh-io")]
    bytes: u64,
    #[cfg(feature = "mesh-io")]
    triangles: u64,
}

impl<'a> MeshCache<'a> {
    pub(super) fn new(options: &'a UrdfOptions) -> Self {
        Self {
            options,
            #[cfg(feature = "mesh-io")]
            read: HashMap::new(),
            #[cfg(feature = "mesh-io")]
            built: HashMap::new(),
            #[cfg(feature = "mesh-io")]
            bytes: 0,
            #[cfg(feature = "mesh-io")]
            triangles: 0,
        }
    }

    /// One `<geometry>` as a primitive in its collision frame, with its parry shape for a mesh
    /// (built once per file and scale in a load).
    pub(super) fn primitive(&mut self, g: &urdf_rs::Geometry) -> Result<(Primitive, Option<SharedShape>)> {
        let p = match g {
            urdf_rs::Geometry::Box { size } => Primitive::Cuboid {
                half_extents: Vector3::from(size.0) * 0.5,
            },
            urdf_rs::Geometry::Cylinder { radius, length } => Primitive::Cylinder {
                radius: *radius,
                half_length: 0.5 * length,
            },
            urdf_rs::Geometry::Capsule { radius, length } => Primitive::Capsule {
                radius: *radius,
                half_length: 0.5 * length,
            },
            urdf_rs::Geometry::Sphere { radius } => Primitive::Ball { radius: *radius },
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let (p, shape) = self.mesh(filename, scale.as_ref().map(|s| s.0))?;
                return Ok((p, Some(shape)));
            }
        };
        Ok((p, None))
    }

    #[cfg(not(feature = "mesh-io"))]
    fn mesh(&mut self, filename: &str, _scale: Option<[Real; 3]>) -> Result<(Primitive, SharedShape)> {
        let _ = self.options;
        Err(Error::Mesh {
            path: filename.to_string(),
            reason: "mesh files need the mesh-io feature",
        })
    }

    #[cfg(feature = "mesh-io")]
    fn mesh(&mut self, filename: &str, scale: Option<[Real; 3]>) -> Result<(Primitive, SharedShape)> {
        let err = |reason| Error::Mesh {
            path: filename.to_string(),
            reason,
        };
        let s = Vector3::from(scale.unwrap_or([1.0; 3]));
        if !s.iter().all(|v| v.is_finite()) {
            return Err(err("the scale is not finite"));
        }
        let (path, mesh) = self.load(filename)?;
        // Every use counts: each is a copy in the hand.
        self.triangles = self.triangles.saturating_add(mesh.triangles.len() as u64);
        check_size(
            Subject::Named("URDF mesh triangles (every use)"),
            self.triangles,
            crate::limits::MAX_URDF_MESH_TRIANGLES,
        )?;
        let key = (path, [s.x.to_bits(), s.y.to_bits(), s.z.to_bits()]);
        if let Some((p, shape)) = self.built.get(&key) {
            return Ok((p.clone(), shape.clone()));
        }
        let primitive = Primitive::TriMesh {
            vertices: mesh
                .vertices
                .iter()
                .map(|p| crate::math::Point3::from(p.coords.component_mul(&s)))
                .collect(),
            triangles: mesh.triangles.clone(),
        };
        let shape = primitive.build()?;
        self.built.insert(key, (primitive.clone(), shape.clone()));
        Ok((primitive, shape))
    }

    /// The mesh a filename names: resolved and checked, from the cache when this load has read
    /// it already.
    #[cfg(feature = "mesh-io")]
    fn load(&mut self, filename: &str) -> Result<(PathBuf, Arc<crate::geometry::shapes::mesh_io::RawMesh>)> {
        use crate::geometry::shapes::mesh_io::{self, MeshFormat};
        let err = |reason| Error::Mesh {
            path: filename.to_string(),
            reason,
        };
        let (dir, rel) = self.resolve(filename)?;
        let full = dir.join(rel);
        let format = MeshFormat::of(&full)
            .ok_or_else(|| err("unsupported mesh format (STL, OBJ and COLLADA .dae are read)"))?;
        let opened = mesh_io::open(&full).map_err(|e| match e {
            Error::Mesh { reason, .. } => err(reason),
            e => e,
        })?;
        if !self.options.allow_outside_paths {
            // The file as opened, not as named: a link swapped in between cannot lead out.
            if !opened.resolved.starts_with(dir.canonicalize()?) {
                return Err(err("the path leaves the mesh directory through a link"));
            }
        }
        if let Some(m) = self.read.get(&opened.resolved) {
            return Ok((opened.resolved.clone(), Arc::clone(m)));
        }
        let resolved = opened.resolved.clone();
        let bytes = opened.read()?;
        self.bytes = self.bytes.saturating_add(bytes.len() as u64);
        check_size(
            Subject::Named("URDF mesh files (bytes)"),
            self.bytes,
            crate::limits::MAX_URDF_MESH_BYTES,
        )?;
        let mesh = Arc::new(mesh_io::parse(&bytes, format)?);
        self.read.insert(resolved.clone(), Arc::clone(&mesh));
        Ok((resolved, mesh))
    }

    /// The directory and the relative path a mesh filename names (`package://NAME/` resolved
    /// through the package map, or stripped without one; `file://` stripped), refused when it
    /// leaves the directory unless allowed.
    #[cfg(feature = "mesh-io")]
    fn resolve<'f>(&self, filename: &'f str) -> Result<(&'a Path, &'f Path)> {
        let err = |reason| Error::Mesh {
            path: filename.to_string(),
            reason,
        };
        let package = filename
            .strip_prefix("package://")
            .map(|rest| rest.split_once('/').unwrap_or((rest, "")));
        let (dir, rel) = match package {
            // A package map: the package's own directory.
            Some((name, rest)) if !self.options.packages.is_empty() => (
                self.options
                    .packages
                    .get(name)
                    .map(PathBuf::as_path)
                    .ok_or_else(|| err("the package is not in the package map"))?,
                rest,
            ),
            _ => (
                self.options
                    .mesh_dir
                    .as_deref()
                    .ok_or_else(|| err("no mesh directory was given"))?,
                match package {
                    Some((_, rest)) => rest,
                    None => filename.strip_prefix("file://").unwrap_or(filename),
                },
            ),
        };
        // An empty directory (the parent of a bare file name) is the current one.
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        let rel = Path::new(rel);
        let escapes = rel.is_absolute()
            || rel
                .components()
                .any(|c| !matches!(c, std::path::Component::Normal(_) | std::path::Component::CurDir));
        if escapes && !self.options.allow_outside_paths {
            return Err(err("the path leaves the mesh directory (absolute or '..')"));
        }
        Ok((dir, rel))
    }
}

#[cfg(all(test, feature = "mesh-io"))]
mod tests {
    use super::*;

    #[test]
    fn a_mesh_named_several_ways_is_read_once_and_built_once_per_scale() {
        let dir = std::env::temp_dir().join(format!("forceflow-meshes-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // One triangle, ASCII STL.
        let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        std::fs::write(dir.join("a.stl"), stl).unwrap();
        let options = UrdfOptions {
            mesh_dir: Some(dir.clone()),
            ..Default::default()
        };
        let mut cache = MeshCache::new(&options);
        let mesh = |filename: &str, scale: Option<[Real; 3]>| urdf_rs::Geometry::Mesh {
            filename: filename.into(),
            scale: scale.map(urdf_rs::Vec3),
        };
        for name in ["a.stl", "./a.stl", "package://hand/a.stl", "file://a.stl"] {
            let (p, shape) = cache.primitive(&mesh(name, None)).unwrap();
            assert!(matches!(p, Primitive::TriMesh { ref triangles, .. } if triangles.len() == 1));
            assert!(shape.is_some());
        }
        let (p, _) = cache.primitive(&mesh("a.stl", Some([2.0, 2.0, 2.0]))).unwrap();
        let Primitive::TriMesh { vertices, .. } = p else {
            panic!()
        };
        assert_eq!(vertices[1], crate::math::Point3::new(2.0, 0.0, 0.0));
        // One file read, its bytes counted once; five uses of its triangle; two scales built.
        assert_eq!(cache.read.len(), 1);
        assert_eq!(cache.bytes, stl.len() as u64);
        assert_eq!(cache.triangles, 5);
        assert_eq!(cache.built.len(), 2);
    }

    #[test]
    fn a_package_map_keeps_two_packages_meshes_apart() {
        let root = std::env::temp_dir().join(format!("forceflow-packages-{}", std::process::id()));
        let tri = |x: Real| {
            format!("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex {x} 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
        };
        for (pkg, x) in [("left", 1.0), ("right", 3.0)] {
            std::fs::create_dir_all(root.join(pkg).join("meshes")).unwrap();
            std::fs::write(root.join(pkg).join("meshes/link.stl"), tri(x)).unwrap();
        }
        let mesh = |filename: &str| urdf_rs::Geometry::Mesh {
            filename: filename.into(),
            scale: None,
        };
        let second_vertex = |p: Primitive| match p {
            Primitive::TriMesh { vertices, .. } => vertices[1].x,
            _ => panic!("a mesh"),
        };
        let options = UrdfOptions {
            mesh_dir: Some(root.join("left")),
            packages: [("left", "left"), ("right", "right")]
                .into_iter()
                .map(|(n, d)| (n.to_string(), root.join(d)))
                .collect(),
            ..Default::default()
        };
        // The second vertex's x of the mesh a filename names (1 in left's, 3 in right's).
        let x_of = |cache: &mut MeshCache, name: &str| second_vertex(cache.primitive(&mesh(name)).unwrap().0);
        let mut cache = MeshCache::new(&options);
        let l = x_of(&mut cache, "package://left/meshes/link.stl");
        let r = x_of(&mut cache, "package://right/meshes/link.stl");
        assert_eq!((l, r), (1.0, 3.0));
        assert_eq!(cache.read.len(), 2);
        // A plain path still resolves against mesh_dir; an unknown package and a path out of
        // its package are refused.
        assert_eq!(x_of(&mut cache, "meshes/link.stl"), 1.0);
        for bad in [
            "package://other/meshes/link.stl",
            "package://left/../right/meshes/link.stl",
        ] {
            assert!(
                matches!(cache.primitive(&mesh(bad)), Err(Error::Mesh { .. })),
                "{bad}"
            );
        }
        // Without a map both names are the mesh directory's one file.
        let plain = UrdfOptions {
            mesh_dir: Some(root.join("right")),
            ..Default::default()
        };
        let mut cache = MeshCache::new(&plain);
        let l = x_of(&mut cache, "package://left/meshes/link.stl");
        let r = x_of(&mut cache, "package://right/meshes/link.stl");
        assert_eq!((l, r), (3.0, 3.0));
        std::fs::remove_dir_all(&root).unwrap();
    }
}

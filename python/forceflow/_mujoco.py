"""A compiled MuJoCo model (`mujoco.MjModel`) written back as MJCF text for forceflow's MJCF
reader: bodies, hinge and other joints, geoms, sites, joint equalities, fixed tendons and
actuators, from the model's arrays (so any file MuJoCo compiles, edited with `MjSpec` or not).

Everything is written in radians, with explicit `limited` flags, in the compiled frames
(`body_pos`/`body_quat` relative to the parent, joints and geoms in their body). A mesh geom's
compiled vertices (MuJoCo's, recentred and scaled) are written to an OBJ file in a temporary
directory, at the geom's compiled pose, so the mesh sits where MuJoCo has it; visual geoms keep
their `contype`/`conaffinity`, so the reader drops them as it does for a file."""

from __future__ import annotations

import os
import tempfile
from typing import Any, Dict, List, Optional, Sequence
from xml.sax.saxutils import quoteattr

# mjtJoint, mjtGeom, mjtEq, mjtWrap, mjtTrn (MuJoCo's enums, stable since 2.x).
_JOINT = {0: "free", 1: "ball", 2: "slide", 3: "hinge"}
_GEOM = {2: "sphere", 3: "capsule", 4: "ellipsoid", 5: "cylinder", 6: "box", 7: "mesh"}
_EQ_JOINT = 2
_WRAP_JOINT = 1
_TRN_JOINT, _TRN_TENDON = 0, 3


def _v(x: Any) -> str:
    return " ".join(repr(float(a)) for a in x)


def _name(model: Any, kind: str, i: int, fallback: str) -> str:
    n = getattr(model, kind)(i).name
    return n if n else fallback


def from_mujoco(model: Any, palm: Optional[str], palm_normal: Optional[Sequence[float]]) -> Any:
    """`Hand.from_mujoco`: the model as MJCF text, its meshes as OBJ files beside it."""
    from ._forceflow import Hand

    with tempfile.TemporaryDirectory(prefix="forceflow-mujoco-") as d:
        text = to_mjcf(model, d)
        return Hand.from_mjcf_text(text, directory=d, palm=palm, palm_normal=palm_normal, name="mujoco")


def _write_mesh(model: Any, m: int, path: str) -> None:
    va, vn = int(model.mesh_vertadr[m]), int(model.mesh_vertnum[m])
    fa, fn = int(model.mesh_faceadr[m]), int(model.mesh_facenum[m])
    with open(path, "w") as f:
        for v in model.mesh_vert[va : va + vn]:
            f.write(f"v {float(v[0])!r} {float(v[1])!r} {float(v[2])!r}\n")
        for t in model.mesh_face[fa : fa + fn]:
            f.write(f"f {int(t[0]) + 1} {int(t[1]) + 1} {int(t[2]) + 1}\n")


def to_mjcf(model: Any, mesh_dir: str) -> str:
    """MJCF text of `model` (a compiled `mujoco.MjModel`), its meshes written to `mesh_dir`."""
    out: List[str] = ['<mujoco model="compiled">', '  <compiler angle="radian" autolimits="false"/>']
    if model.nmesh:
        out.append("  <asset>")
        for m in range(model.nmesh):
            _write_mesh(model, m, os.path.join(mesh_dir, f"mesh{m}.obj"))
            out.append(f'    <mesh name="mesh{m}" file="mesh{m}.obj"/>')
        out.append("  </asset>")
    children: Dict[int, List[int]] = {}
    for b in range(1, model.nbody):
        children.setdefault(int(model.body_parentid[b]), []).append(b)
    body_names = [_name(model, "body", b, f"body{b}") for b in range(model.nbody)]
    joint_names = [_name(model, "joint", j, f"joint{j}") for j in range(model.njnt)]

    def body(b: int, depth: int) -> None:
        pad = "  " * depth
        out.append(
            f"{pad}<body name={quoteattr(body_names[b])} pos=\"{_v(model.body_pos[b])}\" "
            f"quat=\"{_v(model.body_quat[b])}\">"
        )
        for j in range(int(model.body_jntadr[b]), int(model.body_jntadr[b] + model.body_jntnum[b])):
            kind = _JOINT.get(int(model.jnt_type[j]), "unknown")
            lo, hi = model.jnt_range[j]
            limited = "true" if bool(model.jnt_limited[j]) else "false"
            out.append(
                f"{pad}  <joint name={quoteattr(joint_names[j])} type=\"{kind}\" "
                f"pos=\"{_v(model.jnt_pos[j])}\" axis=\"{_v(model.jnt_axis[j])}\" "
                f"limited=\"{limited}\" range=\"{float(lo)!r} {float(hi)!r}\"/>"
            )
        for g in range(int(model.body_geomadr[b]), int(model.body_geomadr[b] + model.body_geomnum[b])):
            kind = _GEOM.get(int(model.geom_type[g]))
            if kind is None:
                continue
            size = model.geom_size[g]
            n = {"sphere": 1, "capsule": 2, "cylinder": 2}.get(kind, 3)
            extra = ""
            if kind == "mesh":
                extra = f' mesh="mesh{int(model.geom_dataid[g])}"'
            out.append(
                f"{pad}  <geom name={quoteattr(_name(model, 'geom', g, f'geom{g}'))} type=\"{kind}\" "
                f"size=\"{_v(size[:n])}\" pos=\"{_v(model.geom_pos[g])}\" "
                f"quat=\"{_v(model.geom_quat[g])}\" contype=\"{int(model.geom_contype[g])}\" "
                f"conaffinity=\"{int(model.geom_conaffinity[g])}\"{extra}/>"
            )
        for s in range(model.nsite):
            if int(model.site_bodyid[s]) == b:
                out.append(
                    f"{pad}  <site name={quoteattr(_name(model, 'site', s, f'site{s}'))} "
                    f"pos=\"{_v(model.site_pos[s])}\" quat=\"{_v(model.site_quat[s])}\"/>"
                )
        for c in children.get(b, []):
            body(c, depth + 1)
        out.append(f"{pad}</body>")

    out.append("  <worldbody>")
    for c in children.get(0, []):
        body(c, 2)
    out.append("  </worldbody>")
    eqs = [e for e in range(model.neq) if int(model.eq_type[e]) == _EQ_JOINT]
    if eqs:
        out.append("  <equality>")
        for e in eqs:
            j1, j2 = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
            j2_attr = f" joint2={quoteattr(joint_names[j2])}" if j2 >= 0 else ""
            out.append(
                f"    <joint joint1={quoteattr(joint_names[j1])}{j2_attr} "
                f"polycoef=\"{_v(model.eq_data[e][:5])}\"/>"
            )
        out.append("  </equality>")
    if model.ntendon:
        out.append("  <tendon>")
        for t in range(model.ntendon):
            name = quoteattr(_name(model, "tendon", t, f"tendon{t}"))
            adr, num = int(model.tendon_adr[t]), int(model.tendon_num[t])
            wraps = range(adr, adr + num)
            limited = "true" if bool(model.tendon_limited[t]) else "false"
            lo, hi = model.tendon_range[t]
            if not all(int(model.wrap_type[w]) == _WRAP_JOINT for w in wraps):
                out.append(f"    <spatial name={name}/>")
                continue
            out.append(f"    <fixed name={name} limited=\"{limited}\" range=\"{float(lo)!r} {float(hi)!r}\">")
            for w in wraps:
                j = int(model.wrap_objid[w])
                out.append(f"      <joint joint={quoteattr(joint_names[j])} coef=\"{float(model.wrap_prm[w])!r}\"/>")
            out.append("    </fixed>")
        out.append("  </tendon>")
    if model.nu:
        out.append("  <actuator>")
        for a in range(model.nu):
            name = quoteattr(_name(model, "actuator", a, f"actuator{a}"))
            trn, target = int(model.actuator_trntype[a]), int(model.actuator_trnid[a][0])
            gear = float(model.actuator_gear[a][0])
            force = ""
            if bool(model.actuator_forcelimited[a]):
                lo, hi = (float(v) for v in model.actuator_forcerange[a])
                force = f" forcelimited=\"true\" forcerange=\"{lo!r} {hi!r}\""
            if trn == _TRN_JOINT:
                out.append(f"    <general name={name} joint={quoteattr(joint_names[target])} gear=\"{gear!r}\"{force}/>")
            elif trn == _TRN_TENDON:
                tname = quoteattr(_name(model, "tendon", target, f"tendon{target}"))
                out.append(f"    <general name={name} tendon={tname} gear=\"{gear!r}\"{force}/>")
            else:
                out.append(f"    <general name={name} site=\"unsupported\"/>")
        out.append("  </actuator>")
    out.append("</mujoco>")
    return "\n".join(out) + "\n"

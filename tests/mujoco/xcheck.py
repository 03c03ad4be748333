#!/usr/bin/env python3
"""MuJoCo cross-check of impact's collision detection (see tests/mujoco/README.md).

    xcheck.py run SCENE -o RESULT              MuJoCo's xcheck-result/1 for an xcheck-scene/1
    xcheck.py compare SCENE OURS REFERENCE     the cross-check rules; exit 1 on a hard failure
    xcheck.py same FRESH COMMITTED             exit 1 if two MuJoCo results differ

The comparison rules and tolerances mirror crates/xcheck/src/compare.rs exactly.
"""

import argparse
import json
import math
import sys
import time
from collections import defaultdict

SCENE_FORMATS = ("xcheck-scene/1", "xcheck-scene/2")
RESULT_FORMAT = "xcheck-result/1"
GROUND = -1
HFIELD = -2
PRIMITIVES = ("sphere", "box", "capsule", "convex")

# Pairs whose MuJoCo signed distance is within NEAR_CUTOFF of 0 are listed per frame
# ("near"), so the Rust test can excuse pairs within the band without running MuJoCo.
# Must be at least the widest band of any pair (checked when comparing).
NEAR_CUTOFF = 1e-4

# Tolerances: relative * L + absolute, L = both bounding radii + the larger distance of
# the two body origins from the world origin (README, "Tolerances").
BAND_RELATIVE, BAND_ABSOLUTE = 1e-5, 1e-6
DEPTH_RELATIVE, DEPTH_ABSOLUTE = 1e-4, 1e-5
# Our separating-axis pairs keep a face axis up to FACE_PREFERENCE (contact::FACE_PREFERENCE)
# times as deep as the best edge axis; MuJoCo reports the minimum.
FACE_PREFERENCE = 1.05
FACE_PREFERENCE_KINDS = {"box-box", "capsule-convex", "box-convex", "convex-convex"}

# Two MuJoCo runs agree if distances differ by at most this (the last bits of a
# double may differ between CPUs; counts and pair sets must be identical).
SAME_TOLERANCE = 1e-9


def fail(message):
    print(f"error: {message}", file=sys.stderr)
    sys.exit(2)


def load_json(path, fmts):
    fmts = (fmts,) if isinstance(fmts, str) else fmts
    try:
        with open(path) as f:
            doc = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")
    if not isinstance(doc, dict) or doc.get("format") not in fmts:
        fail(f"{path}: format is {doc.get('format') if isinstance(doc, dict) else None!r}, expected one of {fmts!r}")
    return doc


def load_scene(path):
    scene = load_json(path, SCENE_FORMATS)
    bodies = scene.get("bodies")
    frames = scene.get("frames")
    if not isinstance(bodies, list) or not isinstance(frames, list):
        fail(f"{path}: needs 'bodies' and 'frames' lists")
    for f, frame in enumerate(frames):
        if len(frame) != len(bodies):
            fail(f"{path}: frame {f} has {len(frame)} poses for {len(bodies)} bodies")
        for b, pose in enumerate(frame):
            if len(pose) != 7 or not all(math.isfinite(x) for x in pose):
                fail(f"{path}: frame {f}, body {b}: a pose is 7 finite numbers, got {pose}")
    v2 = scene.get("hfield") is not None
    for i, body in enumerate(bodies):
        shape = body.get("shape", {})
        if shape.get("type") == "compound":
            v2 = True
            for g in shape.get("geoms", []):
                if g.get("shape", {}).get("type") not in PRIMITIVES:
                    fail(f"{path}: body {i}: a compound's geoms are primitives")
        elif shape.get("type") not in PRIMITIVES:
            fail(f"{path}: body {i}: unknown shape {shape.get('type')!r}")
    if v2 and scene["format"] != "xcheck-scene/2":
        fail(f"{path}: a heightfield or a compound needs format xcheck-scene/2")
    h = scene.get("hfield")
    if h is not None and (h["rows"] < 2 or h["columns"] < 2 or len(h["heights"]) != h["rows"] * h["columns"]):
        fail(f"{path}: hfield: needs at least 2 x 2 samples and rows x columns heights")
    return scene


# ---------------------------------------------------------------- geometry helpers


def norm(v):
    return math.sqrt(sum(x * x for x in v))


def bounding_radius(shape):
    """Mirror of ShapeSpec::bounding_radius."""
    t = shape["type"]
    if t == "sphere":
        return shape["radius"]
    if t == "box":
        return norm(shape["half_extents"])
    if t == "capsule":
        return max(norm(shape["a"]), norm(shape["b"])) + shape["radius"]
    if t == "compound":
        return max(norm(geom_pose(g)[0]) + bounding_radius(g["shape"]) for g in shape["geoms"])
    return max((norm(v) for v in shape["vertices"]), default=0.0)


IDENTITY = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]


def geom_pose(g):
    """A compound geom's pose in the body frame: translation, unit quaternion (w first)."""
    p = g.get("pose", IDENTITY)
    return p[:3], quat_normalize(p[3:])


def quat_normalize(q):
    n = norm(q)
    return [x / n for x in q]


def rotate(q, v):
    """Rotate v by the unit quaternion q = (w, x, y, z)."""
    w, x, y, z = q
    # t = 2 (q_vec × v); v' = v + w t + q_vec × t
    tx = 2.0 * (y * v[2] - z * v[1])
    ty = 2.0 * (z * v[0] - x * v[2])
    tz = 2.0 * (x * v[1] - y * v[0])
    return [
        v[0] + w * tx + (y * tz - z * ty),
        v[1] + w * ty + (z * tx - x * tz),
        v[2] + w * tz + (x * ty - y * tx),
    ]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def quat_mul(p, q):
    """The rotation q then p (w first)."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return [
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    ]


def ground_plane(scene):
    g = scene.get("ground")
    if g is None:
        return None
    n = g["normal"]
    length = norm(n)
    return [x / length for x in n], g["offset"] / length


# ---------------------------------------------------------------- MuJoCo side


def fmt(values):
    return " ".join(repr(float(x)) for x in values)


def primitive_geom(s, name, t=None, q=None):
    """One MJCF geom for a primitive whose frame is at (t, q) in the body frame (None:
    the body frame). Capsules and meshes carry the pose in their points, since MJCF's
    fromto overrides pos and quat and a mesh geom is moved to its mesh's centre."""
    moved = (lambda p: p) if t is None else (lambda p: add(t, rotate(q, p)))
    where = "" if t is None else f' pos="{fmt(t)}" quat="{fmt(q)}"'
    kind = s["type"]
    if kind == "sphere":
        return f'<geom type="sphere" size="{fmt([s["radius"]])}"{where}/>', None
    if kind == "box":
        return f'<geom type="box" size="{fmt(s["half_extents"])}"{where}/>', None
    if kind == "capsule":
        a, b = moved(s["a"]), moved(s["b"])
        if norm(sub(s["a"], s["b"])) == 0.0:
            return f'<geom type="sphere" size="{fmt([s["radius"]])}" pos="{fmt(a)}"/>', None
        return f'<geom type="capsule" size="{fmt([s["radius"]])}" fromto="{fmt(a + b)}"/>', None
    verts = [x for v in s["vertices"] for x in moved(v)]
    return f'<geom type="mesh" mesh="{name}"/>', f'<mesh name="{name}" vertex="{fmt(verts)}"/>'


# MuJoCo's heightfield geom frame is z up with the grid centred on it; ours (the scene's)
# is y up with sample (row, column) at (column * cell, height, row * cell). The rotation
# taking MuJoCo's frame to ours is -90 degrees about x (its x, y, z onto our x, -z, y), so
# MuJoCo's +y runs along our -z: its elevation attribute lists the row at +y first, which
# is our row 0, and the rows come out in the file's order.
HFIELD_TURN = [math.sqrt(0.5), -math.sqrt(0.5), 0.0, 0.0]


def hfield_mjcf(h):
    """The <hfield> asset and its geom. MuJoCo normalises the elevation data to [0, 1]
    and scales it by size[2], so the geom sits at the lowest height and size[2] is the
    height range; size[3], the depth of the prisms' base below the lowest height, is one
    cell (bodies in the scenes never reach below the surface by that much)."""
    rows, cols, cell, heights = h["rows"], h["columns"], h["cell"], h["heights"]
    low, high = min(heights), max(heights)
    span = high - low
    rx, ry = 0.5 * (cols - 1) * cell, 0.5 * (rows - 1) * cell
    elevation = [(x - low) / span if span > 0 else 0.0 for x in heights]
    size = [rx, ry, span if span > 0 else cell * 1e-6, cell]
    t, q = h.get("pose", IDENTITY)[:3], quat_normalize(h.get("pose", IDENTITY)[3:])
    pos = add(t, rotate(q, [rx, low, ry]))
    quat = quat_mul(q, HFIELD_TURN)
    asset = f'<hfield name="terrain" nrow="{rows}" ncol="{cols}" size="{fmt(size)}" elevation="{fmt(elevation)}"/>'
    geom = f'<geom name="hfield" type="hfield" hfield="terrain" pos="{fmt(pos)}" quat="{fmt(quat)}"/>'
    return asset, geom


def build_mjcf(scene):
    """One free body per scene body with one geom (a compound: one geom per child at its
    pose), plus the ground plane and the heightfield (margin 0)."""
    assets, bodies = [], []
    for i, body in enumerate(scene["bodies"]):
        s = body["shape"]
        if s["type"] == "compound":
            parts = [primitive_geom(g["shape"], f"m{i}_{k}", *geom_pose(g)) for k, g in enumerate(s["geoms"])]
        else:
            parts = [primitive_geom(s, f"m{i}")]
        assets.extend(a for _, a in parts if a is not None)
        bodies.append(f'<body name="b{i}"><freejoint/>{"".join(g for g, _ in parts)}</body>')
    plane = ground_plane(scene)
    statics = ""
    if plane is not None:
        n, offset = plane
        pos = [x * offset for x in n]
        statics = f'<geom name="ground" type="plane" size="0 0 1" pos="{fmt(pos)}" zaxis="{fmt(n)}"/>'
    if scene.get("hfield") is not None:
        asset, geom = hfield_mjcf(scene["hfield"])
        assets.append(asset)
        statics += geom
    return (
        '<mujoco model="xcheck"><compiler angle="radian"/>'
        f'<asset>{"".join(assets)}</asset>'
        f'<worldbody>{statics}{"".join(bodies)}</worldbody></mujoco>'
    )


def run(scene_path, out_path):
    import mujoco
    import numpy as np

    scene = load_scene(scene_path)
    t0 = time.perf_counter()
    m = mujoco.MjModel.from_xml_string(build_mjcf(scene))
    d = mujoco.MjData(m)
    nbody = len(scene["bodies"])
    # Scene index per geom: its body, or the ground / the heightfield for world geoms.
    owner = []
    for g in range(m.ngeom):
        body = int(m.geom_bodyid[g]) - 1
        if body < 0:
            body = HFIELD if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_HFIELD else GROUND
        owner.append(body)
    # Geom index within its body (0 for a primitive body and for world geoms).
    local = [0 if owner[g] < 0 else g - int(m.body_geomadr[m.geom_bodyid[g]]) for g in range(m.ngeom)]
    compound = {i for i, b in enumerate(scene["bodies"]) if b["shape"]["type"] == "compound"}

    def keyed(g1, g2):
        """((a, b), (a, i, b, j)) for a geom pair, the lower scene index first."""
        (a, i), (b, j) = sorted(((owner[g1], local[g1]), (owner[g2], local[g2])))
        return (a, b), (a, i, b, j)

    m_wide = mujoco.MjModel.from_xml_string(build_mjcf(scene))
    m_wide.geom_margin[:] = NEAR_CUTOFF
    d_wide = mujoco.MjData(m_wide)
    frames = []
    t_collide = t_near = 0.0
    for frame in scene["frames"]:
        t1 = time.perf_counter()
        d.qpos[:] = np.asarray(frame, dtype=np.float64).reshape(-1)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        pairs, parts = {}, {}
        for c in range(d.ncon):
            g1, g2 = (int(g) for g in d.contact.geom[c])
            (a, b), part = keyed(g1, g2)
            dist = float(d.contact.dist[c])
            n, low = pairs.get((a, b), (0, math.inf))
            pairs[(a, b)] = (n + 1, min(low, dist))
            if a in compound or b in compound:
                n, low = parts.get(part, (0, math.inf))
                parts[part] = (n + 1, min(low, dist))
        t2 = time.perf_counter()
        # Near list: candidates are the pairs a second collision pass with every margin
        # set to NEAR_CUTOFF reports (all pairs closer than 2 NEAR_CUTOFF, with their
        # distance); mj_geomDistance gives the signed distance of those near 0.
        d_wide.qpos[:] = d.qpos
        mujoco.mj_kinematics(m_wide, d_wide)
        mujoco.mj_collision(m_wide, d_wide)
        # A body pair's distance is the least over its geom pairs.
        wide = {}
        for c in range(d_wide.ncon):
            g1, g2 = (int(g) for g in d_wide.contact.geom[c])
            key = (g1, g2) if g1 < g2 else (g2, g1)
            wide[key] = min(wide.get(key, math.inf), float(d_wide.contact.dist[c]))
        closest, near_parts = {}, []
        for (g1, g2), low in sorted(wide.items()):
            if abs(low) > 2.0 * NEAR_CUTOFF:
                continue
            dist = float(mujoco.mj_geomDistance(m, d, g1, g2, NEAR_CUTOFF, None))
            key, part = keyed(g1, g2)
            closest[key] = min(closest.get(key, math.inf), dist)
            if (key[0] in compound or key[1] in compound) and abs(dist) < NEAR_CUTOFF:
                near_parts.append([*part, dist])
        near = sorted([a, b, dist] for (a, b), dist in closest.items() if abs(dist) < NEAR_CUTOFF)
        t_collide += t2 - t1
        t_near += time.perf_counter() - t2
        out = sorted([a, b, n, low] for (a, b), (n, low) in pairs.items())
        result_frame = {"ncon": sum(p[2] for p in out), "pairs": out, "near": near}
        if parts:
            result_frame["parts"] = sorted([*k, n, low] for k, (n, low) in parts.items())
        if near_parts:
            result_frame["near_parts"] = sorted(near_parts)
        frames.append(result_frame)
    result = {
        "format": RESULT_FORMAT,
        "engine": f"mujoco {mujoco.__version__}",
        "near_cutoff": NEAR_CUTOFF,
        "frames": frames,
    }
    with open(out_path, "w") as f:
        json.dump(result, f, separators=(",", ":"))
    print(
        f"{scene_path}: MuJoCo {nbody} bodies, {len(frames)} frames, "
        f"{sum(len(fr['pairs']) for fr in frames)} touching pairs, "
        f"{sum(fr['ncon'] for fr in frames)} contacts; collision {t_collide * 1e3:.0f} ms, "
        f"near list {t_near * 1e3:.0f} ms, total {(time.perf_counter() - t0) * 1e3:.0f} ms"
    )


# ---------------------------------------------------------------- comparison

KIND_RANK = {"plane": 0, "hfield": 0, "sphere": 1, "capsule": 2, "box": 3, "convex": 4, "compound": 5}


def kind(scene, i):
    if i == GROUND:
        return "plane"
    if i == HFIELD:
        return "hfield"
    return scene["bodies"][i]["shape"]["type"]


def pair_kind(scene, a, b):
    x, y = kind(scene, a), kind(scene, b)
    if KIND_RANK[x] > KIND_RANK[y]:
        x, y = y, x
    return f"{x}-{y}"


def pose(scene, f, i):
    p = scene["frames"][f][i]
    return p[:3], quat_normalize(p[3:])


def length_scale(scene, f, a, b):
    def part(i):
        if i < 0:
            return 0.0, 0.0
        return bounding_radius(scene["bodies"][i]["shape"]), norm(pose(scene, f, i)[0])

    (ra, pa), (rb, pb) = part(a), part(b)
    return ra + rb + max(pa, pb)


def plane_count(scene, s, t, q, band):
    """Mirror of compare::plane_count: MuJoCo's contacts of a primitive at (t, q) with the
    ground (0 when apart), or None (no rule, or within the band)."""
    plane = ground_plane(scene)
    if plane is None:
        return None
    n, offset = plane

    def below(points, reach):
        count = 0
        for p in points:
            dist = dot(n, p) - offset - reach
            if abs(dist) <= band:
                return None
            count += dist < 0.0
        return count

    if s["type"] == "sphere":
        return below([t], s["radius"])
    if s["type"] == "box":
        h = s["half_extents"]
        corners = []
        for i in range(8):
            sign = [-1.0 if i & 1 == 0 else 1.0, -1.0 if i & 2 == 0 else 1.0, -1.0 if i & 4 == 0 else 1.0]
            corners.append(add(t, rotate(q, [sign[0] * h[0], sign[1] * h[1], sign[2] * h[2]])))
        c = below(corners, 0.0)
        return None if c is None else min(c, 4)
    if s["type"] == "capsule":
        return below([add(t, rotate(q, s["a"])), add(t, rotate(q, s["b"]))], s["radius"])
    return None


def element(scene, f, b, i):
    """Mirror of compare::element: "plane", "hfield", or (shape, t, q) of geom i of body b."""
    if b == GROUND:
        return "plane"
    if b == HFIELD:
        return "hfield"
    t, q = pose(scene, f, b)
    s = scene["bodies"][b]["shape"]
    if s["type"] == "compound":
        if i >= len(s["geoms"]):
            return None
        g = s["geoms"][i]
        gt, gq = geom_pose(g)
        return g["shape"], add(t, rotate(q, gt)), quat_mul(q, gq)
    return (s, t, q) if i == 0 else None


def element_kind(e):
    return e if isinstance(e, str) else e[0]["type"]


def element_rule(scene, ea, eb, band):
    """Mirror of compare::element_rule: (rule name, count) or None."""
    if ea == "hfield" or eb == "hfield":
        return None
    if element_kind(ea) == "sphere" or element_kind(eb) == "sphere":
        return "sphere-anything: 1", 1
    if ea == "plane" and element_kind(eb) in ("box", "capsule"):
        s, t, q = eb
        n = plane_count(scene, s, t, q, band)
        if not n:
            return None
        return ("box-plane: min(corners below, 4)", n) if s["type"] == "box" else ("capsule-plane: ends below", n)
    if element_kind(ea) == "capsule" and element_kind(eb) == "capsule":
        (sa, _, qa), (sb, _, qb) = ea, eb
        u = rotate(qa, sub(sa["b"], sa["a"]))
        v = rotate(qb, sub(sb["b"], sb["a"]))
        sin = norm(cross(u, v)) / (norm(u) * norm(v))
        if sin > 0.02:
            return "capsule-capsule crossing: 1", 1
    return None


def count_rule(scene, f, a, b, band):
    """Mirror of compare::count_rule: (rule name, count) or None; compound pairs have
    their rules per geom pair."""
    if any(i >= 0 and scene["bodies"][i]["shape"]["type"] == "compound" for i in (a, b)):
        return None
    return element_rule(scene, element(scene, f, a, 0), element(scene, f, b, 0), band)


class Judge:
    """Mirror of compare::judge and the Comparison it fills."""

    def __init__(self, cutoff):
        self.cutoff = cutoff
        self.failures = []
        self.common = self.excused = self.compound_pairs = self.prism_shallower = 0
        self.worst_depth = self.worst_prism = 0.0
        self.rules = defaultdict(int)
        self.histogram = defaultdict(lambda: defaultdict(int))

    def __call__(self, label, kind, po, pr, near, hfield, rule, whole, scale):
        band = BAND_RELATIVE * scale + BAND_ABSOLUTE
        if po is not None and pr is not None:
            if not whole:
                return
            (co, do), (cr, dr) = po, pr
            depth_tol = DEPTH_RELATIVE * scale + DEPTH_ABSOLUTE
            if kind.removeprefix("compound geoms ") in FACE_PREFERENCE_KINDS:
                depth_tol += (FACE_PREFERENCE - 1.0) * abs(dr)
            diff = abs(do - dr)
            if hfield and do < dr - depth_tol:
                # MuJoCo's prism depth may be shallower than the surface's, never deeper
                # (compare.rs, Comparison::prism_shallower).
                self.prism_shallower += 1
                self.worst_prism = max(self.worst_prism, diff)
                diff = 0.0
            self.worst_depth = max(self.worst_depth, diff / depth_tol)
            if not diff <= depth_tol:
                self.failures.append(f"{label}: deepest {do} vs reference {dr} (tolerance {depth_tol:.2e})")
            if rule is not None:
                name, n = rule
                self.rules[name] += 1
                if co != n or cr != n:
                    self.failures.append(f"{label}: rule '{name}' says {n}, ours {co}, reference {cr}")
            else:
                self.histogram[kind][co - cr] += 1
        else:
            who = "ours only" if po is not None else "reference only"
            if near is not None and abs(near) <= band and band <= self.cutoff:
                self.excused += 1
            elif near is not None:
                self.failures.append(f"{label}: touching in {who}, reference signed distance {near:.3e} "
                                     f"outside the band {band:.2e}")
            else:
                self.failures.append(f"{label}: touching in {who}, reference signed distance "
                                     f"beyond {self.cutoff:.1e}")


def compare(scene, ours, ref):
    if not (len(ours["frames"]) == len(ref["frames"]) == len(scene["frames"])):
        return [f"frame counts differ: scene {len(scene['frames'])}, ours {len(ours['frames'])}, "
                f"reference {len(ref['frames'])}"], {}
    judge = Judge(ref.get("near_cutoff") or 0.0)
    nbody = len(scene["bodies"])
    for f, (o, r) in enumerate(zip(ours["frames"], ref["frames"])):
        merged = defaultdict(lambda: [None, None])
        for p in o["pairs"]:
            merged[(p[0], p[1])][0] = p
        for p in r["pairs"]:
            merged[(p[0], p[1])][1] = p
        near = {(p[0], p[1]): p[2] for p in r.get("near", [])}
        parts = defaultdict(lambda: defaultdict(lambda: [None, None]))
        for side, result in ((0, o), (1, r)):
            for p in result.get("parts", []):
                parts[(p[0], p[2])][(p[1], p[3])][side] = (p[4], p[5])
        has_parts = [{(p[0], p[2]) for p in result.get("parts", [])} for result in (o, r)]
        near_parts = {tuple(p[:4]): p[4] for p in r.get("near_parts", [])}
        for (a, b) in sorted(merged):
            po, pr = merged[(a, b)]
            static_missing = (a == GROUND and scene.get("ground") is None) or (a == HFIELD and scene.get("hfield") is None)
            if a < HFIELD or b < 0 or b >= nbody or a >= b or static_missing:
                judge.failures.append(f"frame {f}: pair ({a}, {b}) is not a pair of this scene")
                continue
            k = pair_kind(scene, a, b)
            scale = length_scale(scene, f, a, b)
            band = BAND_RELATIVE * scale + BAND_ABSOLUTE
            both = po is not None and pr is not None
            judge.common += both
            by_parts = both and (a, b) in has_parts[0] and (a, b) in has_parts[1]
            touch = lambda p: None if p is None else (p[2], p[3])
            judge(f"frame {f} {k} ({a}, {b})", k, touch(po), touch(pr), near.get((a, b)), a == HFIELD,
                  count_rule(scene, f, a, b, band), not by_parts, scale)
            if not by_parts:
                continue
            judge.compound_pairs += 1
            for (i, j), (qo, qr) in sorted(parts[(a, b)].items()):
                ea, eb = element(scene, f, a, i), element(scene, f, b, j)
                if ea is None or eb is None:
                    judge.failures.append(f"frame {f} {k} ({a}.{i}, {b}.{j}): no such geoms")
                    continue
                ka, kb = element_kind(ea), element_kind(eb)
                if KIND_RANK[ka] > KIND_RANK[kb]:
                    ka, kb = kb, ka
                pk = f"compound geoms {ka}-{kb}"
                judge(f"frame {f} {pk} ({a}.{i}, {b}.{j})", pk, qo, qr, near_parts.get((a, i, b, j)), a == HFIELD,
                      element_rule(scene, ea, eb, band), True, scale)
    summary = {
        "common": judge.common,
        "excused": judge.excused,
        "worst_depth": judge.worst_depth,
        "compound_pairs": judge.compound_pairs,
        "prism_shallower": judge.prism_shallower,
        "worst_prism": judge.worst_prism,
        "rules": dict(judge.rules),
        "histogram": {k: dict(sorted(v.items())) for k, v in sorted(judge.histogram.items())},
    }
    return judge.failures, summary


def print_comparison(label, failures, summary):
    print(f"{label}: common pairs {summary.get('common', 0)}, excused in band {summary.get('excused', 0)}, "
          f"worst depth difference {summary.get('worst_depth', 0.0):.3f} of tolerance")
    if summary.get("compound_pairs"):
        print(f"  compound pairs judged geom pair by geom pair: {summary['compound_pairs']}")
    if summary.get("prism_shallower"):
        print(f"  hfield pairs with the reference's prism depth shallower than ours: {summary['prism_shallower']} "
              f"(worst by {summary['worst_prism']:.3e} m)")
    for name, n in sorted(summary.get("rules", {}).items()):
        print(f"  rule {name}: {n} pairs")
    for k, hist in summary.get("histogram", {}).items():
        cells = ", ".join(f"{d:+d}: {n}" for d, n in hist.items())
        print(f"  counts ours-ref {k}: {{{cells}}}")
    for line in failures[:20]:
        print(f"  FAIL {line}")
    if len(failures) > 20:
        print(f"  ... {len(failures)} failures in all")


def same(fresh_path, committed_path):
    fresh = load_json(fresh_path, RESULT_FORMAT)
    committed = load_json(committed_path, RESULT_FORMAT)
    problems = []
    if fresh.get("engine") != committed.get("engine") or fresh.get("near_cutoff") != committed.get("near_cutoff"):
        problems.append(f"engine/cutoff {fresh.get('engine')}/{fresh.get('near_cutoff')} vs "
                        f"{committed.get('engine')}/{committed.get('near_cutoff')}")
    if len(fresh["frames"]) != len(committed["frames"]):
        problems.append(f"{len(fresh['frames'])} frames vs {len(committed['frames'])}")
    for f, (x, y) in enumerate(zip(fresh["frames"], committed["frames"])):
        for field in ("pairs", "near", "parts", "near_parts"):
            px, py = x.get(field, []), y.get(field, [])
            keys_x = [tuple(p[:-1]) for p in px]
            keys_y = [tuple(p[:-1]) for p in py]
            if keys_x != keys_y:
                problems.append(f"frame {f} {field}: {sorted(set(keys_x) ^ set(keys_y))[:5]} differ")
                continue
            for p, q in zip(px, py):
                if abs(p[-1] - q[-1]) > SAME_TOLERANCE:
                    problems.append(f"frame {f} {field} {tuple(p[:-1])}: {p[-1]} vs {q[-1]}")
        if x["ncon"] != y["ncon"]:
            problems.append(f"frame {f}: ncon {x['ncon']} vs {y['ncon']}")
    for line in problems[:10]:
        print(f"  CHANGED {line}")
    return not problems


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub_parsers = parser.add_subparsers(dest="command", required=True)
    p_run = sub_parsers.add_parser("run", help="MuJoCo's contacts for every frame of a scene")
    p_run.add_argument("scene")
    p_run.add_argument("-o", "--output", required=True)
    p_cmp = sub_parsers.add_parser("compare", help="our result against MuJoCo's")
    p_cmp.add_argument("scene")
    p_cmp.add_argument("ours")
    p_cmp.add_argument("reference")
    p_same = sub_parsers.add_parser("same", help="two MuJoCo results agree")
    p_same.add_argument("fresh")
    p_same.add_argument("committed")
    args = parser.parse_args()
    if args.command == "run":
        run(args.scene, args.output)
    elif args.command == "compare":
        scene = load_scene(args.scene)
        ours = load_json(args.ours, RESULT_FORMAT)
        ref = load_json(args.reference, RESULT_FORMAT)
        failures, summary = compare(scene, ours, ref)
        print_comparison(args.scene, failures, summary)
        sys.exit(1 if failures else 0)
    else:
        ok = same(args.fresh, args.committed)
        print(f"{args.fresh} vs {args.committed}: {'same' if ok else 'CHANGED'}")
        sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()

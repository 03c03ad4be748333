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

SCENE_FORMAT = "xcheck-scene/1"
RESULT_FORMAT = "xcheck-result/1"
GROUND = -1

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


def load_json(path, fmt):
    try:
        with open(path) as f:
            doc = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")
    if not isinstance(doc, dict) or doc.get("format") != fmt:
        fail(f"{path}: format is {doc.get('format') if isinstance(doc, dict) else None!r}, expected {fmt!r}")
    return doc


def load_scene(path):
    scene = load_json(path, SCENE_FORMAT)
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
    for i, body in enumerate(bodies):
        shape = body.get("shape", {})
        if shape.get("type") not in ("sphere", "box", "capsule", "convex"):
            fail(f"{path}: body {i}: unknown shape {shape.get('type')!r}")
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
    return max((norm(v) for v in shape["vertices"]), default=0.0)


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


def build_mjcf(scene):
    """One free body per scene body with one geom, plus the ground plane (margin 0)."""
    assets, bodies = [], []
    for i, body in enumerate(scene["bodies"]):
        s = body["shape"]
        t = s["type"]
        if t == "sphere":
            geom = f'<geom type="sphere" size="{fmt([s["radius"]])}"/>'
        elif t == "box":
            geom = f'<geom type="box" size="{fmt(s["half_extents"])}"/>'
        elif t == "capsule":
            if norm(sub(s["a"], s["b"])) == 0.0:
                geom = f'<geom type="sphere" size="{fmt([s["radius"]])}" pos="{fmt(s["a"])}"/>'
            else:
                geom = f'<geom type="capsule" size="{fmt([s["radius"]])}" fromto="{fmt(s["a"] + s["b"])}"/>'
        else:
            verts = [x for v in s["vertices"] for x in v]
            assets.append(f'<mesh name="m{i}" vertex="{fmt(verts)}"/>')
            geom = f'<geom type="mesh" mesh="m{i}"/>'
        bodies.append(f'<body name="b{i}"><freejoint/>{geom}</body>')
    plane = ground_plane(scene)
    ground = ""
    if plane is not None:
        n, offset = plane
        pos = [x * offset for x in n]
        ground = f'<geom name="ground" type="plane" size="0 0 1" pos="{fmt(pos)}" zaxis="{fmt(n)}"/>'
    return (
        '<mujoco model="xcheck"><compiler angle="radian"/>'
        f'<asset>{"".join(assets)}</asset>'
        f'<worldbody>{ground}{"".join(bodies)}</worldbody></mujoco>'
    )


def run(scene_path, out_path):
    import mujoco
    import numpy as np

    scene = load_scene(scene_path)
    t0 = time.perf_counter()
    m = mujoco.MjModel.from_xml_string(build_mjcf(scene))
    d = mujoco.MjData(m)
    nbody = len(scene["bodies"])
    # Scene body index per geom (world geoms -> ground), and each body's geom.
    owner = [int(m.geom_bodyid[g]) - 1 for g in range(m.ngeom)]
    body_geom = [0] * nbody
    ground_geom = None
    for g in range(m.ngeom):
        if owner[g] >= 0:
            body_geom[owner[g]] = g
        else:
            ground_geom = g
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
        pairs = {}
        for c in range(d.ncon):
            g1, g2 = d.contact.geom[c]
            a, b = sorted((owner[g1], owner[g2]))
            dist = float(d.contact.dist[c])
            n, low = pairs.get((a, b), (0, math.inf))
            pairs[(a, b)] = (n + 1, min(low, dist))
        t2 = time.perf_counter()
        # Near list: candidates are the pairs a second collision pass with every margin
        # set to NEAR_CUTOFF reports (all pairs closer than 2 NEAR_CUTOFF, with their
        # distance); mj_geomDistance gives the signed distance of those near 0.
        d_wide.qpos[:] = d.qpos
        mujoco.mj_kinematics(m_wide, d_wide)
        mujoco.mj_collision(m_wide, d_wide)
        wide = {}
        for c in range(d_wide.ncon):
            g1, g2 = d_wide.contact.geom[c]
            key = tuple(sorted((owner[g1], owner[g2])))
            wide[key] = min(wide.get(key, math.inf), float(d_wide.contact.dist[c]))
        near = []
        for (a, b), low in wide.items():
            if abs(low) > 2.0 * NEAR_CUTOFF:
                continue
            ga = ground_geom if a == GROUND else body_geom[a]
            dist = float(mujoco.mj_geomDistance(m, d, ga, body_geom[b], NEAR_CUTOFF, None))
            if abs(dist) < NEAR_CUTOFF:
                near.append([a, b, dist])
        near.sort()
        t_collide += t2 - t1
        t_near += time.perf_counter() - t2
        out = sorted([a, b, n, low] for (a, b), (n, low) in pairs.items())
        frames.append({"ncon": sum(p[2] for p in out), "pairs": out, "near": near})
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

KIND_RANK = {"plane": 0, "sphere": 1, "capsule": 2, "box": 3, "convex": 4}


def kind(scene, i):
    return "plane" if i == GROUND else scene["bodies"][i]["shape"]["type"]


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
        if i == GROUND:
            return 0.0, 0.0
        return bounding_radius(scene["bodies"][i]["shape"]), norm(pose(scene, f, i)[0])

    (ra, pa), (rb, pb) = part(a), part(b)
    return ra + rb + max(pa, pb)


def count_rule(scene, f, a, b, band):
    """Mirror of compare::count_rule: (rule name, count) or None."""
    spec = lambda i: None if i == GROUND else scene["bodies"][i]["shape"]
    sa, sb = spec(a), spec(b)
    if (sa and sa["type"] == "sphere") or (sb and sb["type"] == "sphere"):
        return "sphere-anything: 1", 1

    def below(points, reach):
        plane = ground_plane(scene)
        if plane is None:
            return None
        n, offset = plane
        count = 0
        for p in points:
            dist = dot(n, p) - offset - reach
            if abs(dist) <= band:
                return None
            count += dist < 0.0
        return count

    if a == GROUND and sb["type"] == "box":
        t, q = pose(scene, f, b)
        h = sb["half_extents"]
        corners = []
        for i in range(8):
            s = [-1.0 if i & 1 == 0 else 1.0, -1.0 if i & 2 == 0 else 1.0, -1.0 if i & 4 == 0 else 1.0]
            corners.append(add(t, rotate(q, [s[0] * h[0], s[1] * h[1], s[2] * h[2]])))
        n = below(corners, 0.0)
        return ("box-plane: min(corners below, 4)", min(n, 4)) if n else None
    if a == GROUND and sb["type"] == "capsule":
        t, q = pose(scene, f, b)
        ends = [add(t, rotate(q, sb["a"])), add(t, rotate(q, sb["b"]))]
        n = below(ends, sb["radius"])
        return ("capsule-plane: ends below", n) if n else None
    if sa and sa["type"] == "capsule" and sb["type"] == "capsule":
        u = rotate(pose(scene, f, a)[1], sub(sa["b"], sa["a"]))
        v = rotate(pose(scene, f, b)[1], sub(sb["b"], sb["a"]))
        sin = norm(cross(u, v)) / (norm(u) * norm(v))
        if sin > 0.02:
            return "capsule-capsule crossing: 1", 1
    return None


def compare(scene, ours, ref):
    failures = []
    common = excused = 0
    rule_checked = defaultdict(int)
    histogram = defaultdict(lambda: defaultdict(int))
    worst_depth = 0.0
    if not (len(ours["frames"]) == len(ref["frames"]) == len(scene["frames"])):
        return [f"frame counts differ: scene {len(scene['frames'])}, ours {len(ours['frames'])}, "
                f"reference {len(ref['frames'])}"], {}
    cutoff = ref.get("near_cutoff") or 0.0
    nbody = len(scene["bodies"])
    for f, (o, r) in enumerate(zip(ours["frames"], ref["frames"])):
        merged = defaultdict(lambda: [None, None])
        for p in o["pairs"]:
            merged[(p[0], p[1])][0] = p
        for p in r["pairs"]:
            merged[(p[0], p[1])][1] = p
        near = {(p[0], p[1]): p[2] for p in r.get("near", [])}
        for (a, b) in sorted(merged):
            po, pr = merged[(a, b)]
            if a < GROUND or b >= nbody or a >= b:
                failures.append(f"frame {f}: pair ({a}, {b}) is not a pair of this scene")
                continue
            k = pair_kind(scene, a, b)
            scale = length_scale(scene, f, a, b)
            band = BAND_RELATIVE * scale + BAND_ABSOLUTE
            if po is not None and pr is not None:
                common += 1
                depth_tol = DEPTH_RELATIVE * scale + DEPTH_ABSOLUTE
                if k in FACE_PREFERENCE_KINDS:
                    depth_tol += (FACE_PREFERENCE - 1.0) * abs(pr[3])
                diff = abs(po[3] - pr[3])
                worst_depth = max(worst_depth, diff / depth_tol)
                if not diff <= depth_tol:
                    failures.append(f"frame {f} {k} ({a}, {b}): deepest {po[3]} vs reference {pr[3]} "
                                    f"(tolerance {depth_tol:.2e})")
                rule = count_rule(scene, f, a, b, band)
                if rule is not None:
                    name, n = rule
                    rule_checked[name] += 1
                    if po[2] != n or pr[2] != n:
                        failures.append(f"frame {f} {k} ({a}, {b}): rule '{name}' says {n}, ours {po[2]}, "
                                        f"reference {pr[2]}")
                else:
                    histogram[k][po[2] - pr[2]] += 1
            else:
                who = "ours only" if po is not None else "reference only"
                dist = near.get((a, b))
                if dist is not None and abs(dist) <= band and band <= cutoff:
                    excused += 1
                elif dist is not None:
                    failures.append(f"frame {f} {k} ({a}, {b}): touching in {who}, reference signed distance "
                                    f"{dist:.3e} outside the band {band:.2e}")
                else:
                    failures.append(f"frame {f} {k} ({a}, {b}): touching in {who}, reference signed distance "
                                    f"beyond {cutoff:.1e}")
    summary = {
        "common": common,
        "excused": excused,
        "worst_depth": worst_depth,
        "rules": dict(rule_checked),
        "histogram": {k: dict(sorted(v.items())) for k, v in sorted(histogram.items())},
    }
    return failures, summary


def print_comparison(label, failures, summary):
    print(f"{label}: common pairs {summary.get('common', 0)}, excused in band {summary.get('excused', 0)}, "
          f"worst depth difference {summary.get('worst_depth', 0.0):.3f} of tolerance")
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
        for field in ("pairs", "near"):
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

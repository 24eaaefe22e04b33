#!/usr/bin/python3
"""A small scene-interpretation stack for scenecheck's stack protocol (version 1).

It reads each frame's PNGs, finds the horizontal support surfaces, cuts what stands on
them into objects by depth and colour edges, keeps objects over frames with a confidence,
and derives on, stable, on_table, on_ground, clear, near, holding and handempty from the
boxes. It uses numpy and OpenCV only (Debian: python3-numpy python3-opencv).

    scenecheck run scenes/stack_failure.yaml \
        --stack-cmd "/usr/bin/python3 examples/python_stack/stack.py"

It is an example of the protocol, not a rival to the built-in stack: it has no object
models (type is always null), so two touching objects of one colour are one object.
"""

import json
import math
import sys
import time

import cv2
import numpy as np

PROTOCOL = 1
STRIDE = 2                # every second pixel of every second row
MIN_PLANE_SHARE = 0.05    # a support surface holds this share of the points at least
ABOVE_PLANE_M = 0.012     # an object point stands this far above its support
MAX_OBJECT_HEIGHT_M = 0.5
DEPTH_EDGE_M = 0.02       # a depth step this large between neighbours is an edge
HUE_EDGE_DEG = 30.0       # so is a hue step this large between saturated neighbours
MIN_SATURATION = 60
MIN_PIXELS = 25           # smallest object, in sampled pixels
MATCH_M = 0.05            # a detection within this of a kept object is that object
ON_MAX_GAP_M = 0.025      # eq. 6: bottom of one within this of the top of the other
SUPPORT_MAX_GAP_M = 0.025
COLOURS = [(0, "red"), (30, "orange"), (60, "yellow"), (120, "green"), (180, "cyan"),
           (240, "blue"), (300, "purple"), (360, "red")]


def colour_name(hue_deg, saturation, value):
    if saturation < MIN_SATURATION:
        return "black" if value < 60 else ("white" if value > 190 else "grey")
    return min(COLOURS, key=lambda c: abs(c[0] - hue_deg))[1]


def world_points(depth_m, camera, X_WC):
    """Sampled points in the world frame (H x W x 3) and their validity."""
    h, w = depth_m.shape
    v, u = np.mgrid[0:h:STRIDE, 0:w:STRIDE].astype(np.float32)
    z = depth_m[::STRIDE, ::STRIDE]
    x = (u - camera["cx"]) / camera["fx"] * z
    y = (v - camera["cy"]) / camera["fy"] * z
    p_C = np.stack([x, y, z], axis=-1)
    R = X_WC[:3, :3].astype(np.float32)
    t = X_WC[:3, 3].astype(np.float32)
    return p_C @ R.T + t, z > 0


def support_planes(p_W, valid):
    """Heights and xy extents of the horizontal surfaces that hold the most points."""
    z = p_W[..., 2][valid]
    if z.size == 0:
        return []
    bins = np.arange(z.min() - 0.01, z.max() + 0.02, 0.01)
    counts, edges = np.histogram(z, bins=bins)
    planes = []
    for i in np.argsort(counts)[::-1][:4]:
        if counts[i] < MIN_PLANE_SHARE * z.size:
            break
        near = np.abs(z - 0.5 * (edges[i] + edges[i + 1])) < 0.01
        height = float(np.median(z[near]))
        if any(abs(height - p["z"]) < 0.03 for p in planes):
            continue
        xy = p_W[..., :2][valid][near]
        lo, hi = np.percentile(xy, 1, axis=0), np.percentile(xy, 99, axis=0)
        planes.append({"z": height, "lo": lo, "hi": hi})
    return sorted(planes, key=lambda p: p["z"])


def object_mask(p_W, valid, planes):
    """Points above the highest support beneath them, within its extent."""
    mask = np.zeros(valid.shape, bool)
    for p in planes:
        z = p_W[..., 2]
        inside = np.all((p_W[..., :2] >= p["lo"] - 0.02) & (p_W[..., :2] <= p["hi"] + 0.02),
                        axis=-1)
        above = (z > p["z"] + ABOVE_PLANE_M) & (z < p["z"] + MAX_OBJECT_HEIGHT_M)
        higher = [q["z"] for q in planes if q["z"] > p["z"]]
        if higher:
            above &= z < min(higher) - ABOVE_PLANE_M
        mask |= valid & inside & above
    return mask


def edges(depth, hsv):
    """Pixels where depth or saturated hue change between neighbours."""
    edge = np.zeros(depth.shape, bool)
    hue = hsv[..., 0].astype(np.float32) * 2.0
    saturated = hsv[..., 1] >= MIN_SATURATION
    for axis in (0, 1):
        d = np.abs(np.diff(depth, axis=axis))
        dh = np.abs(np.diff(hue, axis=axis))
        dh = np.minimum(dh, 360.0 - dh)
        both = saturated[1:, :] & saturated[:-1, :] if axis == 0 else \
            saturated[:, 1:] & saturated[:, :-1]
        step = (d > DEPTH_EDGE_M) | (both & (dh > HUE_EDGE_DEG))
        if axis == 0:
            edge[1:, :] |= step
        else:
            edge[:, 1:] |= step
    return edge


def detect(rgb, depth_m, camera, X_WC):
    p_W, valid = world_points(depth_m, camera, X_WC)
    planes = support_planes(p_W, valid)
    mask = object_mask(p_W, valid, planes)
    hsv = cv2.cvtColor(rgb[::STRIDE, ::STRIDE], cv2.COLOR_BGR2HSV)
    mask &= ~edges(depth_m[::STRIDE, ::STRIDE], hsv)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=4)
    found = []
    for k in range(1, n):
        if stats[k, cv2.CC_STAT_AREA] < MIN_PIXELS:
            continue
        sel = labels == k
        pts = p_W[sel]
        (cx, cy), (sx, sy), angle = cv2.minAreaRect(pts[:, :2].astype(np.float32))
        top = float(np.percentile(pts[:, 2], 98))
        bottom = float(np.percentile(pts[:, 2], 2))
        for p in planes:  # a front face seen down to a support reaches it
            if 0.0 < bottom - p["z"] < 0.02:
                bottom = p["z"]
        h = hsv[sel]
        found.append({
            "center": np.array([cx, cy, 0.5 * (top + bottom)]),
            "size": np.array([max(sx, 0.01), max(sy, 0.01), max(top - bottom, 0.01)]),
            "yaw": math.radians(angle),
            "colour": colour_name(float(np.median(h[:, 0])) * 2.0, float(np.median(h[:, 1])),
                                  float(np.median(h[:, 2]))),
        })
    return found, planes


class Tracker:
    """Objects kept over frames with a confidence (seen: up; in view and not seen: down)."""

    def __init__(self):
        self.objects = {}
        self.next_id = 1
        self.held = None

    def update(self, found, gripper, depth_m, camera, X_WC):
        holding, p_grip = gripper["holding"], np.array(gripper["p_W"])
        if holding and self.held is None:
            near = [o for o in self.objects.values()
                    if np.linalg.norm(o["center"] - p_grip) < 0.08]
            if near:
                self.held = min(near, key=lambda o: np.linalg.norm(o["center"] - p_grip))["id"]
        if self.held is not None and self.held in self.objects:
            self.objects[self.held]["center"] = p_grip.copy()
        if not holding:
            self.held = None
        seen = set()
        for f in found:
            if holding and np.linalg.norm(f["center"] - p_grip) < 0.08:
                continue  # what the gripper carries follows the gripper
            best = min((o for o in self.objects.values() if o["id"] not in seen
                        and o["id"] != self.held),
                       key=lambda o: np.linalg.norm(o["center"] - f["center"]), default=None)
            if best is not None and np.linalg.norm(best["center"] - f["center"]) < MATCH_M:
                best["center"] = 0.5 * (best["center"] + f["center"])
                best["size"] = 0.5 * (best["size"] + f["size"])
                best["yaw"], best["colour"] = f["yaw"], f["colour"]
                best["confidence"] += 0.4 * (1.0 - best["confidence"])
                seen.add(best["id"])
            else:
                o = dict(f, id=self.next_id, confidence=0.4)
                self.objects[o["id"]] = o
                seen.add(o["id"])
                self.next_id += 1
        for o in list(self.objects.values()):
            if o["id"] in seen or o["id"] == self.held:
                continue
            if in_view_and_unhidden(o, depth_m, camera, X_WC):
                o["confidence"] *= 0.5
                if o["confidence"] < 0.15:
                    del self.objects[o["id"]]


def in_view_and_unhidden(o, depth_m, camera, X_WC):
    p_C = np.linalg.inv(X_WC) @ np.append(o["center"], 1.0)
    if p_C[2] <= 0.1:
        return False
    u = int(camera["fx"] * p_C[0] / p_C[2] + camera["cx"])
    v = int(camera["fy"] * p_C[1] / p_C[2] + camera["cy"])
    if not (0 <= u < depth_m.shape[1] and 0 <= v < depth_m.shape[0]):
        return False
    reading = depth_m[v, u]
    return reading == 0 or reading > p_C[2] - 0.03  # nothing nearer hides it


def footprint(o):
    rect = ((o["center"][0], o["center"][1]), (o["size"][0], o["size"][1]),
            math.degrees(o["yaw"]))
    return cv2.boxPoints(rect).astype(np.float32)


def overlaps(a, b):
    kind, _ = cv2.intersectConvexConvex(footprint(a), footprint(b))
    return kind > 1e-5


def world_extent(o):
    """The box's extent along the world axes (its yaw turns the footprint)."""
    c, s = abs(math.cos(o["yaw"])), abs(math.sin(o["yaw"]))
    return np.array([c * o["size"][0] + s * o["size"][1], s * o["size"][0] + c * o["size"][1],
                     o["size"][2]])


def facts_of(objects, planes, held):
    facts, covered, on_pairs = [], set(), set()
    bottom = {i: o["center"][2] - 0.5 * o["size"][2] for i, o in objects.items()}
    top = {i: o["center"][2] + 0.5 * o["size"][2] for i, o in objects.items()}
    free = [i for i in objects if i != held]
    for a in free:
        supports = [b for b in free if b != a and objects[a]["center"][2] > objects[b]["center"][2]
                    and abs(bottom[a] - top[b]) <= ON_MAX_GAP_M
                    and overlaps(objects[a], objects[b])]
        for b in supports:
            facts.append("on(%d,%d)" % (a, b))
            on_pairs.add((min(a, b), max(a, b)))
            covered.add(b)
            c = objects[a]["center"][:2].astype(np.float32)
            if cv2.pointPolygonTest(footprint(objects[b]), (float(c[0]), float(c[1])), False) >= 0:
                facts.append("stable(%d,%d)" % (a, b))
        if not supports:
            heights = [p["z"] for p in planes] + [0.0]
            best = min(heights, key=lambda z: abs(bottom[a] - z))
            if abs(bottom[a] - best) <= SUPPORT_MAX_GAP_M:
                facts.append(("on_ground(%d)" if abs(best) < 0.05 else "on_table(%d)") % a)
    for a in free:
        if a not in covered:
            facts.append("clear(%d)" % a)
    for i, a in enumerate(free):
        for b in free[i + 1:]:
            d = np.abs(objects[a]["center"] - objects[b]["center"])
            if np.all(d <= world_extent(objects[a]) + world_extent(objects[b])) and \
                    (min(a, b), max(a, b)) not in on_pairs:
                facts.append("near(%d,%d)" % (a, b))
    facts.append("holding(%d)" % held if held is not None else "handempty")
    return facts


def belief(tracker, planes, index, compute_ms):
    objects = [{"id": o["id"], "center": [float(x) for x in o["center"]],
                "size": [float(x) for x in o["size"]], "yaw": float(o["yaw"]), "type": None,
                "colour": o["colour"], "confidence": round(float(o["confidence"]), 4),
                "held": o["id"] == tracker.held}
               for o in tracker.objects.values()]
    return {"type": "belief", "index": index, "compute_ms": compute_ms, "objects": objects,
            "facts": facts_of(tracker.objects, planes, tracker.held)}


def main():
    tracker, planes, last_index = Tracker(), [], -1
    for line in sys.stdin:
        message = json.loads(line)
        kind = message["type"]
        if kind == "hello":
            answer = {"type": "hello", "protocol": PROTOCOL, "name": "python_stack"}
        elif kind == "frame":
            rgb = cv2.imread(message["rgb"], cv2.IMREAD_COLOR)
            depth = cv2.imread(message["depth"], cv2.IMREAD_UNCHANGED)
            if rgb is None or depth is None:
                sys.exit("python_stack: cannot read %s or %s" % (message["rgb"], message["depth"]))
            t0 = time.perf_counter()
            depth_m = depth.astype(np.float32) * float(message["depth_unit_m"])
            X_WC = np.array(message["X_WC"], dtype=np.float64)
            found, planes = detect(rgb, depth_m, message["camera"], X_WC)
            tracker.update(found, message["gripper"], depth_m, message["camera"], X_WC)
            last_index = message["index"]
            answer = belief(tracker, planes, last_index, (time.perf_counter() - t0) * 1000.0)
        elif kind == "displace":
            o = tracker.objects.get(message["id"])
            if o is not None:
                o["center"] = o["center"] + np.array(message["delta"])
            answer = belief(tracker, planes, last_index, 0.0)
        elif kind == "bye":
            return
        else:
            sys.exit("python_stack: unknown message type %r" % kind)
        sys.stdout.write(json.dumps(answer) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    main()

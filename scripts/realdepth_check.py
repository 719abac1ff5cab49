"""Checks `bodies fit` results on the real recordings of ../shared/realdepth (no ground truth).

  realdepth_check.py urfd SEQ RESULT        every frame: are the fitted joints inside the
                                            person's reference mask?
  realdepth_check.py joints SEQ RESULT...   one-frame results (Skeltrack): the 7 joints of the
                                            Skeltrack tests (head, shoulders, elbows, hands)
                                            inside the front person's mask
  realdepth_check.py msr SEQ RESULT         joint error against the sequence's landmarks after
                                            one offset per joint fitted on the first 10 frames

The reference mask of a frame is made without the tracker: the pixels at least 0.15 m nearer
than the 95th percentile of the pixel's depth over every frame of the sequence (what is behind
everything that moved: a person walking towards the camera covers the same pixels in most
frames, so the median would be the person), their largest
8-connected region; for background-removed frames (Skeltrack), the largest valid region (the
front person) with the regions within 0.4 m of its depth. A joint is inside when its projection lands within 3 px of the mask.
Needs Debian's python3-numpy and python3-opencv (run with /usr/bin/python3).
"""
import json
import math
import os
import sys

import cv2
import numpy as np

MARGIN_PX = 3
SKELTRACK_JOINTS = ["head", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
                    "left_hand", "right_hand"]


def load_sequence(folder):
    with open(os.path.join(folder, "sequence.json")) as f:
        info = json.load(f)
    depth = []
    for k in range(info["frames"]):
        path = os.path.join(folder, info["depth"] % k)
        depth.append(cv2.imread(path, cv2.IMREAD_UNCHANGED).astype(np.float32) *
                     info["depth_scale"])
    return info, depth


def project(info, p):
    i = info["intrinsics"]
    return (i["fx"] * p[0] / p[2] + i["cx"], i["fy"] * p[1] / p[2] + i["cy"])


def inside(mask, uv):
    u, v = int(round(uv[0])), int(round(uv[1]))
    h, w = mask.shape
    y0, y1 = max(v - MARGIN_PX, 0), min(v + MARGIN_PX + 1, h)
    x0, x1 = max(u - MARGIN_PX, 0), min(u + MARGIN_PX + 1, w)
    return y0 < y1 and x0 < x1 and mask[y0:y1, x0:x1].any()


def largest_region(mask):
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), 8)
    if count <= 1:
        return np.zeros_like(mask, dtype=bool)
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    return labels == best


def front_person(depth):
    """The largest valid region (the person nearest the camera is the largest), with the regions
    within 0.4 m of its median depth (hands cut off by their shadows)."""
    count, labels, stats, _ = cv2.connectedComponentsWithStats((depth > 0).astype(np.uint8), 8)
    if count <= 1:
        return np.zeros(depth.shape, dtype=bool)
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    z = float(np.median(depth[labels == best]))
    mask = labels == best
    for k in range(1, count):
        if k != best and abs(float(np.median(depth[labels == k])) - z) < 0.4:
            mask |= labels == k
    return mask


def urfd(seq, result_dir):
    info, depth = load_sequence(seq)
    stack = np.stack(depth)
    valid = stack > 0
    with np.errstate(all="ignore"):
        far = np.nanpercentile(np.where(valid, stack, np.nan), 95, axis=0)
    median = np.where(valid.sum(0) > 0, far, 0)
    with open(os.path.join(result_dir, "result.json")) as f:
        result = json.load(f)
    rows = []
    for frame in result["frames"]:
        d = depth[frame["index"]]
        moved = (d > 0) & (median > 0) & (d < median - 0.15)
        mask = largest_region(moved)
        found = frame.get("reason") != "no person found"
        joints = frame["joints_camera"]
        hits = sum(inside(mask, project(info, p)) for p in joints.values()) if found else 0
        rows.append((frame["index"], int(mask.sum()), hits, len(joints), found,
                     frame.get("reason"), frame.get("explained", 0)))
    first = next((r[0] for r in rows if r[4]), None)
    print("frame  mask_px  joints_inside  explained  reason")
    for r in rows:
        print("%5d  %7d  %6d / %2d  %9.2f  %s" % (r[0], r[1], r[2], r[3], r[6], r[5]))
    all_in = sum(1 for r in rows if r[4] and r[2] == r[3])
    most_in = sum(1 for r in rows if r[4] and r[2] >= r[3] - 2)
    print("person found from frame %s; %d of %d frames with all joints inside the reference "
          "mask, %d with at least %d" % (first, all_in, len(rows), most_in, rows[0][3] - 2))
    print("quality: %s" % json.dumps(result.get("quality", {}).get("verdict")))


def joints(seq_dirs_and_results):
    total = 0
    for seq, result_dir in seq_dirs_and_results:
        info, depth = load_sequence(seq)
        mask = front_person(depth[0])
        path = os.path.join(result_dir, "result.json")
        if not os.path.exists(path):
            print("%s: no result (the fit failed)" % seq)
            continue
        with open(path) as f:
            result = json.load(f)
        frame = result["frames"][0]
        hit = [name for name in SKELTRACK_JOINTS
               if inside(mask, project(info, frame["joints_camera"][name]))]
        total += len(hit) == len(SKELTRACK_JOINTS)
        print("%s: %d of 7 inside%s" % (os.path.basename(seq), len(hit),
              "" if len(hit) == 7 else " (missing: %s)" %
              ", ".join(n for n in SKELTRACK_JOINTS if n not in hit)))
    print("%d of %d captures with all 7 joints inside the person" %
          (total, len(seq_dirs_and_results)))


def msr(seq, result_dir):
    with open(os.path.join(seq, "sequence.json")) as f:
        info = json.load(f)
    with open(os.path.join(seq, info["landmarks"])) as f:
        marks = json.load(f)
    with open(os.path.join(result_dir, "result.json")) as f:
        result = json.load(f)
    names = marks["joints"]
    offsets = {}
    for j, name in enumerate(names):
        d = [np.subtract(marks["frames"][fr["index"]]["positions"][j], fr["joints_camera"][name])
             for fr in result["frames"][:10]
             if marks["frames"][fr["index"]]["positions"][j] is not None]
        offsets[name] = np.mean(d, axis=0) if d else np.zeros(3)
    errors = []
    for fr in result["frames"][10:]:
        for j, name in enumerate(names):
            p = marks["frames"][fr["index"]]["positions"][j]
            if p is None or marks["frames"][fr["index"]]["confidence"][j] <= 0:
                continue
            errors.append(100 * np.linalg.norm(np.subtract(p, fr["joints_camera"][name]) -
                                               offsets[name]))
    errors = np.array(errors)
    print("offsets (cm): " + ", ".join("%s %.1f" % (n, 100 * np.linalg.norm(o))
                                       for n, o in offsets.items()))
    print("joint error after the offsets, frames 10-%d: mean %.2f cm, p95 %.2f cm" %
          (len(result["frames"]) - 1, errors.mean(), np.percentile(errors, 95)))


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "urfd":
        urfd(sys.argv[2], sys.argv[3])
    elif mode == "joints":
        args = sys.argv[2:]
        joints(list(zip(args[0::2], args[1::2])))
    elif mode == "msr":
        msr(sys.argv[2], sys.argv[3])

"""Per-frame 3D joint error of a `bodies fit` result against a simulated sequence's gt.json.

A frame's error is the mean over its joints (cm); a frame is lost when that is above 5 cm (the
evaluation scripts' definition). As a program: frame_errors.py RESULT GT prints the mean of the
frames' errors, the lost count and the runs of lost frames.
"""
import json
import math
import sys

LOST_CM = 5.0


def per_frame_errors(result, truth):
    """[(frame index, mean joint error in cm)] over the result's frames."""
    errors = []
    for frame in result["frames"]:
        joints = truth["frames"][frame["index"]]["joints_camera"]
        errors.append((frame["index"], sum(100 * math.dist(frame["joints_camera"][k], joints[k])
                                           for k in joints) / len(joints)))
    return errors


def lost_runs(errors):
    """[[first, last]] of the consecutive frames whose error is above LOST_CM."""
    runs = []
    for index, error in errors:
        if error <= LOST_CM:
            continue
        if runs and runs[-1][1] == index - 1:
            runs[-1][1] = index
        else:
            runs.append([index, index])
    return runs


if __name__ == "__main__":
    errors = per_frame_errors(json.load(open(sys.argv[1])), json.load(open(sys.argv[2])))
    runs = lost_runs(errors)
    print("%d %.2f %d %s" % (len(errors), sum(e for _, e in errors) / len(errors),
                             sum(b - a + 1 for a, b in runs),
                             " ".join("%d-%d" % (a, b) if a != b else str(a) for a, b in runs)))

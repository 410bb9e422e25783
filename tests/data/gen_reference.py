#!/usr/bin/env python3
"""Reference values for tests/robot_urdf.rs from an independent engine.

Loads the committed URDF files with Pinocchio (PyPI package `pin`, version
printed into the JSON) and writes, for 20 fixed pseudo-random states per
arm, the tip frame's pose in the base link's frame, its body Jacobian
(LOCAL frame; Pinocchio's rows are already [v; w]), M(q) (crba, upper
triangle mirrored), C(q, qd) qd (nonLinearEffects - generalized gravity),
G(q) and the inverse dynamics tau = rnea(q, qd, qdd).

The Panda's finger joints (prismatic) are locked at 0 with
buildReducedModel, which lumps the fingers into link 7 as gic's loader does.

    python3 -m venv venv && venv/bin/pip install pin numpy
    venv/bin/python tests/data/gen_reference.py > tests/data/pinocchio_reference.json
"""
import json
import os
import sys

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))

# Variants of ur5e_dh.urdf, made by the same text replacements in
# tests/robot_urdf.rs: "tilted" hangs it from a new root link "world"
# through a fixed joint with a general rotation (gravity is then not along
# J_1's axis); "oblique" turns the first two joint axes to (0.48, -0.6, 0.64).
TILT = (
    '<link name="base"/>',
    '<link name="world"/><joint name="tilt" type="fixed"><parent link="world"/>'
    '<child link="base"/><origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.2 0.5"/></joint>'
    '<link name="base"/>',
)
OBLIQUE = ('<axis xyz="0 0 1"/>', '<axis xyz="0.48 -0.6 0.64"/>')


def variant(text, name):
    if name == "tilted":
        return text.replace(TILT[0], TILT[1], 1)
    if name == "oblique":
        return text.replace(OBLIQUE[0], OBLIQUE[1], 2)
    return text


# (file, base link, tip link, variant); the base is the file's root link.
CASES = [
    ("ur5e_dh.urdf", "base", "flange", ""),
    ("ur5e_dh.urdf", "world", "flange", "tilted"),
    ("ur5e_dh.urdf", "base", "flange", "oblique"),
    ("panda.urdf", "panda_link0", "panda_link8", ""),
    ("panda.urdf", "panda_link0", "panda_hand_tcp", ""),
    ("ur5_robot.urdf", "world", "tool0", ""),
    ("ur3_robot.urdf", "world", "tool0", ""),
    ("ur10_robot.urdf", "world", "tool0", ""),
]


def load(file, var):
    with open(os.path.join(HERE, file)) as f:
        model = pin.buildModelFromXML(variant(f.read(), var))
    lock = [model.getJointId(n) for n in model.names if "finger" in n]
    if lock:
        model = pin.buildReducedModel(model, lock, pin.neutral(model))
    return model


def main():
    rng = np.random.default_rng(20261215)
    out = {"pinocchio": pin.__version__, "cases": []}
    for file, base, tip, var in CASES:
        model = load(file, var)
        data = model.createData()
        fb, ft = model.getFrameId(base), model.getFrameId(tip)
        n = model.nv
        states = []
        for _ in range(20):
            q = rng.uniform(-3.0, 3.0, n)
            qd = rng.uniform(-2.0, 2.0, n)
            qdd = rng.uniform(-5.0, 5.0, n)
            pin.forwardKinematics(model, data, q)
            pin.updateFramePlacements(model, data)
            pose = data.oMf[fb].inverse() * data.oMf[ft]
            pin.computeJointJacobians(model, data, q)
            jb = pin.getFrameJacobian(model, data, ft, pin.ReferenceFrame.LOCAL)
            m = pin.crba(model, data, q)
            m = np.triu(m) + np.triu(m, 1).T
            g = pin.computeGeneralizedGravity(model, data, q)
            cqd = pin.nonLinearEffects(model, data, q, qd) - g
            tau = pin.rnea(model, data, q, qd, qdd)
            states.append(
                {
                    "q": q.tolist(),
                    "qd": qd.tolist(),
                    "qdd": qdd.tolist(),
                    "pose": pose.homogeneous.tolist(),
                    "jb": jb.tolist(),
                    "m": m.tolist(),
                    "cqd": cqd.tolist(),
                    "g": g.tolist(),
                    "tau": tau.tolist(),
                }
            )
        out["cases"].append(
            {"file": file, "variant": var, "base": base, "tip": tip, "n": n, "states": states}
        )
    json.dump(out, sys.stdout, separators=(",", ":"))
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()

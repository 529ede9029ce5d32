"""Pinocchio as the reference of the multibody tests (``test_multibody*.py``): a model with our
joint coordinates mapped to its configuration, agreement to a relative tolerance, random states."""

import numpy as np
import pinocchio as pin


def close(ours, theirs, rtol=1e-9):
    """Agreement to `rtol` relative to the reference's largest entry (at least 1)."""
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    assert ours.shape == theirs.shape
    scale = max(1.0, float(np.max(np.abs(theirs))))
    assert np.max(np.abs(ours - theirs)) <= rtol * scale, np.max(np.abs(ours - theirs)) / scale


class Pin:
    """Pinocchio's model of the same URDF, with our coordinates mapped to its configuration (a
    continuous joint is `(cos q, sin q)` there; a mimic joint has no coordinate of its own)."""

    def __init__(self, model):
        self.model, self.data = model, model.createData()
        self.joints = [j for j in model.joints[1:] if j.nv == 1]

    def config(self, q):
        out = pin.neutral(self.model)
        for joint, value in zip(self.joints, q, strict=True):
            if joint.nq == 2:
                out[joint.idx_q : joint.idx_q + 2] = np.cos(value), np.sin(value)
            else:
                out[joint.idx_q] = value
        return out

    def rnea(self, q, dq, ddq):
        return pin.rnea(self.model, self.data, self.config(q), dq, ddq)

    def crba(self, q):
        m = pin.crba(self.model, self.data, self.config(q))
        return np.triu(m) + np.triu(m, 1).T

    def point(self, q, frame, offset=(0.0, 0.0, 0.0)):
        """Position [m] and LOCAL_WORLD_ALIGNED linear Jacobian of the point at `offset` [m] in `frame`."""
        fid = self.model.getFrameId(frame)
        if np.any(offset):
            f, name = self.model.frames[fid], f"{frame}+{tuple(offset)}"
            if not self.model.existFrame(name):
                placement = f.placement * pin.SE3(np.eye(3), np.asarray(offset, float))
                self.model.addFrame(pin.Frame(name, f.parentJoint, placement, pin.FrameType.OP_FRAME))
                self.data = self.model.createData()
            fid = self.model.getFrameId(name)
        qp = self.config(q)
        pin.framesForwardKinematics(self.model, self.data, qp)
        p = self.data.oMf[fid].translation.copy()
        return p, pin.computeFrameJacobian(self.model, self.data, qp, fid, pin.LOCAL_WORLD_ALIGNED)[:3]


def random_states(model, rng, count):
    """`count` states `(q, dq, ddq)` of our `model`: positions within its limits (and ±π), speeds
    in ±2, accelerations in ±5 [joint units]."""
    lower, upper = model.position_limits
    lo, hi = np.maximum(lower, -np.pi), np.minimum(upper, np.pi)
    for _ in range(count):
        yield rng.uniform(lo, hi), rng.uniform(-2, 2, model.dof), rng.uniform(-5, 5, model.dof)

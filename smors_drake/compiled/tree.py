"""The tree converter: the reduced model's multibody tree as flat arrays, read once from its Drake plant.

``CompiledTree.packed()`` gives the two arrays that every kernel of ``compiled.dynamics`` reads
(its ``unpack_tree`` is the inverse of ``packed``: keep the two in step).
"""

import numpy as np

from smors_drake.pcc import SOFT_ARMS, propeller_spin_sign

REVOLUTE, PRISMATIC = 1, 2  # joint types, as compiled.dynamics reads them


class CompiledTree:
    """The reduced model's multibody tree as flat arrays (read once from its Drake plant)."""

    def __init__(self, model):
        """``model``: a float ``ReducedPccModel`` (its plant, handles and parameters)."""
        from pydrake.multibody.tree import BodyIndex, JointIndex

        plant, handles = model.plant, model.handles
        nb = plant.num_bodies() - 1  # without the world; tree body k = Drake body k + 1
        hub_index = int(handles.hub.index())
        if hub_index != 1:
            raise ValueError("expected the hub to be the first body after the world")
        seg_v = handles.segment_v_indices  # (6, 4) velocity index of each segment's four joints
        slot_of_v = {int(v): (s, j) for s in range(seg_v.shape[0]) for j, v in enumerate(seg_v[s])}
        self.parent = np.full(nb, -1, dtype=np.int64)
        self.jtype = np.zeros(nb, dtype=np.int64)
        self.segment = np.zeros(nb, dtype=np.int64)
        self.slot = np.zeros(nb, dtype=np.int64)
        self.axis = np.zeros((nb, 3))
        self.R_PF = np.tile(np.eye(3), (nb, 1, 1))
        self.p_PF = np.zeros((nb, 3))
        self.R_MB = np.tile(np.eye(3), (nb, 1, 1))
        self.p_MB = np.zeros((nb, 3))
        for j in range(plant.num_joints()):
            joint = plant.get_joint(JointIndex(j))
            b = int(joint.child_body().index()) - 1
            if joint is handles.floating_joint or joint.type_name() == "quaternion_floating":
                continue
            self.parent[b] = int(joint.parent_body().index()) - 1
            X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
            X_BM = joint.frame_on_child().GetFixedPoseInBodyFrame()
            X_MB = X_BM.inverse()
            self.R_PF[b], self.p_PF[b] = X_PF.rotation().matrix(), X_PF.translation()
            self.R_MB[b], self.p_MB[b] = X_MB.rotation().matrix(), X_MB.translation()
            if joint.type_name() == "revolute":
                self.jtype[b], self.axis[b] = REVOLUTE, joint.revolute_axis()
            elif joint.type_name() == "prismatic":
                self.jtype[b], self.axis[b] = PRISMATIC, joint.translation_axis()
            else:
                raise ValueError(f"unexpected joint type {joint.type_name()} of {joint.name()}")
            self.segment[b], self.slot[b] = slot_of_v[joint.velocity_start()]
        if np.any(self.parent[1:] >= np.arange(1, nb)) or np.any(self.parent[1:] < 0):
            raise ValueError("the tree must list parents before children")
        self.mass = np.zeros(nb)
        self.com = np.zeros((nb, 3))
        self.inertia_com = np.zeros((nb, 3, 3))
        for b in range(nb):
            M = plant.get_body(BodyIndex(b + 1)).default_spatial_inertia()
            self.mass[b] = M.get_mass()
            self.com[b] = M.get_com()
            self.inertia_com[b] = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
        self.prop_body = np.zeros(6, dtype=np.int64)
        self.R_BP = np.zeros((6, 3, 3))
        self.p_BP = np.zeros((6, 3))
        for i, frame in enumerate(model._propeller_frames):
            X = frame.GetFixedPoseInBodyFrame()
            self.prop_body[i] = int(frame.body().index()) - 1
            self.R_BP[i], self.p_BP[i] = X.rotation().matrix(), X.translation()
        self.spin = np.array([propeller_spin_sign(i) for i in range(1, 7)])
        self.drag_ratio = float(model.drag_ratio)
        self.gravity = np.asarray(plant.gravity_field().gravity_vector(), float)
        self.lengths = np.asarray(handles.segment_lengths, float)
        self.stiffness = np.asarray(model.stiffness, float)
        self.damping = np.asarray(model.damping, float)
        self.rest_curvature = np.asarray(model.rest_curvature, float)
        if len(SOFT_ARMS) != 3 or len(self.lengths) != 6:
            raise ValueError("the compiled model assumes three soft arms of two segments each")

    def packed(self):
        """(ints, floats): the tree as two flat arrays (``unpack_tree`` reads them back as views).

        Two arguments instead of twenty-two: numba unboxes every array argument on
        every call (~0.3 us each), which at one call per plant step is worth saving.
        """
        ints = np.concatenate([[len(self.parent)], self.parent, self.jtype, self.segment, self.slot,
                               self.prop_body]).astype(np.int64)
        floats = np.concatenate([np.ravel(a) for a in (
            self.axis, self.R_PF, self.p_PF, self.R_MB, self.p_MB, self.mass, self.com, self.inertia_com,
            self.R_BP[:, :, 2], self.p_BP, self.spin, [self.drag_ratio], self.gravity, self.lengths,
            self.stiffness, self.damping, self.rest_curvature)]).astype(float)
        return ints, floats



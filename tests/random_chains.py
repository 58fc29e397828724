"""Seeded random DH tables with physical inertias, for the tests of the dynamics and of
the DH-to-chain conversion (one generator, so that both test the same kind of arm)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from planner.dh import DHJoint
from planner.model import JointLimits


def random_dh_table(seed: int, types: str = "RPRRPR", *, friction: bool = False
                    ) -> list[DHJoint]:
    """A DH table of ``types`` ('R' revolute, 'P' prismatic): random a, alpha, d, theta,
    masses, centres of mass and box inertias rotated at random; with ``friction``, also
    viscous and Coulomb friction and armature growing along the chain."""
    rng = np.random.default_rng(seed)
    rows = []
    for i, kind in enumerate(types):
        mass = rng.uniform(0.5, 3.0)
        box = rng.uniform(0.05, 0.4, size=3)  # edge lengths [m]
        principal = mass / 12 * (np.sum(box**2) - box**2)
        R = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
        inertia = R @ np.diag(principal) @ R.T
        revolute = kind == "R"
        extra = (dict(viscous=0.3 + 0.1 * i, coulomb=0.2 + 0.05 * i, armature=0.02 * (i + 1))
                 if friction else {})
        rows.append(DHJoint(
            name=f"j{i + 1}", type="revolute" if revolute else "prismatic",
            a=rng.uniform(-0.3, 0.3), alpha=rng.uniform(-np.pi, np.pi),
            d=rng.uniform(-0.3, 0.3), theta=rng.uniform(-np.pi, np.pi),
            limits=(JointLimits(-np.pi, np.pi, 3.0, 20.0, 50.0) if revolute
                    else JointLimits(-0.3, 0.3, 0.5, 5.0, 100.0)),
            mass=mass, com=tuple(rng.uniform(-0.1, 0.1, size=3)),
            inertia=(inertia[0, 0], inertia[1, 1], inertia[2, 2],
                     inertia[0, 1], inertia[0, 2], inertia[1, 2]),
            **extra,
        ))
    return rows

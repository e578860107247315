"""Three independent forward kinematics agree to 1e-6 m on 1,000 random in-limit configurations:
the HandModel (pytorch-kinematics on the generated MJCF), MuJoCo on the generated MJCF,
and pytorch-kinematics on the generated URDF."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import pytorch_kinematics as pk
import torch

from afforddex_core.hand.model import HandModel
from afforddex_core.robots.mjcf import to_mjcf
from afforddex_core.robots.registry import get_robot
from afforddex_core.robots.urdf import to_urdf

N = 1000
TOL = 1e-6


def random_configs(desc, n: int, seed: int = 0) -> np.ndarray:
    group = desc.joint_group()
    return np.random.default_rng(seed).uniform(group.lower, group.upper, size=(n, len(group)))


def mujoco_sites(desc, q: np.ndarray, sites: list[str]) -> np.ndarray:
    model = mujoco.MjModel.from_xml_string(to_mjcf(desc))
    data = mujoco.MjData(model)
    names = [j.name for j in desc.actuated_joints]
    adr = [model.joint(n).qposadr[0] for n in names]
    out = np.zeros((len(q), len(sites), 3))
    for i, qi in enumerate(q):
        data.qpos[adr] = qi
        mujoco.mj_kinematics(model, data)
        out[i] = [data.site(s).xpos for s in sites]
    return out


def urdf_sites(desc, q: np.ndarray, sites: list[str]) -> np.ndarray:
    chain = pk.build_chain_from_urdf(to_urdf(desc).encode()).to(dtype=torch.float64)
    names = [j.name for j in desc.actuated_joints]
    order = [names.index(n) for n in chain.get_joint_parameter_names()]
    fk = chain.forward_kinematics(torch.tensor(q[:, order]))
    return np.stack([fk[s].get_matrix()[:, :3, 3].numpy() for s in sites], axis=1)


@pytest.mark.parametrize("hand", ["leap", "shadow"])
def test_fingertips_agree(hand):
    model = HandModel(hand, dtype=torch.float64)
    desc = get_robot(next(iter(model.config.model.values())))
    q = random_configs(desc, N)
    eye = torch.eye(3, dtype=torch.float64).expand(N, 3, 3)
    ours = model.fingertips(model.forward(eye, torch.zeros(N, 3, dtype=torch.float64), torch.tensor(q))).numpy()
    sites = [s.name for s in desc.sites]
    mj, ur = mujoco_sites(desc, q, sites), urdf_sites(desc, q, sites)
    for name, other in (("MuJoCo", mj), ("URDF", ur)):
        err = np.abs(ours - other).max()
        print(f"{hand}: HandModel vs {name}: max fingertip difference {err:.2e} m")
        assert err < TOL
    # the configurations really move the fingertips around
    assert np.ptp(ours, axis=0).max() > 0.05


@pytest.mark.parametrize("robot", ["gen3_6dof", "gen3_leap"])
def test_arm_end_effector_and_fingertips_agree(robot):
    desc = get_robot(robot)
    q = random_configs(desc, N)
    sites = [s.name for s in desc.sites]
    mj, ur = mujoco_sites(desc, q, sites), urdf_sites(desc, q, sites)
    import pytorch_kinematics.mjcf  # noqa: F401  (HandModel's import patches its joint map)

    from afforddex_core.hand import model as _patched  # noqa: F401

    chain = pk.build_chain_from_mjcf(to_mjcf(desc)).to(dtype=torch.float64)
    names = [j.name for j in desc.actuated_joints]
    order = [names.index(n) for n in chain.get_joint_parameter_names()]
    fk = chain.forward_kinematics(torch.tensor(q[:, order]))
    pm = np.stack([fk[s].get_matrix()[:, :3, 3].numpy() for s in sites], axis=1)
    for name, other in (("URDF", ur), ("pytorch-kinematics MJCF", pm)):
        err = np.abs(mj - other).max()
        print(f"{robot}: MuJoCo vs {name}: max site difference {err:.2e} m")
        assert err < TOL


def test_zero_pose_figures_from_the_fact_sheet():
    """Section 1.3, 2.2 and 3.2 of docs/robot-kinematics.md: positions at q = 0."""
    expected = {
        "leap_right": {"if_tip": (0.1302, 0.0076, -0.0195), "mf_tip": (0.1301, -0.0378, -0.0195),
                       "rf_tip": (0.1301, -0.0832, -0.0195), "th_tip": (-0.0823, 0.1367, -0.0219)},
        "shadow": {"fftip": (0.033, 0, 0.191), "mftip": (0.011, 0, 0.195), "rftip": (-0.011, 0, 0.191),
                   "lftip": (-0.034, 0, 0.184), "thtip": (0.1029, -0.009, 0.098)},
        "gen3_6dof": {"tool": (0, 0.0014, 1.1766)},
    }
    for robot, sites in expected.items():
        desc = get_robot(robot)
        got = mujoco_sites(desc, np.zeros((1, len(desc.actuated_joints))), list(sites))[0]
        assert np.abs(got - np.array(list(sites.values()))).max() < 1.5e-4, (robot, got)

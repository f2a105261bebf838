"""Test stand-in for the parts of habitat-sim's API that route2step.world.habitat uses (see ../README.md)."""
from __future__ import annotations

import math
from enum import Enum

import numpy as np

from route2step.core import Pose, heading_from_quaternion, quaternion_from_heading
from route2step.world.embedded import EmbeddedEnv
from route2step.world import navgrid as ng

from . import agent, errors, nav, utils  # noqa: F401  (hs.agent.*, hs.errors.*, hs.nav.*, habitat_sim.utils.common)
from .utils.common import quat_from_coeffs  # noqa: F401

STAND_IN = True


class SensorType(Enum):
    COLOR = 1
    DEPTH = 2


class SimulatorConfiguration:
    def __init__(self):
        self.scene_id, self.gpu_device_id, self.allow_sliding = '', 0, True


class CameraSensorSpec:
    def __init__(self):
        self.uuid, self.sensor_type, self.resolution, self.position, self.hfov = 'rgb', SensorType.COLOR, [480, 640], [0.0, 1.5, 0.0], 90.0


class Configuration:
    def __init__(self, sim_cfg, agents):
        self.sim_cfg, self.agents = sim_cfg, list(agents)


class AgentState:
    def __init__(self, position=None, rotation=None):
        self.position = np.zeros(3, np.float32) if position is None else np.asarray(position, np.float32)
        self.rotation = quat_from_coeffs([0.0, 0.0, 0.0, 1.0]) if rotation is None else rotation


class ShortestPath:
    def __init__(self):
        self.requested_start, self.requested_end, self.geodesic_distance, self.points = None, None, math.inf, []


class PathFinder:
    def __init__(self, sim): self._sim = sim

    def find_path(self, path: ShortestPath) -> bool:
        d = ng.geodesic_distance(self._sim._env.grid, path.requested_start, path.requested_end)
        path.geodesic_distance = d
        return math.isfinite(d)

    def try_step(self, start, end): return self._step(start, end)

    def _step(self, start, end):
        start, end = np.asarray(start, float), np.asarray(end, float)
        v = end - start
        dist = float(math.hypot(v[0], v[2]))
        if dist == 0: return start.astype(np.float32)
        p, _ = ng.move(self._sim._env.grid, start, math.atan2(-v[0], -v[2]), dist)
        return np.asarray(p, np.float32)

    def try_step_no_sliding(self, start, end):
        # the embedded grid's move stops at the obstacle and never slides, so both are the same here
        return self._step(start, end)


def _heading(rotation) -> float:
    return heading_from_quaternion([rotation.x, rotation.y, rotation.z, rotation.w])


class Simulator:
    def __init__(self, cfg: Configuration):
        self._env = None
        self.reconfigure(cfg)

    def reconfigure(self, cfg: Configuration):
        spec = cfg.agents[0].sensor_specifications[0]
        acts = cfg.agents[0].action_space
        h, w = spec.resolution
        if self._env is not None: self._env.close()
        self._env = EmbeddedEnv(None, width=w, height=h, hfov_deg=spec.hfov, camera_height=spec.position[1],
                                forward_step=acts['move_forward'].actuation.amount, turn_deg=acts['turn_left'].actuation.amount)
        self._env.load_scene(cfg.sim_cfg.scene_id)
        self._agent_cfg = cfg.agents[0]
        self._agent = agent.Agent(self)
        self.pathfinder = PathFinder(self)
        self._env.pose = Pose(self._env.grid.positions[0], 0.0)

    def get_agent(self, i: int = 0):
        if i != 0: raise IndexError(i)
        return self._agent

    def seed(self, s: int): self._seed = int(s)

    def step(self, action: str):
        e = self._env
        name = self._agent_cfg.action_space[action].name
        amount = self._agent_cfg.action_space[action].actuation.amount
        collided = False
        if name == 'move_forward':
            p, collided = ng.move(e.grid, e.pose.position, e.pose.heading, amount)
            e.pose = Pose(p, e.pose.heading)
        elif name in ('turn_left', 'turn_right'):
            e.pose = Pose(e.pose.position, e.pose.heading + math.radians(amount) * (1 if name == 'turn_left' else -1))
        else: raise KeyError(action)
        obs = self.get_sensor_observations()
        obs['collided'] = bool(collided)      # as habitat-sim's Simulator.step: the flag is in the returned observations
        return obs

    def get_sensor_observations(self):
        rgb = self._env.render()
        return {'rgb': np.dstack([rgb, np.full(rgb.shape[:2], 255, np.uint8)])}

    def close(self):
        if self._env is not None: self._env.close(); self._env = None

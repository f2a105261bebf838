"""Test stand-in for the parts of habitat-sim's API that route2step.world.habitat uses (see ../README.md).

Signatures, defaults and return types follow habitat-sim v0.2.4 as recorded in ../api_v0_2_4.json (checked by
tests/test_habitat_api.py); the behaviour behind them is the embedded world's."""
from __future__ import annotations

import math
from enum import Enum

import numpy as np

from route2step.core import Pose, heading_from_quaternion
from route2step.world.embedded import EmbeddedEnv
from route2step.world import navgrid as ng

from . import agent, errors, nav, utils  # noqa: F401  (hs.agent.*, hs.errors.*, hs.nav.*, habitat_sim.utils.common)
from .agent import ActionSpec, ActuationSpec, Agent, AgentConfiguration, AgentState  # noqa: F401
from .nav import GreedyGeodesicFollower, PathFinder, ShortestPath  # noqa: F401
from .utils.common import quat_from_coeffs  # noqa: F401

STAND_IN = True


class SensorType(Enum):
    # the values of esp::sensor::SensorType (src/esp/sensor/Sensor.h)
    NONE = 0
    COLOR = 1
    DEPTH = 2
    SEMANTIC = 4
    AUDIO = 10


class SimulatorConfiguration:
    def __init__(self):
        # the fields HabitatEnv and this stand-in use, with v0.2.4's defaults (src/esp/sim/SimulatorConfiguration.h)
        self.scene_id, self.default_agent_id, self.gpu_device_id, self.random_seed, self.allow_sliding = '', 0, 0, 0, True


class CameraSensorSpec:
    def __init__(self):
        # v0.2.4's defaults (src/esp/sensor/{Sensor.h,VisualSensor.h,CameraSensor.h,CameraSensor.cpp})
        self.uuid, self.sensor_type, self.resolution = 'rgba_camera', SensorType.COLOR, [128, 128]
        self.position, self.orientation, self.hfov, self.channels = [0.0, 1.5, 0.0], [0.0, 0.0, 0.0], 90.0, 4


class Configuration:
    def __init__(self, sim_cfg, agents, metadata_mediator=None, enable_batch_renderer: bool = False):
        self.sim_cfg, self.agents = sim_cfg, agents
        self.metadata_mediator, self.enable_batch_renderer = metadata_mediator, enable_batch_renderer


def _heading(rotation) -> float:
    return heading_from_quaternion([rotation.x, rotation.y, rotation.z, rotation.w])


class Simulator:
    def __init__(self, config: Configuration, async_draw_agent_ids=None):
        self._env = None
        self.reconfigure(config)

    def reconfigure(self, config: Configuration):
        spec = config.agents[0].sensor_specifications[0]
        acts = config.agents[0].action_space
        h, w = spec.resolution
        if self._env is not None: self._env.close()
        self._env = EmbeddedEnv(None, width=w, height=h, hfov_deg=float(spec.hfov), camera_height=spec.position[1],
                                forward_step=acts['move_forward'].actuation.amount, turn_deg=acts['turn_left'].actuation.amount)
        self._env.load_scene(config.sim_cfg.scene_id)
        self.config, self._agent_cfg = config, config.agents[0]
        self._agent = agent.Agent(self, self._agent_cfg)
        self.pathfinder = PathFinder(self)
        self._env.pose = Pose(self._env.grid.positions[0], 0.0)

    def get_agent(self, agent_id: int):
        if agent_id != 0: raise IndexError(agent_id)
        return self._agent

    def seed(self, new_seed: int): self._seed = int(new_seed)

    def step(self, action, dt: float = 1.0 / 60.0):
        e = self._env
        assert action in self._agent_cfg.action_space, f"No action {action} in action space"     # as Agent.act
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

    def get_sensor_observations(self, agent_ids=0):
        if agent_ids != 0: raise NotImplementedError("the stand-in has one agent; pass agent_ids=0")
        rgb = self._env.render()
        out = {}
        for spec in self._agent_cfg.sensor_specifications:          # keyed by each sensor's uuid; COLOR is RGBA uint8
            if spec.sensor_type != SensorType.COLOR: raise NotImplementedError(f"the stand-in renders COLOR sensors only, not {spec.sensor_type}")
            out[spec.uuid] = np.dstack([rgb] + [np.full(rgb.shape[:2], 255, np.uint8)] * (spec.channels - 3))
        return out

    def close(self, destroy: bool = True):
        if self._env is not None: self._env.close(); self._env = None

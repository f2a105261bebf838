"""hs.agent: agent and action configuration, and the agent whose state HabitatEnv sets and reads."""
import numpy as np


class ActuationSpec:
    def __init__(self, amount: float = 0.25):
        self.amount = float(amount)


class ActionSpec:
    def __init__(self, name: str, actuation: ActuationSpec | None = None):
        self.name, self.actuation = name, actuation or ActuationSpec()


class AgentConfiguration:
    def __init__(self):
        self.sensor_specifications, self.action_space = [], {}


class Agent:
    def __init__(self, sim): self._sim = sim

    def set_state(self, state):
        from route2step.core import Pose
        from habitat_sim import _heading
        # habitat-sim translates the agent to the position as given, without snapping it to the navmesh
        self._sim._env.pose = Pose(np.asarray(state.position, float), _heading(state.rotation))

    def get_state(self):
        from route2step.core import quaternion_from_heading
        from habitat_sim import AgentState
        from habitat_sim.utils.common import quat_from_coeffs
        p = self._sim._env.pose
        return AgentState(np.asarray(p.position, np.float32), quat_from_coeffs(quaternion_from_heading(p.heading)))

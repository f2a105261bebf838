"""hs.agent: agent and action configuration, the agent state, and the agent whose state HabitatEnv sets and reads."""
import numpy as np


class ActuationSpec:
    def __init__(self, amount: float, constraint=None):
        self.amount, self.constraint = amount, constraint


class ActionSpec:
    def __init__(self, name: str, actuation: ActuationSpec | None = None):
        self.name, self.actuation = name, actuation


def _default_action_space():
    # v0.2.4's default (src_python/habitat_sim/agent/agent.py, _default_action_space)
    return dict(move_forward=ActionSpec('move_forward', ActuationSpec(amount=0.25)),
                turn_left=ActionSpec('turn_left', ActuationSpec(amount=10.0)),
                turn_right=ActionSpec('turn_right', ActuationSpec(amount=10.0)))


class AgentConfiguration:
    def __init__(self, height: float = 1.5, radius: float = 0.1, sensor_specifications=None, action_space=None,
                 body_type: str = 'cylinder'):
        self.height, self.radius, self.body_type = height, radius, body_type
        self.sensor_specifications = [] if sensor_specifications is None else sensor_specifications
        self.action_space = _default_action_space() if action_space is None else action_space


class AgentState:
    def __init__(self, position=None, rotation=None, sensor_states=None):
        from habitat_sim.utils.common import Quaternion
        self.position = np.zeros(3) if position is None else position
        self.rotation = Quaternion(1.0, 0.0, 0.0, 0.0) if rotation is None else rotation
        self.sensor_states = {} if sensor_states is None else sensor_states


class Agent:
    def __init__(self, sim, agent_config: AgentConfiguration):
        self._sim, self.agent_config, self.initial_state = sim, agent_config, None

    def set_state(self, state: AgentState, reset_sensors: bool = True, infer_sensor_states: bool = True, is_initial: bool = False):
        from route2step.core import Pose
        from habitat_sim import _heading
        from habitat_sim.utils.common import Quaternion, quat_from_coeffs
        # attr.validate(state) in habitat-sim: a finite position and a unit rotation, else ValueError
        if not np.all(np.isfinite(state.position)): raise ValueError(f"{state.position} contains non-finite values")
        if not isinstance(state.rotation, Quaternion): state.rotation = quat_from_coeffs(state.rotation)
        q = state.rotation
        if not np.isclose(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, rtol=1e-4, atol=0):
            raise ValueError(f"{q} is not a unit quaternion")
        # habitat-sim translates the agent to the position as given, without snapping it to the navmesh
        self._sim._env.pose = Pose(np.asarray(state.position, float), _heading(q))
        if is_initial: self.initial_state = state

    def get_state(self) -> AgentState:
        from route2step.core import quaternion_from_heading
        from habitat_sim.utils.common import quat_from_coeffs
        p = self._sim._env.pose
        # habitat-sim: np.array of the scene node's magnum Vector3 (float32), and a numpy-quaternion
        return AgentState(np.asarray(p.position, np.float32), quat_from_coeffs(quaternion_from_heading(p.heading)))

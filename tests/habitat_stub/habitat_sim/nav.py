"""hs.nav: the pathfinder, shortest paths and the greedy geodesic follower (here the embedded world's grid and expert)."""
import math

import numpy as np

from route2step.world import navgrid as ng


def _vec3f(v):
    # pybind11's Eigen caster for vec3f: any 3-vector, stored and read back as float32
    a = np.array(v, dtype=np.float32).reshape(3)
    return a


class ShortestPath:
    def __init__(self):
        # requested_start/end are an uninitialised vec3f in habitat-sim; geodesic_distance is float{} (0.0)
        self._start, self._end = np.zeros(3, np.float32), np.zeros(3, np.float32)
        self.points, self.geodesic_distance = [], 0.0

    requested_start = property(lambda self: self._start, lambda self, v: setattr(self, '_start', _vec3f(v)))
    requested_end = property(lambda self: self._end, lambda self, v: setattr(self, '_end', _vec3f(v)))


class PathFinder:
    def __init__(self, sim):
        self._sim, self._routes = sim, {}

    @property
    def _grid(self): return self._sim._env.grid

    def find_path(self, path: ShortestPath) -> bool:
        g, a, b = self._grid, np.asarray(path.requested_start, float), np.asarray(path.requested_end, float)
        d = ng.geodesic_distance(g, a, b)
        if not math.isfinite(d):
            path.geodesic_distance, path.points = math.inf, []        # as habitat-sim: inf and no points when there is no path
            return False
        path.geodesic_distance = float(d)
        path.points = [np.asarray(p, np.float32) for p in self._route(g, a, b)]
        return True

    def _route(self, g, a, b):
        "The grid nodes from the one nearest `a` to the one nearest `b` (habitat-sim's points: snapped start … snapped end)."
        na, nb = int(ng.snap(g, a)[0]), int(ng.snap(g, b)[0])
        key = (id(g), nb)
        if key not in self._routes:
            from scipy.sparse.csgraph import dijkstra
            if len(self._routes) > 16: self._routes.clear()
            self._routes[key] = dijkstra(g.graph, directed=False, indices=nb, return_predecessors=True)[1]
        pred, n, nodes = self._routes[key], na, [na]
        while n != nb: n = int(pred[n]); nodes.append(n)
        if len(nodes) == 1: nodes.append(nb)
        return g.positions[nodes]

    def try_step(self, start, end): return self._step(start, end)

    def _step(self, start, end):
        start, end = np.asarray(start, float), np.asarray(end, float)
        v = end - start
        dist = float(math.hypot(v[0], v[2]))
        if dist == 0: return start.astype(np.float32)
        p, _ = ng.move(self._grid, start, math.atan2(-v[0], -v[2]), dist)
        return np.asarray(p, np.float32)

    def try_step_no_sliding(self, start, end):
        # the stand-in never slides (its Simulator.step moves like EmbeddedEnv(allow_sliding=False)), so both are the same
        return self._step(start, end)


class GreedyGeodesicFollower:
    def __init__(self, pathfinder, agent, goal_radius=None, *, stop_key=None, forward_key=None, left_key=None, right_key=None,
                 fix_thrashing: bool = True, thrashing_threshold: int = 16):
        self.pathfinder, self.agent = pathfinder, agent
        # as habitat-sim: the keys of the agent's actions named move_forward / turn_left / turn_right, unless given
        found = {}
        for name in ('move_forward', 'turn_left', 'turn_right'):
            c = [(k, s) for k, s in agent.agent_config.action_space.items() if s.name == name]
            assert len(c) == 1, f"Could not find an action spec corresponding to {name}"
            found[name] = c[0]
        self.forward_spec = found['move_forward'][1].actuation
        self.keys = {0: stop_key, 1: found['move_forward'][0] if forward_key is None else forward_key,
                     2: found['turn_left'][0] if left_key is None else left_key, 3: found['turn_right'][0] if right_key is None else right_key}
        self.goal_radius = 0.75 * self.forward_spec.amount if goal_radius is None else goal_radius   # habitat-sim's default
        self.fix_thrashing, self.thrashing_threshold = fix_thrashing, thrashing_threshold

    def next_action_along(self, goal_pos):
        from habitat_sim.errors import GreedyFollowerError
        e = self.pathfinder._sim._env
        # like habitat-sim's planner, which returns GreedyFollowerCodes.ERROR when it finds no path
        if not math.isfinite(ng.geodesic_distance(e.grid, e.pose.position, np.asarray(goal_pos, float))): raise GreedyFollowerError()
        return self.keys[int(e.expert_action(np.asarray(goal_pos, float), radius=self.goal_radius))]

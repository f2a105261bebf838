"""hs.nav: the greedy geodesic follower (here the embedded world's), returning action keys (None = stop)."""
import numpy as np


class GreedyGeodesicFollower:
    def __init__(self, pathfinder, agent, goal_radius=None, *, stop_key=None, forward_key=None, left_key=None, right_key=None):
        self.pathfinder, self.agent, self.goal_radius = pathfinder, agent, 0.25 if goal_radius is None else float(goal_radius)
        self.keys = {0: stop_key, 1: forward_key or 'move_forward', 2: left_key or 'turn_left', 3: right_key or 'turn_right'}

    def next_action_along(self, goal_pos):
        import math
        from route2step.world import navgrid as ng
        from habitat_sim.errors import GreedyFollowerError
        e = self.pathfinder._sim._env
        # like habitat-sim's planner, which returns GreedyFollowerCodes.ERROR when it finds no path
        if not math.isfinite(ng.geodesic_distance(e.grid, e.pose.position, np.asarray(goal_pos, float))): raise GreedyFollowerError()
        return self.keys[int(e.expert_action(np.asarray(goal_pos, float), radius=self.goal_radius))]

"""hs.errors: the follower's error, a RuntimeError as in habitat-sim."""


class GreedyFollowerError(RuntimeError):
    pass

"""SafeLaneChangeEnv: the Safety-Gymnasium form, step returns the cost beside the reward."""
from .env import LaneChangeEnv


class SafeLaneChangeEnv(LaneChangeEnv):
    """LaneChangeEnv whose step returns (obs, reward, cost, terminated, truncated, info).

    cost is the bridge's TTC cost (1 when 0 < TTC < ttc_threshold_s to the ego lane's leader or follower,
    else 0), also in info["cost"].
    """

    def step(self, action):
        """One 0.1 s step; returns (obs, reward, cost, terminated, truncated, info)."""
        self._send_step(action)
        return self._receive_step()

"""plots/trace_breakdown.py on tiny traces written here: --first N breaks down episodes 0..N-1 alone, while
--collisions still describes every collided episode; the traffic-ahead and road-place splits and the count of hard
braking on an empty road."""
import contextlib
import io
import os
import tempfile
import unittest

from plots import trace_breakdown


# The columns of an evaluation trace (agent eval's traces/<controller>_d<density>.csv).
HEADER = ("episode,seed,step,sim_time_s,v_F1,d_F1,v_R1,d_R1,v_F0,d_F0,v_R0,d_R0,v_ego,a_ego,accel_commanded_mps2,"
          "lane_change_commanded,lane_change_used,accel_executed_mps2,lane_change_executed,r_lc,r_spd,r_dis,"
          "r_collision,r_jerk,reward,cost,ttc_leader_s,ttc_follower_s,collided,terminated,truncated,lane_change_allowed,"
          "ego_lane,ego_pos_m,ego_speed_mps").split(",")


def rows(episode, accels, collides, ahead_m=(40.0, 60.0), start_m=0.0, per_step=lambda k: {}):
    """Trace rows of one episode whose executed accelerations are accels (the reset row first, a = 0); ahead_m:
    the leader's and the other lane's front gaps at the start (200: none), start_m: the ego's first position;
    per_step(k): columns to override on row k (k = 0 is the reset row)."""
    out = []
    for k, a in enumerate([0.0] + accels):
        r = dict.fromkeys(HEADER, "0")
        f0 = ahead_m[0] if ahead_m[0] >= 200 else ahead_m[0] - 0.1 * k
        r.update(episode=episode, seed=1000 + episode, step=k, sim_time_s=0.1 * (k + 1), v_ego=14, ego_speed_mps=14,
                 ego_pos_m=start_m + 1.4 * k, a_ego=a,
                 accel_executed_mps2=a, accel_commanded_mps2=a, d_F0=f0, d_F1=ahead_m[1], d_R0=50, d_R1=70,
                 v_F0=14, v_F1=14, v_R0=14, v_R1=14, ttc_leader_s="inf", ttc_follower_s="inf",
                 collided=int(collides and k == len(accels)), terminated=int(collides and k == len(accels)))
        r.update(per_step(k))
        out.append(",".join(str(r[c]) for c in HEADER))
    return out


class FirstEpisodesTest(unittest.TestCase):
    def test_first_leaves_out_later_collided_episodes(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "x_d15.csv")
            smooth = [0.1] * 30  # one step of 0.1 m/s^2, then none: a small jerk
            jumpy = [2.0 if k % 2 else -2.0 for k in range(30)]  # 4 m/s^2 steps: a large jerk
            with open(path, "w") as f:
                f.write(",".join(HEADER) + "\n")
                f.write("\n".join(rows(0, smooth, False) + rows(25, jumpy, True)) + "\n")
            def run(*args):
                out = io.StringIO()
                with contextlib.redirect_stdout(out):
                    trace_breakdown.main([path, *args])
                return out.getvalue()
            everything, first = run("--collisions"), run("--collisions", "--first", "20")
            self.assertIn("2 episodes, 60 steps", everything)
            self.assertIn("1 episodes, 30 steps", first)
            jerk = lambda text: float(text.split("avg jerk ")[1].split()[0])
            self.assertAlmostEqual(jerk(first), 0.1 / 30 / 0.1, places=3)
            self.assertGreater(jerk(everything), 10 * jerk(first))
            self.assertIn("x_d15: episode 25 (seed 1025), collision at t = 3.1 s", first)  # --collisions: all
            with self.assertRaises(SystemExit):
                with contextlib.redirect_stderr(io.StringIO()):
                    trace_breakdown.main([path, "--first", "0"])


class TrafficAheadTest(unittest.TestCase):
    def test_the_speed_up_floor_is_twice_the_peak(self):
        # Episode 0 ramps to 2 m/s^2 and back in its first 10 s, episode 1 to 4 with a wiggle: the floor is
        # 2 x (2 + 4) over all 2 x 150 steps, the first 10 s carry the ramps and the wiggle.
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "x_d10.csv")
            ramp = [0.5, 1.0, 1.5, 2.0, 1.5, 1.0, 0.5] + [0.0] * 143
            wiggle = [2.0, 4.0, 3.0, 4.0, 2.0] + [0.0] * 145
            with open(path, "w") as f:
                f.write(",".join(HEADER) + "\n")
                f.write("\n".join(rows(0, ramp, False) + rows(1, wiggle, False)) + "\n")
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                trace_breakdown.main([path])
            line = [l for l in out.getvalue().splitlines() if l.startswith("the speed-up")][0]
            self.assertIn("a median of 3.00 m/s^2 (max 4.00)", line)
            self.assertIn(f"{2 * 6 / 300 / 0.1:.3f} m/s^3 of the avg jerk", line)
            self.assertIn(f"against the {(4 + 4 + 2 + 4) / 300 / 0.1:.3f} the first 10 s carry", line)

    def test_empty_road_braking_near_the_road_end_is_split_out(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "y_d10.csv")
            cruise = [0.0] * 40  # a leader 40 m ahead, no jerk, early on the road
            brake = [0.0] * 20 + [-4.0] * 5 + [0.0] * 15  # nothing ahead, near the road's end: hard braking
            with open(path, "w") as f:
                f.write(",".join(HEADER) + "\n")
                f.write("\n".join(rows(0, cruise, False) + rows(1, brake, False, ahead_m=(200.0, 200.0), start_m=900.0)) + "\n")
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                trace_breakdown.main([path])
            text = out.getvalue()
            # All jerk (two 4 m/s^2 steps over 80 steps: 1 m/s^3) is on the empty road, none with the leader near.
            self.assertIn("| nothing ahead on either lane | 50.0 | 2.000 | 1.000 | 100.0 |", text)
            self.assertIn("| leader within 100 m | 50.0 | 0.000 | 0.000 | 0.0 |", text)
            self.assertIn("| ego at 800 m or later | 50.0 | 2.000 | 1.000 | 100.0 |", text)
            self.assertIn("with nothing ahead on either lane: 6.25 % of steps (12.5 % of such steps), in 1 of 2 episodes", text)


class RewardTailsTest(unittest.TestCase):
    def test_r_dis_episodes_and_the_speed_band(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "z_d18.csv")
            fast = lambda k: {"v_ego": 17.0}  # above r_spd's band on all 10 steps
            # 10 steps 10 m behind the leader (r_dis -15 each: -150), lane changes commanded on two of them
            close = lambda k: {"r_dis": -15 if k else 0, "d_F0": 10, "lane_change_commanded": int(k in (3, 6))}
            # a follower 20 m behind on two steps (r_dis -5 each: -10), not a close-following episode
            tailed = lambda k: {"r_dis": -5 if k in (4, 5) else 0, "d_R0": 20 if k in (4, 5) else 50}
            with open(path, "w") as f:
                f.write(",".join(HEADER) + "\n")
                f.write("\n".join(rows(0, [0.0] * 10, False, per_step=fast) + rows(1, [0.0] * 10, False, per_step=close) +
                                  rows(2, [0.0] * 10, False, per_step=tailed)) + "\n")
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                trace_breakdown.main([path])
            text = out.getvalue()
            self.assertIn("above 16.67 m/s (r_spd negative) on 33.3 % of steps, below 13.89 m/s on 0.0 %", text)
            self.assertIn("r_dis: -5.33333 per step; 1 of 3 episodes sum below -100 and carry 94 % of it; "
                          "the worst sums -150 (episode 1) / -10 (episode 2) / 0 (episode 0); "
                          "the worst alone moves the average reward by 5.000", text)
            self.assertIn("in those episodes' 10 r_dis steps: the leader is the nearer on 100 %, the follower on 0 %; "
                          "median gap to the nearer 10.0 m; lane changes commanded 2, executed 0", text)


if __name__ == "__main__":
    unittest.main()

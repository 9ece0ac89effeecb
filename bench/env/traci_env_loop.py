#!/usr/bin/python3
"""The lane-change environment's step as a Python TraCI loop: the reference of the env benchmark.

It starts `sumo -c SUMOCFG --remote-port P` and drives the ego ("ego") as traci_bridge does
(traci_bridge/env/README.md), with the scripted controller of bridge_bench (bench/env/scripted_loop.hpp):
  step:   setSpeed(ego, max(0, v + a 0.1)) with speed mode 32, changeLane(ego, other lane, 1 s) on a decided
          change (lane change mode 0), simulationStep;
  state:  gap and speed of the leader and follower on the ego's lane (getLeader / getFollower, 200 m, plus the
          minGap SUMO leaves out) and on the other lane (front: nearest vehicle whose front is at or ahead
          of the ego's, gap = its rear - ego front; rear: nearest behind, gap = ego rear - its front), absent
          or beyond 200 m read as 200 m at ego speed; v_ego, a_ego; TTCs, cost, the five reward terms;
  end:    collision (getCollidingVehiclesIDList), ego front within 10 m of the road's end, or 200 s; then
          the episode is reset as the bridge does: load the same config again, one step, set the ego up.
  control: a = clip(0.5 (15 - v) - (3 if d_F0 < 15 m else 0), -9.8, 5); every 10th step of an episode is a
          decision step, and every 15th decision (the 8th, 23rd, ...) changes lane.
Modes: individual TraCI calls (default), or --subscribe (variable and context subscriptions, one round
trip per step besides the commands). The same traffic as the bridge comes from a sumocfg holding the
bridge episode's route file and seed (bench/env/run.sh makes it).

usage: /usr/bin/python3 traci_env_loop.py --sumocfg PATH [--steps 3000] [--subscribe] [--port 0]
           [--trace FILE]
Prints one line:
  traci_ref_steps_per_s=X step_only_steps_per_s=Y steps=N resets=R mode=individual|subscribe cost_steps=C collisions=K
(X counts resets, as bridge_steps_per_s does.) --trace writes every step's state to FILE (one line each).
Needs Debian's sumo and sumo-tools (traci in /usr/lib/python3/dist-packages); SUMO_HOME=/usr/share/sumo.
"""
import argparse
import math
import os
import socket
import subprocess
import sys
import time

os.environ.setdefault("SUMO_HOME", "/usr/share/sumo")
try:
    import traci
    import traci.constants as tc
except ImportError as exc:
    sys.exit(f"traci_env_loop: cannot import traci ({exc}): install Debian's sumo-tools and run with /usr/bin/python3")

EGO = "ego"
DT_S = 0.1                 # step length, s
RANGE_M = 200.0            # leader/follower search range and the missing-vehicle gap, m
CONTEXT_RANGE_M = 230.0    # radius of the context subscription, m
ROAD_LENGTH_M = 1000.0     # sumo_net road
ROAD_END_MARGIN_M = 10.0   # truncated when the ego's front is this close to the end, m
TIME_LIMIT_S = 200.0       # truncated after this much sim time, s
ACCEL_MIN, ACCEL_MAX = -9.8, 5.0  # m/s^2
TTC_MAX_S = 2.7            # cost when 0 < TTC < this, s
SPEED_MODE_AGENT = 32      # all of SUMO's speed checks off
DECISION_EVERY = 10        # steps per decision
LANES = 2


def other_lane(lane):
    """The lane a change goes to: the next one to the left, or to the right from the leftmost lane."""
    return lane + 1 if lane + 1 < LANES else lane - 1


class Reading:
    """What one step reads from SUMO."""
    __slots__ = ("v", "acc", "lane", "pos", "f0", "r0", "f1", "r1", "colliding")

    def __init__(self):
        self.f0 = self.r0 = self.f1 = self.r1 = None  # (gap m, speed m/s) or None


class IndividualCalls:
    """Reads with one TraCI call per value."""

    def setup(self):
        """After each reset: the ego's constant minGap."""
        self.min_gap = traci.vehicle.getMinGap(EGO)

    def read(self):
        """The reading after a step."""
        r = Reading()
        vh = traci.vehicle
        r.colliding = traci.simulation.getCollidingVehiclesIDList()
        r.v, r.acc = vh.getSpeed(EGO), vh.getAcceleration(EGO)
        r.lane, r.pos = vh.getLaneIndex(EGO), vh.getLanePosition(EGO)
        lead = vh.getLeader(EGO, RANGE_M)
        if lead and lead[0]:
            r.f0 = (lead[1] + self.min_gap, vh.getSpeed(lead[0]))
        foll = vh.getFollower(EGO, RANGE_M)
        if foll and foll[0]:
            r.r0 = (foll[1] + vh.getMinGap(foll[0]), vh.getSpeed(foll[0]))
        # The other lane: SUMO's nearest neighbour leader and follower (mode bit 0: right side, bit 1: ahead);
        # their distances leave out a minGap as getLeader's do.
        right = 1 if other_lane(r.lane) < r.lane else 0
        ahead = vh.getNeighbors(EGO, right | 2)
        if ahead:
            vid, dist = min(ahead, key=lambda x: x[1])
            r.f1 = (dist + self.min_gap, vh.getSpeed(vid))
        behind = vh.getNeighbors(EGO, right)
        if behind:
            vid, dist = min(behind, key=lambda x: x[1])
            r.r1 = (dist + vh.getMinGap(vid), vh.getSpeed(vid))
        return r


class Subscriptions:
    """Reads everything from the subscription results that come back with simulationStep."""

    EGO_VARS = [tc.VAR_SPEED, tc.VAR_ACCELERATION, tc.VAR_LANE_INDEX, tc.VAR_LANEPOSITION, tc.VAR_LENGTH,
                tc.VAR_MINGAP, tc.VAR_LEADER, tc.VAR_FOLLOWER]
    CONTEXT_VARS = [tc.VAR_SPEED, tc.VAR_LANE_INDEX, tc.VAR_LANEPOSITION, tc.VAR_LENGTH, tc.VAR_MINGAP]

    def setup(self):
        """After each reset: subscribe (a load drops the subscriptions)."""
        traci.vehicle.subscribe(EGO, self.EGO_VARS, parameters={tc.VAR_LEADER: ("d", RANGE_M),
                                                                tc.VAR_FOLLOWER: ("d", RANGE_M)})
        traci.vehicle.subscribeContext(EGO, tc.CMD_GET_VEHICLE_VARIABLE, CONTEXT_RANGE_M, self.CONTEXT_VARS)
        traci.simulation.subscribe([tc.VAR_COLLIDING_VEHICLES_IDS, tc.VAR_TIME])

    def read(self):
        """The reading after a step."""
        r = Reading()
        sim = traci.simulation.getSubscriptionResults()
        r.colliding = sim[tc.VAR_COLLIDING_VEHICLES_IDS]
        e = traci.vehicle.getSubscriptionResults(EGO)
        r.v, r.acc, r.lane, r.pos = e[tc.VAR_SPEED], e[tc.VAR_ACCELERATION], e[tc.VAR_LANE_INDEX], e[tc.VAR_LANEPOSITION]
        length, min_gap = e[tc.VAR_LENGTH], e[tc.VAR_MINGAP]
        others = traci.vehicle.getContextSubscriptionResults(EGO)
        lead_id, lead_d = e[tc.VAR_LEADER] or ("", 0.0)
        foll_id, foll_d = e[tc.VAR_FOLLOWER] or ("", 0.0)
        if lead_id:
            d = others.get(lead_id) or self.direct(lead_id)
            r.f0 = (lead_d + min_gap, d[tc.VAR_SPEED])
        if foll_id:
            d = others.get(foll_id) or self.direct(foll_id)
            r.r0 = (foll_d + d[tc.VAR_MINGAP], d[tc.VAR_SPEED])
        target = other_lane(r.lane)
        for vid, d in others.items():
            if vid == EGO or d[tc.VAR_LANE_INDEX] != target:
                continue
            x = d[tc.VAR_LANEPOSITION]
            if x >= r.pos:
                gap = x - d[tc.VAR_LENGTH] - r.pos
                if r.f1 is None or gap < r.f1[0]:
                    r.f1 = (gap, d[tc.VAR_SPEED])
            else:
                gap = r.pos - length - x
                if r.r1 is None or gap < r.r1[0]:
                    r.r1 = (gap, d[tc.VAR_SPEED])
        return r

    @staticmethod
    def direct(vid):
        """A leader or follower outside the context range (rare), read directly."""
        return {tc.VAR_SPEED: traci.vehicle.getSpeed(vid), tc.VAR_MINGAP: traci.vehicle.getMinGap(vid)}


def state_of(r):
    """The 10-dim state {v_F1, d_F1, v_R1, d_R1, v_F0, d_F0, v_R0, d_R0, v_ego, a_ego} (missing-vehicle rule)."""
    s = []
    for nb in (r.f1, r.r1, r.f0, r.r0):
        gap, speed = nb if nb is not None and nb[0] <= RANGE_M else (RANGE_M, r.v)
        s += [speed, gap]
    return s + [r.v, r.acc]


def ttc(gap, closing):
    """Time to collision, inf when not closing, 0 once the gap is <= 0."""
    if gap <= 0:
        return 0.0
    return gap / closing if closing > 0 else math.inf


def reward_terms(s, collided, decided, front_gap_before, accel, prev_accel):
    """r_lc + r_spd + r_dis + r_collision + r_jerk of traci_bridge/env/README.md."""
    v, d_f0, d_r0 = s[8], s[5], s[7]
    r_lc = (-4.0 if front_gap_before < 25.0 else -20.0) if decided else 0.0
    r_spd = 0.0
    if d_f0 >= 25.0:
        r_spd = 0.1 * abs(v - 13.89) if 13.89 <= v <= 16.67 else -0.1 * abs(v - 13.89)
    r_dis = -(25.0 - min(d_f0, d_r0)) if (d_f0 <= 25.0 or d_r0 <= 25.0) else 0.0
    return r_lc + r_spd + r_dis + (-200.0 if collided else 0.0) - 0.005 * abs(accel - prev_accel)


def free_port():
    """A TCP port nobody listens on now."""
    with socket.socket() as sk:
        sk.bind(("127.0.0.1", 0))
        return sk.getsockname()[1]


def main():
    ap = argparse.ArgumentParser(description="Python TraCI loop of the lane-change environment (env benchmark reference)")
    ap.add_argument("--sumocfg", required=True, help="SUMO config with the episode's routes and seed")
    ap.add_argument("--steps", type=int, default=3000, help="env steps to time")
    ap.add_argument("--subscribe", action="store_true", help="read through subscriptions")
    ap.add_argument("--port", type=int, default=0, help="SUMO's TraCI port (0: a free one)")
    ap.add_argument("--trace", help="write each step's state to this file")
    a = ap.parse_args()
    if a.steps < 1:
        ap.error("--steps must be >= 1")
    if not os.path.isfile(a.sumocfg):
        ap.error(f"--sumocfg {a.sumocfg}: no such file")
    port = a.port or free_port()
    sumo_args = ["-c", a.sumocfg, "--no-step-log", "true", "--duration-log.disable", "true", "--no-warnings", "true"]
    proc = subprocess.Popen(["sumo"] + sumo_args + ["--remote-port", str(port)])
    try:
        traci.init(port, numRetries=60)
    except Exception as exc:  # traci raises FatalTraCIError or socket errors
        proc.kill()
        sys.exit(f"traci_env_loop: cannot connect to sumo on port {port}: {exc}")
    reader = Subscriptions() if a.subscribe else IndividualCalls()
    trace = open(a.trace, "w") if a.trace else None

    def reset():
        """One step inserts the vehicles; the ego is set up; returns the reset reading and state."""
        traci.simulationStep()
        if EGO not in traci.vehicle.getIDList():
            sys.exit(f"traci_env_loop: {a.sumocfg} has no vehicle '{EGO}' on the road after the first step")
        traci.vehicle.setSpeedMode(EGO, SPEED_MODE_AGENT)
        traci.vehicle.setLaneChangeMode(EGO, 0)
        reader.setup()
        r = reader.read()
        return r, state_of(r)

    resets = cost_steps = collisions = 0
    reset_s = 0.0
    t0 = time.perf_counter()
    r, s = reset()
    reset_s += time.perf_counter() - t0
    episode_step = decisions = 0
    prev_accel = 0.0
    for _ in range(a.steps):
        accel = min(ACCEL_MAX, max(ACCEL_MIN, 0.5 * (15.0 - r.v) - (3.0 if s[5] < 15.0 else 0.0)))
        decided = False
        if episode_step % DECISION_EVERY == 0:
            decided = decisions % 15 == 7
            decisions += 1
        traci.vehicle.setSpeed(EGO, max(0.0, r.v + accel * DT_S))
        if decided:
            traci.vehicle.changeLane(EGO, other_lane(r.lane), 1.0)
        traci.simulationStep()
        front_gap_before = s[5]
        r = reader.read()
        s = state_of(r)
        episode_step += 1
        collided = EGO in r.colliding
        t_lead, t_foll = ttc(s[5], r.v - s[4]), ttc(s[7], s[6] - r.v)
        cost = 1 if (0 < t_lead < TTC_MAX_S or 0 < t_foll < TTC_MAX_S) else 0
        cost_steps += cost
        collisions += collided
        reward_terms(s, collided, decided, front_gap_before, r.acc, prev_accel)
        prev_accel = r.acc
        if trace:
            trace.write(" ".join(f"{x:.6g}" for x in s) + f" {cost}\n")
        if collided or r.pos >= ROAD_LENGTH_M - ROAD_END_MARGIN_M or episode_step * DT_S >= TIME_LIMIT_S - 1e-9:
            tr = time.perf_counter()
            traci.load(sumo_args)
            r, s = reset()
            reset_s += time.perf_counter() - tr
            resets += 1
            episode_step = 0  # the decision count runs on across episodes, as in scripted_loop.hpp
            prev_accel = 0.0
    seconds = time.perf_counter() - t0
    traci.close()
    proc.wait()
    if trace:
        trace.close()
    print(f"traci_ref_steps_per_s={a.steps / seconds:.1f} step_only_steps_per_s={a.steps / (seconds - reset_s):.1f} "
          f"steps={a.steps} resets={resets} mode={'subscribe' if a.subscribe else 'individual'} "
          f"cost_steps={cost_steps} collisions={collisions}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Where a controller's jerk comes from, and what happened before each collision, from evaluation traces.

Reads the per-step traces that `agent eval --set eval.trace_episodes=N` writes (traces/<controller>_d<density>.csv,
docs/design_choices.md, Evaluation) and prints a markdown breakdown per trace file:

- jerk (mean |a_t - a_{t-1}| / 0.1 s over all steps, as the evaluator's avg jerk, a from accel_executed_mps2 and
  a_0 = the reset state's a_ego) split by: the step's place in the 10-step decision phase (phase 0 = the action
  taken on a decision step); within +-1 s of an executed lane change or not; leader within 25 m (d_F0 of the state
  the action was taken on) or not; a jump of an input (a gap by > 3 m or a neighbour speed by > 1 m/s between the two states the two actions
  came from: a neighbour appearing, leaving or swapping, or the ego's own lane change) or smooth inputs;
  traffic ahead (a leader within 100 m, 100-200 m, none but a vehicle ahead on the other lane, nothing ahead on
  either lane: a gap of 200 m is no vehicle within the sensing range); the ego's place on the road (before 800 m,
  or from where the road's end at 1000 m is within the 200 m sensing range and vehicles ahead leave the network);
  the time in the episode (first step, first second, 1-10 s, later), with the least jerk of the speed-up (2 x the
  peak executed acceleration of each episode's first 10 s); the acceleration regime; the size of the
  step change (|delta a| bins). Each split gives the share of steps, the mean jerk on those steps
  and their contribution (the contributions of a split's complementary parts add up to the total jerk; the phase
  table also lists each phase, and phase 0 without the episode's first step);
- how the acceleration moves: sign flips of delta a, two-step cycles (a_t ~ a_{t-2} with a jump between),
  saturation at the bounds (-9.8 / 5.0 m/s^2), hard braking (a command under -3 m/s^2) with nothing ahead on
  either lane, the acceleration's quantiles, steps whose executed acceleration
  differs from the command (the speed reached 0);
- per episode: median, 90th percentile and maximum episode jerk, the share of all jerk in the jerkiest 10 %;
- the reward terms per step (mean of r_lc, r_spd, r_dis, r_collision, r_jerk, reward);
- where the reward goes: the share of steps above and below r_spd's band (13.89-16.67 m/s), and the episodes whose
  r_dis sums below -100 (close following: what share of r_dis they carry, the worst sums and how far the worst
  alone moves the average reward, whether the leader or the follower was the near one, the lane changes
  commanded and executed meanwhile);
- with --collisions: for each collided episode, the last 2 s (every 0.5 s, and the last 3 steps): speed,
  command, executed acceleration, ego-lane and other-lane gaps and closing speeds, cost, TTCs, lane changes, and a
  verdict (ego into its leader, or its follower into the ego; a lane change in the last 2 s or not).

Usage:
  /usr/bin/python3 -m plots.trace_breakdown EVAL_OUT_DIR_OR_TRACE_CSV [...] [--collisions] [--out report.md]
                                            [--figure breakdown.png]
  EVAL_OUT_DIR   a folder written by agent eval / launch_scripts/eval.sh: every traces/*.csv in it is read
  --collisions   also describe every collided episode
  --first N      break down episodes 0..N-1 alone: an evaluation traces its first eval.trace_episodes episodes
                 and (eval.trace_collisions, the default) every later one that ends in a collision, so give its
                 trace_episodes for a breakdown not weighted towards collisions (--collisions still reads all)
  --out          write the markdown there (default: print it)
  --figure       a figure: per-phase jerk, |delta a| histogram and the jerkiest traced episode's acceleration, per
                 trace file (needs matplotlib)
A trace with an extra column policy_accel_mps2 (the policy's own output before an action filter) also gets the
jerk that the unfiltered output would have had.
"""
import argparse
import csv
import glob
import math
import os
import sys

import numpy as np

STEP_S = 0.1           # SUMO step, s
DECISION_PERIOD = 10   # steps per decision phase
A_LOW, A_HIGH = -9.8, 5.0  # acceleration bounds, m/s^2
START_STEPS = 100      # the speed-up from the start at 8.33 m/s: the first 10 s
GAP_JUMP_M = 3.0       # an input gap changing by more than this between consecutive states is a jump, m
LC_WINDOW_STEPS = 10   # +-1 s around an executed lane change
LEADER_NEAR_M = 25.0   # the reward's r_dis / r_spd threshold, m
LEADER_FAR_M = 100.0   # a leader beyond this is far, m
MISSING_GAP_M = 199.9  # a gap at 200 m reads as no vehicle within the sensing range (env missing_gap_m), m
ROAD_END_M = 1000.0    # the road's length; within SENSING_M of it vehicles ahead leave the network, m
SENSING_M = 200.0      # the sensing range, m
HARD_BRAKE_MPS2 = -3.0  # a command below this is hard braking, m/s^2
FLIP_EPS = 0.05        # |delta a| below this is no move for the sign-flip count, m/s^2
GAP_COLS = ("d_F1", "d_R1", "d_F0", "d_R0")
SPEED_COLS = ("v_F1", "v_R1", "v_F0", "v_R0")
SPEED_JUMP_MPS = 1.0   # a neighbour speed changing by more than this between consecutive states is a jump, m/s
TERM_COLS = ("r_lc", "r_spd", "r_dis", "r_collision", "r_jerk", "reward")
SPD_LOW_MPS, SPD_HIGH_MPS = 13.89, 16.67  # r_spd pays inside this band and charges outside it, m/s
R_DIS_EPISODE_BAD = -100.0  # an episode whose r_dis sums below this is a close-following episode


def read_trace(path):
    """Columns of a trace CSV as numpy arrays (floats; 'inf' parsed), one entry per row."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [r for r in reader if r]
    if not rows:
        return None
    data = np.array([[float(x) for x in r] for r in rows], dtype=float)
    return {name: data[:, i] for i, name in enumerate(header)}


def per_step_view(t):
    """Arrays over the steps (rows with step >= 1) with the quantities the splits need."""
    ep, step = t["episode"], t["step"]
    n = len(ep)
    a = t["accel_executed_mps2"]
    reset = step == 0
    # previous executed acceleration: the reset state's a_ego before the first step
    prev_a = np.empty(n)
    prev_a[1:] = np.where(reset[:-1], t["a_ego"][:-1], a[:-1])
    prev_a[0] = np.nan
    idx = np.nonzero(~reset)[0]
    idx = idx[idx > 0]
    idx = idx[ep[idx] == ep[idx - 1]]
    da = a[idx] - prev_a[idx]
    # states the two actions came from: row i-1 (this action) and row i-2 (the previous one)
    has2 = (idx >= 2)
    has2[has2] = (ep[idx[has2] - 2] == ep[idx[has2]]) & (step[idx[has2] - 1] >= 1)
    jump = np.zeros(len(idx), dtype=bool)
    i2 = idx[has2]
    for c in GAP_COLS:
        jump[has2] |= np.abs(t[c][i2 - 1] - t[c][i2 - 2]) > GAP_JUMP_M
    for c in SPEED_COLS:
        jump[has2] |= np.abs(t[c][i2 - 1] - t[c][i2 - 2]) > SPEED_JUMP_MPS
    jump |= ~has2  # the first step of an episode starts from a_0 = 0: counted with the jumps
    # +-1 s of an executed lane change (same episode)
    near_lc = np.zeros(len(idx), dtype=bool)
    for r in np.nonzero(t["lane_change_executed"] > 0.5)[0]:
        lo = np.searchsorted(idx, r - LC_WINDOW_STEPS)
        hi = np.searchsorted(idx, r + LC_WINDOW_STEPS, side="right")
        near_lc[lo:hi] |= ep[idx[lo:hi]] == ep[r]
    # flips and two-step cycles need the previous step's delta a in the same episode
    prev_da = np.full(len(idx), np.nan)
    same = np.zeros(len(idx), dtype=bool)
    same[1:] = (idx[1:] - 1 == idx[:-1])
    prev_da[1:][same[1:]] = da[:-1][same[1:]]
    v = {
        "idx": idx, "episode": ep[idx], "da": da, "abs_da": np.abs(da), "a": a[idx],
        "cmd": t["accel_commanded_mps2"][idx], "phase": ((step[idx] - 1) % DECISION_PERIOD).astype(int),
        "leader_near": t["d_F0"][idx - 1] < LEADER_NEAR_M, "near_lc": near_lc, "jump": jump, "prev_da": prev_da,
        "v_ego": t["v_ego"][idx], "step": step[idx],
        # the state the action was taken on (row i-1): traffic ahead in both lanes, the ego's place on the road
        "d_F0": t["d_F0"][idx - 1], "d_F1": t["d_F1"][idx - 1], "pos": t["ego_pos_m"][idx - 1],
        # the state the step reached (row i), on which its reward is computed
        "d_F0_after": t["d_F0"][idx], "d_R0_after": t["d_R0"][idx],
        "lc_commanded": t["lane_change_commanded"][idx] > 0.5, "lc_executed": t["lane_change_executed"][idx] > 0.5,
    }
    for c in TERM_COLS:
        v[c] = t[c][idx]
    if "policy_accel_mps2" in t:
        v["policy_a"] = t["policy_accel_mps2"][idx]
    return v


def episode_sums(v, values, eps):
    """The sum of one per-step array over each episode of eps, in eps' order."""
    return np.array([values[v["episode"] == e].sum() for e in eps])


def split_rows(v, mask_by_label):
    """(label, share of steps %, mean jerk there m/s^3, contribution m/s^3, share of jerk %) per label."""
    n = len(v["abs_da"])
    total = v["abs_da"].sum()
    out = []
    for label, m in mask_by_label:
        k = int(m.sum())
        s = v["abs_da"][m].sum()
        out.append((label, 100.0 * k / n, (s / k / STEP_S) if k else float("nan"), s / n / STEP_S,
                    100.0 * s / total if total > 0 else float("nan")))
    return out


def table(title, rows):
    lines = [f"**{title}**", "", "| part | steps % | mean jerk there (m/s^3) | contribution (m/s^3) | share of jerk % |",
             "|---|---|---|---|---|"]
    for label, pct, mean, contrib, share in rows:
        lines.append(f"| {label} | {pct:.1f} | {mean:.3f} | {contrib:.3f} | {share:.1f} |")
    return "\n".join(lines) + "\n"


def breakdown(name, t):
    """Markdown breakdown of one trace."""
    v = per_step_view(t)
    n = len(v["da"])
    abs_da = v["abs_da"]
    jerk = abs_da.mean() / STEP_S
    eps = np.unique(v["episode"])
    out = [f"### {name}", "",
           f"{len(eps)} episodes, {n} steps, avg jerk {jerk:.3f} m/s^3 (mean |delta a| {abs_da.mean():.4f} m/s^2 per step)",
           ""]
    if "policy_a" in v:
        pa = v["policy_a"]
        same = np.r_[False, np.diff(v["idx"]) == 1]
        d = np.abs(np.diff(pa))[same[1:]]
        out.append(f"policy output before the filter: jerk {d.sum() / n / STEP_S:.3f} m/s^3; "
                   f"mean |executed - policy output| {np.mean(np.abs(v['a'] - pa)):.3f} m/s^2\n")
    out.append(table("decision phase (phase 0: the action of a decision step)",
                     split_rows(v, [("phase 0 (decision)", v["phase"] == 0),
                                    ("phase 0 without the episode's first step", (v["phase"] == 0) & (v["step"] > 1)),
                                    ("phases 1-9", v["phase"] != 0)] +
                                [(f"phase {p}", v["phase"] == p) for p in range(1, DECISION_PERIOD)])))
    out.append(table("lane change", split_rows(v, [("within 1 s of an executed lane change", v["near_lc"]),
                                                    ("cruising", ~v["near_lc"])])))
    out.append(table("leader", split_rows(v, [("leader within 25 m", v["leader_near"]),
                                               ("free road (d_F0 >= 25 m)", ~v["leader_near"])])))
    no_f0, no_f1 = v["d_F0"] >= MISSING_GAP_M, v["d_F1"] >= MISSING_GAP_M
    out.append(table("traffic ahead (the state the action was taken on; 200 m: none within the sensing range)",
                     split_rows(v, [(f"leader within {LEADER_FAR_M:g} m", v["d_F0"] < LEADER_FAR_M),
                                    (f"leader {LEADER_FAR_M:g}-200 m", (v["d_F0"] >= LEADER_FAR_M) & ~no_f0),
                                    ("no leader, a vehicle ahead on the other lane", no_f0 & ~no_f1),
                                    ("nothing ahead on either lane", no_f0 & no_f1)])))
    end_zone = v["pos"] >= ROAD_END_M - SENSING_M
    out.append(table(f"place on the road (vehicles ahead leave the network at {ROAD_END_M:g} m, inside the sensing range from {ROAD_END_M - SENSING_M:g} m)",
                     split_rows(v, [(f"ego before {ROAD_END_M - SENSING_M:g} m", ~end_zone),
                                    (f"ego at {ROAD_END_M - SENSING_M:g} m or later", end_zone)])))
    out.append(table("inputs", split_rows(v, [(f"an input jumped (gap > {GAP_JUMP_M:g} m or neighbour speed > {SPEED_JUMP_MPS:g} m/s; or first step)", v["jump"]),
                                               ("smooth inputs", ~v["jump"])])))
    st = v["step"]
    out.append(table("time in the episode (the ego starts at 8.33 m/s; a_0 = 0 before the first step)",
                     split_rows(v, [("first step", st == 1), ("rest of the first second", (st >= 2) & (st <= 10)),
                                    ("1-10 s", (st > 10) & (st <= 100)), ("after 10 s", st > 100),
                                    ("after 10 s, smooth inputs, no lane change within 1 s",
                                     (st > 100) & ~v["jump"] & ~v["near_lc"])])))
    start = st <= START_STEPS
    peaks = np.array([v["a"][(v["episode"] == e) & start].max(initial=0.0) for e in eps])  # >= 0: a_0 = 0
    out.append(f"the speed-up: the executed acceleration's peak in the first {START_STEPS * STEP_S:g} s has a median of "
               f"{np.median(peaks):.2f} m/s^2 (max {peaks.max():.2f}); rising from a_0 = 0 to a peak p and coming back "
               f"moves a by at least 2 p, {2 * peaks.sum() / n / STEP_S:.3f} m/s^3 of the avg jerk, against the "
               f"{abs_da[start].sum() / n / STEP_S:.3f} the first {START_STEPS * STEP_S:g} s carry\n")
    out.append(table("acceleration regime (executed a of the step)",
                     split_rows(v, [("a > 0.5", v["a"] > 0.5), ("-0.5 <= a <= 0.5", np.abs(v["a"]) <= 0.5),
                                    ("a < -0.5", v["a"] < -0.5)])))
    bins = [0, 0.01, 0.1, 0.5, 1.0, 3.0, np.inf]
    out.append(table("size of the step change |delta a| (m/s^2)",
                     split_rows(v, [(f"[{lo:g}, {hi:g})", (abs_da >= lo) & (abs_da < hi))
                                    for lo, hi in zip(bins[:-1], bins[1:])])))
    pd = v["prev_da"]
    ok = ~np.isnan(pd)
    flip = ok & (v["da"] * pd < 0) & (abs_da > FLIP_EPS) & (np.abs(pd) > FLIP_EPS)
    moving = ok & (abs_da > FLIP_EPS)
    cyc = np.zeros(n, dtype=bool)
    cyc[ok] = (abs_da[ok] > 1.0) & (np.abs(v["da"][ok] + pd[ok]) < 0.25 * abs_da[ok])  # a_t ~ a_{t-2}
    a = v["a"]
    sat_lo, sat_hi = a <= A_LOW + 0.01, a >= A_HIGH - 0.01
    near = (a <= A_LOW + 0.05 * (A_HIGH - A_LOW)) | (a >= A_HIGH - 0.05 * (A_HIGH - A_LOW))
    clipped = np.abs(a - np.clip(v["cmd"], A_LOW, A_HIGH)) > 1e-6
    tot = abs_da.sum() or float("nan")  # a trace without jerk: its shares are undefined (nan), not a warning
    q = np.quantile(a, [0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99])
    out.append("**how the acceleration moves**\n")
    out.append(f"- steps with |delta a| > {FLIP_EPS:g}: {100 * moving.mean():.1f} %; sign flips of delta a (both moves > "
               f"{FLIP_EPS:g}): {100 * flip.mean():.1f} % of steps, carrying {100 * abs_da[flip].sum() / tot:.1f} % of the jerk")
    out.append(f"- two-step cycles (|delta a| > 1 and a_t within 25 % of it of a_(t-2)): {100 * cyc.mean():.2f} % of steps, "
               f"{100 * abs_da[cyc].sum() / tot:.1f} % of the jerk")
    out.append(f"- at the bounds: {100 * sat_lo.mean():.2f} % of steps at -9.8, {100 * sat_hi.mean():.2f} % at 5.0; "
               f"within 5 % of the range of a bound: {100 * near.mean():.2f} %")
    empty = no_f0 & no_f1
    hard = v["cmd"] < HARD_BRAKE_MPS2
    hard_eps = np.unique(v["episode"][hard & empty])
    out.append(f"- hard braking (command < {HARD_BRAKE_MPS2:g} m/s^2): {100 * hard.mean():.2f} % of steps; with nothing ahead on "
               f"either lane: {100 * (hard & empty).mean():.2f} % of steps ({100 * (hard & empty).sum() / max(1, empty.sum()):.1f} % "
               f"of such steps), in {len(hard_eps)} of {len(eps)} episodes")
    out.append(f"- executed != command (speed at 0, a driver that ignores it, or an actuator lag: then every step): {100 * clipped.mean():.1f} % of steps")
    out.append("- acceleration quantiles 1/5/25/50/75/95/99 %: " + " / ".join(f"{x:.2f}" for x in q) +
               f" m/s^2; mean |a| {np.abs(a).mean():.3f}, mean a {a.mean():.3f}")
    ep_jerk = np.array([abs_da[v["episode"] == e].mean() / STEP_S for e in eps])
    ep_sum = episode_sums(v, abs_da, eps)
    top = np.sort(ep_sum)[::-1][:max(1, int(math.ceil(0.1 * len(eps))))]
    out.append(f"- per episode: median jerk {np.median(ep_jerk):.3f}, 90th percentile {np.quantile(ep_jerk, 0.9):.3f}, "
               f"max {ep_jerk.max():.3f} m/s^3 (episode {int(eps[np.argmax(ep_jerk)])}); the jerkiest 10 % of episodes "
               f"carry {100 * top.sum() / tot:.1f} % of the jerk\n")
    out.append("**reward terms per step (mean)**\n")
    out.append("| " + " | ".join(TERM_COLS) + " |")
    out.append("|" + "---|" * len(TERM_COLS))
    out.append("| " + " | ".join(f"{v[c].mean():.5f}" for c in TERM_COLS) + " |\n")
    out.append(reward_tails(v, eps))
    return "\n".join(out) + "\n", v, ep_jerk, eps


def reward_tails(v, eps):
    """Markdown lines on r_spd's band and on the episodes whose r_dis decides the average reward."""
    spd = v["v_ego"]
    lines = ["**where the reward goes**\n",
             f"- speed: mean {spd.mean():.2f} m/s; above {SPD_HIGH_MPS:g} m/s (r_spd negative) on {100 * (spd > SPD_HIGH_MPS).mean():.1f} % "
             f"of steps, below {SPD_LOW_MPS:g} m/s on {100 * (spd < SPD_LOW_MPS).mean():.1f} %"]
    r_dis = v["r_dis"]
    total = r_dis.sum()
    if total >= 0:
        lines.append(f"- r_dis: 0 on every step (no vehicle within {LEADER_NEAR_M:g} m ahead or behind)")
        return "\n".join(lines) + "\n"
    sums = episode_sums(v, r_dis, eps)
    is_bad = sums < R_DIS_EPISODE_BAD
    bad = eps[is_bad]
    order = np.argsort(sums)
    worst = " / ".join(f"{sums[i]:.0f} (episode {int(eps[i])})" for i in order[:3])
    lines.append(f"- r_dis: {r_dis.mean():.5f} per step; {len(bad)} of {len(eps)} episodes sum below {R_DIS_EPISODE_BAD:g} "
                 f"and carry {100 * sums[is_bad].sum() / total:.0f} % of it; "
                 f"the worst sums {worst}; the worst alone moves the average reward by {-sums[order[0]] / len(r_dis):.3f}")
    if len(bad):
        m = np.isin(v["episode"], bad) & (r_dis < 0)
        front = v["d_F0_after"][m] <= v["d_R0_after"][m]
        nearer = np.minimum(v["d_F0_after"][m], v["d_R0_after"][m])
        cmd, exe = v["lc_commanded"][m], v["lc_executed"][m]
        lines.append(f"- in those episodes' {int(m.sum())} r_dis steps: the leader is the nearer on {100 * front.mean():.0f} %, "
                     f"the follower on {100 * (1 - front.mean()):.0f} %; median gap to the nearer {np.median(nearer):.1f} m; lane changes commanded {int(cmd.sum())}, "
                     f"executed {int(exe.sum())}")
    return "\n".join(lines) + "\n"


def fnum(x, w=6, p=1):
    return "inf" if not np.isfinite(x) else f"{x:{w}.{p}f}"


def collisions(name, t):
    """Markdown account of every collided episode of one trace."""
    out = []
    col_rows = np.nonzero(t["collided"] > 0.5)[0]
    seen = set()
    for r in col_rows:
        e = t["episode"][r]
        if e in seen:
            continue
        seen.add(e)
        rows = np.nonzero(t["episode"] == e)[0]
        first = rows[0]
        lo = max(first, r - 20)
        lc = [i for i in rows if t["lane_change_executed"][i] > 0.5 and i <= r]
        last_lc = lc[-1] if lc else None
        since_lc = (r - last_lc) * STEP_S if last_lc is not None else float("inf")
        p = r - 1  # the state the last action was taken on
        closing_lead = t["v_ego"][p] - t["v_F0"][p]
        closing_foll = t["v_R0"][p] - t["v_ego"][p]
        ttc_lead = t["d_F0"][p] / closing_lead if closing_lead > 0 else float("inf")
        ttc_foll = t["d_R0"][p] / closing_foll if closing_foll > 0 else float("inf")
        who = ("ego into its leader" if ttc_lead < ttc_foll else "its follower into the ego")
        cost_2s = t["cost"][lo:r + 1].sum()
        out.append(f"#### {name}: episode {int(e)} (seed {int(t['seed'][r])}), collision at t = {t['sim_time_s'][r]:.1f} s, "
                   f"x = {t['ego_pos_m'][r]:.0f} m")
        out.append(f"- verdict: {who} (before the step: leader gap {t['d_F0'][p]:.2f} m closing at {closing_lead:.2f} m/s, "
                   f"follower gap {t['d_R0'][p]:.2f} m closing at {closing_foll:.2f} m/s); last lane change "
                   f"{'none' if last_lc is None else f'{since_lc:.1f} s before'}; cost steps in the last 2 s: {cost_2s:.0f}; "
                   f"lane changes in the episode: {len(lc)}")
        out.append("")
        out.append("| t (s) | lane | v_ego | cmd a | exec a | d_F0 | v_F0-v | d_R0 | v_R0-v | d_F1 | v_F1-v | d_R1 | v_R1-v "
                   "| cost | TTC lead | TTC foll | LC allowed | LC exec | r_dis |")
        out.append("|" + "---|" * 19)
        show = sorted(set(list(range(lo, r + 1, 5)) + list(range(max(lo, r - 2), r + 1))))
        for i in show:
            v = t["v_ego"][i]
            out.append("| " + " | ".join([
                f"{t['sim_time_s'][i]:.1f}", f"{int(t['ego_lane'][i])}", fnum(v), fnum(t['accel_commanded_mps2'][i], 5, 2),
                fnum(t['accel_executed_mps2'][i], 5, 2), fnum(t['d_F0'][i]), fnum(t['v_F0'][i] - v, 5, 1),
                fnum(t['d_R0'][i]), fnum(t['v_R0'][i] - v, 5, 1), fnum(t['d_F1'][i]), fnum(t['v_F1'][i] - v, 5, 1),
                fnum(t['d_R1'][i]), fnum(t['v_R1'][i] - v, 5, 1), f"{t['cost'][i]:.0f}", fnum(t['ttc_leader_s'][i], 5, 2),
                fnum(t['ttc_follower_s'][i], 5, 2), f"{int(t['lane_change_allowed'][i])}",
                f"{int(t['lane_change_executed'][i])}", fnum(t['r_dis'][i], 5, 1)]) + " |")
        out.append("")
    if not out:
        out.append(f"{name}: no collided episode among the traced ones\n")
    return "\n".join(out) + "\n"


def figure(path, results):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 1, figsize=(9, 11))
    for name, (v, ep_jerk, eps) in results.items():
        ph = [v["abs_da"][v["phase"] == p].mean() / STEP_S for p in range(DECISION_PERIOD)]
        axes[0].plot(range(DECISION_PERIOD), ph, marker="o", label=name)
        x = np.clip(v["abs_da"], 1e-4, None)
        axes[1].hist(x, bins=np.logspace(-4, 1.2, 60), histtype="step", label=name,
                     weights=x / x.sum())
    axes[0].set_xlabel("step of the decision phase (0 = decision step)")
    axes[0].set_ylabel("mean jerk (m/s^3)")
    axes[0].legend(fontsize=7)
    axes[1].set_xscale("log")
    axes[1].set_xlabel("|delta a| per step (m/s^2)")
    axes[1].set_ylabel("share of all jerk")
    axes[1].legend(fontsize=7)
    name, (v, ep_jerk, eps) = max(results.items(), key=lambda kv: kv[1][1].max())
    e = eps[np.argmax(ep_jerk)]
    m = v["episode"] == e
    axes[2].plot(np.arange(m.sum()) * STEP_S, v["a"][m], lw=0.8)
    axes[2].set_title(f"{name}: episode {int(e)} (jerk {ep_jerk.max():.2f} m/s^3)")
    axes[2].set_xlabel("time (s)")
    axes[2].set_ylabel("executed a (m/s^2)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("inputs", nargs="+", help="eval output folders (traces/*.csv) or trace CSV files")
    ap.add_argument("--collisions", action="store_true", help="describe every collided episode")
    ap.add_argument("--first", type=int, help="break down episodes 0..FIRST-1 alone (the collisions: all)")
    ap.add_argument("--out", help="markdown file (default: stdout)")
    ap.add_argument("--figure", help="PNG figure path")
    args = ap.parse_args(argv)
    if args.first is not None and args.first < 1:
        ap.error(f"--first must be at least 1, got {args.first}")
    files = []
    for x in args.inputs:
        if os.path.isdir(x):
            found = sorted(glob.glob(os.path.join(x, "traces", "*.csv"))) or sorted(glob.glob(os.path.join(x, "*.csv")))
            if not found:
                sys.exit(f"trace_breakdown: no traces/*.csv in {x}")
            files += found
        elif os.path.isfile(x):
            files.append(x)
        else:
            sys.exit(f"trace_breakdown: {x} is neither a folder nor a file")
    md, results = [], {}
    for f in files:
        name = os.path.splitext(os.path.basename(f))[0]
        try:
            t = read_trace(f)
        except (ValueError, StopIteration, KeyError) as e:
            sys.exit(f"trace_breakdown: cannot read {f}: {e}")
        if t is None:
            md.append(f"### {name}\n\nempty trace\n")
            continue
        missing = [c for c in ("episode", "step", "accel_executed_mps2", "d_F0", "collided") if c not in t]
        if missing:
            sys.exit(f"trace_breakdown: {f} is not an evaluation trace (no column {', '.join(missing)})")
        first = t
        if args.first is not None:
            keep = t["episode"] < args.first
            if not keep.any():
                sys.exit(f"trace_breakdown: {f} has no episode below --first {args.first}")
            first = {k: col[keep] for k, col in t.items()}
        text, v, ep_jerk, eps = breakdown(name, first)
        md.append(text)
        results[name] = (v, ep_jerk, eps)
        if args.collisions:
            md.append(collisions(name, t))
    text = "\n".join(md)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)
    else:
        print(text)
    if args.figure and results:
        figure(args.figure, results)


if __name__ == "__main__":
    main()

"""What policies answer on the recorded states where the ego closes on a leader: one row per policy.

Each input is a table that `agent probe --all-episodes --policy P --trace T --out PROBE_CSV` writes: policy P
replayed on every recorded state of trace T. The close-following states are those with the leader 5-25 m ahead
(d_F0) and the ego faster than it (v_ego > v_F0). Per policy, over all its tables' close-following states:

  states               how many (the same for every policy replayed on the same traces)
  median accel         the median of the actor's deterministic acceleration (accel_actor_mps2, before any shield)
  below -1 m/s^2       the share of those commands under -1 m/s^2 (braking)
  decision states      the states where a lane change may be chosen (steps_to_decision 0, lane_change_allowed 1)
  p_change >= 0.5      the share of the decision states where the actor gives a lane change at least 0.5

usage: /usr/bin/python3 -m plots.close_following LABEL=PROBE_CSV[,PROBE_CSV...] [LABEL=... ...]
Prints a markdown table; exits 2 on bad input, naming the file, line and column.
"""
import statistics
import sys

from plots.table_io import TableError, number, read_rows

GAP_MIN_M, GAP_MAX_M = 5.0, 25.0  # the leader's bumper gap that counts as close following, m
BRAKE_MPS2 = -1.0                 # a command under this is braking
COLUMNS = ("d_F0", "v_F0", "v_ego", "steps_to_decision", "lane_change_allowed", "accel_actor_mps2", "p_change")


def close_states(path):
    """[(accel_actor_mps2, p_change, is_decision_state)] of the close-following rows of one probe table."""
    found = []
    for line, row in read_rows(path, COLUMNS, " (an `agent probe --all-episodes` table?)"):
        v = {c: number(path, line, c, row[c]) for c in COLUMNS}
        if GAP_MIN_M <= v["d_F0"] <= GAP_MAX_M and v["v_ego"] > v["v_F0"]:
            decision = v["steps_to_decision"] == 0 and v["lane_change_allowed"] == 1
            found.append((v["accel_actor_mps2"], v["p_change"], decision))
    return found


def summary_row(label, states):
    """The table cells of one policy."""
    if not states:
        return [label, "0", "", "", "0", ""]
    accels = [a for a, _, _ in states]
    decisions = [p for _, p, d in states if d]
    braking = sum(a < BRAKE_MPS2 for a in accels) / len(accels)
    changing = f"{100 * sum(p >= 0.5 for p in decisions) / len(decisions):.0f} %" if decisions else ""
    return [label, str(len(states)), f"{statistics.median(accels):+.2f}", f"{100 * braking:.0f} %",
            str(len(decisions)), changing]


def main(argv):
    if not argv or any("=" not in a for a in argv):
        print(__doc__.split("\n\n")[-1].strip(), file=sys.stderr)
        return 2
    header = ["policy", "close-following states", "median accel (m/s^2)", "below -1 m/s^2", "decision states",
              "p_change >= 0.5"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    try:
        for item in argv:
            label, _, paths = item.partition("=")
            states = [s for path in paths.split(",") if path for s in close_states(path)]
            lines.append("| " + " | ".join(summary_row(label, states)) + " |")
    except TableError as e:
        print(f"close_following: error: {e}", file=sys.stderr)
        return 2
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

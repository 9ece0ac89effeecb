"""Summarises a soak run (bench/soak/run.sh): memory and descriptors per process at the start and the end,
and the training rate over the run. Usage: summarise.py OUT_DIR (standard library only)."""
import csv
import os
import re
import sys

out = sys.argv[1]
samples = list(csv.DictReader(open(os.path.join(out, "samples.csv"))))
progress = list(csv.DictReader(open(os.path.join(out, "run", "progress.csv"))))
config = open(os.path.join(out, "run", "config.toml")).read()
log = open(os.path.join(out, "run", "train.log")).read().splitlines()
checkpoint_line = re.compile(r"checkpoint at env step (\d+): .*serialised ([0-9.]+) MB")
learning_starts = int([l for l in config.splitlines() if l.startswith("learning_starts")][0].split("=")[1])
total = int(progress[-1]["global_step"])

# Training rate per tenth of the run (after learning starts), from progress.csv's wall clock.
rows = [(int(r["global_step"]), float(r["wall_time_s"])) for r in progress if int(r["global_step"]) > learning_starts]
tenth = max(1, len(rows) // 10)
def sps(chunk):
    (s0, t0), (s1, t1) = chunk[0], chunk[-1]
    return (s1 - s0) / (t1 - t0) if t1 > t0 else float("nan")
rates = [sps(rows[i:i + tenth + 1]) for i in range(0, len(rows) - 1, tenth)]
print("training rate per tenth of the run (steps/s):", " ".join(f"{r:.0f}" for r in rates))

# Per process: the first and last sample (restarted processes would show as new pids).
by_proc = {}
for s in samples:
    by_proc.setdefault(s["process"], []).append(s)
fields = {}
print(f"{'process':8} {'pids':>5} {'RSS start MB':>13} {'RSS end MB':>11} {'ratio':>6} {'fds start':>10} {'fds end':>8}")
for name in sorted(by_proc):
    rs = [s for s in by_proc[name] if int(s["rss_kb"]) > 0]
    first, last = rs[min(1, len(rs) - 1)], rs[-1]  # skip the very first sample (still starting up)
    r0, r1 = int(first["rss_kb"]) / 1024, int(last["rss_kb"]) / 1024
    if name == "agent":
        # Take out what is meant to grow: the replay buffer's pages touched meanwhile (96 B per transition),
        # and the storage the checkpoint writer keeps to serialise the next checkpoint into (the largest
        # payload written by then, from train.log).
        grown = (int(last["buffer_transitions"]) - int(first["buffer_transitions"])) * 96 / 2**20
        kept = [float(m.group(2)) for m in map(checkpoint_line.search, log) if m and int(m.group(1)) <= int(last["global_step"])]
        kept_start = [float(m.group(2)) for m in map(checkpoint_line.search, log) if m and int(m.group(1)) <= int(first["global_step"])]
        storage = (max(kept) if kept else 0.0) * 1e6 / 2**20 - (max(kept_start) if kept_start else 0.0) * 1e6 / 2**20
        print(f"  agent RSS growth {r1 - r0:.1f} MB: replay buffer filling {grown:.1f} MB, checkpoint storage "
              f"{storage:.1f} MB, the rest {r1 - r0 - grown - storage:.1f} MB")
        r1 -= grown + storage
        name_shown = "agent*"
    else:
        name_shown = name
    pids = len({s["pid"] for s in rs})
    fields[name] = (r0, r1, int(first["fds"]), int(last["fds"]))
    print(f"{name_shown:8} {pids:5d} {r0:13.1f} {r1:11.1f} {r1 / r0:6.3f} {first['fds']:>10} {last['fds']:>8}")
print("(agent*: end RSS minus the replay buffer's growth and the checkpoint writer's storage)")
pause = [l for l in log if "longest training pause" in l]
minutes = float(progress[-1]["wall_time_s"]) / 60
bridge_rss = max(fields[p][1] / fields[p][0] for p in fields if p.startswith("bridge"))
sumo_rss = max(fields[p][1] / fields[p][0] for p in fields if p.startswith("sumo"))
fd_text = " ".join(f"{p}:{fields[p][2]}->{fields[p][3]}" for p in sorted(fields) if p.startswith("bridge"))
print(pause[-1].split("] ", 1)[1] if pause else "")
print(f"bench soak: steps={total} minutes={minutes:.1f} sps_first={rates[0]:.0f} sps_last={rates[-1]:.0f} "
      f"sps_ratio={rates[-1] / rates[0]:.3f} rss_ratio_agent={fields['agent'][1] / fields['agent'][0]:.3f} "
      f"rss_ratio_bridges={bridge_rss:.3f} rss_ratio_sumo={sumo_rss:.3f} fds={fd_text}")

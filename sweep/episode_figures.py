"""The paper's single-episode figures from a sweep's evaluation traces, one set per controller label:

  <label>_lane_change.png                  an episode with a lane change (the paper's figure 3): the lowest seed,
                                           at the training density 15 veh/km when it has one
  <label>_collision_after_lane_change.png  a collision within 5 s of a lane change (figure 5)
  <label>_collision_following.png          a collision with no lane change in the 5 s before it (figure 7)

Each is the first such episode over the label's seeds (ascending), then densities (15 veh/km first, then
ascending), then episodes. A run's traces (eval/traces/<label>_d<density>.csv) hold its first
eval.trace_episodes episodes and every episode that ended in a collision; eval/eval_episodes.csv says which
episodes collided, so only the traces that hold a collision are read for the collision figures. collect draws
them (draw_all) into its episodes/ folder.
"""
import csv
import os

from plots import plot_episode

TRAINING_DENSITY = "15"  # veh/km: searched first
FIGURES = [("lane_change", "a lane change"),
           ("collision_after_lane_change", "a collision after a lane change"),
           ("collision_following", "a collision while car following")]  # (plot_episode pick, what it shows)
WINDOW_S = 5.0  # a collision this soon after a lane change is one after a lane change, s


def density_order(densities):
    """The densities (text) in search order: the training density first, then ascending."""
    return sorted(densities, key=lambda d: (d != TRAINING_DENSITY, float(d)))


def collided_by_density(run):
    """{density text: set of collided episode numbers} from a run's eval/eval_episodes.csv ({} without it)."""
    path = os.path.join(run.path, "eval", "eval_episodes.csv")
    if not os.path.exists(path):
        return {}
    out = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            try:
                density = format(float(r["density"]), "g")
                if r["collided"].strip() == "1":
                    out.setdefault(density, set()).add(int(r["episode"]))
            except (KeyError, TypeError, ValueError) as e:
                raise ValueError(f"{path}: bad row {r}: {e}") from None
    return out


def traces_of(run):
    """{density text: trace path} of a run's evaluation."""
    folder = os.path.join(run.path, "eval", "traces")
    prefix = f"{run.label}_d"  # eval.sh named them by the run's label
    out = {}
    if os.path.isdir(folder):
        for name in os.listdir(folder):
            if name.startswith(prefix) and name.endswith(".csv"):
                try:
                    out[format(float(name[len(prefix):-4]), "g")] = os.path.join(folder, name)
                except ValueError:
                    continue
    return out


def find_episode(runs, pick):
    """(run, density, episode number, its steps) of the first episode of a kind over runs, or None."""
    for run in runs:
        traces = traces_of(run)
        collided = collided_by_density(run) if pick != "lane_change" else None
        for density in density_order(traces):
            if collided is not None and not collided.get(density):
                continue  # no collision at this density: its trace need not be read
            episodes = plot_episode.read_episodes(traces[density])
            ep = plot_episode.pick_episode(episodes, pick, WINDOW_S)
            if ep is not None:
                return run, density, ep, episodes[ep]
    return None


def figure_source(path):
    """The run id a figure was drawn from (the first word of its PNG "Source" text), "" for a figure drawn
    without one, None when there is no such file."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        return None
    pos = 8  # after the PNG signature: chunks of length (4 bytes), type (4), data, CRC (4)
    while pos + 8 <= len(data):
        length, kind = int.from_bytes(data[pos:pos + 4], "big"), data[pos + 4:pos + 8]
        if kind == b"tEXt":
            key, _, text = data[pos + 8:pos + 8 + length].partition(b"\0")
            if key == b"Source":
                return text.decode("latin-1").split(" ")[0]
        if kind == b"IDAT":
            break  # text chunks come before the image data here
        pos += 12 + length
    return ""


def no_traces(run_ids):
    """The note for runs whose traces are not here (a clone: traces are not committed)."""
    return f"no eval/traces in {', '.join(run_ids)} (launch_scripts/eval.sh writes them again)"


def no_episode_reason(label_runs, without):
    """Why no run of a controller has an episode of a kind: none in the traces that are here, and which runs
    have no traces to look in."""
    if not without:
        return "no such episode in its traces"
    missing = no_traces(without)
    traced = [r.run_id for r in label_runs if r.run_id not in without]
    return f"no such episode in the traces of {', '.join(traced)}, and {missing}" if traced else missing


def draw_all(runs, out_dir, controllers=None):
    """Draws every figure that the evaluated runs have an episode for; returns (written paths, kept paths, notes
    on the figures left out). A figure drawn from one of the controller's runs that has no traces here (a
    clone: traces are not committed) is kept as it is, since drawing it again could pick another episode;
    those are the kept paths (a figure without its source: kept when any of the runs has no traces).
    runs: sweep.runs.Run objects whose evaluation is done."""
    by_label = {}
    for run in runs:
        by_label.setdefault(run.controller, []).append(run)
    written, kept, notes = [], [], []
    for label in sorted(by_label):
        if controllers and label not in controllers:
            continue
        label_runs = sorted(by_label[label], key=lambda r: (r.seed is not None, r.seed or 0))
        without = [r.run_id for r in label_runs if not traces_of(r)]
        for pick, title in FIGURES:
            path = os.path.join(out_dir, f"{label}_{pick}.png")
            source = figure_source(path)
            if without and (source == "" or source in without):
                kept.append(path)
                notes.append(f"`{label}`: the figure of {title} is kept, not drawn again: "
                             f"{no_traces([source] if source else without)}")
                continue
            found = find_episode(label_runs, pick)
            if found is None:
                notes.append(f"`{label}`: no figure of {title}: {no_episode_reason(label_runs, without)}")
                continue
            run, density, ep, steps = found
            seed = "SUMO's driver" if run.seed is None else f"seed {run.seed}"
            env_seed = steps[0].get("seed", "")
            plot_episode.draw(steps, f"{label}, {seed}, {density} veh/km, evaluation episode {ep} "
                                     f"(env seed {env_seed}): {title}\n(dashed: lane change; cross: collision)", path,
                              source=f"{run.run_id} {density} veh/km episode {ep}")
            written.append(path)
    return written, kept, notes

#!/usr/bin/python3
"""Checks one PasacAgent::update() against PyTorch autograd.

Reads what agent_step_dump wrote (DUMP_DIR/manifest.json, DUMP_DIR/arrays.bin): the networks and Adam
states before the step, the sampled replay rows, the noise, and the agent's targets, losses, gradients and
networks after the step. Redoes the step with torch_pasac_step.PasacTorch in float64 from the raw replay
rows (its own state scaling, its own losses, autograd gradients, torch.optim.Adam, its own Polyak and PID
updates), and compares every quantity with the agent's float32 results. The Adam and Polyak steps are
redone from the agent's own gradients, so that each stage is compared on the same inputs.

usage: /usr/bin/python3 torch_step_check.py DUMP_DIR [--perturb ARRAY]
  --perturb ARRAY  self-test: moves one entry of the agent's ARRAY (e.g. grad.q1.layer2.weight) by
                   PERTURB_TOLERANCES tolerances and succeeds only if exactly that comparison fails.
Exit status: 0 all agree, 1 a mismatch, 2 unusable input, 77 PyTorch is not importable (test skipped).

Tolerances (agent float32 against float64; "scale" is the largest |reference| of the compared array):
  arrays (targets, gradients of each weight and bias):  max |agent - ref| <= RTOL_ARRAY * scale + ATOL
  scalars (losses, means, lambda):                      |agent - ref| <= RTOL_SCALAR * max(size, 1), size the
                                                        larger of |ref| and the mean |per-sample term|
  parameters after the step: the step (after - before) is compared, max |error| <= RTOL_STEP * lr + the
  float32 rounding of the parameter (2^-23 |p|, one ulp)
"""
import argparse
import json
import os
import sys

RTOL_ARRAY = 1e-5     # measured worst 7e-7 of the scale with scaled states, 1.1e-6 with raw ones
ATOL = 1e-12
RTOL_SCALAR = 1e-5    # measured worst 7e-8 with scaled states, 2e-6 with raw ones (activations of hundreds)
RTOL_STEP = 1e-5      # of lr (Adam moves a parameter by about lr at most); measured: within the ulp term
PERTURB_TOLERANCES = 3.0
SKIP = 77

try:
    import numpy as np
    import torch
except ImportError as exc:
    print(f"torch_step_check: SKIP: PyTorch is not importable by {sys.executable} ({exc}); "
          "install Debian's python3-torch to run this check", file=sys.stderr)
    sys.exit(SKIP)

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
import torch_pasac_step as tps  # noqa: E402  (beside this script: the script's folder is first on the module path)

DTYPE = torch.float64


class Dump:
    """The manifest and arrays of one agent_step_dump run."""

    def __init__(self, folder):
        manifest_path = os.path.join(folder, "manifest.json")
        self.bin_path = os.path.join(folder, "arrays.bin")
        try:
            with open(manifest_path) as f:
                self.manifest = json.load(f)
        except OSError as exc:
            raise ValueError(f"cannot read {manifest_path}: {exc.strerror}") from None
        except json.JSONDecodeError as exc:
            raise ValueError(f"{manifest_path} is not valid JSON: {exc}") from None
        for key in ("config", "arrays", "before", "after", "state_low", "state_high"):
            if key not in self.manifest:
                raise ValueError(f"{manifest_path} has no '{key}'")
        try:
            self.size = os.path.getsize(self.bin_path)
        except OSError as exc:
            raise ValueError(f"cannot read {self.bin_path}: {exc.strerror}") from None

    def array(self, name):
        """The named array as stored (numpy)."""
        spec = self.manifest["arrays"].get(name)
        if spec is None:
            raise ValueError(f"{self.bin_path}: the manifest lists no array '{name}'")
        dtype = np.dtype(spec["dtype"]).newbyteorder("<")
        count = int(np.prod(spec["shape"], dtype=np.int64))
        if spec["offset"] + count * dtype.itemsize > self.size:
            raise ValueError(f"{self.bin_path} ends inside array '{name}' (file truncated?)")
        data = np.fromfile(self.bin_path, dtype=dtype, count=count, offset=spec["offset"])
        return data.reshape(spec["shape"])

    def tensor(self, name):
        """The named array as a float64 tensor."""
        return torch.from_numpy(self.array(name).astype(np.float64))


def load_flat(net, flat):
    """Sets an mlp's parameters from the agent's flat layout: per layer W (out x in, column-major), then b."""
    at = 0
    with torch.no_grad():
        for layer in tps.linear_layers(net):
            out_f, in_f = layer.weight.shape
            layer.weight.copy_(flat[at:at + out_f * in_f].reshape(in_f, out_f).t())
            at += out_f * in_f
            layer.bias.copy_(flat[at:at + out_f])
            at += out_f
    if at != flat.numel():
        raise ValueError(f"a network of {at} parameters got a vector of {flat.numel()}")


def split_flat(net, flat):
    """The agent's flat vector cut into (name, tensor shaped as the torch parameter) per weight and bias."""
    parts, at = [], 0
    for i, layer in enumerate(tps.linear_layers(net), 1):
        out_f, in_f = layer.weight.shape
        parts.append((f"layer{i}.weight", flat[at:at + out_f * in_f].reshape(in_f, out_f).t()))
        at += out_f * in_f
        parts.append((f"layer{i}.bias", flat[at:at + out_f]))
        at += out_f
    return parts


def torch_parts(net, what):
    """(name, tensor) per weight and bias of an mlp: the parameters or their .grad."""
    parts = []
    for i, layer in enumerate(tps.linear_layers(net), 1):
        for kind in ("weight", "bias"):
            p = getattr(layer, kind)
            parts.append((f"layer{i}.{kind}", (p.grad if what == "grad" else p).detach()))
    return parts


def use_agent_grads(net, flat):
    """Replaces an mlp's .grad by the agent's gradient (flat layout)."""
    for (_, g), p in zip(split_flat(net, flat), net.parameters()):
        p.grad = g.clone(memory_format=torch.contiguous_format)


def load_adam(opt, net, m_flat, v_flat, steps):
    """Gives a torch Adam the agent's moments and step count."""
    if steps == 0:
        return
    for (_, m), (_, v), p in zip(split_flat(net, m_flat), split_flat(net, v_flat), net.parameters()):
        opt.state[p] = {"step": torch.tensor(float(steps), dtype=DTYPE), "exp_avg": m.clone().contiguous(),
                        "exp_avg_sq": v.clone().contiguous()}


class Checker:
    """Collects comparisons and prints them."""

    def __init__(self, perturb):
        self.rows = []           # (name, error, bound, ok)
        self.perturb = perturb   # array name to move, or None
        self.perturbed = False   # the perturbation was applied

    def _move(self, name, agent, bound):
        if name != self.perturb:
            return agent
        agent = agent.clone(memory_format=torch.contiguous_format)
        agent.view(-1)[0] += PERTURB_TOLERANCES * bound
        self.perturbed = True
        return agent

    def array(self, name, agent, ref):
        """max |agent - ref| <= RTOL_ARRAY * max |ref| + ATOL."""
        if agent.shape != ref.shape:
            self.rows.append((name, float("inf"), 0.0, False))
            return
        bound = RTOL_ARRAY * float(ref.abs().max()) + ATOL
        agent = self._move(name, agent, bound)
        err = float((agent - ref).abs().max())
        self.rows.append((name, err, bound, err <= bound))

    def scalar(self, name, agent, ref, terms=None):
        """|agent - ref| <= RTOL_SCALAR * max(mean |terms|, |ref|, 1) for a mean over these per-sample terms."""
        size = float(terms.abs().mean()) if terms is not None else 0.0
        bound = RTOL_SCALAR * max(size, abs(ref), 1.0)
        agent = float(self._move(name, torch.tensor([float(agent)], dtype=DTYPE), bound)[0])
        err = abs(agent - ref)
        self.rows.append((name, err, bound, err <= bound))

    def step(self, name, before, agent_after, ref_after, lr):
        """The parameter step (after - before) to RTOL_STEP * lr plus the float32 rounding of the parameter."""
        bound_t = RTOL_STEP * lr + ref_after.abs() * 2.0 ** -23
        agent_after = self._move(name, agent_after, float(bound_t.reshape(-1)[0]))
        err_t = ((agent_after - before) - (ref_after - before)).abs()
        worst = int(torch.argmax(err_t / bound_t))
        err, bound = float(err_t.reshape(-1)[worst]), float(bound_t.reshape(-1)[worst])
        self.rows.append((name, err, bound, err <= bound))

    def report(self):
        """Prints the table; returns the names that failed."""
        print(f"{'quantity':44s} {'max |error|':>12s} {'tolerance':>12s}  ok")
        for name, err, bound, ok in self.rows:
            print(f"{name:44s} {err:12.3e} {bound:12.3e}  {'yes' if ok else 'NO'}")
        return [name for name, _, _, ok in self.rows if not ok]


def check(dump, checker):
    """Redoes the dumped step and records every comparison."""
    cfg = tps.StepConfig.from_manifest(dump.manifest["config"])
    before, after = dump.manifest["before"], dump.manifest["after"]
    torch.manual_seed(0)  # only the init of networks that are then overwritten draws from it
    model = tps.PasacTorch(cfg, DTYPE)
    names = ["q1", "q2", "qc"][:len(model.critics)]
    for net, name in zip(model.critics, names):
        load_flat(net, dump.tensor(f"before.{name}.params"))
    for net, name in zip(model.targets, names):
        load_flat(net, dump.tensor(f"before.{name}_target.params"))
    load_flat(model.actor, dump.tensor("before.actor.params"))
    steps = before["adam_steps"]
    load_adam(model.actor_opt, model.actor, dump.tensor("before.actor.adam_m"), dump.tensor("before.actor.adam_v"),
              steps["actor"])
    for opt, net, name in zip(model.critic_opts, model.critics, names):
        load_adam(opt, net, dump.tensor(f"before.{name}.adam_m"), dump.tensor(f"before.{name}.adam_v"), steps[name])
    model.pid.integral = before["pid"]["integral"]
    model.pid.previous_jc = before["pid"]["previous_jc"]
    model.pid.lam = before["pid"]["lambda"]
    start = {name: [p.detach().clone() for _, p in torch_parts(net, "param")]
             for name, net in zip(["actor"] + names + [n + "_target" for n in names],
                                  [model.actor] + model.critics + model.targets)}

    # The batch from the raw replay rows, scaled here.
    flags = torch.from_numpy(dump.array("replay.flags").astype(np.int64))
    low, high, scaled = dump.manifest["state_low"], dump.manifest["state_high"], cfg.normalize_observations
    b = tps.Batch(state=tps.scale_states(dump.tensor("replay.state"), low, high, scaled),
                  next_state=tps.scale_states(dump.tensor("replay.next_state"), low, high, scaled),
                  accel=dump.tensor("replay.accel"), lane_change=flags[:, 0], reward=dump.tensor("replay.reward"),
                  cost=dump.tensor("replay.cost"), terminated=flags[:, 1].to(DTYPE), allowed=flags[:, 2] == 1,
                  next_allowed=flags[:, 3] == 1)
    checker.array("batch.state (scaled)", dump.tensor("batch.state"), b.state)
    checker.array("batch.next_state (scaled)", dump.tensor("batch.next_state"), b.next_state)
    noise, next_noise = dump.tensor("noise.current"), dump.tensor("noise.next")

    # Critics: targets, losses, gradients; then Adam and Polyak from the agent's gradients, so that each
    # stage is checked on the same inputs (Adam's step amplifies float error where |g| is near eps).
    losses, y, y_c, qs = model.critic_grads(b, next_noise)
    stats = after["critic"]
    checker.array("target y", dump.tensor("agent.target"), y)
    checker.scalar("target_mean", stats["target_mean"], float(y.mean()), y)
    for name, loss, q in zip(names, losses, qs):
        loss_key = {"q1": "qf1_loss", "q2": "qf2_loss", "qc": "qc_loss"}[name]
        checker.scalar(loss_key, stats[loss_key], float(loss))
        checker.scalar(f"{name}_mean", stats[f"{name}_mean"], float(q.mean()), q.detach())
    if cfg.uses_cost:
        checker.array("cost target y_c", dump.tensor("agent.cost_target"), y_c)
    for net, name in zip(model.critics, names):
        for (part, agent_g), (_, ref_g) in zip(split_flat(net, dump.tensor(f"grad.{name}")), torch_parts(net, "grad")):
            checker.array(f"grad.{name}.{part}", agent_g, ref_g)
    for net, name in zip(model.critics, names):
        use_agent_grads(net, dump.tensor(f"grad.{name}"))
    model.step_critics()

    # Actor with the updated critics, then Adam (from the agent's gradient), then lambda.
    lam = model.lam()
    out = model.actor_grads(b, noise, lam)
    pol, r_terms, c_terms = out.pol, out.r_terms.detach(), out.c_terms.detach()
    stats = after["actor"]
    checker.scalar("actor_loss", stats["actor_loss"], float(out.loss), (r_terms.abs() + lam * c_terms.abs()) / (1 + lam))
    checker.scalar("loss_r", stats["loss_r"], float(out.loss_r), r_terms)
    if cfg.uses_cost:
        checker.scalar("loss_c", stats["loss_c"], float(out.loss_c), c_terms)
    checker.scalar("logp_c_mean", stats["logp_c_mean"], float(pol.logp_c.mean()), pol.logp_c.detach())
    checker.scalar("entropy_d_mean", stats["entropy_d_mean"], float(-(pol.p * pol.logp).sum(1).mean()))
    checker.scalar("std_mean", stats["std_mean"], float(pol.std.mean()))
    for (part, agent_g), (_, ref_g) in zip(split_flat(model.actor, dump.tensor("grad.actor")),
                                          torch_parts(model.actor, "grad")):
        checker.array(f"grad.actor.{part}", agent_g, ref_g)
    use_agent_grads(model.actor, dump.tensor("grad.actor"))
    model.actor_opt.step()
    if cfg.uses_cost and before["jc_window"]:
        model.pid.update(sum(before["jc_window"]) / len(before["jc_window"]))
        checker.scalar("lambda after the step", after["lambda"], model.pid.lam)
        checker.scalar("pid integral after the step", after["pid"]["integral"], model.pid.integral)

    # Every network after the step.
    lrs = {"actor": cfg.actor_lr}
    for name in names:
        lrs[name] = cfg.critic_lr
        lrs[name + "_target"] = cfg.critic_lr * cfg.tau  # a target moves by tau times its critic's step
    for name, net in zip(["actor"] + names + [n + "_target" for n in names],
                         [model.actor] + model.critics + model.targets):
        agent_parts = split_flat(net, dump.tensor(f"after.{name}.params"))
        for (part, agent_p), (_, ref_p), p0 in zip(agent_parts, torch_parts(net, "param"), start[name]):
            checker.step(f"after.{name}.{part}", p0, agent_p, ref_p, lrs[name])
    return cfg


def main():
    ap = argparse.ArgumentParser(description="Checks a PasacAgent::update() written by agent_step_dump "
                                             "against PyTorch autograd")
    ap.add_argument("dump_dir", help="folder with manifest.json and arrays.bin")
    ap.add_argument("--perturb", metavar="ARRAY", help="self-test: move one entry of this agent array "
                    "(a name of the report, e.g. grad.q1.layer2.weight) and expect exactly it to fail")
    a = ap.parse_args()
    checker = Checker(a.perturb)
    try:
        dump = Dump(a.dump_dir)
        cfg = check(dump, checker)
    except (ValueError, KeyError) as exc:
        print(f"torch_step_check: unusable dump in {a.dump_dir}: {exc}", file=sys.stderr)
        return 2
    failed = checker.report()
    m = dump.manifest
    print(f"torch {torch.__version__}, algorithm {m['config']['algorithm']}, batch {m['config']['batch_size']}, "
          f"actor {m['config']['actor_sizes']}, {m['warmup_updates']} warm-up updates, agent blas_core={m['blas_core']}, "
          f"{len(checker.rows)} comparisons")
    if a.perturb:
        if not checker.perturbed:
            print(f"torch_step_check: --perturb {a.perturb}: no comparison of that name", file=sys.stderr)
            return 2
        if failed == [a.perturb]:
            print(f"torch_step_check: self-test passed: moving one entry of {a.perturb} by "
                  f"{PERTURB_TOLERANCES:g} tolerances is caught, and nothing else fails")
            return 0
        print(f"torch_step_check: self-test FAILED: expected exactly [{a.perturb}] to fail, got {failed}")
        return 1
    if failed:
        print(f"torch_step_check: MISMATCH in {len(failed)} of {len(checker.rows)}: {', '.join(failed)}")
        return 1
    print(f"torch_step_check: all {len(checker.rows)} comparisons agree ({cfg.uses_cost and 'PASAC-PIDLag' or 'PASAC'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())

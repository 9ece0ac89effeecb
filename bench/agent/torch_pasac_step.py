#!/usr/bin/python3
"""The PASAC-PIDLag gradient step of agent/core (PasacAgent::update), written in PyTorch.

As a program it is the reference of the agent benchmark: the same step as agent_update_bench on the same
kind of replay buffer, timed, one line printed:
    torch_pasac_updates_per_s=X cpu_updates_per_s=Y updates=N batch=B hidden=H threads=T
usage: /usr/bin/python3 torch_pasac_step.py [--threads 1] [--updates 300] [--warmup 20] [--batch 256]
           [--hidden 256] [--transitions 20000] [--seed 1]
As a module it gives torch_step_check.py the same step on given weights, batch and noise (any dtype).

The step (agent/core/README.md, "What the learner computes"): sample a batch from the replay buffer and
scale its states to about [-1, 1]; critic targets from the target critics at (s', a' ~ pi(.|s')) with the
exact expectation over the lane change and the mask at s'; MSE of each critic (twin reward critics, cost
critic) and one Adam step each, then Polyak targets; the actor loss (L_r + lambda L_c) / (1 + lambda) with
the updated critics, whose weights get no gradient; one Adam step of the actor; lambda from the PID
Lagrangian. Networks Linear-ReLU-Linear-ReLU-Linear (256 x 256), PyTorch's default init, batch 256.
Needs Debian's python3-torch (it runs its products on the system's libopenblas).
"""
import argparse
import copy
import math
import sys
import time
from dataclasses import dataclass, field

import torch
import torch.nn.functional as F
from torch import nn

HALF_LOG_2PI = 0.5 * math.log(2.0 * math.pi)
LOG_2 = math.log(2.0)
A_EGO_COLUMN = 9  # a_ego in the state (the input the actor may be kept from)
# The bridge's state bounds (PROTOCOL.md handshake): gaps and speeds of F1, R1, F0, R0, then v_ego, a_ego.
STATE_LOW = [0, 0, 0, 0, 0, 0, 0, 0, 0, -9.8]
STATE_HIGH = [16.67, 200, 16.67, 200, 16.67, 200, 16.67, 200, 16.67, 5.0]


@dataclass
class StepConfig:
    """The learner's settings (agent/core/pasac_config.hpp names; defaults are the agent's)."""
    uses_cost: bool = True                   # PASAC-PIDLag (cost critic and lambda); False: PASAC
    state_dim: int = 10                      # observation width
    gamma: float = 0.99                      # discount per env step
    alpha: float = 0.2                       # entropy temperature
    actor_lr: float = 1e-4                   # Adam step size of the actor
    critic_lr: float = 3e-4                  # Adam step size of every critic
    adam_beta1: float = 0.9                  # Adam first-moment decay
    adam_beta2: float = 0.999                # Adam second-moment decay
    adam_eps: float = 1e-8                   # Adam denominator offset
    tau: float = 0.005                       # Polyak factor
    hidden: list = field(default_factory=lambda: [256, 256])         # actor hidden widths
    critic_hidden: list = field(default_factory=lambda: [256, 256])  # critic hidden widths
    log_std_min: float = -20.0               # clamp of the log-std head
    log_std_max: float = 2.0                 # clamp of the log-std head
    accel_scale: float = 7.4                 # k in a_c = b + k tanh(u), m/s^2
    accel_bias: float = -2.4                 # b, m/s^2
    logprob_includes_scale: bool = True      # log pi_c includes -log k
    normalize_observations: bool = True      # states scaled to [-1, 1] from the bounds
    critic_action_scaled: bool = True        # critics see (a_c - b) / k instead of m/s^2
    actor_sees_accel: bool = True            # False: the actor's a_ego input is held at 0
    pid_kp: float = 2e-6                     # PID proportional gain
    pid_ki: float = 2e-7                     # PID integral gain
    pid_kd: float = 1e-7                     # PID derivative gain
    pid_cost_limit: float = 0.0              # d, cost units per episode
    pid_lambda_init: float = 0.001           # lambda before the first update
    pid_positional: bool = True              # positional form (else incremental)
    lane_change_forward_kl: bool = False     # the logits minimise the cross-entropy to softmax(v / alpha) instead

    @staticmethod
    def from_manifest(c):
        """Settings from the "config" object written by agent_step_dump."""
        return StepConfig(
            uses_cost=c["algorithm"] == "pasac_pidlag", state_dim=c["state_dim"], gamma=c["gamma"],
            alpha=c["alpha"], actor_lr=c["actor_lr"], critic_lr=c["critic_lr"], adam_beta1=c["adam_beta1"],
            adam_beta2=c["adam_beta2"], adam_eps=c["adam_eps"], tau=c["tau"],
            hidden=list(c["actor_sizes"][1:-1]), critic_hidden=list(c["critic_sizes"][1:-1]),
            log_std_min=c["log_std_min"], log_std_max=c["log_std_max"], accel_scale=c["accel_scale"],
            accel_bias=c["accel_bias"], logprob_includes_scale=c["logprob_includes_scale"],
            normalize_observations=c["normalize_observations"], critic_action_scaled=c["critic_action_scaled"],
            actor_sees_accel=c["actor_sees_accel"], pid_kp=c["pid"]["kp"], pid_ki=c["pid"]["ki"],
            pid_kd=c["pid"]["kd"], pid_cost_limit=c["pid"]["cost_limit"], pid_lambda_init=c["pid"]["lambda_init"],
            pid_positional=c["pid"]["form"] == "positional",
            lane_change_forward_kl=c.get("lane_change_head_loss", "reverse_kl") == "forward_kl")


def mlp(sizes, dtype):
    """Linear-ReLU-...-Linear with PyTorch's default nn.Linear init."""
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1], dtype=dtype))
        if i + 2 < len(sizes):
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


def linear_layers(net):
    """The nn.Linear layers of an mlp(), input first."""
    return [m for m in net if isinstance(m, nn.Linear)]


class Pid:
    """The PID Lagrange multiplier from the mean episode cost Jc (agent/core/pid_lagrangian.hpp)."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.lam = cfg.pid_lambda_init                                # lambda, >= 0
        self.integral = cfg.pid_lambda_init if cfg.pid_positional else 0.0  # I
        self.previous_jc = 0.0                                        # Jc of the previous update

    def update(self, jc):
        """One update from Jc; returns the new lambda."""
        c = self.cfg
        error, change = jc - c.pid_cost_limit, jc - self.previous_jc
        if c.pid_positional:
            self.integral = max(0.0, self.integral + c.pid_ki * error)
            self.lam = max(0.0, c.pid_kp * error + self.integral + c.pid_kd * max(0.0, change))
        else:
            self.integral += error
            self.lam = max(0.0, self.lam + c.pid_kp * error + c.pid_ki * self.integral + c.pid_kd * change)
        self.previous_jc = jc
        return self.lam


def scale_states(raw, low, high, enabled):
    """(x - (low + high) / 2) / ((high - low) / 2) per column; the identity when not enabled."""
    if not enabled:
        return raw
    low = torch.as_tensor(low, dtype=raw.dtype)
    high = torch.as_tensor(high, dtype=raw.dtype)
    return (raw - 0.5 * (low + high)) * (2.0 / (high - low))


@dataclass
class Batch:
    """A minibatch, one row per sample; states already scaled."""
    state: torch.Tensor        # s, (B, state_dim)
    next_state: torch.Tensor   # s', (B, state_dim)
    accel: torch.Tensor        # a_c taken, m/s^2, (B,)
    lane_change: torch.Tensor  # a_d taken, int64 in {0, 1}, (B,)
    reward: torch.Tensor       # r, (B,)
    cost: torch.Tensor         # c, (B,)
    terminated: torch.Tensor   # 1 where s' is terminal, (B,)
    allowed: torch.Tensor      # lane change allowed at s, bool, (B,)
    next_allowed: torch.Tensor  # lane change allowed at s', bool, (B,)


@dataclass
class PolicyOut:
    """The hybrid policy at a batch of states for given noise."""
    feature: torch.Tensor   # the critics' action input: tanh(u), or a_c in m/s^2, (B,)
    logp_c: torch.Tensor    # log pi_c(a_c|s), (B,)
    p: torch.Tensor         # lane-change probabilities (keep, change), (1, 0) where masked, (B, 2)
    logp: torch.Tensor      # their logs, 0 where masked, (B, 2)
    std: torch.Tensor       # sigma of u, (B,)


@dataclass
class ActorLoss:
    """The actor loss of a batch and its parts."""
    loss: torch.Tensor     # (L_r + lambda L_c) / (1 + lambda)
    grad_loss: torch.Tensor  # what the actor's gradient is taken of: loss, or with the forward-KL lane-change head
                             # the same with the logits' part replaced by the cross-entropy to the detached target
    loss_r: torch.Tensor   # L_r
    loss_c: torch.Tensor   # L_c (0 for PASAC)
    r_terms: torch.Tensor  # per-sample terms of L_r, (B,)
    c_terms: torch.Tensor  # per-sample terms of L_c, (B,)
    pol: PolicyOut         # the policy at s


class PasacTorch:
    """Networks, optimisers and the gradient step."""

    def __init__(self, cfg, dtype=torch.float32):
        self.cfg = cfg
        self.dtype = dtype
        critic_sizes = [cfg.state_dim + 1] + list(cfg.critic_hidden) + [2]
        self.actor = mlp([cfg.state_dim] + list(cfg.hidden) + [4], dtype)  # mean, log-std, 2 logits
        self.critics = [mlp(critic_sizes, dtype) for _ in range(3 if cfg.uses_cost else 2)]  # Q1, Q2, (Qc)
        self.targets = [copy.deepcopy(q) for q in self.critics]
        for t in self.targets:
            t.requires_grad_(False)
        betas = (cfg.adam_beta1, cfg.adam_beta2)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), cfg.actor_lr, betas, cfg.adam_eps)
        self.critic_opts = [torch.optim.Adam(q.parameters(), cfg.critic_lr, betas, cfg.adam_eps) for q in self.critics]
        self.pid = Pid(cfg)
        self.masked_p = torch.tensor([[1.0, 0.0]], dtype=dtype)  # the only action where a change is not allowed

    def lam(self):
        """Lambda the next actor step uses (0 for PASAC)."""
        return self.pid.lam if self.cfg.uses_cost else 0.0

    def policy(self, state, noise, allowed):
        """pi(.|s) with u = mu + sigma noise and the lane-change mask."""
        c = self.cfg
        x = state
        if not c.actor_sees_accel and state.shape[1] > A_EGO_COLUMN:
            x = state.clone()
            x[:, A_EGO_COLUMN] = 0.0
        out = self.actor(x)
        log_std = out[:, 1].clamp(c.log_std_min, c.log_std_max)
        std = log_std.exp()
        u = out[:, 0] + std * noise
        tanh_u = torch.tanh(u)
        # log N(u; mu, sigma) - log(1 - tanh^2 u), the latter as 2 (log 2 - u - softplus(-2u)).
        logp_c = -0.5 * noise * noise - log_std - HALF_LOG_2PI - 2.0 * (LOG_2 - u - F.softplus(-2.0 * u))
        if c.logprob_includes_scale:
            logp_c = logp_c - math.log(c.accel_scale)
        logp_free = F.log_softmax(out[:, 2:4], dim=1)
        free = allowed.unsqueeze(1)
        p = torch.where(free, logp_free.exp(), self.masked_p)
        logp = torch.where(free, logp_free, torch.zeros_like(logp_free))
        feature = tanh_u if c.critic_action_scaled else c.accel_bias + c.accel_scale * tanh_u
        return PolicyOut(feature, logp_c, p, logp, std)

    def critic_targets(self, b, next_noise):
        """y and y_c (None for PASAC), without gradient."""
        c = self.cfg
        with torch.no_grad():
            pn = self.policy(b.next_state, next_noise, b.next_allowed)
            x = torch.cat([b.next_state, pn.feature.unsqueeze(1)], 1)
            q_min = torch.min(self.targets[0](x), self.targets[1](x))
            v = (pn.p * (q_min - c.alpha * pn.logp)).sum(1) - c.alpha * pn.logp_c
            not_done = 1.0 - b.terminated
            y = b.reward + c.gamma * not_done * v
            y_c = b.cost + c.gamma * not_done * (pn.p * self.targets[2](x)).sum(1) if c.uses_cost else None
        return y, y_c

    def critic_losses(self, b, next_noise):
        """MSE of each critic at (s, a_c taken)[a_d] against its target; also returns the targets and Q."""
        c = self.cfg
        y, y_c = self.critic_targets(b, next_noise)
        feature = (b.accel - c.accel_bias) / c.accel_scale if c.critic_action_scaled else b.accel
        x = torch.cat([b.state, feature.unsqueeze(1)], 1)
        taken = b.lane_change.unsqueeze(1)
        qs = [q(x).gather(1, taken).squeeze(1) for q in self.critics]
        goals = [y, y, y_c][:len(self.critics)]
        losses = [((q - goal) ** 2).mean() for q, goal in zip(qs, goals)]
        return losses, y, y_c, qs

    def critic_grads(self, b, next_noise):
        """Critic losses, their gradients left in .grad."""
        losses, y, y_c, qs = self.critic_losses(b, next_noise)
        for opt in self.critic_opts:
            opt.zero_grad(set_to_none=True)
        sum(losses).backward()  # the critics share no parameter: each gets its own loss's gradient
        return losses, y, y_c, qs

    def critic_step(self, b, next_noise):
        """Critic gradients (left in .grad), one Adam step per critic, then the Polyak targets."""
        out = self.critic_grads(b, next_noise)
        self.step_critics()
        return out

    def step_critics(self):
        """One Adam step per critic from its .grad, then the Polyak targets."""
        for opt in self.critic_opts:
            opt.step()
        keep, tau = 1.0 - self.cfg.tau, self.cfg.tau
        with torch.no_grad():
            for target, online in zip(self.targets, self.critics):
                for wt, w in zip(target.parameters(), online.parameters()):
                    wt.mul_(keep).add_(w, alpha=tau)

    def actor_loss(self, b, noise, lam):
        """(L_r + lambda L_c) / (1 + lambda) with the current critics (lambda = 0 for PASAC), and its parts."""
        c = self.cfg
        pol = self.policy(b.state, noise, b.allowed)
        x = torch.cat([b.state, pol.feature.unsqueeze(1)], 1)
        q_min = torch.min(self.critics[0](x), self.critics[1](x))
        r_terms = (pol.p * (c.alpha * pol.logp - q_min)).sum(1) + c.alpha * pol.logp_c
        c_terms = (pol.p * self.critics[2](x)).sum(1) if c.uses_cost else torch.zeros_like(r_terms)
        loss_r, loss_c = r_terms.mean(), c_terms.mean()
        loss = (loss_r + lam * loss_c) / (1.0 + lam)
        grad_loss = loss
        if c.lane_change_forward_kl:
            # v_d = min Q_d - lambda Qc_d; the continuous head sees sum_d p_d (-v_d) with p held fixed, the logits
            # alpha sum_d -q_d log p_d with q = softmax(v / alpha) held fixed (masked rows: log p is constant 0).
            v = q_min - lam * self.critics[2](x) if c.uses_cost else q_min
            q = torch.softmax(v.detach() / c.alpha, dim=1)
            terms = (pol.p.detach() * -v).sum(1) + c.alpha * pol.logp_c - c.alpha * (q * pol.logp).sum(1)
            grad_loss = terms.mean() / (1.0 + lam)
        return ActorLoss(loss, grad_loss, loss_r, loss_c, r_terms, c_terms, pol)

    def actor_grads(self, b, noise, lam):
        """Actor loss, its gradient left in .grad (none is formed for the critics' weights)."""
        out = self.actor_loss(b, noise, lam)
        params = list(self.actor.parameters())
        grads = torch.autograd.grad(out.grad_loss, params)
        for p, g in zip(params, grads):
            p.grad = g
        return out

    def actor_step(self, b, noise, lam):
        """Actor gradient (left in .grad), then one Adam step."""
        out = self.actor_grads(b, noise, lam)
        self.actor_opt.step()
        return out

    def update(self, b, next_noise, noise, jc):
        """One gradient step: critics, actor, then lambda from Jc (skipped when jc is None)."""
        critic = self.critic_step(b, next_noise)
        actor = self.actor_step(b, noise, self.lam())
        if self.cfg.uses_cost and jc is not None:
            self.pid.update(jc)
        return critic, actor


class ReplayTensors:
    """A replay buffer of raw transitions filled like agent_update_bench's: states U(0, 16), a_c U(-9.8, 5),
    a decision step (lane change allowed, a_d random) every 10th, reward U(-1, 1), cost 1 with p = 0.1."""

    def __init__(self, n, state_dim, dtype):
        idx = torch.arange(n)
        decision = idx % 10 == 0
        self.state = torch.rand(n, state_dim, dtype=dtype) * 16.0
        self.next_state = torch.rand(n, state_dim, dtype=dtype) * 16.0
        self.accel = torch.rand(n, dtype=dtype) * 14.8 - 9.8
        self.lane_change = torch.where(decision, torch.randint(0, 2, (n,)), torch.zeros(n, dtype=torch.int64))
        self.reward = torch.rand(n, dtype=dtype) * 2.0 - 1.0
        self.cost = (torch.rand(n) < 0.1).to(dtype)
        self.terminated = torch.zeros(n, dtype=dtype)
        self.allowed = decision
        self.next_allowed = idx % 10 == 9
        self.size = n

    def sample(self, batch, cfg):
        """Uniform indices with replacement; states scaled as the agent's gather does."""
        i = torch.randint(0, self.size, (batch,))
        s = scale_states(self.state.index_select(0, i), STATE_LOW, STATE_HIGH, cfg.normalize_observations)
        s2 = scale_states(self.next_state.index_select(0, i), STATE_LOW, STATE_HIGH, cfg.normalize_observations)
        return Batch(s, s2, self.accel[i], self.lane_change[i], self.reward[i], self.cost[i], self.terminated[i],
                     self.allowed[i], self.next_allowed[i])


def main():
    ap = argparse.ArgumentParser(description="PASAC-PIDLag gradient steps/s in PyTorch (reference of bench/agent)")
    ap.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    ap.add_argument("--updates", type=int, default=300, help="timed updates")
    ap.add_argument("--warmup", type=int, default=20, help="untimed updates first")
    ap.add_argument("--batch", type=int, default=256, help="transitions per update")
    ap.add_argument("--hidden", type=int, default=256, help="width of both hidden layers")
    ap.add_argument("--transitions", type=int, default=20000, help="replay buffer size")
    ap.add_argument("--seed", type=int, default=1, help="torch seed")
    a = ap.parse_args()
    for name in ("threads", "updates", "batch", "hidden", "transitions"):
        if getattr(a, name) < 1:
            ap.error(f"--{name} must be >= 1")
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads)
    cfg = StepConfig(hidden=[a.hidden, a.hidden], critic_hidden=[a.hidden, a.hidden])
    model = PasacTorch(cfg)
    replay = ReplayTensors(a.transitions, cfg.state_dim, torch.float32)
    jc = 2.0  # ten finished episodes of cost 2, as agent_update_bench records

    def one_update():
        b = replay.sample(a.batch, cfg)
        next_noise = torch.randn(a.batch)
        noise = torch.randn(a.batch)
        critic, _ = model.update(b, next_noise, noise, jc)
        return critic[0][0]

    for _ in range(a.warmup):
        one_update()
    cpu0, t0 = time.process_time(), time.perf_counter()
    sink = 0.0
    for _ in range(a.updates):
        sink += float(one_update())
    seconds, cpu = time.perf_counter() - t0, time.process_time() - cpu0
    print(f"torch_pasac_updates_per_s={a.updates / seconds:.1f} cpu_updates_per_s={a.updates / cpu:.1f} "
          f"updates={a.updates} batch={a.batch} hidden={a.hidden} threads={a.threads} loss_sum={sink:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

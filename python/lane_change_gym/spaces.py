"""Action and observation spaces: gymnasium.spaces when gymnasium is importable, else minimal equivalents.

The minimal classes follow gymnasium's constructors and methods used by learners: sample(), contains()
(and `in`), shape, dtype, seed(), np_random; Box also has low, high and is_bounded().
"""
import numpy as np

try:
    import gymnasium.spaces as _gym_spaces
except ImportError:  # gymnasium is optional
    _gym_spaces = None

HAVE_GYMNASIUM = _gym_spaces is not None  # True when the classes below are gymnasium's own


class Space:
    """Base of the minimal spaces: shape, dtype and a seedable numpy Generator."""

    def __init__(self, shape, dtype, seed=None):
        self.shape = None if shape is None else tuple(shape)  # shape of one element (tuple of int)
        self.dtype = None if dtype is None else np.dtype(dtype)  # numpy dtype of one element
        self._np_random = None  # the Generator sample() draws from, made on first use
        if seed is not None:
            self.seed(seed)

    @property
    def np_random(self):
        """The Generator behind sample(), seeded from OS entropy unless seed() was called."""
        if self._np_random is None:
            self.seed()
        return self._np_random

    def seed(self, seed=None):
        """Seeds sample(); returns the seeds used, as gymnasium does."""
        self._np_random = np.random.default_rng(seed)
        return [seed]

    def __contains__(self, x):
        return self.contains(x)


class MinimalBox(Space):
    """A box in R^n: low <= x <= high elementwise, of one dtype."""

    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        dtype = np.dtype(dtype)
        if shape is None:
            shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
        shape = tuple(int(n) for n in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=dtype), shape).copy()  # lower bounds, per element
        self.high = np.broadcast_to(np.asarray(high, dtype=dtype), shape).copy()  # upper bounds, per element
        if np.any(self.low > self.high):
            raise ValueError(f"Box: low {self.low} is above high {self.high}")
        super().__init__(shape, dtype, seed)

    def is_bounded(self, manner="both"):
        """True when every element is bounded below ('below'), above ('above') or both ('both')."""
        below = bool(np.all(np.isfinite(self.low)))
        above = bool(np.all(np.isfinite(self.high)))
        if manner == "both":
            return below and above
        if manner == "below":
            return below
        if manner == "above":
            return above
        raise ValueError(f"Box.is_bounded: manner must be 'both', 'below' or 'above', got {manner!r}")

    def sample(self):
        """A uniform sample where both bounds are finite, else shifted exponential or normal draws."""
        rng = self.np_random
        low = self.low.astype(np.float64)
        high = self.high.astype(np.float64)
        out = rng.normal(size=self.shape)
        lower_only = np.isfinite(low) & ~np.isfinite(high)
        upper_only = ~np.isfinite(low) & np.isfinite(high)
        both = np.isfinite(low) & np.isfinite(high)
        out[lower_only] = low[lower_only] + rng.exponential(size=int(lower_only.sum()))
        out[upper_only] = high[upper_only] - rng.exponential(size=int(upper_only.sum()))
        out[both] = rng.uniform(low[both], high[both])
        if self.dtype.kind in "iu":
            out = np.floor(out)
        return np.clip(out, low, high).astype(self.dtype)

    def contains(self, x):
        """True when x has this shape, a dtype castable to this one and lies within the bounds."""
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (TypeError, ValueError):
                return False
        if x.shape != self.shape or not np.can_cast(x.dtype, self.dtype):
            return False
        return bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

    def __eq__(self, other):
        return (isinstance(other, MinimalBox) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))


class MinimalDiscrete(Space):
    """The integers start, ..., start + n - 1."""

    def __init__(self, n, seed=None, start=0):
        if int(n) < 1:
            raise ValueError(f"Discrete: n must be >= 1, got {n}")
        self.n = np.int64(n)  # number of values
        self.start = np.int64(start)  # smallest value
        super().__init__((), np.int64, seed)

    def sample(self):
        """A uniformly drawn value (numpy int64)."""
        return np.int64(self.start + self.np_random.integers(self.n))

    def contains(self, x):
        """True for an integer (Python, numpy or a 0-d integer array) in range."""
        if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
            value = int(x)
        elif isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in "iu":
            value = int(x)
        else:
            return False
        return int(self.start) <= value < int(self.start + self.n)

    def __repr__(self):
        return f"Discrete({self.n})" if self.start == 0 else f"Discrete({self.n}, start={self.start})"

    def __eq__(self, other):
        return isinstance(other, MinimalDiscrete) and self.n == other.n and self.start == other.start


class MinimalMultiDiscrete(Space):
    """A vector of independent discrete values, element i in 0, ..., nvec[i] - 1."""

    def __init__(self, nvec, dtype=np.int64, seed=None):
        self.nvec = np.asarray(nvec, dtype=dtype)  # number of values per element
        if np.any(self.nvec < 1):
            raise ValueError(f"MultiDiscrete: every nvec entry must be >= 1, got {self.nvec}")
        super().__init__(self.nvec.shape, dtype, seed)

    def sample(self):
        """A uniformly drawn vector."""
        return self.np_random.integers(self.nvec).astype(self.dtype)

    def contains(self, x):
        """True for an integer array of this shape with every element in range."""
        x = np.asarray(x)
        if x.shape != self.shape or x.dtype.kind not in "iu":
            return False
        return bool(np.all(x >= 0) and np.all(x < self.nvec))

    def __repr__(self):
        return f"MultiDiscrete({self.nvec})"

    def __eq__(self, other):
        return isinstance(other, MinimalMultiDiscrete) and np.array_equal(self.nvec, other.nvec)


class MinimalDict(Space):
    """A dictionary of named subspaces; elements are dicts with exactly these keys."""

    def __init__(self, spaces, seed=None):
        self.spaces = dict(spaces)  # the subspaces by name, in the given order
        super().__init__(None, None)
        if seed is not None:
            self.seed(seed)

    def seed(self, seed=None):
        """Seeds every subspace from one generator; returns the seeds used."""
        super().seed(seed)
        seeds = [seed]
        for space in self.spaces.values():
            seeds += space.seed(int(self._np_random.integers(2**32)))
        return seeds

    @property
    def np_random(self):
        """The Generator that seeds the subspaces."""
        if self._np_random is None:
            self.seed()
        return self._np_random

    def sample(self):
        """A dict with one sample of every subspace."""
        if self._np_random is None:
            self.seed()
        return {key: space.sample() for key, space in self.spaces.items()}

    def contains(self, x):
        """True for a dict with exactly these keys whose values lie in their subspaces."""
        return (isinstance(x, dict) and set(x) == set(self.spaces)
                and all(self.spaces[k].contains(v) for k, v in x.items()))

    def __getitem__(self, key):
        return self.spaces[key]

    def keys(self):
        """The subspaces' names."""
        return self.spaces.keys()

    def items(self):
        """(name, subspace) pairs."""
        return self.spaces.items()

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k!r}: {v}" for k, v in self.spaces.items()) + ")"

    def __eq__(self, other):
        return isinstance(other, MinimalDict) and self.spaces == other.spaces


Box = _gym_spaces.Box if HAVE_GYMNASIUM else MinimalBox  # the Box class in use
Discrete = _gym_spaces.Discrete if HAVE_GYMNASIUM else MinimalDiscrete  # the Discrete class in use
MultiDiscrete = _gym_spaces.MultiDiscrete if HAVE_GYMNASIUM else MinimalMultiDiscrete  # the MultiDiscrete in use
Dict = _gym_spaces.Dict if HAVE_GYMNASIUM else MinimalDict  # the Dict class in use


def batch_space(space, n):
    """The space of n stacked elements of space (Box -> Box with a leading n, Discrete -> MultiDiscrete)."""
    if isinstance(space, Box):
        return Box(np.stack([space.low] * n), np.stack([space.high] * n), dtype=space.dtype)
    if isinstance(space, Discrete):
        if int(space.start) != 0:
            raise ValueError("batch_space: Discrete spaces must start at 0")
        return MultiDiscrete(np.full(n, int(space.n)), dtype=space.dtype)
    if isinstance(space, Dict):
        return Dict({key: batch_space(sub, n) for key, sub in space.spaces.items()})
    raise TypeError(f"batch_space: cannot batch {space!r}")

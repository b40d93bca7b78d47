"""Box: gymnasium.spaces.Box when gymnasium is importable, otherwise a small stand-in with the
part of its interface the evade environments need (shape, low, high, dtype, sample, contains, seed).
"""

import numpy as np

try:  # pragma: no cover - depends on the machine
    from gymnasium.spaces import Box as _GymnasiumBox
except ImportError:  # Debian 12 packages no gymnasium
    _GymnasiumBox = None


class _Box:
    """A box in R^shape: low <= x <= high elementwise (bounds may be infinite)."""

    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        self.dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low)
        self.shape = tuple(int(d) for d in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        """Uniform in bounded dimensions, normal where unbounded on both sides, shifted
        exponential where bounded on one side (as gymnasium's Box)."""
        low, high = self.low.astype(np.float64), self.high.astype(np.float64)
        x = np.empty(self.shape, dtype=np.float64)
        lo_inf, hi_inf = np.isinf(low), np.isinf(high)
        both = lo_inf & hi_inf
        bounded = ~lo_inf & ~hi_inf
        lower_only = ~lo_inf & hi_inf
        upper_only = lo_inf & ~hi_inf
        x[both] = self._rng.normal(size=both.sum())
        x[bounded] = self._rng.uniform(low[bounded], high[bounded])
        x[lower_only] = low[lower_only] + self._rng.exponential(size=lower_only.sum())
        x[upper_only] = high[upper_only] - self._rng.exponential(size=upper_only.sum())
        return np.clip(x, low, high).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return bool(
            x.shape == self.shape
            and np.can_cast(x.dtype, self.dtype)
            and np.all(x >= self.low)
            and np.all(x <= self.high)
        )

    __contains__ = contains

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

    def __eq__(self, other):
        return (
            isinstance(other, _Box)
            and self.shape == other.shape
            and self.dtype == other.dtype
            and np.array_equal(self.low, other.low)
            and np.array_equal(self.high, other.high)
        )


Box = _GymnasiumBox if _GymnasiumBox is not None else _Box

"""Policy: a policy.safetensors run by the reference evaluator (docs/python.md, "Policy")."""

import os

from . import _evade


class Policy(_evade.Policy):
    """A trained policy model file, the network of `evade eval --controller policy:FILE`.

    act(obs) -> action in [-1, 1]: obs is (obs_dim,) or (N, obs_dim) float32 (float64 is rounded
    to float32 first); bit-identical to `policy:` and to the generated code.
    controller() -> a stateful controller whose step(q, target, obstacle_centre,
    obstacle_radius, obstacle_age=0, obstacle_new=1) returns qdot_cmd [rad/s] as the generated
    controller_step does; reset() starts a new episode.
    arithmetic: "strict" (default, the canonical arithmetic) or "fma", the bits of
    `evade-codegen --arithmetic fma` code (docs/arithmetic.md).
    metadata: the model file's metadata (layout, sizes, normalisation, config, commit, hash).
    """

    def __init__(self, path, arithmetic="strict"):
        super().__init__(os.fspath(path), arithmetic)

    def __repr__(self):
        return (f"evade.Policy({self.path!r}, arithmetic={self.arithmetic!r}, "
                f"obs_layout={self.obs_layout!r})")

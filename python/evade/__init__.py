"""evade from Python: the benchmark environment, the policies and the tools (docs/python.md).

    ReachEnv, VecEnv        the benchmark episode, gymnasium-style (numpy in, numpy out)
    Policy                  a policy.safetensors run by the reference evaluator
    evaluate                the `evade eval` protocol and report, for a controller or a callable
    fk, mjcf, codegen       kinematics, the MuJoCo scene, the code generator
    export_actor, load_actor  SB3/PyTorch actor tensors <-> policy.safetensors

Everything here is a thin layer over the C++ (evade._evade): C++ errors surface with their
message unchanged, std::invalid_argument as ValueError and the rest as RuntimeError.
"""

from . import _evade
from ._evade import benchmark_version, git_commit, max_steps, eval_seed_base, action_scale
from .spaces import Box
from .reach_env import ReachEnv
from .vec_env import VecEnv
from .policy import Policy
from .evaluation import evaluate
from .tools import fk, mjcf, codegen
from .actor_file import export_actor, load_actor

__all__ = [
    "ReachEnv", "VecEnv", "Policy", "evaluate", "fk", "mjcf", "codegen", "export_actor",
    "load_actor", "Box", "benchmark_version", "git_commit", "max_steps", "eval_seed_base",
    "action_scale",
]

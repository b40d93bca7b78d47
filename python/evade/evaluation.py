"""evaluate: the benchmark's evaluation protocol, the report of `evade eval --json`."""

from . import _evade
from .policy import Policy


def evaluate(controller, dataset="combined", seeds=10, episodes=100,
             seed_base=_evade.eval_seed_base, threads=2, *, obs_layout="rich", obstacle=True,
             noise=True, perception="ideal", faults=None, name=None):
    """Runs `seeds` x `episodes` episodes (episode k of seed s from episode_rng(s, k)) and returns
    the report as a dict, the content `evade eval --json` writes for the same arguments.

    controller: a spec string as `evade eval --controller` takes it ("scripted", "apf",
    "policy:FILE", "policy+apf:FILE,PARAMS", ...), an evade.Policy (run as "policy:PATH"; an
    fma one through its act()), or a
    Python callable called once per control step with the observation (obs_layout, float32) that
    returns the action (6 values in [-1, 1], policy units): qdot = action * pi, as the policy
    controller does. name: the report's "controller" for a callable (default "python:QUALNAME").
    faults: `evade eval --faults`'s syntax. Bad arguments raise ValueError with the C++ message.
    """
    args = (dataset, int(seeds), int(episodes), int(seed_base), int(threads), bool(obstacle),
            bool(noise), perception, faults or "")
    if isinstance(controller, Policy):
        if controller.arithmetic == "strict":
            controller = "policy:" + controller.path
        else:  # `policy:` runs the strict arithmetic: run this one's act() as a callable
            name = name or f"python:evade.Policy({controller.path}, {controller.arithmetic})"
            obs_layout = controller.obs_layout
            controller = controller.act
    if isinstance(controller, str):
        return _evade.evaluate_spec(controller, *args)
    if callable(controller):
        if name is None:
            name = "python:" + getattr(controller, "__qualname__", type(controller).__qualname__)
        return _evade.evaluate_callable(controller, name, obs_layout, *args)
    raise TypeError(
        f"controller: expected a spec string, an evade.Policy or a callable, got "
        f"{type(controller).__name__}")

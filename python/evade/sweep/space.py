"""The search-space file: what a study searches, how a trial's config is made, what it optimises.

    {
      "base_config": "configs/smoke.json",          # path (relative to the space file) or an object
      "overrides": {"total_steps": 4000},           # fixed for every trial
      "params": {                                   # config key -> distribution; "a.b" = nested key
        "lr": {"type": "float", "low": 1e-4, "high": 1e-3, "log": true},
        "batch_size": {"type": "int", "low": 32, "high": 256, "log": true},
        "hidden": {"type": "categorical", "choices": [[64, 64], [256, 256]]},
        "reward.delta": {"type": "float", "low": 1, "high": 3}
      },
      "seeds": {"repeat": 4, "first": 3},           # each configuration on seeds 3, 4, 5, 6
                                                    # or {"choices": [3, 4]}: the seed as a parameter
      "objectives": ["success"],                    # or ["success", "collision"] (multi-objective)
      "select": "best",                             # the trial's value: best or last snapshot
      "validation": {"dataset": "combined", "seeds": 2, "episodes": 100, "seed_base": 500000000},
      "trials": 20,                                 # the study's budget of finished trials
      "threshold": 95,                              # recorded: first snapshot with success >= it
      "stop_at_threshold": false,                   # true: stop the trainer once one reaches it
      "sampler": {"name": "tpe", "seed": 1, "startup_trials": 5},   # tpe | random | grid
      "pruner": {"name": "median", "startup_trials": 2, "warmup_steps": 0}   # median | none
    }

Only "base_config" is required. The study stores the resolved space (the base config inlined),
and its SHA-256 (`space_hash`), so workers anywhere run the same trials and a worker given a
different space refuses. Validation seeds must lie in [500,000,000, 1,000,000,000): never a
training seed, never an evaluation seed.
"""

import copy
import hashlib
import json
import os

from .errors import SweepError
from .evade_cli import EVAL_SEED_BASE, VALIDATION_SEED_BASE, check_config

_TOP_KEYS = {"base_config", "overrides", "params", "seeds", "objectives", "select", "validation",
             "trials", "threshold", "stop_at_threshold", "sampler", "pruner", "comment"}
# time_to_threshold: the trainer's wall time (s) at the first snapshot whose validation success
# reaches "threshold"; a trial that never reaches it scores twice its whole training time.
_OBJECTIVES = {"success": "maximize", "collision": "minimize", "time_to_threshold": "minimize"}
_DEFAULT_VALIDATION = {"dataset": "combined", "seeds": 2, "episodes": 100,
                       "seed_base": VALIDATION_SEED_BASE}
# Set per trial by the worker, so a space may not choose them.
_RESERVED = {"name"}


def _fail(src, field, what):
    raise SweepError(f"{src}: '{field}': {what}")


def _is_int(v):
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _parse_param(src, name, d):
    f = f"params.{name}"
    if not isinstance(d, dict):
        _fail(src, f, 'must be an object like {"type": "float", "low": 0, "high": 1}')
    t = d.get("type")
    if t in ("float", "int"):
        allowed = {"type", "low", "high", "log", "step"}
        for k in ("low", "high"):
            if k not in d:
                _fail(src, f, f"{t} parameter needs '{k}'")
            ok = _is_int(d[k]) if t == "int" else _is_num(d[k])
            if not ok:
                _fail(src, f"{f}.{k}", f"must be {'an integer' if t == 'int' else 'a number'}, "
                      f"got {json.dumps(d[k])}")
        if not d["low"] < d["high"]:
            _fail(src, f, f"low {d['low']} must be below high {d['high']}")
        log = d.get("log", False)
        if not isinstance(log, bool):
            _fail(src, f"{f}.log", "must be true or false")
        if log and d["low"] <= 0:
            _fail(src, f, "log scale needs low > 0")
        if "step" in d and (log or not _is_num(d["step"]) or d["step"] <= 0):
            _fail(src, f"{f}.step", "must be a positive number, and not with log")
    elif t == "categorical":
        allowed = {"type", "choices"}
        c = d.get("choices")
        if not isinstance(c, list) or not c:
            _fail(src, f"{f}.choices", "must be a non-empty list")
    else:
        _fail(src, f"{f}.type", f"must be float, int or categorical, got {json.dumps(t)}")
    extra = set(d) - allowed
    if extra:
        _fail(src, f"{f}.{sorted(extra)[0]}", f"unknown key for a {t} parameter")
    return dict(d)


def _set_key(config, key, value, src):
    """config[a][b] = value for key "a.b"."""
    parts = key.split(".")
    node = config
    for p in parts[:-1]:
        if p not in node:
            node[p] = {}
        if not isinstance(node[p], dict):
            _fail(src, key, f"'{p}' is not an object in the config")
        node = node[p]
    node[parts[-1]] = value


def load_space(path):
    """The resolved space of the file at path (base config inlined); SweepError naming the file
    and field at fault. Checks the file's own rules; `check_against_trainer` checks the configs."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError as e:
        raise SweepError(f"--space '{path}': cannot read: {e.strerror}") from None
    try:
        raw = json.loads(text)
    except json.JSONDecodeError as e:
        raise SweepError(f"{path}: invalid JSON: {e}") from None
    return resolve_space(raw, path, os.path.dirname(os.path.abspath(path)))


def resolve_space(raw, src, base_dir):
    if not isinstance(raw, dict):
        raise SweepError(f"{src}: top level must be a JSON object")
    extra = set(raw) - _TOP_KEYS
    if extra:
        _fail(src, sorted(extra)[0], "unknown key (known: " + ", ".join(sorted(_TOP_KEYS)) + ")")
    if "base_config" not in raw:
        _fail(src, "base_config", "required: a config file path or a config object")
    base = raw["base_config"]
    base_source = None
    if isinstance(base, str):
        base_source = base if os.path.isabs(base) else os.path.join(base_dir, base)
        try:
            with open(base_source) as f:
                base = json.load(f)
        except OSError as e:
            _fail(src, "base_config", f"cannot read '{base_source}': {e.strerror}")
        except json.JSONDecodeError as e:
            _fail(src, "base_config", f"'{base_source}' is not valid JSON: {e}")
    if not isinstance(base, dict):
        _fail(src, "base_config", "must be a config object or a path to one")
    base.pop("comment", None)

    overrides = raw.get("overrides", {})
    if not isinstance(overrides, dict):
        _fail(src, "overrides", "must be an object of config keys")
    params = raw.get("params", {})
    if not isinstance(params, dict):
        _fail(src, "params", "must be an object: config key -> distribution")
    for key in list(params) + list(overrides):
        if key in _RESERVED:
            _fail(src, key, "is set by the worker for each trial")
    parsed = {name: _parse_param(src, name, d) for name, d in params.items()}

    seeds = raw.get("seeds")
    if seeds is None:
        seed_spec = {"mode": "fixed"}
    elif isinstance(seeds, dict) and set(seeds) <= {"repeat", "first"} and "repeat" in seeds:
        r = seeds["repeat"]
        if not _is_int(r) or r < 1 or r > 100:
            _fail(src, "seeds.repeat", f"must be an integer in [1, 100], got {json.dumps(r)}")
        first = seeds.get("first", overrides.get("seed", base.get("seed", 1)))
        if not _is_int(first) or first < 0 or first + r > VALIDATION_SEED_BASE:
            _fail(src, "seeds.first", f"must be an integer >= 0 with first + repeat <= "
                  f"{VALIDATION_SEED_BASE} (training seeds), got {json.dumps(first)}")
        seed_spec = {"mode": "repeat", "values": list(range(first, first + r))}
    elif isinstance(seeds, dict) and set(seeds) == {"choices"}:
        c = seeds["choices"]
        if not isinstance(c, list) or not c or not all(_is_int(s) and 0 <= s < VALIDATION_SEED_BASE
                                                        for s in c):
            _fail(src, "seeds.choices", f"must be a non-empty list of integers in "
                  f"[0, {VALIDATION_SEED_BASE}), got {json.dumps(c)}")
        seed_spec = {"mode": "choices", "values": list(c)}
    else:
        _fail(src, "seeds", 'must be {"repeat": N[, "first": S]} or {"choices": [S, ...]}')
    if seed_spec["mode"] != "fixed" and ("seed" in parsed or "seed" in overrides):
        _fail(src, "seed", "is given by 'seeds'; do not also set it in params or overrides")

    objectives = raw.get("objectives", ["success"])
    if (not isinstance(objectives, list) or not objectives or len(set(objectives)) != len(objectives)
            or any(o not in _OBJECTIVES for o in objectives)):
        _fail(src, "objectives", f"must be a list of distinct names from {sorted(_OBJECTIVES)}, "
              f"got {json.dumps(objectives)}")
    select = raw.get("select", "best")
    if select not in ("best", "last"):
        _fail(src, "select", f"must be best or last, got {json.dumps(select)}")

    validation = dict(_DEFAULT_VALIDATION)
    v = raw.get("validation", {})
    if not isinstance(v, dict):
        _fail(src, "validation", "must be an object")
    for k, val in v.items():
        if k not in validation:
            _fail(src, f"validation.{k}", "unknown key (known: " + ", ".join(validation) + ")")
        validation[k] = val
    if validation["dataset"] not in ("1d", "2d", "3d", "combined"):
        _fail(src, "validation.dataset", f"must be 1d, 2d, 3d or combined, got "
              f"{json.dumps(validation['dataset'])}")
    for k in ("seeds", "episodes"):
        if not _is_int(validation[k]) or validation[k] < 1:
            _fail(src, f"validation.{k}", f"must be a positive integer, got "
                  f"{json.dumps(validation[k])}")
    sb = validation["seed_base"]
    if not _is_int(sb) or sb < VALIDATION_SEED_BASE or sb + validation["seeds"] > EVAL_SEED_BASE:
        _fail(src, "validation.seed_base", f"validation seeds must lie in [{VALIDATION_SEED_BASE}, "
              f"{EVAL_SEED_BASE}): below are training seeds, from {EVAL_SEED_BASE} the held-out "
              f"evaluation seeds; got {json.dumps(sb)}")

    trials = raw.get("trials", 20)
    if not _is_int(trials) or trials < 1:
        _fail(src, "trials", f"must be a positive integer, got {json.dumps(trials)}")
    if seed_spec["mode"] == "repeat" and trials % len(seed_spec["values"]):
        _fail(src, "trials", f"{trials} is not a multiple of seeds.repeat "
              f"{len(seed_spec['values'])}")
    threshold = raw.get("threshold", 95)
    if not _is_num(threshold) or not 0 <= threshold <= 100:
        _fail(src, "threshold", f"must be a success rate in [0, 100] %, got {json.dumps(threshold)}")
    stop_at_threshold = raw.get("stop_at_threshold", False)
    if not isinstance(stop_at_threshold, bool):
        _fail(src, "stop_at_threshold", "must be true or false")

    sampler = {"name": "tpe", "seed": 1, "startup_trials": 10}
    s = raw.get("sampler", {})
    if not isinstance(s, dict) or set(s) - set(sampler):
        _fail(src, "sampler", 'must be an object with name (tpe|random|grid), seed, startup_trials')
    sampler.update(s)
    if sampler["name"] not in ("tpe", "random", "grid"):
        _fail(src, "sampler.name", f"must be tpe, random or grid, got {json.dumps(sampler['name'])}")
    if not _is_int(sampler["seed"]) or not _is_int(sampler["startup_trials"]):
        _fail(src, "sampler", "seed and startup_trials must be integers")
    if sampler["name"] == "grid" and any(p["type"] != "categorical" for p in parsed.values()):
        _fail(src, "sampler.name", "grid needs every parameter categorical")
    pruner = {"name": "median", "startup_trials": 2, "warmup_steps": 0}
    p = raw.get("pruner", {})
    if not isinstance(p, dict) or set(p) - set(pruner):
        _fail(src, "pruner", "must be an object with name (median|none), startup_trials, "
              "warmup_steps")
    pruner.update(p)
    if pruner["name"] not in ("median", "none"):
        _fail(src, "pruner.name", f"must be median or none, got {json.dumps(pruner['name'])}")
    if objectives != ["success"]:
        # Optuna cannot prune multi-objective trials, and the intermediate values are success
        # rates, which a pruner of a time objective would read the wrong way round.
        pruner["name"] = "none"

    return {"version": 1, "base": base, "overrides": overrides, "params": parsed,
            "seeds": seed_spec, "objectives": objectives, "select": select,
            "validation": validation, "trials": trials, "threshold": threshold,
            "stop_at_threshold": stop_at_threshold,
            "sampler": sampler, "pruner": pruner,
            # informative only, not hashed: where the base config came from
            "base_source": base_source}


def space_hash(space):
    """SHA-256 of everything that defines the trials (not where the base config came from)."""
    hashed = {k: v for k, v in space.items() if k != "base_source"}
    return hashlib.sha256(json.dumps(hashed, sort_keys=True, separators=(",", ":"))
                          .encode()).hexdigest()


def directions(space):
    return [_OBJECTIVES[o] for o in space["objectives"]]


def trial_config(space, params, seed, name, threads=None):
    """The config dict of one trial: base, then overrides, then the trial's params and seed."""
    config = copy.deepcopy(space["base"])
    for key, value in space["overrides"].items():
        _set_key(config, key, copy.deepcopy(value), "overrides")
    for key, value in params.items():
        if key != "seed" or space["seeds"]["mode"] == "fixed":
            _set_key(config, key, copy.deepcopy(value), "params")
    if seed is not None:
        config["seed"] = seed
    config["name"] = name
    if threads is not None:
        config["threads"] = threads
    return config


def _probe_values(p):
    if p["type"] == "categorical":
        return p["choices"]
    return [p["low"], p["high"]]


def check_against_trainer(space, src, evade, cwd=None):
    """Every parameter's extreme values (and every choice), each on top of base + overrides,
    must be a config `evade train` accepts; SweepError naming the field and the trainer's words."""
    seed0 = space["seeds"].get("values", [None])[0]
    _, err = check_config(evade, trial_config(space, {}, seed0, "check"), cwd)
    if err:
        raise SweepError(f"{src}: base_config + overrides: evade train refuses it: {err}")
    for name, p in space["params"].items():
        for value in _probe_values(p):
            _, err = check_config(evade, trial_config(space, {name: value}, seed0, "check"), cwd)
            if err:
                raise SweepError(f"{src}: 'params.{name}' = {json.dumps(value)}: evade train "
                                 f"refuses it: {err}")
    for seed in space["seeds"].get("values", [])[1:]:
        _, err = check_config(evade, trial_config(space, {}, seed, "check"), cwd)
        if err:
            raise SweepError(f"{src}: seed {seed}: evade train refuses it: {err}")


def suggest(trial, space):
    """The trial's parameter values, drawn by Optuna (or fixed, for a queued or retried trial)."""
    values = {}
    for name, p in space["params"].items():
        if p["type"] == "float":
            values[name] = trial.suggest_float(name, p["low"], p["high"], log=p.get("log", False),
                                               step=p.get("step"))
        elif p["type"] == "int":
            values[name] = trial.suggest_int(name, p["low"], p["high"], log=p.get("log", False),
                                             step=p.get("step", 1))
        else:
            # Optuna's categorical choices must be scalars: index lists like [64, 64] by JSON text.
            texts = [json.dumps(c) for c in p["choices"]]
            values[name] = json.loads(trial.suggest_categorical(name, texts))
    if space["seeds"]["mode"] == "choices":
        values["seed"] = trial.suggest_categorical("seed", space["seeds"]["values"])
    return values


def make_sampler(space, worker_index):
    """The space's sampler; each worker's seed is the space's seed + 1000 x its index, so two
    workers never draw the same random start-up points."""
    import optuna

    s = space["sampler"]
    seed = s["seed"] + 1000 * worker_index
    if s["name"] == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if s["name"] == "grid":
        grid = {n: [json.dumps(c) for c in p["choices"]] for n, p in space["params"].items()}
        if space["seeds"]["mode"] == "choices":
            grid["seed"] = space["seeds"]["values"]
        return optuna.samplers.GridSampler(grid, seed=seed)
    multi = len(space["objectives"]) > 1
    return optuna.samplers.TPESampler(seed=seed, n_startup_trials=s["startup_trials"],
                                      multivariate=not multi)


def make_pruner(space):
    import optuna

    p = space["pruner"]
    if p["name"] == "none":
        return optuna.pruners.NopPruner()
    return optuna.pruners.MedianPruner(n_startup_trials=p["startup_trials"],
                                       n_warmup_steps=p["warmup_steps"])

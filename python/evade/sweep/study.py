"""Creating a study with its space attached, and opening one with the checks workers need.

The study's user attributes hold the resolved space (`space`), its hash (`space_hash`), where
trials write their run directories (`runs_dir`), the directory trainings run in (`workdir`:
configs name files such as models/apf_combined.json relative to it) and the heartbeat settings
every worker uses.
"""

import os

from .errors import SweepError
from .space import directions, space_hash
from .storage import masked, normalise_url, open_storage


def _study_names(storage):
    import optuna

    try:
        return sorted(s.study_name for s in optuna.study.get_all_study_summaries(storage))
    except Exception:  # an empty or foreign database: no study there
        return []


def create(name, url, space, runs_dir, workdir, heartbeat_interval, grace_period, max_retry):
    """Creates study NAME on URL with space; returns (study, created). An existing study with the
    same space hash is left as it is (created False); one with another space is refused."""
    import optuna

    storage = open_storage(url, must_exist=False)
    h = space_hash(space)
    if name in _study_names(storage):
        study = optuna.load_study(study_name=name, storage=storage)
        old = study.user_attrs.get("space_hash")
        if old != h:
            raise SweepError(f"study '{name}' already exists on '{masked(normalise_url(url))}' "
                             f"with another space (hash {str(old)[:12]}, this space {h[:12]}); "
                             "choose another --study name")
        return study, False
    if grace_period <= heartbeat_interval:
        raise SweepError(f"--grace-period {grace_period} must exceed --heartbeat-interval "
                         f"{heartbeat_interval} (seconds)")
    study = optuna.create_study(study_name=name, storage=storage, directions=directions(space))
    attrs = {"space": space, "space_hash": h, "runs_dir": os.path.abspath(runs_dir),
             "workdir": os.path.abspath(workdir), "heartbeat_interval": heartbeat_interval,
             "grace_period": grace_period, "max_retry": max_retry}
    for k, v in attrs.items():
        study.set_user_attr(k, v)
    return study, True


def open_study(name, url, expect_hash=None, heartbeat=False):
    """Loads study NAME; SweepError when the storage or the study is missing, the study was not
    made by `create`, or its space hash differs from expect_hash. heartbeat: reopen the storage
    with the study's heartbeat settings and the retry callback (workers)."""
    import optuna

    storage = open_storage(url, must_exist=True)
    names = _study_names(storage)
    if name not in names:
        there = ", ".join(names) if names else "none"
        raise SweepError(f"study '{name}' not found on '{masked(normalise_url(url))}' "
                         f"(studies there: {there})")
    study = optuna.load_study(study_name=name, storage=storage)
    attrs = study.user_attrs
    if "space" not in attrs or "space_hash" not in attrs:
        raise SweepError(f"study '{name}' was not created by `evade.sweep create` (no space)")
    if space_hash(attrs["space"]) != attrs["space_hash"]:
        raise SweepError(f"study '{name}': the stored space does not match its stored hash")
    if expect_hash is not None and expect_hash != attrs["space_hash"]:
        raise SweepError(f"study '{name}' was created with space hash {attrs['space_hash'][:12]}, "
                         f"this worker was given {expect_hash[:12]}: refusing to run trials of "
                         "a different space")
    if heartbeat:
        retry = optuna.storages.RetryFailedTrialCallback(max_retry=attrs["max_retry"])
        storage = open_storage(url, must_exist=True,
                               heartbeat_interval=attrs["heartbeat_interval"],
                               grace_period=attrs["grace_period"], failed_trial_callback=retry)
        study = optuna.load_study(study_name=name, storage=storage)
    return study

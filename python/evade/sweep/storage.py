"""Storage URLs: a SQLite file (the default: one machine, nothing to start) or PostgreSQL.

A bare path (`sweeps.db`) means `sqlite:///ABSOLUTE/PATH`; `sqlite:///...` and
`postgresql://USER@HOST:PORT/DB` (or `postgresql+psycopg2://`) are passed to SQLAlchemy as they
are. Errors name the URL with any password masked.
"""

import os
import re

from .errors import SweepError

_PG_SCHEMES = ("postgresql://", "postgresql+psycopg2://")


def normalise_url(url):
    """The SQLAlchemy URL for URL: bare paths become absolute sqlite:/// URLs."""
    if not url:
        raise SweepError("--storage: empty storage URL")
    if url.startswith("sqlite:///"):
        return url
    if url.startswith(_PG_SCHEMES):
        return url
    if "://" in url:
        raise SweepError(f"--storage '{masked(url)}': unsupported scheme (use a file path, "
                         "sqlite:///FILE or postgresql://USER@HOST:PORT/DB)")
    return "sqlite:///" + os.path.abspath(url)


def masked(url):
    """URL with the password of user:password@ replaced by ***."""
    return re.sub(r"(://[^:/@]+):[^@]*@", r"\1:***@", url)


def sqlite_path(url):
    """The file of a sqlite:/// URL, or None for other URLs."""
    return url[len("sqlite:///"):] if url.startswith("sqlite:///") else None


def open_storage(url, must_exist, heartbeat_interval=None, grace_period=None,
                 failed_trial_callback=None):
    """An optuna RDBStorage on URL, connected; SweepError naming the URL when it cannot be used.

    must_exist: refuse a SQLite file that is not there (worker and report must not create an
    empty database by a typo). heartbeat_interval / grace_period (seconds) switch on Optuna's
    heartbeat: a RUNNING trial whose heartbeat is older than grace_period is failed by the next
    worker that starts a trial, and failed_trial_callback (RetryFailedTrialCallback) requeues it.
    """
    import optuna  # imported here so that --help works without it

    url = normalise_url(url)
    path = sqlite_path(url)
    if path is not None:
        if must_exist and not os.path.isfile(path):
            raise SweepError(f"--storage '{url}': no such SQLite file (create the study first)")
        parent = os.path.dirname(path) or "."
        if not os.path.isdir(parent):
            raise SweepError(f"--storage '{url}': directory '{parent}' does not exist")
    # SQLite: wait for the other workers' write locks instead of failing at once.
    engine_kwargs = {"connect_args": {"timeout": 60}} if path is not None else {
        "pool_pre_ping": True, "connect_args": {"connect_timeout": 10}}
    try:
        return optuna.storages.RDBStorage(
            url, engine_kwargs=engine_kwargs, heartbeat_interval=heartbeat_interval,
            grace_period=grace_period, failed_trial_callback=failed_trial_callback)
    except ImportError as e:
        raise SweepError(f"--storage '{masked(url)}': driver missing ({e}); "
                         "PostgreSQL needs python3-psycopg2") from None
    except Exception as e:  # sqlalchemy.exc.OperationalError and friends: unreachable server
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise SweepError(f"--storage '{masked(url)}': cannot connect: {first}") from None

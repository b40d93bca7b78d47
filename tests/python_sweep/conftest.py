"""Fixtures of the evade.sweep tests: the evade binary, a package root holding only evade.sweep
(so the tests need no native extension), scratch directories, and a throw-away PostgreSQL server
on 127.0.0.1 (initdb + pg_ctl in a temporary directory, a free port, stopped at the end even
when a test fails or the run is terminated)."""

import glob
import os
import pwd
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))


# ctest stops a test that runs over its timeout with SIGTERM: turn it into KeyboardInterrupt so
# that pytest still runs the fixtures' teardown (the PostgreSQL server is stopped).
def _terminate(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


signal.signal(signal.SIGTERM, _terminate)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def evade_bin():
    path = os.environ.get("EVADE_BIN", os.path.join(SOURCE, "build", "bin", "evade"))
    if not os.access(path, os.X_OK):
        pytest.fail(f"no evade binary at {path} (set EVADE_BIN)")
    return path


@pytest.fixture(scope="session")
def scratch():
    base = os.environ.get("TEST_TMPDIR") or tempfile.gettempdir()
    d = tempfile.mkdtemp(prefix="sweep_", dir=base)
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def package_root(scratch):
    """A directory with evade/__init__.py (empty) and evade/sweep -> the source package."""
    root = os.path.join(scratch, "pkg")
    os.makedirs(os.path.join(root, "evade"))
    with open(os.path.join(root, "evade", "__init__.py"), "w") as f:
        f.write('"""evade.sweep alone, without the native extension (tests)."""\n')
    os.symlink(os.path.join(SOURCE, "python", "evade", "sweep"),
               os.path.join(root, "evade", "sweep"))
    return root


@pytest.fixture(scope="session")
def sweep_env(package_root, evade_bin):
    env = dict(os.environ)
    env["PYTHONPATH"] = package_root
    env["PYTHONDONTWRITEBYTECODE"] = "1"  # no __pycache__ in the source tree
    env["EVADE_BIN"] = evade_bin
    return env


@pytest.fixture(scope="session")
def sweep(sweep_env):
    """sweep(*args) -> CompletedProcess of `python3 -m evade.sweep ARGS` (text, captured)."""

    def run(*args, timeout=120):
        return subprocess.run([sys.executable, "-m", "evade.sweep", *map(str, args)],
                              env=sweep_env, cwd=SOURCE, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, timeout=timeout)

    return run


def _pg_bin(name):
    found = sorted(glob.glob(f"/usr/lib/postgresql/*/bin/{name}"))
    if not found:
        pytest.fail(f"no {name} under /usr/lib/postgresql/*/bin (scripts/setup.sh installs "
                    "postgresql)")
    return found[-1]


@pytest.fixture(scope="session")
def sweep_main(package_root, sweep_env):
    """sweep_main(*args) -> (exit code, stdout, stderr) of evade.sweep's main() in this process:
    the same code as the command line without an interpreter start (Optuna's import takes
    seconds) per call."""
    import contextlib
    import io

    sys.path.insert(0, package_root)
    os.environ["EVADE_BIN"] = sweep_env["EVADE_BIN"]
    from evade.sweep.__main__ import main

    def run(*args):
        out, err = io.StringIO(), io.StringIO()
        cwd = os.getcwd()
        os.chdir(SOURCE)
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                try:
                    rc = main([str(a) for a in args])
                except SystemExit as e:  # argparse errors
                    rc = e.code
        finally:
            os.chdir(cwd)
        return subprocess.CompletedProcess(args, rc, out.getvalue(), err.getvalue())

    return run


@pytest.fixture(scope="session")
def postgres_url():
    """postgresql://sweep@127.0.0.1:PORT/sweeps on a server of our own."""
    initdb, pg_ctl = _pg_bin("initdb"), _pg_bin("pg_ctl")
    tmp = tempfile.mkdtemp(prefix="evade_sweep_pg_")
    data, log = os.path.join(tmp, "data"), os.path.join(tmp, "server.log")
    as_user = []
    if os.geteuid() == 0:  # the server refuses to run as root: run it as the package's user
        pw = pwd.getpwnam("postgres")
        os.chown(tmp, pw.pw_uid, pw.pw_gid)
        as_user = ["runuser", "-u", "postgres", "--"]
    port = free_port()
    subprocess.run(as_user + [initdb, "-D", data, "-A", "trust", "-U", "sweep", "--no-sync",
                              "-E", "UTF8"], check=True, stdout=subprocess.DEVNULL)
    opts = f"-p {port} -k {tmp} -c listen_addresses=127.0.0.1 -c fsync=off"
    started = False
    try:
        subprocess.run(as_user + [pg_ctl, "-D", data, "-l", log, "-o", opts, "-w", "-t", "30",
                                  "start"], check=True, stdout=subprocess.DEVNULL)
        started = True
        import psycopg2

        conn = psycopg2.connect(host="127.0.0.1", port=port, user="sweep", dbname="postgres")
        conn.autocommit = True
        conn.cursor().execute("CREATE DATABASE sweeps")
        conn.close()
        yield f"postgresql://sweep@127.0.0.1:{port}/sweeps"
    finally:
        if started:
            subprocess.run(as_user + [pg_ctl, "-D", data, "-m", "immediate", "-w", "stop"],
                           stdout=subprocess.DEVNULL)
        shutil.rmtree(tmp, ignore_errors=True)


def wait_for(cond, timeout, what, every=0.2):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        v = cond()
        if v:
            return v
        time.sleep(every)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")

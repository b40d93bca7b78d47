"""fk, mjcf and codegen equal their CLI counterparts; the generator's refusals surface."""

import json
import subprocess

import numpy as np
import pytest

import evade
from conftest import BIN_DIR, SHIPPED_POLICY, run_cli


def test_fk_equals_evade_fk():
    q = [2.54, -1.57, 1.57, -1.57, -1.57, 0.0]
    cli = json.loads(run_cli("fk", "--q", ",".join(map(str, q)), "--json").stdout)
    py = evade.fk(np.array(q))
    np.testing.assert_array_equal(py["ee"], cli["ee"])
    np.testing.assert_array_equal(py["points"], np.array(cli["points"]))
    assert py["points"].shape == (10, 3) and len(py["point_names"]) == 10
    with pytest.raises(ValueError, match=r"q: shape \(5,\), expected \(6,\)"):
        evade.fk(q[:5])


def test_mjcf_equals_evade_mjcf():
    assert evade.mjcf() == run_cli("mjcf").stdout
    assert "<mujoco" in evade.mjcf()


def test_codegen_equals_evade_codegen(tmp_dir):
    # The same --out for both: the "regenerate with" comment names it.
    py_dir = tmp_dir / "out"
    py_dir.mkdir(exist_ok=True)
    subprocess.run([str(BIN_DIR / "evade-codegen"), str(SHIPPED_POLICY), "--name", "p", "--out",
                    str(py_dir)], check=True, capture_output=True)
    expected = {f.name: f.read_bytes() for f in py_dir.iterdir()}
    for f in py_dir.iterdir():
        f.unlink()
    paths = evade.codegen(SHIPPED_POLICY, "p", py_dir)
    assert sorted(p.rsplit("/", 1)[-1] for p in paths) == sorted(expected)
    for name, data in expected.items():
        assert (py_dir / name).read_bytes() == data, name


def test_codegen_fma_variant_equals_evade_codegen(tmp_dir):
    out = tmp_dir / "fma"
    out.mkdir(exist_ok=True)
    args = ["--arithmetic", "fma", "--panel-width", "16"]
    subprocess.run([str(BIN_DIR / "evade-codegen"), str(SHIPPED_POLICY), "--name", "p", "--out",
                    str(out), *args], check=True, capture_output=True)
    expected = {f.name: f.read_bytes() for f in out.iterdir()}
    for f in out.iterdir():
        f.unlink()
    evade.codegen(SHIPPED_POLICY, "p", out, arithmetic="fma", panel_width=16)
    for name, data in expected.items():
        assert (out / name).read_bytes() == data, name
    with pytest.raises(ValueError, match="arithmetic: 'fast': must be strict or fma"):
        evade.codegen(SHIPPED_POLICY, "p", out, arithmetic="fast")


def test_codegen_refusals(tmp_dir):
    with pytest.raises(RuntimeError, match="name"):
        evade.codegen(SHIPPED_POLICY, "not a name", tmp_dir)
    with pytest.raises(RuntimeError, match="nowhere"):
        evade.codegen(SHIPPED_POLICY, "p", tmp_dir / "nowhere")
    with pytest.raises(RuntimeError, match="missing.safetensors"):
        evade.codegen(tmp_dir / "missing.safetensors", "p", tmp_dir)

"""fk, mjcf, codegen: the CLI's tools as functions (docs/python.md, "Tools")."""

import os

from . import _evade


def fk(q):
    """Forward kinematics of the UR5e in double precision, as `evade fk --json`: a dict with "ee"
    (flange origin, 3), "points" (the 10 reference points, 10 x 3) and "point_names"."""
    return _evade.fk(q)


def mjcf():
    """The generated MuJoCo scene (MJCF text), as `evade mjcf`."""
    return _evade.mjcf()


def codegen(model, name, out_dir, *, safety_filter=False, safety_filter_params=None,
            arithmetic="strict", panel_width=None):
    """evade-codegen MODEL --name NAME --out OUT_DIR [--safety-filter [--safety-filter-params P]]
    [--arithmetic strict|fma] [--panel-width N]: writes OUT_DIR/NAME.hpp, NAME.cpp and
    NAME_golden.hpp (all or nothing) and returns their paths. The bytes equal the tool's for the
    same arguments."""
    extra = {} if panel_width is None else {"panel_width": int(panel_width)}
    return _evade.codegen(os.fspath(model), name, os.fspath(out_dir), bool(safety_filter),
                          os.fspath(safety_filter_params) if safety_filter_params else "",
                          arithmetic, **extra)

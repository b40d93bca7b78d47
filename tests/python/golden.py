"""Reads the golden vectors from a generated NAME_golden.hpp (the reference evaluator's outputs at
generation time, as float bits) so the Python results can be compared with them bit for bit."""

import re

import numpy as np


def golden_array(text, name):
    """The uint32 words of `inline constexpr uint32_t NAME[..][..] = {...};` as float32 rows."""
    match = re.search(r"uint32_t " + name + r"\[(\w+)\]\[(\w+)\] = \{(.*?)\n\};", text, re.S)
    if match is None:
        raise AssertionError(f"{name} not found in the golden header")
    rows = []
    for line_group in re.findall(r"\{([^{}]*)\}", match.group(3)):
        words = [int(w, 16) for w in re.findall(r"0x([0-9a-fA-F]{8})u", line_group)]
        rows.append(words)
    return np.array(rows, dtype=np.uint32).view(np.float32)


def read_golden(path):
    text = open(path).read()
    return {name: golden_array(text, name)
            for name in ("kPolicyObs", "kPolicyAction", "kStepInputs", "kStepQdot")}

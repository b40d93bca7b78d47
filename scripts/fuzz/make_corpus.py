#!/usr/bin/env python3
"""Writes the committed fuzz corpora (tests/fuzz_corpus/) from small valid models.

    scripts/fuzz/make_corpus.py EVADE_MODEL_TOOL OUT_DIR

OUT_DIR/model_file/: malformed safetensors files, one per refusal of the reader (header length,
header JSON, entry fields, offsets, policy tensors and metadata, a quantized model's scales and
int8 values) plus three valid models (one quantized by `evade-model quantize`).
OUT_DIR/codegen/: models the reader accepts whose contents stress the generator (hostile metadata
text, extreme but finite weights, partial panels, three hidden layers) plus a few refusals.
The names say what each input is; the output is deterministic. Replayed by CTest
(tests/fuzz_corpus.cmake), seeds of the libFuzzer runs (scripts/fuzz/run.sh, docs/fuzzing.md).
"""
import json
import os
import struct
import subprocess
import sys
import tempfile


def split(blob):
    n = struct.unpack("<Q", blob[:8])[0]
    return json.loads(blob[8:8 + n]), blob[8 + n:]


def join(header, data, raw_header=None):
    text = raw_header if raw_header is not None else json.dumps(header, separators=(",", ":"))
    body = text.encode() if isinstance(text, str) else text
    return struct.pack("<Q", len(body)) + body + data


def tensor_names(header):
    return sorted(k for k in header if k != "__metadata__")


def with_value(header, data, name, index, value):
    """data with float `index` of tensor `name` set to the float32 bits of value."""
    begin = header[name]["data_offsets"][0] + 4 * index
    return data[:begin] + struct.pack("<f", value) + data[begin + 4:]


def relayout(header, data, drop=None, add=None):
    """The file with tensor `drop` removed and tensors `add` ({name: (shape, bytes)}) added,
    data packed again in name order (metadata kept, so an evade file's content hash goes stale)."""
    blobs = {k: data[v["data_offsets"][0]:v["data_offsets"][1]] for k, v in header.items()
             if k != "__metadata__" and k != drop}
    shapes = {k: header[k]["shape"] for k in blobs}
    for k, (shape, blob) in (add or {}).items():
        blobs[k], shapes[k] = blob, shape
    out, packed = {"__metadata__": header["__metadata__"]} if "__metadata__" in header else {}, b""
    for k in sorted(blobs):
        span = [len(packed), len(packed) + len(blobs[k])]
        out[k] = {"dtype": "F32", "shape": shapes[k], "data_offsets": span}
        packed += blobs[k]
    return out, packed


def make_model(tool, args):
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "m.safetensors")
        subprocess.run([tool, "random", *args, "--out", path], check=True,
                       stdout=subprocess.DEVNULL)
        with open(path, "rb") as f:
            return f.read()


def make_quantized(tool, args):
    """A model of `evade-model random ARGS`, quantized by `evade-model quantize` (int8 weights)."""
    with tempfile.TemporaryDirectory() as tmp:
        path, out = os.path.join(tmp, "m.safetensors"), os.path.join(tmp, "q.safetensors")
        subprocess.run([tool, "random", *args, "--out", path], check=True,
                       stdout=subprocess.DEVNULL)
        subprocess.run([tool, "quantize", path, out], check=True, stdout=subprocess.DEVNULL)
        with open(out, "rb") as f:
            return f.read()


def with_byte(header, data, name, index, value):
    """data with byte `index` of (I8) tensor `name` set to value (0..255)."""
    begin = header[name]["data_offsets"][0] + index
    return data[:begin] + bytes([value]) + data[begin + 1:]


def quantized_cases(quantized):
    """Refusals of a quantized model (policy_model.hpp): scales, int8 range, missing pieces."""
    h, d = split(quantized)
    scale = "latent_pi.0.weight_scale"
    cases = {"quantized_valid": quantized}
    for label, value in [("zero", 0.0), ("negative", -0.5), ("nan", float("nan")),
                         ("inf", float("inf")), ("overflow", 3e37)]:
        cases[f"quantized_scale_{label}"] = join(h, with_value(h, d, scale, 1, value))
    cases["quantized_int8_m128"] = join(h, with_byte(h, d, "latent_pi.0.weight", 2, 0x80))
    cases["quantized_scale_missing"] = join(*relayout_keep_dtypes(h, d, drop="mu.weight_scale"))
    return cases


def relayout_keep_dtypes(header, data, drop):
    """The file with tensor `drop` removed, every other tensor's bytes and dtype kept."""
    out = {"__metadata__": header["__metadata__"]} if "__metadata__" in header else {}
    packed = b""
    for k in tensor_names(header):
        if k == drop:
            continue
        begin, end = header[k]["data_offsets"]
        out[k] = dict(header[k], data_offsets=[len(packed), len(packed) + end - begin])
        packed += data[begin:end]
    return out, packed


def model_file_cases(valid, bare):
    h, d = split(valid)
    names = tensor_names(h)
    first = names[0]
    meta = h["__metadata__"]
    cases = {}

    def edit(fn):
        g = json.loads(json.dumps(h))
        fn(g)
        return g

    # Header length and framing.
    cases["empty"] = b""
    cases["short_length"] = valid[:7]
    cases["length_max_u64"] = struct.pack("<Q", 2**64 - 1) + valid[8:]
    cases["length_past_end"] = struct.pack("<Q", len(valid)) + valid[8:]
    cases["length_over_limit"] = struct.pack("<Q", 100_000_001) + valid[8:]
    cases["length_one"] = struct.pack("<Q", 1) + b"{"
    cases["header_array"] = join(None, b"", raw_header="[]")
    cases["header_nul"] = join(None, b"", raw_header='{"a":1}\x00 ')
    cases["header_truncated_json"] = join(None, b"", raw_header=json.dumps(h)[:-7])
    cases["header_deep_nesting"] = join(
        None, b"", raw_header='{"__metadata__":' + "[" * 64 + "]" * 64 + "}")
    cases["header_invalid_utf8"] = join(None, b"", raw_header=b'{"\xff\xfe":{}}')
    cases["header_duplicate_key"] = join(
        None, d,
        raw_header=json.dumps(h)[:-1] + "," + json.dumps(first) + ":" + json.dumps(h[first]) + "}")
    # __metadata__.
    cases["metadata_number"] = join(edit(lambda g: g.update({"__metadata__": 3})), d)
    cases["metadata_value_not_string"] = join(
        edit(lambda g: g["__metadata__"].update({"obs_dim": 4})), d)
    # Tensor entries.
    cases["entry_not_object"] = join(edit(lambda g: g.update({first: [1, 2]})), d)
    cases["entry_unknown_key"] = join(edit(lambda g: g[first].update({"strides": [1]})), d)
    cases["entry_empty_name"] = join(edit(lambda g: g.update({"": g.pop(first)})), d)
    cases["dtype_missing"] = join(edit(lambda g: g[first].pop("dtype")), d)
    cases["dtype_number"] = join(edit(lambda g: g[first].update({"dtype": 32})), d)
    cases["dtype_unknown"] = join(edit(lambda g: g[first].update({"dtype": "F128"})), d)
    cases["dtype_f64"] = join(edit(lambda g: g[first].update({"dtype": "F64"})), d)
    cases["shape_negative"] = join(edit(lambda g: g[first].update({"shape": [-1, 4]})), d)
    cases["shape_fraction"] = join(edit(lambda g: g[first].update({"shape": [2.5]})), d)
    cases["shape_overflow"] = join(
        edit(lambda g: g[first].update({"shape": [2**32, 2**32, 2**32]})), d)
    cases["shape_rank_9"] = join(edit(lambda g: g[first].update({"shape": [1] * 9})), d)
    cases["shape_zero"] = join(edit(lambda g: g[first].update({"shape": [0, 4]})), d)
    cases["offsets_reversed"] = join(edit(lambda g: g[first].update(
        {"data_offsets": g[first]["data_offsets"][::-1]})), d)
    cases["offsets_past_end"] = join(edit(lambda g: g[first].update(
        {"data_offsets": [len(d) - 4, len(d) + 4]})), d)
    cases["offsets_huge"] = join(
        edit(lambda g: g[first].update({"data_offsets": [0, 2**64 - 1]})), d)
    cases["offsets_one_value"] = join(edit(lambda g: g[first].update({"data_offsets": [0]})), d)
    cases["offsets_overlap"] = join(edit(lambda g: g[names[1]].update(
        {"data_offsets": g[first]["data_offsets"]})), d)
    cases["data_truncated"] = valid[:-5]
    cases["data_trailing_bytes"] = valid + b"\0\0\0\0"
    # The policy on top of a well-formed file.
    weight = next(k for k in names
                  if k.endswith(".weight") and h[k]["shape"][0] != h[k]["shape"][1])
    cases["policy_missing_tensor"] = join(*relayout(h, d, drop=weight))
    cases["policy_unexpected_tensor"] = join(
        *relayout(h, d, add={"extra.weight": ([1], b"\0" * 4)}))
    cases["policy_transposed_weight"] = join(edit(lambda g: g[weight].update(
        {"shape": g[weight]["shape"][::-1]})), d)
    cases["policy_nan_weight"] = join(h, with_value(h, d, first, 0, float("nan")))
    cases["policy_inf_weight"] = join(h, with_value(h, d, first, 1, float("inf")))
    cases["policy_hash_mismatch"] = join(h, with_value(h, d, first, 0, 0.125))
    cases["policy_hash_malformed"] = join(
        edit(lambda g: g["__metadata__"].update({"content_hash": "sha256:xyz"})), d)
    for key, value in [("format", "other-policy"), ("format_version", "2"),
                       ("format_version", "1e99"),
                       ("obs_layout", "fancy"), ("obs_dim", "-3"), ("act_dim", "7"),
                       ("action_scale", "nan"), ("activation", "gelu"), ("benchmark_version", "0"),
                       ("obs_norm_eps", "0"), ("obs_clip", "-1")]:
        if key in meta or key in ("obs_norm_eps", "obs_clip"):
            cases[f"policy_meta_{key}_{value.replace('-', 'm').replace('.', '_')}"] = join(
                edit(lambda g, k=key, v=value: g["__metadata__"].update({k: v})), d)
    cases["policy_meta_missing_content_hash"] = join(
        edit(lambda g: g["__metadata__"].pop("content_hash")), d)
    hb, db = split(bare)
    bnames = tensor_names(hb)
    cases["bare_renamed_tensor"] = join(
        {("x" + k if k == bnames[0] else k): v for k, v in hb.items()}, db)
    cases["bare_nan_bias"] = join(hb, with_value(hb, db, bnames[-1], 0, float("nan")))
    cases["valid_paper_norm"] = valid
    cases["valid_bare"] = bare
    return cases


def codegen_cases(tool):
    cases = {}
    hostile = {
        "comment_close": "*/ int evil; /*",
        "line_splice": "ends in a backslash \\",
        "newlines": "line\nbreak\r\nand\ttab",
        "non_ascii": "caf\u00e9 \u2603 \U0001f600",
        "control_chars": "\x01\x07\x1b[31m",
        "preprocessor": "\n#include <cstdlib>\n#define policy abort",
        "quotes": "\" ' \\\" R\"x(\"",
        "long": "x" * 5000,
    }
    base = make_model(tool, ["--layout", "rich", "--hidden", "3,2", "--seed", "11", "--obs-norm"])
    h, d = split(base)
    for name, text in hostile.items():
        g = json.loads(json.dumps(h))
        g["__metadata__"]["training_config"] = json.dumps({"name": text, "note": text})
        g["__metadata__"]["git_commit"] = text[:64]
        cases[f"accepted_metadata_{name}"] = join(g, d)
    cases["accepted_three_layers_partial_panels"] = make_model(
        tool, ["--layout", "paper", "--hidden", "33,2,5", "--seed", "12"])
    cases["accepted_width_1"] = make_model(
        tool, ["--layout", "paper", "--hidden", "1", "--seed", "13"])
    bare = make_model(tool, ["--layout", "paper", "--hidden", "2", "--seed", "14", "--bare"])
    hb, db = split(bare)
    first = tensor_names(hb)[0]
    for label, value in [("subnormal", 1e-45), ("negative_zero", -0.0), ("max_float", 3.4028234e38),
                         ("min_normal", -1.17549435e-38)]:
        cases[f"accepted_bare_{label}_weight"] = join(hb, with_value(hb, db, first, 0, value))
    cases["refused_bare_nan_weight"] = join(hb, with_value(hb, db, first, 0, float("nan")))
    cases["refused_rich_without_metadata_layout"] = join(
        {k: v for k, v in h.items() if k != "__metadata__"}, d)
    q = make_quantized(tool, ["--layout", "rich", "--hidden", "33,2,5", "--seed", "15",
                              "--obs-norm"])
    cases["accepted_quantized_three_layers_partial_panels"] = q
    hq, dq = split(q)
    cases["refused_quantized_zero_scale"] = join(
        hq, with_value(hq, dq, "mu.weight_scale", 0, 0.0))
    return cases


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    tool, out = sys.argv[1], sys.argv[2]
    valid = make_model(tool, ["--layout", "paper", "--hidden", "3,2", "--seed", "2", "--obs-norm"])
    bare = make_model(tool, ["--layout", "paper", "--hidden", "2", "--seed", "5", "--bare"])
    quantized = make_quantized(tool, ["--layout", "paper", "--hidden", "3,2", "--seed", "2",
                                      "--obs-norm"])
    for target, cases in [("model_file", {**model_file_cases(valid, bare),
                                          **quantized_cases(quantized)}),
                          ("codegen", codegen_cases(tool))]:
        os.makedirs(os.path.join(out, target), exist_ok=True)
        for name, blob in sorted(cases.items()):
            with open(os.path.join(out, target, name + ".safetensors"), "wb") as f:
                f.write(blob)
        print(f"{target}: {len(cases)} inputs")


if __name__ == "__main__":
    main()

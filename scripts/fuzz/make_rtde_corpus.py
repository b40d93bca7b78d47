#!/usr/bin/env python3
"""Writes the committed corpora of fuzz_rtde_package and fuzz_perception_packet (docs/fuzzing.md).

    scripts/fuzz/make_rtde_corpus.py tests/fuzz_corpus

fuzz_rtde_package input: byte 0 selects the data recipe's four field types (two bits each:
0 VECTOR6D, 1 INT32, 2 UINT32, 3 BOOL), byte 1 the chunk size (byte % 64 + 1), then the TCP
byte stream. One file per kind of package and per refusal; the names say what each is.
"""
import os
import struct
import sys


def pkg(t, payload=b""):
    return struct.pack(">HB", 3 + len(payload), ord(t)) + payload


def text(msg, src, level):
    return pkg("M", bytes([len(msg)]) + msg + bytes([len(src)]) + src + bytes([level]))


# selector 0x00: four VECTOR6D (192 bytes); 0xe4 = v0 VECTOR6D, v1 INT32, v2 UINT32, v3 BOOL
SEL_MIXED = 0xE4
DATA_MIXED = struct.pack(">B6diIB", 1, *[0.1 * i for i in range(6)], -5, 7, 1)

rtde = {
    "valid_protocol_request": (0, 0, pkg("V", struct.pack(">H", 2))),
    "valid_accepted_replies": (0, 3, pkg("V", b"\x01") + pkg("S", b"\x01") + pkg("P", b"\x00")),
    "valid_controller_version": (0, 63, pkg("v", struct.pack(">4I", 5, 11, 2, 1234))),
    "valid_text_message": (0, 1, text(b"hello", b"RTDE", 3)),
    "valid_setup_outputs": (0, 10, pkg("O", struct.pack(">d", 500.0) + b"timestamp,actual_q,robot_mode")),
    "valid_setup_inputs": (0, 10, pkg("I", b"input_double_register_24,input_int_register_24")),
    "valid_setup_reply_not_found_in_use": (0, 5, pkg("O", b"\x01VECTOR6D,NOT_FOUND,IN_USE,INT32")),
    "valid_data_mixed": (SEL_MIXED, 7, pkg("U", DATA_MIXED)),
    "valid_data_four_vectors": (0, 17, pkg("U", b"\x01" + struct.pack(">24d", *range(24)))),
    "valid_stream_of_three": (SEL_MIXED, 2, pkg("V", b"\x01") + pkg("U", DATA_MIXED) + text(b"x", b"y", 1)),
    "refused_size_zero": (0, 0, b"\x00\x00V"),
    "refused_size_two": (0, 0, b"\x00\x02V\x00"),
    "refused_size_over_limit": (0, 0, b"\x10\x01U" + b"\x00" * 16),
    "refused_size_max": (0, 0, b"\xff\xffU"),
    "truncated_package": (0, 0, pkg("V", b"\x00\x02")[:-1]),
    "refused_protocol_trailing": (0, 0, pkg("V", b"\x00\x02\x00")),
    "refused_accepted_2": (0, 0, pkg("S", b"\x02")),
    "refused_controller_version_short": (0, 0, pkg("v", b"\x00" * 15)),
    "refused_text_length_past_end": (0, 0, pkg("M", b"\x20abc")),
    "refused_text_level_9": (0, 0, text(b"m", b"s", 9)),
    "refused_text_source_missing": (0, 0, pkg("M", b"\x01m")),
    "refused_setup_outputs_nan_frequency": (0, 0, pkg("O", struct.pack(">d", float("nan")) + b"a")),
    "refused_setup_outputs_negative_frequency": (0, 0, pkg("O", struct.pack(">d", -1.0) + b"a")),
    "refused_setup_outputs_no_names": (0, 0, pkg("O", struct.pack(">d", 125.0))),
    "refused_setup_inputs_empty_name": (0, 0, pkg("I", b"a,,b")),
    "refused_setup_inputs_bad_char": (0, 0, pkg("I", b"a;b")),
    "refused_setup_inputs_long_name": (0, 0, pkg("I", b"a" * 49)),
    "refused_setup_inputs_33_names": (0, 0, pkg("I", b",".join(b"v%d" % i for i in range(33)))),
    "refused_setup_reply_unknown_type": (0, 0, pkg("O", b"\x01VECTOR6D,FLOAT")),
    "refused_setup_reply_five_types": (0, 0, pkg("O", b"\x01INT32,INT32,INT32,INT32,INT32")),
    "refused_setup_reply_empty_type": (0, 0, pkg("I", b"\x01INT32,,INT32,INT32")),
    "refused_data_wrong_recipe": (SEL_MIXED, 0, pkg("U", b"\x02" + DATA_MIXED[1:])),
    "refused_data_short": (SEL_MIXED, 0, pkg("U", DATA_MIXED[:-1])),
    "refused_data_long": (SEL_MIXED, 0, pkg("U", DATA_MIXED + b"\x00")),
    "refused_data_bool_2": (SEL_MIXED, 0, pkg("U", DATA_MIXED[:-1] + b"\x02")),
    "refused_data_no_recipe_id": (0, 0, pkg("U")),
    "refused_unknown_type": (0, 0, pkg("Z", b"\x01\x02")),
}

PERCEPTION = struct.Struct(">4sHHIIQdddd")


def perception(**kw):
    f = dict(magic=b"EVOB", version=1, size=56, seq=1, flags=1, t=1_700_000_000_000_000_000,
             x=0.5, y=-0.3, z=0.3, r=0.06)
    f.update(kw)
    return PERCEPTION.pack(f["magic"], f["version"], f["size"], f["seq"], f["flags"], f["t"],
                           f["x"], f["y"], f["z"], f["r"])


percep = {
    "valid": perception(),
    "valid_not_seen": perception(flags=0),
    "valid_sequence_wraps": perception(seq=0xFFFFFFFF),
    "refused_empty": b"",
    "refused_short": perception()[:55],
    "refused_long": perception() + b"\x00",
    "refused_magic": perception(magic=b"EVOX"),
    "refused_version_2": perception(version=2),
    "refused_size_field": perception(size=57),
    "refused_reserved_flags": perception(flags=3),
    "refused_centre_nan": perception(x=float("nan")),
    "refused_centre_inf": perception(y=float("inf")),
    "refused_centre_far": perception(z=1e3),
    "refused_radius_zero": perception(r=0.0),
    "refused_radius_negative": perception(r=-0.05),
    "refused_radius_huge": perception(r=3.0),
}


def main():
    root = sys.argv[1]
    d = os.path.join(root, "rtde_package")
    os.makedirs(d, exist_ok=True)
    for name, (sel, chunk, stream) in rtde.items():
        with open(os.path.join(d, name + ".bin"), "wb") as f:
            f.write(bytes([sel, chunk]) + stream)
    d = os.path.join(root, "perception_packet")
    os.makedirs(d, exist_ok=True)
    for name, data in percep.items():
        with open(os.path.join(d, name + ".bin"), "wb") as f:
            f.write(data)
    print(f"wrote {len(rtde)} + {len(percep)} inputs under {root}")


if __name__ == "__main__":
    main()

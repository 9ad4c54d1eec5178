#!/usr/bin/env python3
"""Reads one generated sequence with numpy alone (motion.npz and the PCD files,
including PCL's binary_compressed LZF layout) and checks shapes and values
against what the C++ generator recorded. Usage: read_dataset.py SEQUENCE_DIR"""
import json
import pathlib
import struct
import sys

import numpy as np

TYPES = {("F", 4): "<f4", ("F", 8): "<f8", ("U", 1): "u1", ("U", 2): "<u2", ("U", 4): "<u4",
         ("I", 1): "i1", ("I", 2): "<i2", ("I", 4): "<i4"}


def lzf_decompress(data, size):
    out = bytearray()
    i = 0
    while i < len(data):
        ctrl = data[i]
        i += 1
        if ctrl < 32:
            out += data[i:i + ctrl + 1]
            i += ctrl + 1
        else:
            length = ctrl >> 5
            if length == 7:
                length += data[i]
                i += 1
            ref = len(out) - ((ctrl & 0x1F) << 8) - data[i] - 1
            i += 1
            for _ in range(length + 2):
                out.append(out[ref])
                ref += 1
    assert len(out) == size, (len(out), size)
    return bytes(out)


def read_pcd(path):
    raw = path.read_bytes()
    header, pos = {}, 0
    while True:
        end = raw.index(b"\n", pos)
        line = raw[pos:end].decode().strip()
        pos = end + 1
        if not line or line.startswith("#"):
            continue
        key, *vals = line.split()
        header[key] = vals
        if key == "DATA":
            break
    names, sizes, types = header["FIELDS"], list(map(int, header["SIZE"])), header["TYPE"]
    n = int(header["POINTS"][0])
    mode = header["DATA"][0]
    if n == 0:
        return {name: np.zeros(0) for name in names}
    if mode == "binary_compressed":
        csize, usize = struct.unpack("<II", raw[pos:pos + 8])
        data = lzf_decompress(raw[pos + 8:pos + 8 + csize], usize)
        fields, off = {}, 0
        for name, size, typ in zip(names, sizes, types):
            fields[name] = np.frombuffer(data, dtype=TYPES[(typ, size)], count=n, offset=off)
            off += size * n
        return fields
    if mode == "ascii":
        table = np.loadtxt(raw[pos:].decode().splitlines(), ndmin=2)
        return {name: table[:, i] for i, name in enumerate(names)}
    raise ValueError(f"{path}: DATA {mode} not expected")


def main(seq):
    seq = pathlib.Path(seq)
    meta = json.loads((seq / "sequence.json").read_text())
    m = np.load(seq / "motion.npz")
    T = meta["frames"]
    assert m["poses"].shape == (T, 72), m["poses"].shape
    assert m["trans"].shape == (T, 3)
    assert m["joints"].shape == (T, 24, 3)
    assert m["occlusion"].shape == (T,)
    assert m["part_visibility"].shape == (T, 24)
    assert m["world_from_sensor"].shape == (4, 4)
    assert np.all(np.isfinite(m["joints"]))
    assert abs(float(m["fps"]) - meta["fps"]) < 1e-9
    for t in range(T):
        frame = read_pcd(seq / "frames" / f"{t:06d}.pcd")
        human = read_pcd(seq / "human" / f"{t:06d}.pcd")
        assert len(frame["x"]) == m["points"][t], (t, len(frame["x"]), m["points"][t])
        assert len(human["x"]) == m["human_points"][t]
        if len(human["x"]):
            assert np.all(human["label"] == 1)
            assert np.all((human["part"] >= 0) & (human["part"] < 24))
            centroid = np.array([human["x"].mean(), human["y"].mean(), human["z"].mean()])
            # Points lie on the visible side of the body: within 0.6 m of the pelvis.
            assert np.linalg.norm(centroid - m["joints"][t, 0]) < 0.6, (centroid, m["joints"][t, 0])
    # Pedestrians: their joints beside the subject's, their points labelled 6 with no body part.
    P = meta.get("pedestrians", 0)
    walker_points = 0
    if P:
        assert m["pedestrian_joints_world"].shape == (T, P, 24, 3), m["pedestrian_joints_world"].shape
        assert np.all(np.isfinite(m["pedestrian_joints_world"]))
        for t in range(T):
            frame = read_pcd(seq / "frames" / f"{t:06d}.pcd")
            walkers = frame["label"] == 6
            walker_points += int(walkers.sum())
            assert np.all(frame["part"][walkers] == -1)
    # Rig sensors: their own scans and crops, counted in motion.npz.
    for r in meta.get("rig", []):
        key = "rig_" + r["name"] + "_"
        assert m[key + "world_from_sensor"].shape == (4, 4)
        for t in range(T):
            frame = read_pcd(seq / "sensors" / r["name"] / "frames" / f"{t:06d}.pcd")
            assert len(frame["x"]) == m[key + "points"][t]
    print(f"{seq}: {T} frames checked, points/labels/joints consistent; {P} pedestrians "
          f"({walker_points} points), {len(meta.get('rig', []))} rig sensors")


if __name__ == "__main__":
    main(sys.argv[1])

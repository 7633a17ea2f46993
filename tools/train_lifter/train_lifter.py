#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Trains bodyfit's keypoint lifter (lib/bodyfit/fit/lifter.h) on make_lifter_data records.

A residual MLP from the lifter's input (normalised BODY_25 rays + confidences) to 22 rotations in
the 6D representation (global orientation in the camera frame, body joints 1..21). Loss: the 6D
entries' squared error plus the joints' error after forward kinematics on the model's mean-shape
skeleton (metres, root-relative, camera frame). Adam, cosine learning rate, a checkpoint after
every epoch (--resume continues). Writes the weights as a .blf file (format: lifter_io.cc).
Uses Debian's python3-torch and numpy only; offline, not run in CI. README.md here.
"""
import argparse
import json
import math
import os
import struct
import sys
import time
import zlib

import numpy as np
import torch
from torch import nn

LIMB12 = [1, 2, 4, 5, 7, 8, 16, 17, 18, 19, 20, 21]
LIMB_BONES = [(16, 18), (17, 19), (18, 20), (19, 21), (1, 4), (2, 5), (4, 7), (5, 8)]
MAGIC = b"\x89BLF\r\n\x1a\n"


def read_records(path):
    with open(path, "rb") as f:
        header = json.loads(f.readline())
        data = np.fromfile(f, dtype="<f4")
    n, k = header["records"], header["record_floats"]
    data = data[: n * k].reshape(n, k)
    ni, no = header["inputs"], header["outputs"]
    return header, data[:, :ni], data[:, ni:ni + no], data[:, ni + no], data[:, ni + no + 1]


class Lifter(nn.Module):
    def __init__(self, inputs, hidden, blocks, outputs):
        super().__init__()
        self.register_buffer("mean", torch.zeros(inputs))
        self.register_buffer("std", torch.ones(inputs))
        self.inp = nn.Linear(inputs, hidden)
        self.blocks = nn.ModuleList([nn.ModuleList([nn.Linear(hidden, hidden), nn.Linear(hidden, hidden)])
                                     for _ in range(blocks)])
        self.out = nn.Linear(hidden, outputs)

    def forward(self, x):
        h = torch.relu(self.inp((x - self.mean) / self.std))
        for a, b in self.blocks:
            h = h + torch.relu(b(torch.relu(a(h))))
        return self.out(h)


def rot6d_to_matrix(o):
    o = o.reshape(*o.shape[:-1], -1, 6)
    a, b = o[..., 0:3], o[..., 3:6]
    x = a / a.norm(dim=-1, keepdim=True).clamp_min(1e-8)
    y = b - (x * b).sum(-1, keepdim=True) * x
    y = y / y.norm(dim=-1, keepdim=True).clamp_min(1e-8)
    z = torch.cross(x, y, dim=-1)
    return torch.stack([x, y, z], dim=-1)  # columns x, y, z


class Kinematics:
    def __init__(self, header):
        self.parents = header["parents"]
        j = torch.tensor(header["j_template"], dtype=torch.float32).reshape(24, 3)
        self.offsets = torch.stack([j[i] - (j[p] if p >= 0 else j[i]) for i, p in enumerate(self.parents)])

    def joints(self, R):  # R: N x 22 x 3 x 3 -> N x 24 x 3, root at 0
        n = R.shape[0]
        G, P = [None] * 24, [None] * 24
        eye = torch.eye(3).expand(n, 3, 3)
        for i, p in enumerate(self.parents):
            Ri = R[:, i] if i < 22 else eye
            if p < 0:
                G[i], P[i] = Ri, torch.zeros(n, 3)
            else:
                G[i] = G[p] @ Ri
                P[i] = P[p] + (G[p] @ self.offsets[i])
        return torch.stack(P, dim=1)


def pa_mpjpe(a, b):
    """Similarity-aligned mean joint error of a onto b (numpy, N x J x 3)."""
    out = np.empty(len(a))
    for k in range(len(a)):
        x, y = a[k] - a[k].mean(0), b[k] - b[k].mean(0)
        u, s, vt = np.linalg.svd(x.T @ y)
        d = np.sign(np.linalg.det(u @ vt))
        D = np.diag([1, 1, d])
        R = u @ D @ vt
        scale = (s * np.diag(D)).sum() / (x ** 2).sum()
        out[k] = np.linalg.norm(scale * x @ R - y, axis=1).mean()
    return out


def evaluate(model, kin, x, y, cond, names):
    model.eval()
    with torch.no_grad():
        jp = kin.joints(rot6d_to_matrix(model(torch.from_numpy(x)))).numpy()
        jt = kin.joints(rot6d_to_matrix(torch.from_numpy(y))).numpy()
    model.train()
    rows = []
    for c in sorted(set(cond.tolist())):
        m = cond == c
        pa = 1e3 * pa_mpjpe(jp[m][:, LIMB12], jt[m][:, LIMB12])
        flipped = counted = 0
        for p, ch in LIMB_BONES:
            dt = jt[m][:, ch, 2] - jt[m][:, p, 2]
            dp = jp[m][:, ch, 2] - jp[m][:, p, 2]
            length = np.linalg.norm(jt[m][:, ch] - jt[m][:, p], axis=1)
            use = np.abs(dt) > 0.2 * length
            counted += use.sum()
            flipped += (use & (np.sign(dt) != np.sign(dp))).sum()
        rows.append((names.get(int(c), str(int(c))), int(m.sum()), pa.mean(), np.median(pa),
                     100.0 * flipped / max(1, counted)))
    return rows


def export(model, path, header, args, history):
    sd = {k: v.detach().cpu().numpy().astype("<f4") for k, v in model.state_dict().items()}
    parts = [sd["mean"], sd["std"], sd["inp.weight"], sd["inp.bias"]]
    for i in range(args.blocks):
        for j in range(2):
            parts += [sd[f"blocks.{i}.{j}.weight"], sd[f"blocks.{i}.{j}.bias"]]
    parts += [sd["out.weight"], sd["out.bias"]]
    payload = b"".join(p.tobytes() for p in parts)
    meta = {
        "format": "bodyfit keypoint lifter", "version": 1,
        "inputs": header["inputs"], "hidden": args.hidden, "blocks": args.blocks, "outputs": header["outputs"],
        "activation": "relu", "model": header["model"],
        "license": args.license,
        "provenance": args.provenance or ("tools/train_lifter/train_lifter.py " + " ".join(sys.argv[1:])),
        "training": history,
    }
    text = json.dumps(meta).encode()
    blob = MAGIC + struct.pack("<IIII", 1, len(text), zlib.crc32(text), zlib.crc32(payload)) + text + payload
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(blob)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--train", required=True)
    ap.add_argument("--val", required=True)
    ap.add_argument("--tune", help="hard-suite tune records: evaluated after every epoch")
    ap.add_argument("--out", required=True, help=".blf weights")
    ap.add_argument("--work", required=True, help="checkpoint folder")
    ap.add_argument("--hidden", type=int, default=512)
    ap.add_argument("--blocks", type=int, default=2)
    ap.add_argument("--epochs", type=int, default=8)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--joint-weight", type=float, default=5.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--start-from", help="a checkpoint.pt whose weights start this run (fine-tuning: new "
                    "optimiser and schedule)")
    ap.add_argument("--license", default="NON-COMMERCIAL: trained on build/pose_sets/pose_set_all.bps "
                    "(its sources' terms apply, as for assets/prior/gmm8.json)")
    ap.add_argument("--provenance", default="")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    os.makedirs(args.work, exist_ok=True)

    header, xt, yt, _, _ = read_records(args.train)
    _, xv, yv, cv, _ = read_records(args.val)
    kin = Kinematics(header)
    model = Lifter(header["inputs"], args.hidden, args.blocks, header["outputs"])
    model.mean.copy_(torch.from_numpy(xt.mean(0)))
    model.std.copy_(torch.from_numpy(xt.std(0) + 1e-3))
    opt = torch.optim.Adam(model.parameters(), lr=args.lr)
    steps_per_epoch = len(xt) // args.batch
    total = steps_per_epoch * args.epochs
    sched = torch.optim.lr_scheduler.LambdaLR(opt, lambda s: 0.5 * (1 + math.cos(math.pi * min(s, total) / total)))
    epoch0, history = 0, []
    ckpt = os.path.join(args.work, "checkpoint.pt")
    if args.resume and os.path.exists(ckpt):
        st = torch.load(ckpt)
        model.load_state_dict(st["model"]); opt.load_state_dict(st["opt"]); sched.load_state_dict(st["sched"])
        epoch0, history = st["epoch"], st["history"]
        print(f"resumed after epoch {epoch0}", flush=True)
    if args.start_from and not (args.resume and os.path.exists(ckpt)):
        model.load_state_dict(torch.load(args.start_from)["model"])
        history = list(torch.load(args.start_from)["history"])
        print(f"started from {args.start_from}", flush=True)
    names = {0: "detector", 1: "detector-occluded", 2: "studio14", 3: "clean"}
    tune = read_records(args.tune) if args.tune else None
    X, Y = torch.from_numpy(xt), torch.from_numpy(yt)
    for epoch in range(epoch0, args.epochs):
        t0 = time.time()
        g = torch.Generator().manual_seed(args.seed * 1000 + epoch)
        perm = torch.randperm(len(X), generator=g)
        run = 0.0
        for s in range(steps_per_epoch):
            b = perm[s * args.batch:(s + 1) * args.batch]
            out = model(X[b])
            rp, rt = rot6d_to_matrix(out), rot6d_to_matrix(Y[b])
            loss6 = ((out - Y[b]) ** 2).mean()
            lossj = (kin.joints(rp) - kin.joints(rt)).norm(dim=-1).mean()
            loss = loss6 + args.joint_weight * lossj
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            run += loss.item()
            if s % 500 == 499:
                print(f"epoch {epoch + 1} step {s + 1}/{steps_per_epoch} loss {run / 500:.4f} "
                      f"({time.time() - t0:.0f} s)", flush=True)
                run = 0.0
        val = evaluate(model, kin, xv, yv, cv, names)
        rec = {"epoch": epoch + 1, "seconds": round(time.time() - t0, 1),
               "validation": [[r[0], r[1], round(r[2], 1), round(r[3], 1), round(r[4], 1)] for r in val]}
        if tune:
            tr = evaluate(model, kin, tune[1], tune[2], tune[3], names)
            rec["tune"] = [[r[0], r[1], round(r[2], 1), round(r[3], 1), round(r[4], 1)] for r in tr]
        history.append(rec)
        print(json.dumps(rec), flush=True)
        torch.save({"model": model.state_dict(), "opt": opt.state_dict(), "sched": sched.state_dict(),
                    "epoch": epoch + 1, "history": history}, ckpt + ".tmp")
        os.replace(ckpt + ".tmp", ckpt)
        export(model, args.out, header, args, history)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""PyTorch reference networks for the checkpoint parity tests (docs/interop.md).

Written here from the reference notes (reference/mapf-gpt.md §3, mapf-world-release.md §2):
  - MapfGpt: MAPF-GPT's nanoGPT network under its state-dict names (transformer.wte/wpe,
    transformer.h.{i}.ln_1/attn.c_attn/attn.c_proj/ln_2/mlp.c_fc/mlp.c_proj, transformer.ln_f,
    lm_head tied to wte): non-causal, pre-LN without biases, exact GELU, logits at position 255.
  - MapfWorld: the release's FastAndSlow network under its names: the same fast path on a
    shared backbone, plus the world path (own embedding + SRE, RMSNorm blocks with biases and
    RoPE on q and k pairing dimensions (2i, 2i+1), RMSNorm, head with bias).

  generate OUT   writes checkpoints (both formats, two shapes, with and without the
                 torch.compile prefix), 64 observations, the reference logits, and the
                 checkpoints every import must refuse (OUT/refusals.tsv: file, format, message).
  verify OUT     loads every OUT/export-*.pt with torch.load(weights_only=True) into the
                 reference network (strict) and checks its logits against the originals.
"""
import math
import os
import random
import sys
import zipfile

import torch
import torch.nn as nn
import torch.nn.functional as F

torch.set_num_threads(2)
VOCAB, BLOCK = 67, 256


class Block(nn.Module):
    """Pre-LN transformer block of the fast path (LayerNorm weight only, no biases)."""

    def __init__(self, d, heads, mask_buffer=False):
        super().__init__()
        self.heads = heads
        self.ln_1 = nn.LayerNorm(d, elementwise_affine=True)
        self.ln_2 = nn.LayerNorm(d, elementwise_affine=True)
        self.ln_1.bias = None
        self.ln_2.bias = None
        self.attn = nn.Module()
        self.attn.c_attn = nn.Linear(d, 3 * d, bias=False)
        self.attn.c_proj = nn.Linear(d, d, bias=False)
        if mask_buffer:  # what nanoGPT registers when flash attention is unavailable
            self.attn.register_buffer("bias", torch.tril(torch.ones(BLOCK, BLOCK)).view(1, 1, BLOCK, BLOCK))
        self.mlp = nn.Module()
        self.mlp.c_fc = nn.Linear(d, 4 * d, bias=False)
        self.mlp.c_proj = nn.Linear(4 * d, d, bias=False)

    def forward(self, x):
        b, t, d = x.shape
        h = F.layer_norm(x, (d,), self.ln_1.weight, None, 1e-5)
        q, k, v = self.attn.c_attn(h).split(d, dim=2)
        q, k, v = (z.view(b, t, self.heads, d // self.heads).transpose(1, 2) for z in (q, k, v))
        att = torch.softmax(q @ k.transpose(-2, -1) / math.sqrt(d // self.heads), dim=-1)  # no mask
        y = (att @ v).transpose(1, 2).reshape(b, t, d)
        x = x + self.attn.c_proj(y)
        h = F.layer_norm(x, (d,), self.ln_2.weight, None, 1e-5)
        return x + self.mlp.c_proj(F.gelu(self.mlp.c_fc(h)))


class MapfGpt(nn.Module):
    def __init__(self, layers, heads, d, mask_buffer=False):
        super().__init__()
        self.transformer = nn.Module()
        self.transformer.wte = nn.Embedding(VOCAB, d)
        self.transformer.wpe = nn.Embedding(BLOCK, d)
        self.transformer.h = nn.ModuleList([Block(d, heads, mask_buffer) for _ in range(layers)])
        self.transformer.ln_f = nn.LayerNorm(d)
        self.transformer.ln_f.bias = None
        self.lm_head = nn.Linear(d, VOCAB, bias=False)
        self.lm_head.weight = self.transformer.wte.weight

    def forward(self, idx):
        x = self.transformer.wte(idx) + self.transformer.wpe(torch.arange(idx.shape[1]))
        for blk in self.transformer.h:
            x = blk(x)
        x = F.layer_norm(x, (x.shape[-1],), self.transformer.ln_f.weight, None, 1e-5)
        return self.lm_head(x[:, -1, :])[:, :5]


def token_values():
    """The number each token id stands for (ids 0..43), NaN for the others."""
    v = torch.full((VOCAB,), float("nan"))
    v[:41] = torch.arange(-20, 21, dtype=torch.float32)
    v[41], v[42], v[43] = -80.0, -40.0, 40.0
    return v


def polar(x, y):
    return torch.stack([torch.sqrt(x * x + y * y), torch.sin(torch.atan2(y, x)), torch.cos(torch.atan2(y, x))], -1)


class Sre(nn.Module):
    """Spatial relational encoding as the release computes it: window cells by their fixed
    offset, agent offsets 0,1 and 4..9 by the agent's position, 2,3 by its goal, pads zero."""

    def __init__(self, d):
        super().__init__()
        self.linear = nn.Linear(3, d)
        self.register_buffer("vocab_tensor", token_values())

    def forward(self, idx):
        b = idx.shape[0]
        i, j = torch.meshgrid(torch.arange(-5, 6), torch.arange(-5, 6), indexing="ij")
        cells = self.linear(polar(i.reshape(-1).float(), j.reshape(-1).float())).expand(b, -1, -1)
        blocks = idx[:, 121:251].reshape(b, 13, 10)
        vals = torch.nan_to_num(self.vocab_tensor[blocks[:, :, :4]], nan=0.0)
        pos = self.linear(polar(vals[..., 0], vals[..., 1]))
        goal = self.linear(polar(vals[..., 2], vals[..., 3]))
        agents = torch.stack([pos, pos, goal, goal] + [pos] * 6, dim=2).reshape(b, 130, -1)
        return torch.cat([cells, agents, torch.zeros(b, 5, agents.shape[-1])], dim=1)


class RmsNorm(nn.Module):
    def __init__(self, d):
        super().__init__()
        self.weight = nn.Parameter(torch.ones(d))

    def forward(self, x):
        return self.weight * (x / torch.sqrt(x.pow(2).mean(-1, keepdim=True) + 1e-8))


class WorldBlock(nn.Module):
    def __init__(self, d, heads):
        super().__init__()
        self.heads, self.hd = heads, d // heads
        self.ln1, self.ln2 = RmsNorm(d), RmsNorm(d)
        self.attn = nn.Module()
        self.attn.qkv_proj = nn.Linear(d, 3 * d)
        self.attn.out_proj = nn.Linear(d, d)
        self.attn.register_buffer("inv_freq", 1.0 / (10000 ** (torch.arange(0, self.hd, 2).float() / self.hd)))
        self.ff = nn.Module()
        self.ff.feed = nn.Sequential(nn.Linear(d, 4 * d), nn.GELU(), nn.Linear(4 * d, d))

    def rope(self, x):  # rotate pairs (2i, 2i+1) by position * inv_freq[i]
        ang = torch.arange(x.shape[2]).float()[:, None] * self.attn.inv_freq[None, :]
        a, b = x[..., 0::2], x[..., 1::2]
        return torch.stack([a * ang.cos() - b * ang.sin(), a * ang.sin() + b * ang.cos()], -1).flatten(-2)

    def forward(self, x):
        bsz, t, d = x.shape
        qkv = self.attn.qkv_proj(self.ln1(x)).view(bsz, t, 3, self.heads, self.hd)
        q, k, v = (qkv[:, :, n].transpose(1, 2) for n in range(3))
        q, k = self.rope(q), self.rope(k)
        att = torch.softmax(q @ k.transpose(-2, -1) / math.sqrt(self.hd), dim=-1)
        x = x + self.attn.out_proj((att @ v).transpose(1, 2).reshape(bsz, t, d))
        return x + self.ff.feed(self.ln2(x))


class MapfWorld(nn.Module):
    def __init__(self, d, layers, heads, world_layers, world_heads):
        super().__init__()
        self.fast_token_embedding = nn.Embedding(VOCAB, d)
        self.fast_position_embedding = nn.Embedding(BLOCK, d)
        self.shared_backbone = nn.Sequential(*[Block(d, heads) for _ in range(layers)])
        self.fast_norm = nn.LayerNorm(d)
        self.fast_norm.bias = None
        self.lm_head = nn.Linear(d, VOCAB, bias=False)
        self.lm_head.weight = self.fast_token_embedding.weight
        self.world_token_embedding = nn.Embedding(VOCAB, d)
        self.world_position_encoding = Sre(d)
        self.world_branch = nn.Sequential(*[WorldBlock(d, world_heads) for _ in range(world_layers)])
        self.world_norm = RmsNorm(d)
        self.world_head = nn.Linear(d, VOCAB)

    def forward(self, idx):
        fast = self.fast_token_embedding(idx) + self.fast_position_embedding(torch.arange(idx.shape[1]))
        fast = self.shared_backbone(fast)
        fast = F.layer_norm(fast, (fast.shape[-1],), self.fast_norm.weight, None, 1e-5)
        world = self.world_token_embedding(idx) + self.world_position_encoding(idx)
        world = self.world_head(self.world_norm(self.world_branch(self.shared_backbone(world))))
        return self.lm_head(fast[:, -1, :])[:, :5], world


def perturb(model, gen):
    """Weights that are not the 0.02 initialisation: every matrix at its own scale, norms
    away from 1, biases non-zero."""
    with torch.no_grad():
        for name, p in model.named_parameters():
            if p.dim() == 1 and ("ln" in name or "norm" in name):
                p.copy_(1.0 + 0.3 * torch.randn(p.shape, generator=gen))
            else:
                scale = 0.02 + 0.25 * torch.rand(1, generator=gen).item()
                p.copy_(scale * torch.randn(p.shape, generator=gen) / math.sqrt(max(1, p.shape[-1] / 64)))


def observations(n, gen):
    """Token lines with the observation's structure: a cost-to-go window, 13 agent blocks
    (some absent), 5 pads; values drawn at random from each region's ids."""
    obs = torch.full((n, 256), 66, dtype=torch.long)
    obs[:, :121] = torch.randint(0, 44, (n, 121), generator=gen)
    for a in range(13):
        base = 121 + 10 * a
        present = torch.rand(n, generator=gen) < (1.0 if a == 0 else 0.6)
        blk = torch.cat([torch.randint(15, 26, (n, 2), generator=gen), torch.randint(0, 44, (n, 2), generator=gen),
                         torch.randint(44, 50, (n, 5), generator=gen), torch.randint(50, 66, (n, 1), generator=gen)], 1)
        obs[:, base:base + 10] = torch.where(present[:, None], blk, obs[:, base:base + 10])
    obs[:8] = torch.randint(0, 67, (8, 256), generator=gen)  # and a few of any ids at all
    return obs


SHAPES = {  # name: (d, backbone layers, heads, world layers, world heads)
    "tiny": (64, 2, 2, 1, 2),
    "small": (160, 5, 5, 4, 4),  # MAPF-GPT-2M's backbone, the release's small (3M) world branch
}


def build(fmt, shape, mask_buffer=False):
    d, layers, heads, wl, wh = SHAPES[shape]
    return MapfGpt(layers, heads, d, mask_buffer) if fmt == "mapf-gpt" else MapfWorld(d, layers, heads, wl, wh)


def checkpoint(fmt, shape, model, prefix, extra_model=None):
    sd = model.state_dict()
    if prefix:
        sd = type(sd)(("_orig_mod." + k, v) for k, v in sd.items())
    if extra_model:
        extra_model(sd, prefix)
    d, layers, heads, wl, wh = SHAPES[shape]
    opt = torch.optim.AdamW(model.parameters(), lr=1e-4)
    if fmt == "mapf-gpt":
        return {"model": sd, "optimizer": opt.state_dict(),
                "model_args": {"n_layer": layers, "n_head": heads, "n_embd": d, "block_size": BLOCK, "bias": False,
                               "vocab_size": VOCAB, "dropout": 0.0},
                "iter_num": 30000, "best_val_loss": torch.tensor(0.25), "config": {"batch_size": 4096, "compile": True}}
    ckpt = {"format_version": 3, "model_layout": "shared_backbone_v1", "objective": "joint_action_world",
            "supervised_heads": ["action", "world"], "model": sd, "optimizer": opt.state_dict(), "step": 500,
            "best_validation_loss": 1.5, "config": {"batch_size": 256, "learning_rate": 6e-4},
            "ranks": [{"rng": {"torch": torch.get_rng_state(), "python": random.getstate()}}]}
    if shape == "small":
        ckpt["config"]["model_size"] = "small"
    return ckpt


def write_tokens(path, obs):
    with open(path, "w") as f:
        for row in obs.tolist():
            f.write(" ".join(map(str, row)) + "\n")


def generate(out):
    gen = torch.Generator().manual_seed(20261221)
    random.seed(7)
    obs = observations(64, gen)
    write_tokens(os.path.join(out, "tokens.txt"), obs)
    for fmt in ("mapf-gpt", "mapf-world"):
        for shape in SHAPES:
            model = build(fmt, shape, mask_buffer=(fmt == "mapf-gpt" and shape == "tiny"))
            perturb(model, gen)
            model.eval()
            with torch.no_grad():
                res = model(obs)
            fast, world = (res, None) if fmt == "mapf-gpt" else res
            stem = os.path.join(out, f"{fmt}-{shape}")
            fast.double().numpy().tofile(stem + ".fast.f64")
            if world is not None:
                world.double().numpy().tofile(stem + ".world.f64")
            for prefix in (False, True):
                torch.save(checkpoint(fmt, shape, model, prefix), stem + ("-compiled" if prefix else "") + ".pt")
    refusals(out, gen)
    published(out)


def published(out):
    """MAPF-GPT's 6M and 85M shapes (reference/mapf-gpt.md §3.2) as their state dicts,
    filled with a constant (only names, shapes and the format matter here)."""
    for layers, heads, d in ((8, 8, 256), (12, 12, 768)):
        shapes = {"transformer.wte.weight": (VOCAB, d), "transformer.wpe.weight": (BLOCK, d),
                  "transformer.ln_f.weight": (d,)}
        for i in range(layers):
            p = f"transformer.h.{i}."
            shapes.update({p + "ln_1.weight": (d,), p + "attn.c_attn.weight": (3 * d, d),
                           p + "attn.c_proj.weight": (d, d), p + "ln_2.weight": (d,),
                           p + "mlp.c_fc.weight": (4 * d, d), p + "mlp.c_proj.weight": (d, 4 * d)})
        sd = {"_orig_mod." + k: torch.full(v, 0.01) for k, v in shapes.items()}
        sd["_orig_mod.lm_head.weight"] = sd["_orig_mod.transformer.wte.weight"]
        args = {"n_layer": layers, "n_head": heads, "n_embd": d, "block_size": BLOCK, "bias": False,
                "vocab_size": VOCAB, "dropout": 0.0}
        torch.save({"model": sd, "model_args": args, "iter_num": 1}, os.path.join(out, f"published-{layers}-{heads}-{d}.pt"))


def refusals(out, gen):
    rows = []

    def save(name, fmt, obj, expect):
        torch.save(obj, os.path.join(out, name))
        rows.append((name, fmt, expect))

    gpt = build("mapf-gpt", "tiny")
    perturb(gpt, gen)
    world = build("mapf-world", "tiny")
    perturb(world, gen)

    def g(edit=None, args=None):
        c = checkpoint("mapf-gpt", "tiny", gpt, False)
        if edit:
            edit(c["model"])
        c["model_args"].update(args or {})
        return c

    def w(edit=None, top=None):
        c = checkpoint("mapf-world", "tiny", world, False)
        if edit:
            edit(c["model"])
        c.update(top or {})
        return c

    def drop(name):
        return lambda sd: sd.pop(name)

    def put(name, value):
        return lambda sd: sd.__setitem__(name, value)

    def nan_at(name):
        def edit(sd):
            t = sd[name].clone()
            t.view(-1)[3] = float("nan")
            sd[name] = t
        return edit

    save("gpt-missing.pt", "mapf-gpt", g(drop("transformer.h.1.mlp.c_fc.weight")),
         "missing tensor transformer.h.1.mlp.c_fc.weight")
    save("gpt-unexpected.pt", "mapf-gpt", g(put("transformer.h.0.attn.extra.weight", torch.zeros(3))),
         "unexpected tensor transformer.h.0.attn.extra.weight")
    save("gpt-shape.pt", "mapf-gpt", g(put("transformer.ln_f.weight", torch.ones(65))),
         "tensor transformer.ln_f.weight has shape [65], expected [64]")
    save("gpt-bias.pt", "mapf-gpt", g(args={"bias": True}), "model_args['bias'] is True")
    save("gpt-bias-tensor.pt", "mapf-gpt", g(put("transformer.h.0.attn.c_attn.bias", torch.zeros(192))),
         "unexpected tensor transformer.h.0.attn.c_attn.bias")
    save("gpt-block.pt", "mapf-gpt", g(args={"block_size": 128}), "model_args['block_size'] is 128")
    save("gpt-vocab.pt", "mapf-gpt", g(args={"vocab_size": 50}), "model_args['vocab_size'] is 50")
    save("gpt-nan.pt", "mapf-gpt", g(nan_at("transformer.h.0.attn.c_proj.weight")),
         "tensor transformer.h.0.attn.c_proj.weight has a non-finite value (nan) at element 3")
    save("gpt-untied.pt", "mapf-gpt", g(put("lm_head.weight", torch.zeros(VOCAB, 64))), "lm_head.weight differs")
    save("gpt-no-args.pt", "mapf-gpt", {"model": gpt.state_dict()}, "no 'model_args'")
    save("gpt-list.pt", "mapf-gpt", [1, 2, 3], "the file holds a list")
    save("gpt-int8.pt", "mapf-gpt", g(put("transformer.ln_f.weight", torch.ones(64, dtype=torch.int8))),
         "has dtype CharStorage")
    save("world-v2.pt", "mapf-world", w(top={"format_version": 2}), "format_version 2")
    save("world-missing.pt", "mapf-world", w(drop("world_head.bias")), "missing tensor world_head.bias")
    save("world-nan.pt", "mapf-world", w(nan_at("world_branch.0.attn.qkv_proj.bias")),
         "tensor world_branch.0.attn.qkv_proj.bias has a non-finite value")
    save("world-shape.pt", "mapf-world", w(put("world_position_encoding.linear.weight", torch.zeros(64, 4))),
         "tensor world_position_encoding.linear.weight has shape [64,4], expected [64,3]")
    save("world-vocab.pt", "mapf-world", w(put("fast_token_embedding.weight", torch.zeros(50, 64))), "vocabulary 50")
    save("world-block.pt", "mapf-world", w(put("fast_position_embedding.weight", torch.zeros(128, 64))), "block_size must be 256")
    save("world-unexpected.pt", "mapf-world", w(put("world_branch.0.attn.extra", torch.zeros(2))),
         "unexpected tensor world_branch.0.attn.extra")
    save("world-freq.pt", "mapf-world", w(put("world_branch.0.attn.inv_freq", torch.ones(16))), "not RoPE base 10000")
    save("world-as-gpt.pt", "mapf-gpt", w(), "no 'model_args'")
    # Files that are not checkpoints at all.
    with open(os.path.join(out, "text.pt"), "w") as f:
        f.write("this is not a checkpoint\n" * 3)
    rows.append(("text.pt", "mapf-gpt", "not a checkpoint"))
    with zipfile.ZipFile(os.path.join(out, "plain.zip"), "w") as z:
        z.writestr("notes/readme.txt", "hello")
    rows.append(("plain.zip", "mapf-gpt", "not a checkpoint: no notes/data.pkl"))
    torch.save(g(), os.path.join(out, "legacy.pt"), _use_new_zipfile_serialization=False)
    rows.append(("legacy.pt", "mapf-gpt", "bare pickle"))
    with zipfile.ZipFile(os.path.join(out, "gpt-missing.pt")) as src, \
            zipfile.ZipFile(os.path.join(out, "deflated.pt"), "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            dst.writestr(item.filename, src.read(item.filename))
    rows.append(("deflated.pt", "mapf-gpt", "is compressed"))
    with open(os.path.join(out, "refusals.tsv"), "w") as f:
        for r in rows:
            f.write("\t".join(r) + "\n")


def verify(out):
    obs = torch.tensor([list(map(int, l.split())) for l in open(os.path.join(out, "tokens.txt"))])
    failures, checked = [], 0
    for name in sorted(os.listdir(out)):
        if not (name.startswith("export-") and name.endswith(".pt")):
            continue
        # export-<format>-<shape>[-anything].pt
        _, fmt_a, fmt_b, shape = name[:-3].split("-")[:4]
        fmt = fmt_a + "-" + fmt_b
        ckpt = torch.load(os.path.join(out, name), map_location="cpu", weights_only=True)
        model = build(fmt, shape)
        if fmt == "mapf-gpt":
            assert ckpt["model_args"]["n_layer"] == SHAPES[shape][1] and ckpt["model_args"]["bias"] is False
            model.load_state_dict(ckpt["model"], strict=True)
        else:
            assert ckpt["format_version"] == 3 and ckpt["objective"] == "joint_action_world"
            model.load_state_dict(ckpt["model"], strict=True)
        model.eval()
        with torch.no_grad():
            res = model(obs)
        fast = res if fmt == "mapf-gpt" else res[0]
        source = "mapf-world" if name.endswith("-from-world.pt") else fmt  # a world model's fast path alone
        want = torch.from_numpy(__import__("numpy").fromfile(os.path.join(out, f"{source}-{shape}.fast.f64")).reshape(-1, 5))
        diff = (fast.double() - want).abs().max().item()
        line = f"{name}: torch.load(weights_only=True) + strict load_state_dict ok, fast max|diff| {diff:.3g}"
        if fmt == "mapf-world":
            wantw = torch.from_numpy(__import__("numpy").fromfile(os.path.join(out, f"{fmt}-{shape}.world.f64")))
            dw = (res[1].double().reshape(-1) - wantw).abs().max().item()
            line += f", world max|diff| {dw:.3g}"
            diff = max(diff, dw)
        print(line)
        checked += 1
        if diff > 1e-5:
            failures.append(name)
    if failures or checked == 0:
        print("FAILED:", failures or "no export-*.pt files")
        sys.exit(1)


if __name__ == "__main__":
    {"generate": generate, "verify": verify}[sys.argv[1]](sys.argv[2])

"""The embedded default backbone: a small lerobot ACT policy trained from scratch on CPU.

Its inputs are the joint state and the visible scene state only (no images, forces, torques
or hidden parameters); chunk size 50. The checkpoint is a plain lerobot policy folder (policy,
pre- and post-processors), used as ``lerobot:CKPT`` everywhere else.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from dataset.features import ACTION, ENV_STATE, STATE
from dataset.lerobot_root import open_dataset
from teleop.errors import OutputExistsError


@dataclass(frozen=True)
class BackboneTrainConfig:
    steps: int = 6000
    """About 9 minutes on this CPU at the default size (measured: 6,000 steps in 8 min 49 s)."""
    batch_size: int = 64
    lr: float = 1e-4
    chunk_size: int = 50
    dim_model: int = 128
    heads: int = 4
    feedforward: int = 512
    encoder_layers: int = 2
    seed: int = 0


class _Chunks(torch.utils.data.Dataset):
    """(state, env state, 50-step action chunk with padding flags) from the parquet columns,
    without decoding the videos the backbone does not read."""

    def __init__(self, ds, chunk: int) -> None:
        rows = ds.hf_dataset.with_format("numpy")
        self.state = np.asarray(rows[STATE], dtype=np.float32)
        self.env = np.asarray(rows[ENV_STATE], dtype=np.float32)
        self.action = np.asarray(rows[ACTION], dtype=np.float32)
        self.episode = np.asarray(rows["episode_index"])
        self.chunk = chunk
        ends = {}
        for i, e in enumerate(self.episode):
            ends[int(e)] = i
        self.end = np.array([ends[int(e)] for e in self.episode])

    def __len__(self) -> int:
        return len(self.state)

    def __getitem__(self, i: int) -> dict:
        idx = np.arange(i, i + self.chunk)
        pad = idx > self.end[i]
        idx = np.minimum(idx, self.end[i])
        return {
            STATE: self.state[i],
            ENV_STATE: self.env[i],
            ACTION: self.action[idx],
            "action_is_pad": pad,
        }


def train_backbone(
    root: str | Path,
    out: str | Path,
    cfg: BackboneTrainConfig,
    *,
    repo_id: str = "local/vtb",
    progress: bool = True,
) -> dict:
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.factory import make_policy, make_pre_post_processors
    from lerobot.utils.feature_utils import dataset_to_policy_features

    root, out = Path(root), Path(out)
    if out.exists():
        raise OutputExistsError(out)
    ds = open_dataset(root, repo_id)
    torch.manual_seed(cfg.seed)
    feats = dataset_to_policy_features(ds.meta.features)
    act = ACTConfig(
        chunk_size=cfg.chunk_size,
        n_action_steps=cfg.chunk_size,
        dim_model=cfg.dim_model,
        n_heads=cfg.heads,
        dim_feedforward=cfg.feedforward,
        n_encoder_layers=cfg.encoder_layers,
        n_decoder_layers=1,
        use_vae=False,
        pretrained_backbone_weights=None,
        device="cpu",
        push_to_hub=False,
        optimizer_lr=cfg.lr,
    )
    act.input_features = {k: feats[k] for k in (STATE, ENV_STATE)}  # never forces or images
    policy = make_policy(act, ds_meta=ds.meta)
    pre, post = make_pre_post_processors(act, dataset_stats=ds.meta.stats)
    data = _Chunks(ds, cfg.chunk_size)
    loader = torch.utils.data.DataLoader(
        data,
        batch_size=cfg.batch_size,
        shuffle=True,
        generator=torch.Generator().manual_seed(cfg.seed),
        drop_last=len(data) > cfg.batch_size,
    )
    optimizer = torch.optim.AdamW(policy.parameters(), lr=cfg.lr, weight_decay=1e-4)
    policy.train()
    step, loss_value = 0, float("nan")
    bar = tqdm(total=cfg.steps, desc="train-backbone", disable=not progress)
    while step < cfg.steps:
        for batch in loader:
            loss, _ = policy.forward(pre(batch))
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(policy.parameters(), 10.0)
            optimizer.step()
            step += 1
            loss_value = float(loss.detach())
            bar.update(1)
            bar.set_postfix(loss=f"{loss_value:.4f}")
            if step >= cfg.steps:
                break
    bar.close()
    tmp = out.with_name(out.name + ".partial")
    shutil.rmtree(tmp, ignore_errors=True)
    policy.save_pretrained(tmp)
    pre.save_pretrained(tmp)
    post.save_pretrained(tmp)
    summary = {
        "steps": step,
        "final_loss": loss_value,
        "dataset": str(root.resolve()),
        "inputs": [STATE, ENV_STATE],
        "chunk_size": cfg.chunk_size,
        "parameters": sum(p.numel() for p in policy.parameters()),
    }
    (tmp / "vtb_backbone.json").write_text(json.dumps(summary, indent=1))
    tmp.rename(out)
    return summary

"""The adapter model: parameter count, identity at init, shapes, bounds, the step input."""

import numpy as np
import pytest
import torch

from adapter.config import AdapterConfig
from adapter.model import ResidualAdapter, parameter_count
from core.errors import ConfigError


def test_default_has_0_98m_parameters_within_2_percent() -> None:
    assert parameter_count(ResidualAdapter(AdapterConfig())) == pytest.approx(0.98e6, rel=0.02)


def _inputs(cfg: AdapterConfig, g: int = 3, s: int = 4):
    torch.manual_seed(0)
    chunks = torch.randn(g, cfg.horizon, cfg.action_dim)
    group = torch.arange(g).repeat_interleave(s)
    forces = torch.randn(g * s, cfg.window, cfg.force_dim) * 10
    step = torch.randint(0, cfg.horizon, (g * s,))
    return chunks, group, forces, step


def test_identity_at_init_and_shapes() -> None:
    cfg = AdapterConfig()
    model = ResidualAdapter(cfg)
    out = model(*_inputs(cfg))
    assert out.shape == (12, cfg.action_dim)
    assert torch.count_nonzero(out) == 0  # zero-initialised output layer: a_exe = a_k


def test_residual_is_bounded_by_the_data_scale() -> None:
    cfg = AdapterConfig()
    model = ResidualAdapter(cfg)
    scale = torch.linspace(0.01, 0.08, cfg.action_dim)
    model.set_statistics(
        {
            "chunk": {"mean": [0.0] * 8, "std": [1.0] * 8},
            "forces": {"mean": [0.0] * 7, "std": [1.0] * 7},
            "target_abs_p99_contact": scale.tolist(),
        }
    )
    with torch.no_grad():
        for p in model.decoder[-1].parameters():
            p.fill_(50.0)  # saturate on purpose
    out = model(*_inputs(cfg))
    assert torch.all(out.abs() <= scale + 1e-7)
    assert torch.allclose(out.abs().max(0).values, scale, rtol=1e-3)


def test_encode_once_then_refine_equals_the_training_form() -> None:
    cfg = AdapterConfig()
    model = ResidualAdapter(cfg).eval()
    with torch.no_grad():
        for p in model.decoder[-1].parameters():
            p.normal_(0.0, 0.1)
        chunks, group, forces, step = _inputs(cfg)
        batched = model(chunks, group, forces, step)
        z_a = model.encode_chunk(chunks)
        one_by_one = torch.stack(
            [
                model.residual(
                    z_a[group[i]][None],
                    forces[i][None],
                    step[i][None],
                    chunks[group[i], step[i]][None],
                )[0]
                for i in range(len(step))
            ]
        )
    assert torch.allclose(batched, one_by_one, atol=1e-5)


def test_without_the_step_input_the_decoder_cannot_tell_steps_apart() -> None:
    cfg = AdapterConfig(step_dim=0)
    model = ResidualAdapter(cfg).eval()
    with torch.no_grad():
        for p in model.decoder[-1].parameters():
            p.normal_(0.0, 0.1)
        chunk = torch.zeros(1, cfg.horizon, cfg.action_dim)  # the same action at every step
        forces = torch.zeros(2, cfg.window, cfg.force_dim)
        out = model(chunk, torch.zeros(2, dtype=torch.long), forces, torch.tensor([3, 40]))
    assert torch.allclose(out[0], out[1])
    assert np.isfinite(out.numpy()).all()


@pytest.mark.parametrize("patch", [1, 5])
def test_cls_only_last_layer_matches_the_full_encoder(patch: int) -> None:
    cfg = AdapterConfig(force_patch=patch)
    encoder = ResidualAdapter(cfg).force_encoder.eval()
    x = torch.randn(3, cfg.window, cfg.force_dim)
    tokens = x.reshape(3, cfg.window // patch, cfg.force_dim * patch)
    tokens = torch.cat([encoder.cls.expand(3, -1, -1), encoder.embed(tokens)], dim=1)
    with torch.no_grad():
        full = encoder.norm(encoder.encoder(tokens + encoder.position)[:, 0])
        assert torch.allclose(encoder(x), full, atol=1e-5)


def test_force_patches_must_divide_the_window() -> None:
    with pytest.raises(ConfigError, match="divisor of window 50"):
        AdapterConfig(force_patch=7)

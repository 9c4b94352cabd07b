"""The VRNN's sampler (vrnn.md §5) as batched matrix products, in float64 or float32.

`Network(weights, dtype)` prepares the state_dict once, so that one step of the B = 16
samples is eleven matrix products and about thirty elementwise calls:

* the samples are columns: every activation is a C-contiguous `(features, B)` array, a layer
  is `W @ x` with the state_dict's own `(out, in)` weights, and the row blocks of a stacked
  product are contiguous (numpy's elementwise calls on strided blocks cost three times more);
* every layer is *augmented*: its bias is an extra input column, fed by a row of ones at the
  end of each activation, and it has an extra output row that is 1 (ReLU keeps it), so a
  layer is one product, bias included;
* the weights of concatenated inputs are split by input block, and products that share an
  input are stacked: `top` (h1 before the step) -> [prior (or encoder) layer 0 | the
  decoder's `top` part | GRU layer 1's hidden gates]; `phi_z` -> [the decoder's `phi_z` part |
  GRU layer 0's input gates]; h0 after the step -> [GRU layer 1's input gates | GRU layer 0's
  hidden gates of the next step];
* the GRU's reset and update rows are negated, so that exp of the summed gates is exp(-x) of
  the logistic 1 / (1 + exp(-x)); the new gate's hidden bias stays inside r * (W_hn h + b_hn),
  as PyTorch computes it; the log-variance heads are halved, so the standard deviation is one
  exp. Negating and halving are exact in floating point.

In the encoder phase the input embedding and its products are computed for the six steps at
once. The arithmetic is the release's up to the order of additions: in float64 the samples
match the release run in float64 to ~1e-11 px.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import DTypeLike, NDArray

__all__ = ["ENCODER_STEPS", "HIDDEN", "STEPS", "X_DIM", "Z_DIM", "Network"]

X_DIM, Z_DIM, HIDDEN = 8, 6, 64
STEPS = 120  # output steps sampled (seq_len at deployment)
ENCODER_STEPS = 6  # H // skip = 30 // 5, computed at load time and never updated (§5)
H, GATES = HIDDEN, 3 * HIDDEN
# row blocks of the product of `top`: layer 0 of the prior or the encoder with its ones row,
# the decoder's part, GRU 1's hidden gates
TOP_DEC = slice(H + 1, 2 * H + 1)
TOP_GATES = slice(2 * H + 1, 2 * H + 1 + GATES)


def _w(w: Mapping[str, NDArray], key: str) -> NDArray:
    return np.asarray(w[key], dtype=np.float64)


def _aug(weight: NDArray, bias: NDArray | None, ones: bool = True) -> NDArray:
    """`(out, in)` -> `(out [+ 1], in + 1)`: the bias as the last column (it meets the input's
    row of ones); with `ones`, an extra output row that is 1."""
    n_out, n_in = weight.shape
    out = np.zeros((n_out + int(ones), n_in + 1))
    out[:n_out, :n_in] = weight
    if bias is not None:
        out[:n_out, n_in] = bias
    if ones:
        out[n_out, n_in] = 1.0
    return out


def _gates(weight: NDArray, bias: NDArray | None) -> NDArray:
    """GRU gate weights `(192, in)` augmented with their bias, reset and update rows negated."""
    out = _aug(weight, bias, ones=False)
    out[: 2 * H] *= -1.0
    return out


def _heads(w: Mapping[str, NDArray], name: str) -> NDArray:
    """[mean; logvar / 2] heads `(12, 65)` of the encoder or the prior."""
    weight = np.vstack([_w(w, f"{name}_mean.weight"), _w(w, f"{name}_std.weight")])
    bias = np.concatenate([_w(w, f"{name}_mean.bias"), _w(w, f"{name}_std.bias")])
    out = _aug(weight, bias, ones=False)
    out[Z_DIM:] *= 0.5
    return out


class Network:
    """The VRNN's layers from a state_dict, ready for `sample`.

    Args:
        weights: state_dict tensors by key (shapes as in the data README), any float dtype.
        dtype: the precision of every product and activation (float64 or float32).
    """

    def __init__(self, weights: Mapping[str, NDArray], dtype: DTypeLike = np.float64) -> None:
        self.dtype = np.dtype(dtype)
        self.weights = w = weights
        enc0, dec0, ih0 = _w(w, "enc.0.weight"), _w(w, "dec.0.weight"), _w(w, "gru.weight_ih_l0")
        hh1 = _gates(_w(w, "gru.weight_hh_l1"), _w(w, "gru.bias_hh_l1"))
        dec_top = _aug(dec0[:, H:], _w(w, "dec.0.bias"), ones=False)
        p = {
            # plain: the encoder phase's six input rows at once
            "ex0": _w(w, "emb_x.0.weight"),
            "ex0_b": _w(w, "emb_x.0.bias")[:, None],
            "ex2": _w(w, "emb_x.2.weight"),
            "ex2_b": _w(w, "emb_x.2.bias")[:, None],
            "enc0_x": enc0[:, :H],
            "enc0_b": _w(w, "enc.0.bias")[:, None],
            "ih0_x": _gates(ih0[:, :H], None)[:, :H],
            # augmented: one product per layer and step
            "top_enc": np.vstack([_aug(enc0[:, H:], None), dec_top, hh1]),
            "top_prior": np.vstack(
                [_aug(_w(w, "prior.0.weight"), _w(w, "prior.0.bias")), dec_top, hh1]
            ),
            "enc2": _aug(_w(w, "enc.2.weight"), _w(w, "enc.2.bias")),
            "enc_heads": _heads(w, "enc"),
            "prior2": _aug(_w(w, "prior.2.weight"), _w(w, "prior.2.bias")),
            "prior_heads": _heads(w, "prior"),
            "ez0": _aug(_w(w, "emb_z.0.weight"), _w(w, "emb_z.0.bias")),
            "phiz": np.vstack(
                [_aug(dec0[:, :H], None, ones=False), _gates(ih0[:, H:], _w(w, "gru.bias_ih_l0"))]
            ),
            "dec2": _aug(_w(w, "dec.2.weight"), _w(w, "dec.2.bias")),
            "ex0_aug": _aug(_w(w, "emb_x.0.weight"), _w(w, "emb_x.0.bias")),
            "ex2_aug": _aug(_w(w, "emb_x.2.weight"), _w(w, "emb_x.2.bias")),
            "ih0_x_aug": _gates(ih0[:, :H], None),
            "h0": np.vstack(
                [
                    _gates(_w(w, "gru.weight_ih_l1"), _w(w, "gru.bias_ih_l1")),
                    _gates(_w(w, "gru.weight_hh_l0"), _w(w, "gru.bias_hh_l0")),
                ]
            ),
        }
        self.p = {k: np.ascontiguousarray(v, dtype=self.dtype) for k, v in p.items()}

    def _encoder_inputs(self, x: NDArray) -> tuple[NDArray, NDArray]:
        """For the six encoder steps, from x `(B, 30, 8)`: encoder layer 0's input part with
        its bias and a zero ones row `(6, 65, B)`, and GRU 0's input gates from phi_x
        `(6, 192, B)`."""
        p = self.p
        xt = np.ascontiguousarray(x[:, :ENCODER_STEPS].transpose(1, 2, 0))  # (6, 8, B)
        a = np.maximum(p["ex0"] @ xt + p["ex0_b"], 0.0)
        phi_x = np.maximum(p["ex2"] @ a + p["ex2_b"], 0.0)
        enc_x = np.zeros((ENCODER_STEPS, H + 1, x.shape[0]), self.dtype)
        enc_x[:, :H] = p["enc0_x"] @ phi_x + p["enc0_b"]
        return enc_x, p["ih0_x"] @ phi_x

    def sample(self, x: NDArray, eps: NDArray) -> NDArray:
        """Sample 120 steps from the histories `x` `(B, 30, 8)` with noise `eps` `(120, B, 6)`.

        Returns `(B, 120, 8)` in `self.dtype`: output step t is the decoder's output at step t
        (the first six read x[:, 0..5] through the encoder; the rest feed back their output).
        """
        p, dt = self.p, self.dtype
        x = np.asarray(x, dtype=dt)
        B = x.shape[0]
        if x.shape[1:] != (30, X_DIM) or np.shape(eps) != (STEPS, B, Z_DIM):
            got = f"{x.shape}, {np.shape(eps)}"
            raise ValueError(f"sample: expected x (B, 30, 8) and eps (120, B, 6), got {got}")
        eps_t = np.ascontiguousarray(np.asarray(eps, dtype=dt).transpose(0, 2, 1))  # (120, 6, B)
        enc_x, gi_x = self._encoder_inputs(x)
        # activations (features, B); the augmented ones end in a row of ones
        top, h0, z, dh = (np.zeros((n + 1, B), dt) for n in (H, H, Z_DIM, H))
        for buf in (top, h0, z, dh):
            buf[-1] = 1.0
        a = np.empty((p["top_prior"].shape[0], B), dt)
        l2, pz, e0, e1 = (np.empty((H + 1, B), dt) for _ in range(4))
        ml, std = np.empty((2 * Z_DIM, B), dt), np.empty((Z_DIM, B), dt)
        zz, gi0 = np.empty((H + GATES, B), dt), np.empty((GATES, B), dt)
        hh = p["h0"] @ h0  # (384, B): GRU 1 input gates | GRU 0 hidden gates (h0 = 0)
        out = np.empty((STEPS, X_DIM + 1, B), dt)
        zeros, ones = np.zeros((H + 1, B), dt), np.ones((2 * H, B), dt)
        s, n = np.empty((2 * H, B), dt), np.empty((H, B), dt)
        layer0, dec_top, gh1 = a[: H + 1], a[TOP_DEC], a[TOP_GATES]
        mean, half_logvar, zs = ml[:Z_DIM], ml[Z_DIM:], z[:Z_DIM]
        zz_dec, zz_gates, dh_h = zz[:H], zz[H:], dh[:H]
        gi1, gh0, h0_h, top_h = hh[:GATES], hh[GATES:], h0[:H], top[:H]
        scratch = (s, n, ones)
        for t in range(STEPS):
            if t < ENCODER_STEPS:
                np.dot(p["top_enc"], top, out=a)
                layer0 += enc_x[t]
                np.maximum(layer0, zeros, out=layer0)
                np.dot(p["enc2"], layer0, out=l2)
                np.maximum(l2, zeros, out=l2)
                np.dot(p["enc_heads"], l2, out=ml)
            else:
                np.dot(p["top_prior"], top, out=a)
                np.maximum(layer0, zeros, out=layer0)
                np.dot(p["prior2"], layer0, out=l2)
                np.maximum(l2, zeros, out=l2)
                np.dot(p["prior_heads"], l2, out=ml)
            np.exp(half_logvar, out=std)
            np.multiply(std, eps_t[t], out=zs)
            zs += mean
            np.dot(p["ez0"], z, out=pz)
            np.maximum(pz, zeros, out=pz)
            np.dot(p["phiz"], pz, out=zz)
            np.add(zz_dec, dec_top, out=dh_h)
            np.maximum(dh_h, zeros[:H], out=dh_h)
            np.dot(p["dec2"], dh, out=out[t])
            if t < ENCODER_STEPS:
                np.add(gi_x[t], zz_gates, out=gi0)
            else:  # the whole output fed back through emb_x
                np.dot(p["ex0_aug"], out[t], out=e0)
                np.maximum(e0, zeros, out=e0)
                np.dot(p["ex2_aug"], e0, out=e1)
                np.maximum(e1, zeros, out=e1)
                np.dot(p["ih0_x_aug"], e1, out=gi0)
                gi0 += zz_gates
            _gru(gi0, gh0, h0_h, *scratch)
            np.dot(p["h0"], h0, out=hh)
            _gru(gi1, gh1, top_h, *scratch)
        return np.ascontiguousarray(out[:, :X_DIM].transpose(2, 0, 1))


def _gru(gi: NDArray, gh: NDArray, h: NDArray, s: NDArray, n: NDArray, ones: NDArray) -> None:
    """One GRU cell (PyTorch's), in place: `h` `(64, B)` becomes the new state.

    `gi`, `gh` `(192, B)` are the input and hidden gates with their biases, the reset and
    update rows negated; `s` `(128, B)` and `n` `(64, B)` are scratch, `ones` `(128, B)` ones.
    With e = exp(-x): r = 1 / (1 + e_r), u = 1 / (1 + e_u), n = tanh(gi_n + r gh_n) and
    h' = (1 - u) n + u h = n + (h - n) / (1 + e_u).
    """
    np.add(gi[: 2 * H], gh[: 2 * H], out=s)
    np.exp(s, out=s)
    s += ones
    np.divide(gh[2 * H :], s[:H], out=n)
    n += gi[2 * H :]
    np.tanh(n, out=n)
    h -= n
    h /= s[H:]
    h += n

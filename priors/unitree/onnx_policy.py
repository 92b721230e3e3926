"""An exported MLP policy (``policy.onnx``) rebuilt as a torch module with the same weights.

Unitree RL Lab exports rsl-rl actors as a chain of Gemm layers and activations. Reading the weights
with the ``onnx`` package (no runtime) gives a torch module on any device, inside the controller's
autograd graph. Anything but a single chain of supported operators is refused by name.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch import nn


def _activation(node) -> nn.Module:
    import onnx

    attrs = {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}
    if node.op_type == "Elu":
        return nn.ELU(alpha=attrs.get("alpha", 1.0))
    if node.op_type == "LeakyRelu":
        return nn.LeakyReLU(negative_slope=attrs.get("alpha", 0.01))
    return {"Relu": nn.ReLU, "Tanh": nn.Tanh, "Sigmoid": nn.Sigmoid}[node.op_type]()


ACTIVATIONS = ("Elu", "LeakyRelu", "Relu", "Tanh", "Sigmoid")


class OnnxMLP(nn.Sequential):
    """obs [..., input_size] -> action [..., output_size]; the layers of the ONNX graph in order."""

    def __init__(self, layers: list[nn.Module], path: Path):
        super().__init__(*layers)
        linear = [m for m in layers if isinstance(m, nn.Linear)]
        self.input_size = linear[0].in_features
        self.output_size = linear[-1].out_features
        self.source = path


def load_onnx_mlp(path: str | Path) -> OnnxMLP:
    """The float32 torch module equivalent to the ONNX file at ``path``."""
    import onnx
    from onnx import numpy_helper

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"ONNX policy not found: {path}")
    graph = onnx.load(str(path)).graph
    if len(graph.input) != 1 or len(graph.output) != 1:
        raise ValueError(f"{path}: expected one input and one output, got {len(graph.input)} and {len(graph.output)}")
    weights = {t.name: numpy_helper.to_array(t) for t in graph.initializer}
    layers: list[nn.Module] = []
    value = graph.input[0].name
    for node in graph.node:
        data = [i for i in node.input if i not in weights]
        if data != [value]:
            raise ValueError(f"{path}: node {node.name or node.op_type} reads {data}, expected only {value!r}: "
                             "the graph is not a single chain")
        if node.op_type == "Gemm":
            layers.append(_gemm(node, weights, path))
        elif node.op_type in ACTIVATIONS:
            layers.append(_activation(node))
        else:
            raise ValueError(f"{path}: unsupported ONNX operator {node.op_type!r}; expected Gemm or one of {ACTIVATIONS}")
        value = node.output[0]
    if value != graph.output[0].name:
        raise ValueError(f"{path}: the chain ends in {value!r}, not the graph output {graph.output[0].name!r}")
    if not any(isinstance(m, nn.Linear) for m in layers):
        raise ValueError(f"{path}: expected at least one Gemm layer, found none")
    return OnnxMLP(layers, path)


def _gemm(node, weights: dict[str, np.ndarray], path: Path) -> nn.Linear:
    """Gemm: Y = alpha * A' B' + beta * C with A the data, B the weight, C the bias (A' = A when transA = 0)."""
    import onnx

    attrs = {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}
    if attrs.get("transA", 0):
        raise ValueError(f"{path}: Gemm {node.name} transposes its data input (transA=1), which an MLP layer never does")
    w = weights[node.input[1]]
    w = w if attrs.get("transB", 0) else w.T  # nn.Linear keeps [out, in]
    alpha, beta = attrs.get("alpha", 1.0), attrs.get("beta", 1.0)
    bias = weights[node.input[2]] if len(node.input) > 2 and node.input[2] else np.zeros(w.shape[0])
    layer = nn.Linear(w.shape[1], w.shape[0])
    with torch.no_grad():
        layer.weight.copy_(torch.from_numpy(np.ascontiguousarray(alpha * w, dtype=np.float32)))
        layer.bias.copy_(torch.from_numpy(np.ascontiguousarray(beta * np.broadcast_to(bias, (w.shape[0],)), dtype=np.float32)))
    return layer

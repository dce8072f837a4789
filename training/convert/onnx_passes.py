"""Small ONNX graph clean-ups for the converters (the TorchScript exporter leaves F.pad messy)."""

from __future__ import annotations

import numpy as np


def fold_constants(m):
    """Evaluate every node whose inputs are all constants (the legacy exporter leaves F.pad's pads
    as a small Constant/Reshape/Slice/Concat subgraph) and store the results as initializers."""
    import onnx
    from onnx import numpy_helper
    from onnx.reference import ReferenceEvaluator

    g = m.graph
    const = {i.name: numpy_helper.to_array(i) for i in g.initializer}
    keep = []
    for node in g.node:
        if node.op_type == "Constant":
            const[node.output[0]] = numpy_helper.to_array(node.attribute[0].t)
            continue
        if node.input and all(i == "" or i in const for i in node.input) and node.op_type != "Pad":
            sub = onnx.helper.make_graph(
                [node], "fold",
                [onnx.helper.make_tensor_value_info(i, onnx.helper.np_dtype_to_tensor_dtype(const[i].dtype), const[i].shape)
                 for i in node.input if i],
                [onnx.helper.make_tensor_value_info(o, onnx.TensorProto.UNDEFINED, None) for o in node.output])
            model = onnx.helper.make_model(sub, opset_imports=m.opset_import)
            for name, val in zip(node.output, ReferenceEvaluator(model).run(None, {i: const[i] for i in node.input if i})):
                const[name] = np.asarray(val)
            continue
        keep.append(node)
    needed = {i for n in keep for i in n.input} | {o.name for o in g.output}
    del g.node[:]
    g.node.extend(keep)
    del g.initializer[:]
    g.initializer.extend(numpy_helper.from_array(v, k) for k, v in const.items() if k in needed)
    return m


def fold_pads(m):
    """Pad -> Conv (pad value 0) or Pad -> MaxPool (pad value -inf), spatial pads only, becomes one
    Conv / MaxPool with asymmetric `pads` (ONNX allows them; PyTorch's modules do not)."""
    from onnx import helper, numpy_helper

    g = m.graph
    init = {i.name: numpy_helper.to_array(i) for i in g.initializer}
    consumers: dict[str, list] = {}
    for n in g.node:
        for i in n.input:
            consumers.setdefault(i, []).append(n)
    drop = []
    for pad in [n for n in g.node if n.op_type == "Pad"]:
        users = consumers.get(pad.output[0], [])
        mode = next((helper.get_attribute_value(a) for a in pad.attribute if a.name == "mode"), b"constant")
        value = init.get(pad.input[2]) if len(pad.input) > 2 and pad.input[2] else None
        pads = init.get(pad.input[1])
        fill = 0.0 if value is None else float(np.asarray(value).reshape(-1)[0])
        if len(users) != 1 or mode != b"constant" or pads is None or pads[[0, 1, 4, 5]].any():
            continue
        if not ((users[0].op_type == "Conv" and fill == 0.0) or (users[0].op_type == "MaxPool" and fill == -np.inf)):
            continue
        conv = users[0]
        old = next((helper.get_attribute_value(a) for a in conv.attribute if a.name == "pads"), [0, 0, 0, 0])
        new = [int(pads[2]) + old[0], int(pads[3]) + old[1], int(pads[6]) + old[2], int(pads[7]) + old[3]]
        attrs = [a for a in conv.attribute if a.name != "pads"]
        del conv.attribute[:]
        conv.attribute.extend(attrs + [helper.make_attribute("pads", new)])
        conv.input[0] = pad.input[0]
        drop.append(pad)
    for n in drop:
        g.node.remove(n)
    needed = {i for n in g.node for i in n.input}
    kept = [i for i in g.initializer if i.name in needed]
    del g.initializer[:]
    g.initializer.extend(kept)
    return m

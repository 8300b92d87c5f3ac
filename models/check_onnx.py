"""Check that an exported ONNX model has the stock YOLOv8 detect layout.

Checks: input `images` 1x3xHxW, output `output0` 1x(4+nc)xN with N = sum (H/s)*(W/s) over strides
8/16/32, a Concat whose output feeds a Split with sizes [64, nc], metadata names/stride/task/imgsz;
and that OpenCV 4.6 rejects the full graph (parseBias on the decode Add) like a stock export does.
With --cv2-cut it also loads the graph cut at that Concat with cv2.dnn and runs it.

Usage: /usr/bin/python3 models/check_onnx.py MODEL.onnx [--cv2]
"""
from __future__ import annotations

import argparse
import ast
import os
import sys

import numpy as np
import onnx
from onnx import numpy_helper


def dims(vi):
    return [d.dim_value if d.HasField("dim_value") else d.dim_param for d in vi.type.tensor_type.shape.dim]


def cut_at(m, output_name: str):
    """Sub-model from `images` to `output_name` (what detect/ loads into OpenCV).

    onnx.utils.Extractor in onnx 1.12 walks the graph without memoisation, which takes minutes
    on this residual network; this is the same backward slice with a visited set."""
    from onnx import helper

    producer = {o: n for n in m.graph.node for o in n.output}
    needed, stack, seen = [], [output_name], set()
    while stack:
        t = stack.pop()
        n = producer.get(t)
        if n is None or id(n) in seen:
            continue
        seen.add(id(n))
        needed.append(n)
        stack.extend(i for i in n.input if i)
    order = {id(n): k for k, n in enumerate(m.graph.node)}
    nodes = sorted(needed, key=lambda n: order[id(n)])
    used = {i for n in nodes for i in n.input}
    inits = [t for t in m.graph.initializer if t.name in used]
    shape = None
    for vi in list(m.graph.value_info) + list(onnx.shape_inference.infer_shapes(m).graph.value_info):
        if vi.name == output_name:
            shape = vi
            break
    out = shape or helper.make_tensor_value_info(output_name, onnx.TensorProto.FLOAT, None)
    g = helper.make_graph(nodes, "cut", list(m.graph.input), [out], inits)
    cut = helper.make_model(g, opset_imports=m.opset_import, producer_name="gapf-cut")
    cut.ir_version = m.ir_version
    return cut


def cut_for_opencv(m):
    """The graph detect/ loads into OpenCV 4.6: cut_at the output of the last Concat that feeds a
    Split (the head's input; OpenCV cannot load the decode after it)."""
    producer = {o: n for n in m.graph.node for o in n.output}
    outs = [n.input[0] for n in m.graph.node
            if n.op_type == "Split" and n.input[0] in producer and producer[n.input[0]].op_type == "Concat"]
    if not outs:
        raise ValueError("no Concat -> Split in the graph: not the YOLOv8 detect layout")
    return cut_at(m, outs[-1])


def check(path: str, use_cv2: bool) -> dict:
    m = onnx.load(path)
    g = m.graph
    meta = {p.key: p.value for p in m.metadata_props}
    names = ast.literal_eval(meta["names"])
    nc = len(names)
    assert [i.name for i in g.input] == ["images"], [i.name for i in g.input]
    assert [o.name for o in g.output] == ["output0"], [o.name for o in g.output]
    in_dims, out_dims = dims(g.input[0]), dims(g.output[0])
    assert in_dims[:2] == [1, 3], in_dims
    h, w = in_dims[2], in_dims[3]
    n = sum((h // s) * (w // s) for s in (8, 16, 32))
    assert out_dims == [1, 4 + nc, n], (out_dims, n)
    assert meta["task"] == "detect" and meta["stride"] == "32" and ast.literal_eval(meta["imgsz"]) == [h, w]

    inits = {t.name: numpy_helper.to_array(t) for t in g.initializer}
    consts = {}
    for node in g.node:
        if node.op_type == "Constant":
            consts[node.output[0]] = numpy_helper.to_array(node.attribute[0].t)
    producer = {o: node for node in g.node for o in node.output}
    split_facts = None
    for node in g.node:
        if node.op_type != "Split":
            continue
        src = producer.get(node.input[0])
        if src is None or src.op_type != "Concat":
            continue
        sizes = None
        for a in node.attribute:
            if a.name == "split":
                sizes = list(a.ints)
        if sizes is None and len(node.input) > 1:  # opset >= 13: sizes are an input
            t = node.input[1]
            sizes = (inits.get(t) if t in inits else consts.get(t)).tolist()
        if sizes == [64, nc]:
            split_facts = {"concat": src.name, "concat_output": src.output[0], "split": node.name}
    assert split_facts, "no Concat -> Split [64, nc]"
    facts = {"input": in_dims, "output0": out_dims, "N": n, "nc": nc, "opset": m.opset_import[0].version,
             **split_facts, "metadata": meta}

    if use_cv2:
        import cv2

        try:
            cv2.dnn.readNetFromONNX(path)
            facts["cv2_full"] = "loaded (unexpected for a stock layout)"
        except cv2.error as e:
            msg = str(e)
            facts["cv2_full"] = "parseBias" if "parseBias" in msg else msg.strip().splitlines()[-1]
        # Cut at the Concat (what detect/ does) and run it.
        cut = cut_at(m, split_facts["concat_output"])
        cut_path = _tmp_save(cut)
        net = cv2.dnn.readNetFromONNX(cut_path)
        os.remove(cut_path)
        net.setInput(np.random.default_rng(0).random((1, 3, h, w), dtype=np.float32))
        out = net.forward()
        facts["cv2_cut_output"] = list(out.shape)
    return facts


def _tmp_save(model) -> str:
    import tempfile

    fd, p = tempfile.mkstemp(suffix=".onnx")
    os.close(fd)
    onnx.save(model, p)
    return p


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("model")
    ap.add_argument("--cv2", action="store_true", help="also check OpenCV 4.6 behaviour")
    args = ap.parse_args()
    facts = check(args.model, args.cv2)
    for k, v in facts.items():
        print(f"{k}: {v}")
    if args.cv2 and facts["cv2_full"] != "parseBias":
        print("FAIL: OpenCV did not reject the full graph with parseBias", file=sys.stderr)
        return 1
    print("OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The detector's weights as an ONNX graph, run by ONNX Runtime.

Why: on two CPU cores ONNX Runtime runs TinyTOP in about half of torch's time (its fused,
pre-packed convolutions), and a mission then never imports torch (seconds of start-up on a
modest machine); torch stays for training and for the ``backend="torch"`` path that the bench
measures beside it. The graph is exported from ``tinytop.pt`` with its batch norms folded and
carries the weights' SHA-256 in its metadata, so a graph that no longer matches the weights
beside it is never used: it is exported again (with torch, once) or the load fails loudly.
"""

from __future__ import annotations

import hashlib
import logging
import tempfile
import warnings
from pathlib import Path

import numpy as np

ONNX = "tinytop.onnx"
WEIGHTS_SHA_KEY = "weights_sha256"
OUTPUTS = ("heatmap", "size", "offset", "mask")
OPSET = 17

log = logging.getLogger(__name__)


def weights_sha256(weights: Path) -> str:
    return hashlib.sha256(weights.read_bytes()).hexdigest()


def export(model, weights: Path, out: Path) -> Path:
    """Write ``model`` (TinyTOP in eval mode, batch norms folded) as an ONNX graph whose
    image height and width are free, stamped with the SHA-256 of ``weights``."""
    import onnx
    import torch

    class _Outputs(torch.nn.Module):
        def __init__(self, inner) -> None:
            super().__init__()
            self.inner = inner

        def forward(self, image):
            out = self.inner(image)
            return tuple(out[k] for k in OUTPUTS)

    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
        # the TorchScript exporter is deprecated; torch.export's needs onnxscript besides,
        # and this one exports TinyTOP (plain convolutions) exactly
        warnings.simplefilter("ignore", DeprecationWarning)
        raw = Path(tmp) / ONNX
        torch.onnx.export(
            _Outputs(model).eval(),
            (torch.zeros(1, 3, 480, 640),),
            str(raw),
            input_names=["image"],
            output_names=list(OUTPUTS),
            dynamic_axes={"image": {2: "height", 3: "width"}},
            opset_version=OPSET,
            dynamo=False,
        )
        graph = onnx.load(str(raw))
    onnx.helper.set_model_props(graph, {WEIGHTS_SHA_KEY: weights_sha256(weights)})
    out.parent.mkdir(parents=True, exist_ok=True)
    onnx.save(graph, str(out))
    return out


class OnnxModel:
    """TinyTOP's forward pass through ONNX Runtime on a fixed number of threads.

    The thread pool does not spin between frames: spinning threads would take the cores the
    physics and the planner need between two detections.
    """

    def __init__(self, path: Path, threads: int) -> None:
        import onnxruntime as ort

        options = ort.SessionOptions()
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = 1
        options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
        options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
        options.add_session_config_entry("session.intra_op.allow_spinning", "0")
        options.log_severity_level = 3
        self.session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
        self.path = path
        #: the weights' SHA-256 the graph was exported from (None: not stamped)
        self.weights_sha = self.session.get_modelmeta().custom_metadata_map.get(WEIGHTS_SHA_KEY)

    def __call__(self, image: np.ndarray) -> dict[str, np.ndarray]:
        """``image``: (1, 3, H, W) float32 in [0, 1], H and W multiples of 32."""
        outputs = self.session.run(None, {"image": image})
        return dict(zip(OUTPUTS, outputs, strict=True))


def load(model_dir: Path, weights: Path, threads: int, build_model) -> OnnxModel:
    """The folder's ONNX graph, exported again first when it is missing or was made from
    other weights; ``build_model()`` gives the folded TinyTOP to export (torch is imported
    only then). A folder that cannot be written gets its graph in the temporary folder."""
    path = model_dir / ONNX
    sha = weights_sha256(weights)
    if path.is_file():
        model = OnnxModel(path, threads)
        if model.weights_sha == sha:
            return model
    why = "missing" if not path.is_file() else "made from other weights"
    log.warning("detector graph %s is %s: exporting it from %s", path, why, weights.name)
    try:
        return OnnxModel(export(build_model(), weights, path), threads)
    except OSError:
        fallback = Path(tempfile.gettempdir()) / f"top-detector-{sha[:16]}" / ONNX
        if fallback.is_file() and OnnxModel(fallback, threads).weights_sha == sha:
            return OnnxModel(fallback, threads)
        return OnnxModel(export(build_model(), weights, fallback), threads)

"""The detector's ONNX graphs: made from the weights beside them, the same detections as
torch's forward pass, exported again when stale, and no torch import when detecting."""

from __future__ import annotations

import shutil
import subprocess
import sys

import numpy as np
import pytest

from tests.perception.test_detector import shapes_image
from top_app.perception.detector import onnx_model
from top_app.perception.detector.infer import MODEL_DIR, Detector

SHIPPED = ("detector", "detector_bins", "detector_bolts")


@pytest.mark.parametrize("name", SHIPPED)
def test_each_shipped_graph_is_stamped_with_the_weights_beside_it(name):
    folder = MODEL_DIR.parent / name
    graph = onnx_model.OnnxModel(folder / onnx_model.ONNX, threads=1)
    assert graph.weights_sha == onnx_model.weights_sha256(folder / "tinytop.pt")


def _frames() -> list[np.ndarray]:
    rng = np.random.default_rng(4)
    table = [cv2_upscaled(shapes_image(rng)[0]) for _ in range(2)]
    return [*table, rng.integers(0, 256, (480, 640, 3), dtype=np.uint8)]


def cv2_upscaled(image: np.ndarray) -> np.ndarray:
    return np.kron(image, np.ones((4, 3, 1), np.uint8))[:480, :576]  # odd width: padded


def test_onnx_and_torch_forward_passes_give_the_same_detections():
    fast, reference = Detector(threads=1), Detector(threads=1, backend="torch")
    for frame in _frames():
        a, b = fast.raw(frame), reference.raw(frame)
        for key in a:
            assert a[key].shape == b[key].shape
            assert np.abs(a[key] - b[key]).max() < 1e-3, key
        ours, theirs = fast.detect(frame, 0.05), reference.detect(frame, 0.05)
        assert [d.label for d in ours] == [d.label for d in theirs]
        for d, e in zip(ours, theirs, strict=True):
            assert d.score == pytest.approx(e.score, abs=1e-4)
            assert d.box == pytest.approx(e.box, abs=0.05)
            assert (d.mask != e.mask).sum() <= 2


def test_a_graph_made_from_other_weights_is_exported_again(tmp_path, caplog):
    folder = tmp_path / "bolts"
    shutil.copytree(MODEL_DIR.parent / "detector_bolts", folder)
    shutil.copy(MODEL_DIR / onnx_model.ONNX, folder / onnx_model.ONNX)  # another model's graph
    with caplog.at_level("WARNING"):
        detector = Detector(folder, threads=1)
    assert "made from other weights" in caplog.text
    assert detector._forward.weights_sha == onnx_model.weights_sha256(folder / "tinytop.pt")
    assert detector.raw(np.zeros((240, 320, 3), np.uint8))["heatmap"].shape[1] == 2
    (folder / onnx_model.ONNX).unlink()
    caplog.clear()
    with caplog.at_level("WARNING"):
        Detector(folder, threads=1)
    assert "is missing" in caplog.text and (folder / onnx_model.ONNX).is_file()


def test_detecting_never_imports_torch():
    code = (
        "import sys, numpy as np\n"
        "from top_app.perception.detector.infer import Detector\n"
        "Detector(threads=1).detect(np.zeros((480, 640, 3), np.uint8))\n"
        "assert 'torch' not in sys.modules, 'torch was imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)

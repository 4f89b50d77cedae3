"""Camera frames and detections as rerun archetypes, small enough to record for a whole mission.

Why the sizes: a 640x480 depth image is 600 kB as uint16 and sensor noise leaves rerun's LZ4
little to squeeze (about 250 kB a frame), so two head frames a second would fill 30 MB a minute.
Frames wider than ``max_width`` are therefore logged at an integer fraction of their resolution
(640x480 becomes 320x240, about 65 kB of depth), and image, depth, pinhole, boxes and masks are
all scaled by the same factor: the viewer projects depth through the pinhole, so they must agree.
Colour goes as JPEG (about 10 kB), depth as uint16 millimetres with 0 where the sensor saw nothing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
import rerun as rr

from top_app.robot.object_classes import DETECTOR_CLASSES

#: the detector's classes in its order; class id 0 is the background
KNOWN_CLASSES = DETECTOR_CLASSES
_COLOURS = ((66, 135, 245), (245, 166, 35), (230, 57, 70), (46, 196, 182), (155, 93, 229))


@dataclass(frozen=True)
class ImageGeometry:
    """How a camera's frames are logged: shrunk by ``factor`` from ``source`` (w, h) pixels to
    ``width`` x ``height``."""

    factor: int
    width: int
    height: int
    source: tuple[int, int]

    @staticmethod
    def of(width: int, height: int, max_width: int | None) -> ImageGeometry:
        factor = 1 if not max_width else max(1, math.ceil(width / max_width))
        return ImageGeometry(
            factor, max(1, width // factor), max(1, height // factor), (width, height)
        )

    def intrinsics(self, info: Any) -> np.ndarray:
        """``info.matrix()`` for the logged resolution."""
        k = np.array(info.matrix(), dtype=float)
        k[0, :] *= self.width / info.width
        k[1, :] *= self.height / info.height
        return k

    def shrink(self, image: np.ndarray) -> np.ndarray:
        """Every ``factor``-th pixel of a source-sized image (nearest: no averaging across depth
        edges or labels); an image of another size is resized to the logged one, nearest too."""
        f, (w, h) = self.factor, self.source
        if image.shape[:2] == (self.height, self.width):
            return image
        if image.shape[:2] == (h, w):
            return image[: self.height * f : f, : self.width * f : f]
        return cv2.resize(image, (self.width, self.height), interpolation=cv2.INTER_NEAREST)


def pinhole(info: Any, geometry: ImageGeometry) -> rr.Pinhole:
    """The optical frame's pinhole (x right, y down, z forward) at the logged resolution."""
    return rr.Pinhole(
        image_from_camera=geometry.intrinsics(info),
        resolution=[geometry.width, geometry.height],
        camera_xyz=rr.ViewCoordinates.RDF,
        image_plane_distance=0.3,
    )


def camera_pose(pose: Any) -> rr.Transform3D:
    """The optical frame in the map: ``pose.position`` and ``pose.quaternion`` (x, y, z, w)."""
    return rr.Transform3D(
        translation=np.asarray(pose.position, dtype=float),
        quaternion=rr.Quaternion(xyzw=np.asarray(pose.quaternion, dtype=float)),
    )


def jpeg(rgb: np.ndarray, geometry: ImageGeometry, quality: int) -> rr.EncodedImage:
    """An RGB uint8 image, resized by area averaging and JPEG-compressed."""
    rgb = np.ascontiguousarray(rgb[..., :3], dtype=np.uint8)
    if rgb.shape[:2] != (geometry.height, geometry.width):
        rgb = cv2.resize(rgb, (geometry.width, geometry.height), interpolation=cv2.INTER_AREA)
    ok, buf = cv2.imencode(
        ".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, int(quality)]
    )
    if not ok:
        raise ValueError(f"could not JPEG-encode an image of shape {rgb.shape}")
    return rr.EncodedImage(contents=buf.tobytes(), media_type="image/jpeg")


def depth_image(depth: np.ndarray, geometry: ImageGeometry) -> rr.DepthImage:
    """Metres (NaN where nothing came back) as uint16 millimetres, 0 meaning no reading."""
    metres = geometry.shrink(np.asarray(depth, dtype=np.float32))
    mm = np.nan_to_num(metres * 1000.0, nan=0.0, posinf=0.0, neginf=0.0)
    mm = np.clip(mm, 0.0, 65535.0).astype(np.uint16)
    return rr.DepthImage(mm, meter=1000.0)


class ClassIds:
    """Stable class ids for labels: the detector's classes first, unknown labels after them."""

    def __init__(self, known: Sequence[str] = KNOWN_CLASSES) -> None:
        self.ids: dict[str, int] = {}
        for label in known:
            self.id_of(label)
        self.dirty = True  # the annotation context has to be (re)logged

    def id_of(self, label: str) -> int:
        if label not in self.ids:
            self.ids[label] = len(self.ids) + 1
            self.dirty = True
        return self.ids[label]

    def colour(self, class_id: int) -> tuple[int, int, int]:
        return _COLOURS[(class_id - 1) % len(_COLOURS)]

    def annotation_context(self) -> rr.AnnotationContext:
        """Labels and colours of every id, for boxes and segmentation images below it."""
        infos = [rr.AnnotationInfo(id=0, label="background", color=(0, 0, 0, 0))]
        infos += [
            rr.AnnotationInfo(id=i, label=n, color=self.colour(i)) for n, i in self.ids.items()
        ]
        self.dirty = False
        return rr.AnnotationContext(infos)


def detection_boxes(detections: Sequence[Any], ids: ClassIds, sx: float, sy: float) -> rr.Boxes2D:
    """Boxes (x0, y0, x1, y1 scaled to the logged image) labelled like ``card 0.93``."""
    boxes = np.array([d.box for d in detections], dtype=float).reshape(-1, 4)
    boxes *= np.array([sx, sy, sx, sy])
    return rr.Boxes2D(
        array=boxes,
        array_format=rr.Box2DFormat.XYXY,
        labels=[f"{d.label} {float(d.score):.2f}" for d in detections],
        class_ids=[ids.id_of(d.label) for d in detections],
        show_labels=True,
    )


def detection_masks(
    detections: Sequence[Any], ids: ClassIds, width: int, height: int
) -> rr.SegmentationImage | None:
    """All masks as one image of class ids at ``width`` x ``height``; the best detection wins
    where masks overlap. None when no detection has a mask."""
    masks = [(d, np.asarray(d.mask, dtype=bool)) for d in detections if d.mask is not None]
    if not masks:
        return None
    h, w = masks[0][1].shape[:2]
    seg = np.zeros((h, w), dtype=np.uint8)
    for det, mask in sorted(masks, key=lambda dm: float(dm[0].score)):
        if mask.shape[:2] == (h, w):
            seg[mask] = ids.id_of(det.label)
    if (h, w) != (height, width):
        seg = cv2.resize(seg, (width, height), interpolation=cv2.INTER_NEAREST)
    return rr.SegmentationImage(seg)


def detection_archetypes(
    detections: Sequence[Any], ids: ClassIds, geometry: ImageGeometry | None
) -> tuple[rr.Boxes2D, rr.SegmentationImage | None]:
    """Boxes and masks scaled from the detector's image (the masks' size, else the camera's
    source size) to the logged one; unscaled when the camera was never logged."""
    masks = [d.mask for d in detections if getattr(d, "mask", None) is not None]
    if masks:
        src_h, src_w = np.shape(masks[0])[:2]
    elif geometry is not None:
        src_w, src_h = geometry.source
    else:
        src_w, src_h = 1, 1
    width, height = (src_w, src_h) if geometry is None else (geometry.width, geometry.height)
    boxes = detection_boxes(detections, ids, width / src_w, height / src_h)
    return boxes, detection_masks(detections, ids, width, height)

"""Regions of released parts on the work table, from a top-down RGB pair (seed 000, section 3.4).

Shiny parts defeat depth, but a picture of the bare table taken just before the release and
one just after differ wherever a part now lies. The steps are the seed's: background
difference, binarisation, dilation then erosion (a closing: halation leaves bright patches
and thin bright streaks in a shiny part that would otherwise break it apart or pit it), and
connected regions. Holes a closing cannot bridge (a specular patch wholly inside a part, a
nut's own bore showing the table) are filled too, so a part's area does not depend on how it
catches the light; the single-part area learnt by ``counting`` is measured the same way.

The colour distance is the largest per-channel absolute difference (0..255): cheap, blind to
channel order (RGB or BGR), and it sees a grey part on a table of another grey as surely as a
coloured one. A saturated highlight on a light table is missed by any distance; the filling
above is what recovers it. Parts closer than about ``close_px`` pixels merge into one region,
as they would under the seed's dilation; their count then comes from the area.

Pixel coordinates are image coordinates: x to the right (columns), y down (rows).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np

#: a pixel is foreground where some channel changed by more than this (0..255)
THRESHOLD = 40
#: diameter (px) of the closing's disc; 0 or 1 turns the closing off
CLOSE_PX = 7
#: regions smaller than this (px) are specks (dust, noise), not parts
MIN_AREA_PX = 50


@dataclass(frozen=True)
class Region:
    """One connected region of changed pixels: a part, or parts touching each other."""

    label: int  # its index in the list ``table_regions`` returns
    area_px: int  # after closing and hole filling
    centroid_px: tuple[float, float]  # (x, y)
    bbox: tuple[int, int, int, int]  # (x, y, width, height)
    #: the region's pixels within ``bbox`` (bool, height x width, read-only); kept cropped so a
    #: scene of many parts costs its parts' sizes, not the image's size per region
    mask: np.ndarray = field(compare=False, repr=False)

    def full_mask(self, shape: tuple[int, int]) -> np.ndarray:
        """The region as a bool mask of an image of ``shape`` (height, width)."""
        out = np.zeros(shape[:2], dtype=bool)
        x, y, w, h = self.bbox
        out[y : y + h, x : x + w] = self.mask
        return out

    def pixels(self) -> np.ndarray:
        """Its pixels' image coordinates, (area_px, 2) as (x, y)."""
        ys, xs = np.nonzero(self.mask)
        return np.stack([xs + self.bbox[0], ys + self.bbox[1]], axis=1)

    def summary(self) -> dict[str, Any]:
        """Plain numbers for a report (JSON/YAML-ready)."""
        return {
            "label": self.label,
            "area_px": self.area_px,
            "centroid_px": [round(self.centroid_px[0], 2), round(self.centroid_px[1], 2)],
            "bbox": list(self.bbox),
        }


def _colour(image: np.ndarray, name: str) -> np.ndarray:
    """The image as H x W x C uint8 (an alpha channel, as a simulator's RGBA has, dropped)."""
    a = np.asarray(image)
    if a.dtype != np.uint8:
        raise ValueError(f"{name} must be uint8, got {a.dtype}")
    if a.ndim == 2:
        return a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in (1, 3, 4):
        raise ValueError(f"{name} must be H x W, H x W x 3 or H x W x 4, got shape {a.shape}")
    return a[:, :, :3]


def difference(before_rgb: np.ndarray, after_rgb: np.ndarray) -> np.ndarray:
    """The background difference: per pixel, the largest channel's absolute change (uint8)."""
    before, after = _colour(before_rgb, "before_rgb"), _colour(after_rgb, "after_rgb")
    if before.shape != after.shape:
        raise ValueError(f"before {before.shape} and after {after.shape} differ in shape")
    return cv2.absdiff(before, after).max(axis=2)


def fill_holes(mask: np.ndarray) -> np.ndarray:
    """``mask`` with every background pocket it encloses filled (halation patches, bores)."""
    m = mask.astype(np.uint8)
    padded = np.pad(m, 1)  # a frame of background, so the flood reaches every outside pixel
    outside = padded.copy()
    cv2.floodFill(outside, None, (0, 0), 1)
    holes = outside[1:-1, 1:-1] == 0
    return mask.astype(bool) | holes


def table_mask(
    before_rgb: np.ndarray,
    after_rgb: np.ndarray,
    *,
    threshold: float = THRESHOLD,
    close_px: int = CLOSE_PX,
    fill: bool = True,
) -> np.ndarray:
    """The binarised, closed (and filled) foreground as a bool mask: what the regions are cut
    from, returned on its own so a report can show it."""
    if threshold < 0 or close_px < 0:
        raise ValueError(f"threshold ({threshold}) and close_px ({close_px}) must be >= 0")
    binary = (difference(before_rgb, after_rgb) > threshold).astype(np.uint8)
    if close_px > 1:
        disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (close_px, close_px))
        # a dilation then an erosion; the constant border keeps a part at the edge from
        # growing out of the frame's zeros
        binary = cv2.morphologyEx(
            binary, cv2.MORPH_CLOSE, disc, borderType=cv2.BORDER_CONSTANT, borderValue=0
        )
    return fill_holes(binary) if fill else binary.astype(bool)


def regions_of_mask(mask: np.ndarray, *, min_area_px: int = MIN_AREA_PX) -> list[Region]:
    """The 8-connected regions of ``mask`` of at least ``min_area_px`` pixels, in the raster
    order of their first pixel (top to bottom, then left to right), labelled 0, 1, ..."""
    m = np.asarray(mask).astype(np.uint8)
    if m.ndim != 2:
        raise ValueError(f"mask must be H x W, got shape {m.shape}")
    n, labels, stats, centroids = cv2.connectedComponentsWithStats(m, connectivity=8)
    out: list[Region] = []
    for k in range(1, n):  # 0 is the background
        x, y, w, h, area = (int(v) for v in stats[k])
        if area < min_area_px:
            continue
        crop = labels[y : y + h, x : x + w] == k
        crop.setflags(write=False)
        cx, cy = (float(v) for v in centroids[k])
        out.append(Region(len(out), area, (cx, cy), (x, y, w, h), crop))
    return out


def table_regions(
    before_rgb: np.ndarray,
    after_rgb: np.ndarray,
    *,
    threshold: float = THRESHOLD,
    close_px: int = CLOSE_PX,
    min_area_px: int = MIN_AREA_PX,
    fill: bool = True,
) -> list[Region]:
    """The regions where parts now lie: ``table_mask`` cut into connected regions, specks
    under ``min_area_px`` dropped. Empty when nothing changed."""
    mask = table_mask(before_rgb, after_rgb, threshold=threshold, close_px=close_px, fill=fill)
    return regions_of_mask(mask, min_area_px=min_area_px)

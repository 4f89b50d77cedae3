"""TinyTOP: a small anchor-free detector with instance masks, trained from scratch on CPU.

Why this design: no pretrained weights may be downloaded here, training must fit in 45 minutes
on two cores, and a frame must take at most 40 ms. A CenterNet-style head (a heatmap per class
whose peaks are object centres, plus size and sub-cell offset) needs no anchors or region
proposals, and a semantic mask head at stride 4 gives each instance its mask by cropping to its
box, which keeps a card lying on the box apart from the box under it. Outputs per instance match
the thesis's Mask R-CNN: class, score, box and mask.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F
from torch.nn.utils.fusion import fuse_conv_bn_eval

from top_app.perception.detector.infer import STRIDE
from top_app.robot.object_classes import DETECTOR_CLASSES as TARGET_KINDS

CLASSES = TARGET_KINDS  # what a model trained by TOP tells apart (its config says its own)
__all__ = ["CLASSES", "STRIDE", "TinyTOP", "fold_batch_norms"]


def conv_bn(cin: int, cout: int, stride: int = 1, groups: int = 1, k: int = 3) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, k, stride, k // 2, groups=groups, bias=False),
        nn.BatchNorm2d(cout),
        nn.ReLU(inplace=True),
    )


class Block(nn.Module):
    """Residual block: 3x3 conv, 3x3 conv, identity or a strided 1x1 shortcut."""

    def __init__(self, cin: int, cout: int, stride: int = 1) -> None:
        super().__init__()
        self.body = nn.Sequential(
            conv_bn(cin, cout, stride),
            nn.Conv2d(cout, cout, 3, 1, 1, bias=False),
            nn.BatchNorm2d(cout),
        )
        self.skip = (
            nn.Identity()
            if stride == 1 and cin == cout
            else nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return F.relu(self.body(x) + self.skip(x), inplace=True)


class TinyTOP(nn.Module):
    """Backbone to stride 32, a feature pyramid back to stride 4, one shared head trunk."""

    def __init__(self, width: int = 32, num_classes: int = len(CLASSES)) -> None:
        super().__init__()
        w = width
        self.num_classes = num_classes
        self.stem = nn.Sequential(conv_bn(3, w // 2, 2), conv_bn(w // 2, w, 2))  # stride 4
        self.c3 = nn.Sequential(Block(w, 2 * w, 2), Block(2 * w, 2 * w))  # stride 8
        self.c4 = nn.Sequential(Block(2 * w, 3 * w, 2), Block(3 * w, 3 * w))  # stride 16
        self.c5 = nn.Sequential(Block(3 * w, 4 * w, 2), Block(4 * w, 4 * w))  # stride 32
        self.lat5 = nn.Conv2d(4 * w, w, 1)
        self.lat4 = nn.Conv2d(3 * w, w, 1)
        self.lat3 = nn.Conv2d(2 * w, w, 1)
        self.lat2 = nn.Conv2d(w, w, 1)
        self.trunk = nn.Sequential(conv_bn(w, w), conv_bn(w, w))
        # heatmap (C) | log size (2) | offset (2) | mask logits (background + C)
        self.head = nn.Conv2d(w, num_classes + 4 + num_classes + 1, 1)
        with torch.no_grad():
            self.head.bias[:num_classes].fill_(-2.19)  # prior 0.1: a stable focal-loss start

    def forward(self, image: torch.Tensor) -> dict[str, torch.Tensor]:
        """``image``: (B, 3, H, W) floats in [0, 1], H and W multiples of 32."""
        x = (image - 0.45) / 0.25
        c2 = self.stem(x)
        c3 = self.c3(c2)
        c4 = self.c4(c3)
        c5 = self.c5(c4)
        p = self.lat5(c5)
        p = F.interpolate(p, size=c4.shape[-2:], mode="nearest") + self.lat4(c4)
        p = F.interpolate(p, size=c3.shape[-2:], mode="nearest") + self.lat3(c3)
        p = F.interpolate(p, size=c2.shape[-2:], mode="nearest") + self.lat2(c2)
        out = self.head(self.trunk(p))
        c = self.num_classes
        return {
            "heatmap": out[:, :c],  # logits, (B, C, H/4, W/4)
            "size": out[:, c : c + 2],  # log of (w, h) in input pixels
            "offset": out[:, c + 2 : c + 4],  # sub-cell centre offset, in cells
            "mask": out[:, c + 4 :],  # logits: background, then the classes
        }


def fold_batch_norms(module: nn.Module) -> None:
    """Replace every Conv2d-then-BatchNorm2d pair of a Sequential with one convolution."""
    for child in module.children():
        fold_batch_norms(child)
    if isinstance(module, nn.Sequential):
        for k in range(len(module) - 1):
            conv, bn = module[k], module[k + 1]
            if isinstance(conv, nn.Conv2d) and isinstance(bn, nn.BatchNorm2d):
                module[k] = fuse_conv_bn_eval(conv, bn)
                module[k + 1] = nn.Identity()

"""Rendering only the part of a camera image that a feature extractor reads (the virtual
perspective window of 9.9.3): a :class:`CameraWindow` is a fixed-size rectangle of a camera's
pixels whose origin moves from frame to frame; the renderer sees it as a small camera."""
from __future__ import annotations

import cv2
import numpy as np


class CameraWindow:
    """``width`` x ``height`` pixels of ``camera`` starting at (``u0``, ``v0``): rays of window
    pixel (u, v) are the camera's rays of pixel (u + u0, v + v0).  Render it with a renderer that
    does not cache rays (the window moves)."""

    def __init__(self, camera, width: int, height: int):
        self.camera = camera
        self.width = int(min(width, camera.width))
        self.height = int(min(height, camera.height))
        self.u0 = 0
        self.v0 = 0

    @property
    def central(self) -> bool:
        return self.camera.central

    def rays(self, u, v):
        return self.camera.rays(np.asarray(u, dtype=float) + self.u0, np.asarray(v, dtype=float) + self.v0)

    def place(self, map_x: np.ndarray, map_y: np.ndarray) -> None:
        """Centre the window on the camera pixels that remap maps read (entries < 0: none)."""
        ok = (map_x >= 0) & (map_y >= 0)
        if not ok.any():
            return
        uc = 0.5 * (float(map_x[ok].min()) + float(map_x[ok].max()))
        vc = 0.5 * (float(map_y[ok].min()) + float(map_y[ok].max()))
        self.u0 = int(np.clip(round(uc - self.width / 2.0), 0, self.camera.width - self.width))
        self.v0 = int(np.clip(round(vc - self.height / 2.0), 0, self.camera.height - self.height))

    def remap(self, image: np.ndarray, map_x: np.ndarray, map_y: np.ndarray) -> np.ndarray:
        """``cv2.remap`` of the window's image with maps given in full-image pixels."""
        mx = np.where(map_x >= 0, map_x - self.u0, -1.0).astype(np.float32)
        my = np.where(map_y >= 0, map_y - self.v0, -1.0).astype(np.float32)
        return cv2.remap(image, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)


def window_size(camera, view, pans_deg=range(0, 360, 15), margin_px: int = 6) -> tuple[int, int]:
    """The largest footprint (px) of ``view`` on ``camera``'s image over the pans, at its tilt."""
    from .features import VirtualView

    w = h = 0
    for pan in pans_deg:
        v = VirtualView(view.width, view.height, view.focal_px, np.radians(pan), view.tilt)
        un = v.unwarper(camera)
        ok = (un.map_x >= 0) & (un.map_y >= 0)
        if ok.any():
            w = max(w, int(np.ceil(un.map_x[ok].max() - un.map_x[ok].min())))
            h = max(h, int(np.ceil(un.map_y[ok].max() - un.map_y[ok].min())))
    return w + 2 * margin_px, h + 2 * margin_px

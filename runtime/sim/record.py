"""Pictures of a run: `--snapshot out.png` (the final scene) and `--record out.gif|.mp4`.

Frames are rendered offscreen by PyBullet's TinyRenderer (a software
rasteriser: no display, no GPU), from a fixed camera 55 degrees above the
floor, turned 30 degrees from the room's -y side, at a distance that fits
every body in, so every picture of a world frames it alike. GIF and PNG
are written with Pillow; MP4 is piped through `ffmpeg` when it is on PATH,
and is otherwise refused up front with a diagnostic (rather than after a
whole run). Rendering is deterministic (no lighting noise), so two runs
give identical pictures.
"""
from __future__ import annotations

import os
import shutil
import subprocess

import numpy as np

WIDTH, HEIGHT = 640, 480
FPS = 10


class PictureError(Exception):
    """A picture cannot be written; str() is the reason."""


def check_target(path: str, kinds=(".png", ".gif", ".mp4")) -> None:
    """Refuse before the run what cannot be written after it."""
    ext = os.path.splitext(path)[1].lower()
    if ext not in kinds:
        raise PictureError(f"{path}: unsupported picture format {ext or '(none)'} (use {', '.join(kinds)})")
    if ext == ".mp4" and shutil.which("ffmpeg") is None:
        raise PictureError(f"{path}: writing MP4 needs ffmpeg on PATH; use .gif instead")
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise PictureError(f"{path}: directory {directory} does not exist")


class Camera:
    """A fixed view of the scene, computed once from the bodies' bounding boxes."""

    def __init__(self, p, client: int, bodies: list[int]):
        self.p, self.client = p, client
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for b in bodies:
            blo, bhi = p.getAABB(b, -1, physicsClientId=client)
            lo, hi = np.minimum(lo, blo), np.maximum(hi, bhi)
        if not np.all(np.isfinite(lo)):
            lo, hi = np.array([-2.0, -2.0, 0.0]), np.array([2.0, 2.0, 1.0])
        target = (lo + hi) / 2
        target[2] = 0.4
        extent = float(np.max(hi[:2] - lo[:2]))
        self.view = p.computeViewMatrixFromYawPitchRoll(target.tolist(), max(2.0, 1.05 * extent), 30.0, -50.0, 0.0, 2,
                                                        physicsClientId=client)
        self.projection = p.computeProjectionMatrixFOV(55.0, WIDTH / HEIGHT, 0.05, 30.0, physicsClientId=client)

    def frame(self) -> np.ndarray:
        """An RGB image (HEIGHT x WIDTH x 3, uint8) of the scene now."""
        p = self.p
        _, _, rgba, _, _ = p.getCameraImage(WIDTH, HEIGHT, self.view, self.projection, shadow=0,
                                            renderer=p.ER_TINY_RENDERER, physicsClientId=self.client)
        return np.reshape(np.asarray(rgba, dtype=np.uint8), (HEIGHT, WIDTH, 4))[:, :, :3].copy()


def write_png(path: str, image: np.ndarray) -> None:
    from PIL import Image

    Image.fromarray(image).save(path, format="PNG")


class Recorder:
    """Collects a frame every `1 / FPS` simulated seconds and writes them at the end."""

    def __init__(self, path: str, camera: Camera):
        self.path, self.camera = path, camera
        self.frames: list[np.ndarray] = []
        self.next_time = 0.0

    def capture(self, sim_time: float) -> None:
        if sim_time + 1e-9 >= self.next_time:
            self.frames.append(self.camera.frame())
            self.next_time += 1.0 / FPS

    def write(self) -> None:
        if not self.frames:
            self.frames.append(self.camera.frame())
        if self.path.lower().endswith(".mp4"):
            self._mp4()
            return
        from PIL import Image

        images = [Image.fromarray(f) for f in self.frames]
        # One shared palette (from the first frame) keeps the GIF small and its bytes stable.
        palette = images[0].quantize(colors=128, method=Image.Quantize.MEDIANCUT)
        frames = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in images]
        frames[0].save(self.path, format="GIF", save_all=True, append_images=frames[1:],
                       duration=int(1000 / FPS), loop=0, optimize=False)

    def _mp4(self) -> None:
        cmd = ["ffmpeg", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
               "-s", f"{WIDTH}x{HEIGHT}", "-r", str(FPS), "-i", "-", "-pix_fmt", "yuv420p", self.path]
        try:
            proc = subprocess.run(cmd, input=b"".join(f.tobytes() for f in self.frames), capture_output=True)
        except OSError as exc:
            raise PictureError(f"{self.path}: cannot run ffmpeg: {exc}") from None
        if proc.returncode != 0:
            raise PictureError(f"{self.path}: ffmpeg failed: {proc.stderr.decode(errors='replace').strip()[:200]}")

"""Pictures of a run: `--snapshot out.png` (the final scene) and `--record out.gif|.mp4`.

Frames are rendered offscreen by PyBullet's TinyRenderer (a software
rasteriser: no display, no GPU). Its cost grows with the pixels the
triangles cover, and a floor filling the picture was two thirds of it, so
the floor is not rendered (the backend makes it transparent offscreen): it
is the renderer's white background, where no body is.

The snapshot (640x480) is taken from a fixed camera 50 degrees above the
floor (its view, `Camera.scene`), turned 30 degrees from the room's -y side, at a distance that fits
every body in. A recording follows the run instead: every `FRAME_EVERY`
control periods (0.5 s simulated) a 320x240 frame framing the robot and the
objects of the steps running (`Recorder.capture`, called by the backend),
the camera easing towards that framing so it does not jump, with the
running steps' names captioned at the top (Pillow's ImageDraw, its bundled
font). Played at `FPS`, a recording runs 4 times faster than the
simulation. Rendering makes the run slower (benchmarks/sim.py measures by
how much; the run says so when recording starts).

GIF and PNG are written with Pillow, each GIF frame with its own palette
(so the bottle's blue is kept whatever the first frame shows); MP4 is piped
through `ffmpeg`: the one on PATH, else the one the `imageio-ffmpeg` wheel
ships (a dependency, so no system package is needed); without either it is
refused up front with a diagnostic (rather than after a whole run).
Rendering is deterministic (no lighting noise), so two runs give identical
pictures.
"""
from __future__ import annotations

import math
import os
import shutil
import subprocess

import numpy as np
from PIL import Image, ImageDraw, ImageFont

WIDTH, HEIGHT = 640, 480  # the snapshot
FRAME_WIDTH, FRAME_HEIGHT = 320, 240  # a recording's frames
FRAME_EVERY = 30  # control periods (1/60 s) between two frames of a recording
FPS = 8  # frames a second when played
CAPTION = 16  # px: the caption band's height
EASE = 0.35  # how far the camera moves towards the new framing each frame


class PictureError(Exception):
    """A picture cannot be written; str() is the reason."""


def check_target(path: str, kinds=(".png", ".gif", ".mp4")) -> None:
    """Refuse before the run what cannot be written after it."""
    ext = os.path.splitext(path)[1].lower()
    if ext not in kinds:
        raise PictureError(f"{path}: unsupported picture format {ext or '(none)'} (use {', '.join(kinds)})")
    if ext == ".mp4" and ffmpeg() is None:
        raise PictureError(f"{path}: writing MP4 needs ffmpeg (on PATH, or the imageio-ffmpeg package); "
                           f"use .gif instead")
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise PictureError(f"{path}: directory {directory} does not exist")


def ffmpeg() -> str | None:
    """The ffmpeg executable: on PATH, else imageio-ffmpeg's, else None."""
    found = shutil.which("ffmpeg")
    if found is not None:
        return found
    try:  # the bundled ffmpeg, only when none is on PATH (an optional dependency in effect)
        import imageio_ffmpeg
    except ImportError:
        return None
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:  # the wheel has no binary for this platform
        return None


def announcement(path: str) -> str:
    """The line a run prints when it starts recording."""
    return (f"recording {path}: {FRAME_WIDTH}x{FRAME_HEIGHT}, a frame every {FRAME_EVERY / 60:.2g} s simulated, "
            f"played at {FPS} frames a second; rendering slows the run (up to twice its time)")


class Camera:
    """Renders the scene from the fixed view of the whole scene (`scene`, the
    snapshot's) or from the view `frame_points` aims (`view`, the recording's)."""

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
        self.scene = p.computeViewMatrixFromYawPitchRoll(target.tolist(), max(2.0, 1.05 * extent), 30.0, -50.0, 0.0,
                                                         2, physicsClientId=client)
        self.view = self.scene
        self._aim: tuple[np.ndarray, float, np.ndarray] | None = None  # target, distance, direction to the eye

    def frame_points(self, points) -> None:
        """Aim at the points (the robot first, then the objects it works on): their
        middle, seen from the side of the line from the robot to the objects (so
        neither hides the other), from a distance that keeps them all in the
        picture; eased from the last aim, so the camera glides."""
        pts = np.asarray(points, dtype=float)
        target = (pts.min(axis=0) + pts.max(axis=0)) / 2
        target[2] = 0.45
        spread = float(np.max(pts[:, :2].max(axis=0) - pts[:, :2].min(axis=0)))
        distance = max(1.8, 1.1 * spread + 1.2)
        last = self._aim
        side = last[2] if last is not None else np.array([math.sin(math.radians(30)), -math.cos(math.radians(30))])
        towards = pts[1:, :2].mean(axis=0) - pts[0, :2] if len(pts) > 1 else np.zeros(2)
        if np.linalg.norm(towards) > 0.2:
            normal = np.array([-towards[1], towards[0]]) / np.linalg.norm(towards)
            side = normal if normal @ side >= 0 else -normal  # the side the camera is on already
        if last is not None:
            target = last[0] + EASE * (target - last[0])
            distance = last[1] + EASE * (distance - last[1])
            side = last[2] + EASE * (side - last[2])
            side = side / (np.linalg.norm(side) or 1.0)
        self._aim = (target, distance, side)
        pitch = math.radians(40)
        eye = target + distance * np.array([side[0] * math.cos(pitch), side[1] * math.cos(pitch), math.sin(pitch)])
        self.view = self.p.computeViewMatrix(eye.tolist(), target.tolist(), [0, 0, 1], physicsClientId=self.client)

    def frame(self, width: int = WIDTH, height: int = HEIGHT, aimed: bool = False) -> np.ndarray:
        """An RGB image (height x width x 3, uint8) of the scene now, from the
        fixed view, or from the aimed one."""
        p = self.p
        projection = p.computeProjectionMatrixFOV(55.0, width / height, 0.05, 30.0, physicsClientId=self.client)
        view = self.view if aimed else self.scene
        _, _, rgba, _, _ = p.getCameraImage(width, height, view, projection, shadow=0,
                                            renderer=p.ER_TINY_RENDERER, flags=p.ER_NO_SEGMENTATION_MASK,
                                            physicsClientId=self.client)
        return np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3].copy()


def write_png(path: str, image: np.ndarray) -> None:
    Image.fromarray(image).save(path, format="PNG")


class Recorder:
    """Frames of a run, captioned, kept as palette images until `write()`."""

    every = FRAME_EVERY

    def __init__(self, path: str, camera: Camera):
        self.path, self.camera = path, camera
        self.frames: list = []
        self.mp4 = path.lower().endswith(".mp4")
        self.font = ImageFont.load_default(size=11)

    def capture(self, caption: str, points) -> None:
        """One frame aimed at `points`, with `caption` (the running steps) on top."""
        self.camera.frame_points(points)
        image = Image.fromarray(self.camera.frame(FRAME_WIDTH, FRAME_HEIGHT, aimed=True))
        draw = ImageDraw.Draw(image)
        draw.rectangle((0, 0, FRAME_WIDTH, CAPTION), fill=(24, 24, 24))
        text = caption
        while text and draw.textlength(text, font=self.font) > FRAME_WIDTH - 8:
            text = text[:-2] + "…"
        draw.text((4, 2), text, font=self.font, fill=(255, 255, 255))
        # Each frame its own palette: one shared palette (from the first frame) lost
        # every colour the first frame did not show, the bottle's among them.
        self.frames.append(image if self.mp4 else
                           image.quantize(colors=255, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE))

    def write(self) -> None:
        if not self.frames:
            self.capture("", [[0.0, 0.0, 0.0]])
        if self.mp4:
            self._mp4()
            return
        self.frames[0].save(self.path, format="GIF", save_all=True, append_images=self.frames[1:],
                            duration=int(1000 / FPS), loop=0, optimize=False)

    def _mp4(self) -> None:
        cmd = [ffmpeg() or "ffmpeg", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
               "-s", f"{FRAME_WIDTH}x{FRAME_HEIGHT}", "-r", str(FPS), "-i", "-", "-pix_fmt", "yuv420p", self.path]
        try:
            proc = subprocess.run(cmd, input=b"".join(f.tobytes() for f in self.frames), capture_output=True)
        except OSError as exc:
            raise PictureError(f"{self.path}: cannot run ffmpeg: {exc}") from None
        if proc.returncode != 0:
            raise PictureError(f"{self.path}: ffmpeg failed: {proc.stderr.decode(errors='replace').strip()[:200]}")

"""``--record DIR``: each frame as a PNG as it comes, and at the end a video of them all (an MP4
through imageio-ffmpeg, or a GIF through pillow)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from sct_sdk.errors import SctError

from .extra import need

VIDEOS = ("mp4", "gif")
FPS = 24


class Recorder:
    """Frames into ``folder`` (``frame_00000.png``, ...) and the video ``run.mp4`` / ``run.gif``."""

    def __init__(self, folder: str | Path, video: str = "mp4", fps: int = FPS) -> None:
        if video not in VIDEOS:
            raise SctError(f"unknown video format {video!r}: one of {', '.join(VIDEOS)}")
        self.folder = Path(folder)
        if self.folder.exists() and any(self.folder.glob("frame_*.png")):
            raise SctError(f"{self.folder} already holds a recording (remove it or choose another folder)")
        self.folder.mkdir(parents=True, exist_ok=True)
        self.video, self.fps = video, fps
        self.frames: list[Path] = []
        self._image = need("PIL.Image")
        self._writer: Any = None

    def add(self, frame: np.ndarray) -> None:
        """Write ``frame`` (``(h, w, 3)`` uint8) as the next PNG (and into the MP4)."""
        path = self.folder / f"frame_{len(self.frames):05d}.png"
        self._image.fromarray(frame).save(path)
        self.frames.append(path)
        if self.video == "mp4":
            if self._writer is None:
                ffmpeg = need("imageio_ffmpeg")
                self._writer = ffmpeg.write_frames(str(self.folder / "run.mp4"), (frame.shape[1], frame.shape[0]),
                                                   fps=self.fps, macro_block_size=1, quality=7)
                self._writer.send(None)
            self._writer.send(np.ascontiguousarray(frame))

    def finish(self) -> Path | None:
        """Close the video; its path (``None`` with no frames)."""
        if not self.frames:
            return None
        if self.video == "mp4":
            self._writer.close()
            return self.folder / "run.mp4"
        path = self.folder / "run.gif"
        images = [self._image.open(p).convert("P", palette=self._image.Palette.ADAPTIVE) for p in self.frames]
        images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000 / self.fps), loop=0)
        return path

"""A small user script checked with `mypy --strict` against the stubs."""

from typing import Dict, Optional

import numpy as np
import numpy.typing as npt

import meshfilter


def clean(path: str) -> npt.NDArray[np.float64]:
    vertices, faces = meshfilter.read(path)
    smoothed: np.ndarray = meshfilter.smooth(vertices, faces, steps=20, weights="fujiwara")
    report: Dict[str, Optional[float]] = meshfilter.compare(smoothed, faces, vertices)
    print(report["mean_angle_deg"])
    return meshfilter.denoise(vertices, faces, normal_weights="bilateral", integrate="solve")

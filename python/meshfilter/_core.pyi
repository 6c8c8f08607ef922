# Type stub of the extension module meshfilter._core (Rust, pyo3). The
# public, documented API is meshfilter/__init__.py, which normalises arrays
# (vertices (n, 3) float64, face offsets and indices uint32) and defaults.
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
U32 = npt.NDArray[np.uint32]
I64 = npt.NDArray[np.int64]

class MeshFormatError(ValueError): ...

def smooth(v: F64, offsets: Union[int, U32], indices: I64, *, filter: str, lam: Optional[float], mu: Optional[float],
           pass_band: Optional[float], window: str, steps: Optional[int], lambdas: Optional[List[float]],
           weights: str, nonlinear: bool, refresh_every: int, boundary: str,
           fixed: Optional[npt.NDArray[np.bool_]], crease_angle: Optional[float],
           creases: Optional[npt.NDArray[np.uint64]], out: Optional[F64]) -> F64: ...
def normals(v: F64, offsets: Union[int, U32], indices: I64, *, normal_filter: str, normal_steps: Optional[int],
            normal_lambda: Optional[float], normal_mu: Optional[float], normal_lambdas: Optional[List[float]],
            normal_weights: str, sigma_c: Optional[float], sigma_s: Optional[float], sigma_r: Optional[float],
            neighbours: Optional[str], radius: float,
            fixed_faces: Optional[npt.NDArray[np.bool_]], fix_boundary_faces: bool,
            crease_angle: Optional[float], creases: Optional[npt.NDArray[np.uint64]]) -> F64: ...
def denoise(v: F64, offsets: Union[int, U32], indices: I64, *, preset: Optional[str], normal_filter: str,
            normal_steps: Optional[int], normal_lambda: Optional[float], normal_mu: Optional[float],
            normal_lambdas: Optional[List[float]], normal_weights: Optional[str], sigma_c: Optional[float],
            sigma_s: Optional[float], sigma_r: Optional[float], neighbours: Optional[str], radius: float,
            fixed_faces: Optional[npt.NDArray[np.bool_]],
            fix_boundary_faces: bool, vertex_filter: str, vertex_steps: int, vertex_lambda: Optional[float],
            vertex_mu: Optional[float], vertex_lambdas: Optional[List[float]],
            vertex_update: Optional[str], rounds: Optional[int],
            fixed: Optional[npt.NDArray[np.bool_]], boundary: str, presmooth_boundary: int,
            presmooth_filter: Optional[str], crease_angle: Optional[float],
            creases: Optional[npt.NDArray[np.uint64]], integrate: str, fidelity: Optional[float],
            solver: str, rigidity: Optional[float], allow_flips: bool, out: Optional[F64]) -> F64: ...
def integrate(v: F64, offsets: Union[int, U32], indices: I64, normals: F64, *, at: str, integrate: str, fidelity: Optional[float],
              solver: str, rigidity: Optional[float],
              steps: Optional[int], lam: Optional[float], fixed: Optional[npt.NDArray[np.bool_]],
              boundary: str, out: Optional[F64]) -> F64: ...
def dual(v: F64, offsets: Union[int, U32], indices: I64) -> Tuple[Tuple[F64, U32, U32], U32]: ...
def subdivide(v: F64, offsets: Union[int, U32], indices: I64, *, levels: int) -> Tuple[F64, U32, U32]: ...
def noise(v: F64, offsets: Union[int, U32], indices: I64, *, sigma: float, direction: str, impulsive: Optional[float],
          seed: int) -> F64: ...
def compare(v: F64, offsets: Union[int, U32], indices: I64, truth: F64) -> Dict[str, Optional[float]]: ...
def info(v: F64, offsets: Union[int, U32], indices: I64) -> Dict[str, Any]: ...
def read(path: str, format: Optional[str] = None) -> Tuple[F64, U32, U32, Optional[F64]]: ...
def write(path: str, v: F64, offsets: Union[int, U32], indices: I64, *, format: Optional[str] = None,
          binary: Optional[bool] = None, face_normals: Optional[F64] = None,
          like: Optional[str] = None) -> None: ...
def render(meshes: List[Tuple[F64, Union[int, U32], I64]], *, width: int, height: int, azimuth: float, elevation: float,
           edges: bool, titles: List[str], truth: Optional[F64], error_max: float) -> npt.NDArray[np.uint8]: ...
def transfer(k: F64, *, filter: str, lam: Optional[float], mu: Optional[float], pass_band: Optional[float],
             window: str, steps: Optional[int], lambdas: Optional[List[float]]) -> F64: ...
def spectrum(v: F64, offsets: Union[int, U32], indices: I64, *, weights: str, modes: Optional[int], highest: bool,
             vectors: bool, fixed: Optional[npt.NDArray[np.bool_]]) -> Tuple[F64, Optional[F64], List[int]]: ...

"""Type stubs of the biotrack package (see the docstrings in biotrack/__init__.py)."""

import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
git_revision: str

PathLike = Union[str, os.PathLike]
Config = Union[PathLike, Mapping[str, Any]]
Overrides = Optional[Mapping[str, Any]]
Json = Dict[str, Any]

class InputError(ValueError): ...
class SolverError(RuntimeError): ...

class Run:
    status: str
    message: str
    metrics: Json
    metrics_perceived: Optional[Json]
    summary: Json
    trajectory: Optional[Dict[str, npt.NDArray[np.float64]]]
    config: Json
    config_yaml: str
    @property
    def ok(self) -> bool: ...

def simulate(
    config: Config,
    overrides: Overrides = ...,
    *,
    seed: Optional[int] = ...,
    base_dir: Optional[PathLike] = ...,
    sample: Optional[int] = ...,
    trajectory: bool = ...,
) -> Run: ...

Params = Union[None, str, Mapping[str, float], Sequence[float], npt.NDArray[np.float64]]

class Problem:
    file: str
    parameters: List[str]
    lower: npt.NDArray[np.float64]
    upper: npt.NDArray[np.float64]
    base: npt.NDArray[np.float64]
    continuous: bool
    def __init__(
        self, path: PathLike, overrides: Overrides = ..., *, seed: Optional[int] = ..., threads: int = ...
    ) -> None: ...
    @property
    def bounds(self) -> List[Tuple[float, float]]: ...
    def vector(self, by_key: Mapping[str, float]) -> npt.NDArray[np.float64]: ...
    def evaluate(self, params: Params = ..., gradient: bool = ..., *, smooth: bool = ...) -> Json: ...

def evaluate(
    problem: Union[PathLike, Problem],
    params: Params = ...,
    gradient: bool = ...,
    *,
    smooth: bool = ...,
    overrides: Overrides = ...,
    seed: Optional[int] = ...,
    threads: int = ...,
) -> Json: ...
def tune(
    problem: PathLike,
    *,
    overrides: Overrides = ...,
    seed: Optional[int] = ...,
    threads: int = ...,
    out: Optional[PathLike] = ...,
    resume: bool = ...,
    progress: Optional[Callable[[Json], Any]] = ...,
    client: Any = ...,
    tasks: Optional[int] = ...,
) -> Json: ...
def verify(
    config: Config,
    disturbance_bound: Tuple[float, float],
    *,
    tracking_tolerance: Optional[float] = ...,
    overrides: Overrides = ...,
    seed: Optional[int] = ...,
    base_dir: Optional[PathLike] = ...,
) -> Json: ...
def fit_noise(
    log: PathLike,
    model: str,
    *,
    config: Optional[Config] = ...,
    overrides: Overrides = ...,
    method: str = ...,
    full: bool = ...,
    false_switch_rate: float = ...,
    base_dir: Optional[PathLike] = ...,
) -> Json: ...
def fit_model(
    log: PathLike,
    config: Config,
    *,
    overrides: Overrides = ...,
    input_delay: Optional[int] = ...,
    out: Optional[PathLike] = ...,
    base_dir: Optional[PathLike] = ...,
) -> Json: ...
def export(
    config: Config,
    format: str,
    *,
    node: str = ...,
    namespace: str = ...,
    overrides: Overrides = ...,
    out: Optional[PathLike] = ...,
    base_dir: Optional[PathLike] = ...,
) -> str: ...
class StepRefused(InputError):
    status: int
    status_name: str

class Controller:
    def __init__(
        self, config: Config, overrides: Overrides = ..., *, base_dir: Optional[PathLike] = ...
    ) -> None: ...
    @classmethod
    def from_export(cls, path: PathLike) -> "Controller": ...
    def step(self, t: float, z: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def step_desired(
        self, t: float, z: npt.ArrayLike, desired: npt.ArrayLike
    ) -> npt.NDArray[np.float64]: ...
    def reset(self) -> None: ...
    @property
    def estimate(self) -> npt.NDArray[np.float64]: ...
    @property
    def torque(self) -> npt.NDArray[np.float64]: ...
    @property
    def period(self) -> float: ...
    @property
    def has_reference(self) -> bool: ...

class Filter:
    def __init__(
        self, config: Config, kind: str, overrides: Overrides = ..., *, base_dir: Optional[PathLike] = ...
    ) -> None: ...
    def step(
        self, u: npt.ArrayLike, z: Optional[npt.ArrayLike] = ..., u_cov: Optional[npt.ArrayLike] = ...
    ) -> npt.NDArray[np.float64]: ...
    def run(
        self,
        t: npt.ArrayLike,
        inputs: npt.ArrayLike,
        measurements: npt.ArrayLike,
        input_cov: Optional[npt.ArrayLike] = ...,
    ) -> Dict[str, Any]: ...
    def reset(self) -> None: ...
    @property
    def state(self) -> npt.NDArray[np.float64]: ...
    @property
    def covariance(self) -> npt.NDArray[np.float64]: ...
    @property
    def switched(self) -> bool: ...
    @property
    def period(self) -> float: ...
    @property
    def kind(self) -> str: ...
    @property
    def type(self) -> str: ...

def campaign(
    config: Config,
    samples: Optional[int] = ...,
    *,
    threads: int = ...,
    overrides: Overrides = ...,
    seed: Optional[int] = ...,
    out: Optional[PathLike] = ...,
    base_dir: Optional[PathLike] = ...,
    progress: Optional[Callable[[Json], Any]] = ...,
    shard: Optional[Tuple[int, int]] = ...,
    client: Any = ...,
    shards: Optional[int] = ...,
) -> Json: ...
def merge(inputs: Union[PathLike, Sequence[PathLike]], *, out: PathLike) -> Json: ...

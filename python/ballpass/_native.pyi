"""Type stubs of the native module (the Rust library's entry points);
``ballpass`` documents and wraps them."""

from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class CaseError(ValueError): ...
class SimulationError(RuntimeError): ...

_Progress = Optional[Callable[[float, float], Any]]

def presets() -> Dict[str, str]: ...
def load_case(case: Any = None, set: Optional[Mapping[str, Any]] = None, bearing: Optional[str] = None) -> Dict[str, Any]: ...
def kinematics(
    bearing: Optional[str] = None,
    shaft_rpm: Optional[float] = None,
    loaded: bool = False,
    set: Optional[Mapping[str, Any]] = None,
    case: Any = None,
    contact_angle_deg: Optional[float] = None,
    gyroscopic: bool = True,
) -> Dict[str, Any]: ...
def quasistatic(case: Any = None, set: Optional[Mapping[str, Any]] = None, bearing: Optional[str] = None, gyroscopic: bool = True, force: bool = False) -> Dict[str, Any]: ...
def simulate(case: Any = None, set: Optional[Mapping[str, Any]] = None, bearing: Optional[str] = None, backend: Optional[str] = None, progress: _Progress = None) -> Dict[str, Any]: ...
def ensemble(
    case: Any = None,
    variants: int = 8,
    vary: Optional[Mapping[str, Any]] = None,
    random: bool = False,
    seed: int = 1,
    backend: Optional[str] = None,
    chunk: Optional[int] = None,
    set: Optional[Mapping[str, Any]] = None,
    bearing: Optional[str] = None,
    progress: _Progress = None,
) -> Dict[str, Any]: ...
def envelope(
    x: npt.NDArray[np.float64],
    fs: float,
    bearing: Any = None,
    shaft_hz: Union[None, float, Sequence[float]] = None,
    band: Optional[str] = None,
    whiten: bool = False,
    window: float = 0.15,
    harmonics: int = 5,
    run_case: Optional[Mapping[str, Any]] = None,
    run_summary: Optional[str] = None,
) -> List[Dict[str, Any]]: ...
def study(study: Any, out: Optional[str] = None, backend: Optional[str] = None, shard: Union[None, str, Tuple[int, int]] = None, chunk: Optional[int] = None, progress: _Progress = None) -> Dict[str, Any]: ...
def dataset(spec: Any, out: Optional[str] = None, backend: Optional[str] = None, shard: Union[None, str, Tuple[int, int]] = None, progress: _Progress = None) -> Dict[str, Any]: ...
def to_toml(d: Mapping[str, Any]) -> str: ...

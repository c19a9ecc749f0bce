import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str
ArrayLike = npt.ArrayLike

def chi(alpha: ArrayLike, alpha0: ArrayLike, mu: ArrayLike, omega: ArrayLike, case: str = ..., dim: int = ...) -> npt.NDArray[np.float64]: ...
def thermal_diffusion_factor(alpha: ArrayLike, alpha0: ArrayLike, mu: ArrayLike, omega: ArrayLike, case: str = ..., dim: int = ...) -> npt.NDArray[np.float64]: ...
def barodiffusion_factor(alpha: ArrayLike, alpha0: ArrayLike, mu: ArrayLike, omega: ArrayLike, case: str = ..., dim: int = ...) -> npt.NDArray[np.float64]: ...
def gravity_profile(y: ArrayLike, T: ArrayLike, lambda_: float, lambda_p: float, g: Optional[float] = ..., n: Optional[ArrayLike] = ..., p: Optional[ArrayLike] = ...) -> Dict[str, npt.NDArray[np.float64]]: ...
def diffusion_coefficients(alpha: ArrayLike, alpha0: ArrayLike, mu: ArrayLike, omega: ArrayLike, case: str = ..., dim: int = ..., thermostat: str = ...) -> Dict[str, npt.NDArray[np.float64]]: ...
def marginal_mu(omega: ArrayLike, alpha: ArrayLike, alpha0: ArrayLike, case: str = ..., dim: int = ..., mu_min: float = ..., mu_max: float = ..., points: int = ...) -> npt.NDArray[np.float64]: ...
def marginal_mu_roots(omega: float, alpha: float, alpha0: float, case: str = ..., dim: int = ..., mu_min: float = ..., mu_max: float = ..., points: int = ...) -> npt.NDArray[np.float64]: ...
def profiles(alpha: float, alpha0: float, mu: float, omega: float, case: str = ..., dim: int = ..., t_ratio: float = ..., h: float = ..., y: Optional[ArrayLike] = ...) -> Dict[str, Any]: ...
def usf(alpha: float, alpha0: float, mu: float, omega: float, dim: int = ...) -> Dict[str, float]: ...

class Result:
    summary: Dict[str, Any]
    profiles: Dict[str, npt.NDArray[Any]]
    snapshots: List[Dict[str, Any]]
    chi: float
    chi_err: Optional[float]
    lambda_: Optional[float]
    lambda_err: Optional[float]
    lambda_undefined: Optional[str]
    theory: Optional[Dict[str, Any]]
    heat_flux_spread: float
    pyy_spread: float
    heat_flux_spread_noise: Optional[float]
    pyy_spread_noise: Optional[float]
    def __init__(
        self,
        summary: Dict[str, Any],
        profiles: Dict[str, npt.NDArray[Any]],
        snapshots: Optional[List[Dict[str, Any]]] = ...,
    ) -> None: ...
    def dataframe(self) -> Any: ...

class Simulation:
    settings: Dict[str, Any]
    def __init__(self, settings: Optional[Mapping[str, Any]] = ..., **kwargs: Any) -> None: ...
    @classmethod
    def from_toml(cls, path: Union[str, os.PathLike[str]]) -> "Simulation": ...
    def run(
        self,
        callback: Optional[Callable[[int, int], Optional[bool]]] = ...,
        progress: bool = ...,
        checkpoint: Optional[Union[str, os.PathLike[str]]] = ...,
    ) -> Result: ...

class SweepError(ValueError):
    results: List[Optional[Result]]
    errors: Dict[int, str]
    def __init__(self, results: List[Optional[Result]], errors: Dict[int, str]) -> None: ...

def sweep(settings: List[Union[Mapping[str, Any], Simulation]]) -> List[Result]: ...

"""Type stubs of the native module ``muav._muav`` (re-exported by ``muav``)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "DivergedError",
    "Model",
    "Dynamics",
    "Scenario",
    "Run",
    "Spectrum",
    "Linearization",
    "SweepResult",
    "WallContactCore",
    "WallContactBatchCore",
    "simulate",
    "lyapunov",
    "linearize",
    "sweep",
    "optimize",
    "builtin_names",
    "__version__",
]

__version__: str

_Path = Union[str, PathLike]
_F64 = npt.NDArray[np.float64]

class DivergedError(RuntimeError):
    """A computation that diverged (exit code 1 of the CLI)."""

    time: Optional[float]
    """Time (s) at which it stopped, as the message gives it."""
    state: Dict[str, float]
    """State at which it stopped, by state name, as the message gives it."""

@final
class Dynamics:
    """The dynamics at one state (the numbers of ``muav dynamics``)."""

    mass_matrix: _F64
    """M(q), nv x nv."""
    bias: _F64
    """h(q, nu): Coriolis, centrifugal and gravity terms."""
    nudot: _F64
    """M^-1 (tau - h)."""
    state_derivative: _F64
    """The state derivative of paper eq. (9)."""
    coupling_force: _F64
    """Force the arm exerts on the vehicle (body axes, N)."""
    coupling_torque: _F64
    """Torque the arm exerts on the vehicle (body axes, N m)."""

@final
class Model:
    """A multibody model of the vehicle and its arm, with its rotors."""

    @staticmethod
    def paper() -> "Model":
        """The paper's model (Table 1): vehicle, one revolute joint, quad-plus rotors."""
    @staticmethod
    def load(path: _Path) -> "Model":
        """Reads a model file (TOML; an arm from URDF through it)."""
    @property
    def nq(self) -> int:
        """Number of configuration coordinates (Euler angles, position, joints)."""
    @property
    def nv(self) -> int:
        """Number of generalized velocities."""
    @property
    def state_names(self) -> List[str]:
        """Names of the state entries (paper eq. 8)."""
    @property
    def joint_names(self) -> List[str]:
        """Names of the joints."""
    @property
    def total_mass(self) -> float:
        """Mass of vehicle and arm (kg)."""
    @property
    def n_rotors(self) -> int:
        """Number of rotors."""
    @property
    def warnings(self) -> List[str]:
        """Warnings of the model file."""
    def dynamics(self, state: npt.ArrayLike, tau: npt.ArrayLike) -> Dynamics:
        """The dynamics at ``state`` (2 nv) under generalized force ``tau`` (nv)."""
    def jacobian(self, state: npt.ArrayLike, tau: npt.ArrayLike) -> _F64:
        """The exact state-derivative Jacobian (automatic differentiation)."""

@final
class Scenario:
    """A complete, runnable scenario; fields by dotted key (``sc["wall.stiffness"]``)."""

    @staticmethod
    def builtin(name: str) -> "Scenario":
        """A built-in scenario (see ``builtin_names()``)."""
    @staticmethod
    def load(path: _Path) -> "Scenario":
        """Reads a scenario file (TOML)."""
    @staticmethod
    def from_toml(text: str, path: Optional[_Path] = None) -> "Scenario":
        """A scenario from a scenario file's text."""
    def to_toml(self) -> str:
        """The complete, commented scenario file."""
    @property
    def name(self) -> str:
        """The scenario's name."""
    @property
    def model(self) -> Model:
        """The scenario's model."""
    def copy(self) -> "Scenario":
        """A copy."""
    def __copy__(self) -> "Scenario": ...
    def __getitem__(self, key: str, /) -> Any:
        """The file field at a dotted key."""
    def __setitem__(self, key: str, value: Any, /) -> None:
        """Sets the file field at a dotted key (checked as in a file)."""

@final
class Run:
    """The result of ``simulate``."""

    columns: List[str]
    """The ``timeseries.csv`` columns."""
    data: _F64
    """Samples x columns."""
    summary: Dict[str, Any]
    """The ``summary.json`` keys."""
    @property
    def t(self) -> _F64:
        """Sample times (s)."""
    @property
    def data_uncompensated(self) -> Optional[_F64]:
        """The run without compensation of the ``coupling`` comparison, or None."""
    def __getitem__(self, name: str, /) -> _F64:
        """A column by name."""
    def __len__(self) -> int: ...
    def to_pandas(self) -> Any:
        """The samples as a pandas DataFrame."""
    def save(
        self, dir: _Path, figures: Optional[str] = ..., report: bool = True
    ) -> List[str]:
        """Writes the CLI's files into ``dir``: the CSV and summary, the figures
        (``"png"``, ``"svg"``, ``"pdf"``; None: none) and ``report.html``."""

@final
class Spectrum:
    """A Lyapunov spectrum."""

    @property
    def system(self) -> str:
        """What was analysed."""
    @property
    def exponents(self) -> _F64:
        """The exponents, descending (1/s)."""
    @property
    def sum(self) -> float:
        """Sum of the exponents."""
    @property
    def trace_average(self) -> Optional[float]:
        """Time-averaged trace of the Jacobian."""
    @property
    def kaplan_yorke_dimension(self) -> float:
        """Kaplan-Yorke dimension."""
    @property
    def history_t(self) -> _F64:
        """Times of the convergence history (s)."""
    @property
    def history(self) -> _F64:
        """Running estimates, one row per time."""
    @property
    def attribution(self) -> List[Dict[str, Any]]:
        """Per exponent: exponent, dominant state, weights by state name."""
    @property
    def state_names(self) -> List[str]:
        """State names of the analysed system."""
    @property
    def averaging_time(self) -> float:
        """Length of the averaging window (s)."""
    @property
    def lost_control(self) -> Optional[Tuple[float, str]]:
        """(time, reason) if the vehicle left the flight envelope."""
    def to_dict(self) -> Dict[str, Any]:
        """The ``spectrum.json`` content."""
    def save(
        self, dir: _Path, figures: Optional[str] = ..., report: bool = True
    ) -> List[str]:
        """Writes ``spectrum.json``, the figures (``"png"``, ``"svg"``, ``"pdf"``; None:
        none) and ``report.html``."""

@final
class Linearization:
    """The linearization at the initial state."""

    state_names: List[str]
    jacobian: _F64
    eigenvalues: npt.NDArray[np.complex128]

@final
class SweepResult:
    """A stability map."""

    x_name: str
    y_name: str
    x: _F64
    y: _F64
    values: _F64
    """values[j, i]: the maximal exponent at (x[i], y[j]); NaN where a run failed."""
    lost_control: _F64
    """Time the vehicle lost control, NaN where it kept control."""
    exponents: _F64
    """ny x nx x k exponents."""

_Target = Union[Scenario, str, PathLike]

def builtin_names() -> List[str]:
    """The names of the built-in scenarios."""

def optimize(scenario: Scenario, *, out: Optional[_Path] = None) -> Dict[str, Any]:
    """Plans by optimal control (``muav optimize``): the ``solution.json`` keys, ``columns``,
    ``xs`` (knots x states) and ``us`` (knots - 1 x controls)."""

def simulate(
    scenario: Scenario,
    *,
    rate: Optional[float] = None,
    t_end: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    out: Optional[_Path] = None,
    figures: Optional[str] = None,
    report: bool = False,
) -> Run:
    """Simulates a scenario (``muav simulate``)."""

def lyapunov(
    target: _Target,
    *,
    t_end: Optional[float] = None,
    dt_qr: Optional[float] = None,
    transient: Optional[float] = None,
    k: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    tangent_rtol: Optional[float] = None,
    scheme: Optional[str] = None,
    fd: bool = False,
    clv: bool = True,
    history: Optional[int] = None,
    plant: bool = False,
    through_lost_control: bool = False,
) -> Spectrum:
    """The Lyapunov spectrum (``muav lyapunov``); Ctrl-C stops it (``KeyboardInterrupt``)."""

def linearize(target: _Target) -> Linearization:
    """The exact Jacobian at the initial state and its eigenvalues (``muav linearize``)."""

def sweep(
    scenario: Scenario,
    x: Tuple[str, float, float, int],
    y: Tuple[str, float, float, int],
    *,
    t_end: float = 20.0,
    transient: float = 0.0,
    dt_qr: float = 0.01,
    k: int = 1,
    rtol: Optional[float] = None,
    tangent_rtol: Optional[float] = None,
    scheme: Optional[str] = None,
    through_lost_control: bool = False,
) -> SweepResult:
    """The maximal Lyapunov exponent over a grid of two parameters (``muav sweep``)."""

@final
class WallContactCore:
    """Native core of ``muav.envs.WallContactEnv``."""

    def __new__(
        cls,
        scenario: Optional[Scenario] = None,
        action_mode: str = "setpoint",
        seed: int = 0,
        settings: Optional[Dict[str, Any]] = None,
        dtype: str = "float32",
    ) -> "WallContactCore": ...
    def reset(
        self,
        seed: Optional[int] = None,
        wall_distance: Optional[float] = None,
        stiffness: Optional[float] = None,
        force_desired: Optional[float] = None,
    ) -> npt.NDArray[Any]: ...
    def step(
        self, action: npt.NDArray[Any]
    ) -> Tuple[npt.NDArray[Any], float, bool, bool]: ...
    def observation(self) -> npt.NDArray[Any]: ...
    def info(self) -> Dict[str, float]: ...
    def integrator_stats(self) -> Tuple[int, int, int]: ...
    def state(self) -> _F64: ...
    def render(self, width: int = 480, height: int = 360) -> npt.NDArray[np.uint8]: ...
    def describe(self) -> Dict[str, Any]: ...
    @property
    def action_dim(self) -> int: ...
    @property
    def observation_dim(self) -> int: ...

@final
class WallContactBatchCore:
    """Native core of ``muav.envs.WallContactVectorEnv``."""

    observations: npt.NDArray[Any]
    final_observations: npt.NDArray[Any]
    rewards: _F64
    terminated: npt.NDArray[np.bool_]
    truncated: npt.NDArray[np.bool_]
    was_reset: npt.NDArray[np.bool_]
    def __new__(
        cls,
        num_envs: int,
        scenario: Optional[Scenario] = None,
        action_mode: str = "setpoint",
        seed: int = 0,
        settings: Optional[Dict[str, Any]] = None,
        autoreset_mode: str = "next-step",
        dtype: str = "float32",
    ) -> "WallContactBatchCore": ...
    def reset(
        self,
        seed: Optional[int] = None,
        mask: Optional[npt.NDArray[np.bool_]] = None,
        wall_distance: Optional[float] = None,
        stiffness: Optional[float] = None,
        force_desired: Optional[float] = None,
    ) -> None: ...
    def step(self, actions: npt.NDArray[Any]) -> None: ...
    def parameters(self) -> _F64: ...
    def render(
        self, index: int = 0, width: int = 480, height: int = 360
    ) -> npt.NDArray[np.uint8]: ...
    def describe(self) -> Dict[str, Any]: ...
    @property
    def num_envs(self) -> int: ...

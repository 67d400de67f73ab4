# Type stub of advpr's compiled kernel (python/door.cpp); the advpr package
# wraps it (door.py). tests/python_package.sh checks that every name here
# (but the TypedDicts, which describe the dicts it returns) is the module's,
# and every public name of the module is here.
from typing import Any, Dict, List, Optional, Sequence, TypedDict

import numpy
import numpy.typing

abi_version: int
version: str

class Error(RuntimeError): ...

class ParamInfo(TypedDict):
    name: str
    type: str
    default: Any
    min: Optional[float]
    max: Optional[float]
    choices: List[str]
    doc: str

class PluginInfo(TypedDict):
    kind: str
    name: str
    summary: str
    library: str
    params: List[ParamInfo]

class LiveStep(TypedDict):
    frame: int
    reference: int
    reference_name: str
    position: float
    distance: float
    estimate: Optional[float]
    flagged: bool
    score: Optional[float]
    state: str
    latency_ms: float

def run(manifest: str, overrides: Sequence[str], force: bool, multirun: bool, progress: bool) -> List[str]: ...
def validate(manifest: str, overrides: Sequence[str], multirun: bool) -> int: ...
def plugins(plugin_path: Sequence[str]) -> List[PluginInfo]: ...

class LivePipeline:
    def __init__(self, manifest: str, overrides: Sequence[str], descriptor: str, method: str) -> None: ...
    def step(self, image: numpy.typing.NDArray[numpy.uint8], odometry: float = 1.0) -> LiveStep: ...
    def step_batch(self, frame: int, odometry: float = 1.0) -> LiveStep: ...
    def reset(self) -> None: ...
    @property
    def descriptor(self) -> str: ...
    @property
    def method(self) -> str: ...
    @property
    def unit(self) -> str: ...
    @property
    def reference_count(self) -> int: ...
    @property
    def batch_frames(self) -> int: ...

"""dem2d from Python: scenes in, numpy arrays and pandas frames out.

The scenes, runs and sweeps are those of the ``dem2d`` command line, called from here with
the same code (the Rust crate, compiled into ``dem2d._native``); names follow the scene
files' keys and the CSV columns.

>>> import dem2d
>>> scene = dem2d.Scene.named("small")
>>> scene["contact.p_pl"] = 1e9          # as --set contact.p_pl=1e9
>>> r = dem2d.run(scene, engine="reference")
>>> r.stop_reason
'completed'
>>> r.timeseries["W_ext"][-1] > 0         # a numpy array per column of timeseries.csv
True
"""

from __future__ import annotations

import csv
import json
import math
import os
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, NamedTuple, Optional, Tuple, Union

import numpy as np

from . import _native

__all__ = [
    "Scene",
    "Run",
    "Sweep",
    "Frame",
    "experiments",
    "run",
    "sweep",
    "load",
    "resume",
    "__version__",
    "__commit__",
]

__version__, __commit__ = _native.version()

PathLike = Union[str, "os.PathLike[str]"]

# Columns of timeseries.csv that count pairs or elements: whole numbers.
_COUNTS = tuple(_native.COUNTS)


def _setting_text(value: Any) -> str:
    """A Python value as ``--set`` takes it: ``1e9`` → ``1000000000.0``, ``inf``, ``true``,
    ``[[0, 1]]``, ``{ median = 0.01, sigma = 0.2 }``; a string as its text."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return _shortest(value)
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_item_text(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_item_text(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"cannot set a scene key to a {type(value).__name__}: {value!r}")


def _shortest(value: float) -> str:
    """The shorter of a float's shortest decimal and shortest scientific forms, each exact:
    ``1e9``, ``0.25``, ``2.5e-7``."""
    scientific = np.format_float_scientific(value, unique=True, trim="-")
    mantissa, exponent = scientific.split("e")
    scientific = f"{mantissa}e{int(exponent)}"
    decimal = repr(value)
    return scientific if len(scientific) < len(decimal) else decimal


def _item_text(value: Any) -> str:
    """A value inside a list or an inline table: strings quoted."""
    return json.dumps(value) if isinstance(value, str) else _setting_text(value)


class Scene:
    """A scene: a scene file's contents with ``--set`` overrides applied, checked as the
    command line checks them (a bad key or value raises ``ValueError`` with its message)."""

    def __init__(self, native: "_native.Scene") -> None:
        self._native = native

    @classmethod
    def named(cls, name: str) -> "Scene":
        """A named experiment (see :func:`experiments`), e.g. ``"paper-flat"``."""
        return cls(_native.Scene.load(name))

    @classmethod
    def from_file(cls, path: PathLike) -> "Scene":
        """The scene file at ``path``."""
        return cls(_native.Scene.load(os.fspath(path)))

    @classmethod
    def from_toml(cls, text: str, source: str = "(in memory)") -> "Scene":
        """A scene from TOML text; ``source`` names it in errors and titles."""
        return cls(_native.Scene.from_toml(text, source))

    def set(self, key: str, value: Any) -> "Scene":
        """Sets ``key`` (dotted, e.g. ``"contact.p_pl"``) to ``value``, as
        ``--set key=value`` does; returns the scene."""
        self._native = self._native.with_setting(f"{key}={_setting_text(value)}")
        return self

    def __setitem__(self, key: str, value: Any) -> None:
        self.set(key, value)

    def __getitem__(self, key: str) -> Any:
        """The value of a dotted key, or a table as a dict."""
        return self._native.get(key)

    def copy(self) -> "Scene":
        """An independent copy."""
        return Scene(self._native.copy())

    def to_toml(self) -> str:
        """The scene as a scene file holds it."""
        return self._native.to_toml()

    @property
    def label(self) -> str:
        """The scene's name and overrides, as the figures' titles give them."""
        return self._native.label()

    @property
    def hash(self) -> str:
        """``sha256:…`` of what the scene computes (``scene_hash`` of ``summary.json``)."""
        return self._native.hash()

    def __repr__(self) -> str:
        return f"Scene({self.label!r})"


def experiments() -> Dict[str, str]:
    """The named experiments and what each is for, as ``dem2d list`` gives them."""
    return dict(_native.experiments())


def _columns(pairs: Iterable[Tuple[str, List[float]]]) -> Dict[str, np.ndarray]:
    columns = {}
    for name, values in pairs:
        dtype = np.int64 if name in _COUNTS else np.float64
        columns[name] = np.asarray(values, dtype=dtype)
    return columns


def _read_csv(
    path: Path, texts: Iterable[str] = (), whole: Iterable[str] = ()
) -> Dict[str, np.ndarray]:
    """A CSV file as a numpy array per column: the ``whole`` columns as int64, the ``texts``
    and any column that is not numbers as str, the others float64 (each parsed to the
    nearest double, so that a value written in shortest form comes back to the bit; an empty
    cell NaN)."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    texts, whole = set(texts), set(whole)
    columns: Dict[str, np.ndarray] = {}
    for k, name in enumerate(header):
        cells = [row[k] if k < len(row) else "" for row in rows]
        columns[name] = _parse_column(cells, name in texts, name in whole)
    return columns


def _parse_column(cells: List[str], text: bool, whole: bool) -> np.ndarray:
    if whole:
        return np.asarray([int(c) for c in cells], dtype=np.int64)
    if not text:
        try:
            return np.asarray([float(c) if c else math.nan for c in cells], dtype=np.float64)
        except ValueError:
            pass
    return np.asarray(cells, dtype=str)


def _to_pandas(columns: Dict[str, np.ndarray]):
    try:
        import pandas
    except ImportError as e:
        raise ImportError("to_pandas() needs pandas: pip install pandas") from e
    return pandas.DataFrame(columns)


class Frame(NamedTuple):
    """One VTK frame: its time (s) and its three files (``record.vtk_interval``)."""

    time: float
    elements: Path
    contacts: Path
    box: Path


class Run:
    """What a run gave.

    * ``timeseries``: a numpy array per column of ``timeseries.csv``, keyed by its name;
    * ``summary``: ``summary.json`` as a dict; ``stop_reason`` its reason
      (``"completed"``, ``"interrupted"``, ``"stopped: …"``, ``"unstable: …"``);
    * ``folder``: the run folder, or None for a run in memory;
    * ``pairs``: ``pairs.csv`` as arrays when the scene recorded pairs (``record.pairs``);
    * ``frames``: the VTK frames when it recorded them (``record.vtk_interval``), each a
      :class:`Frame` of its time and its elements', contacts' and box's files.
    """

    def __init__(
        self,
        timeseries: Dict[str, np.ndarray],
        summary: Dict[str, Any],
        folder: Optional[Path] = None,
    ) -> None:
        self.timeseries = timeseries
        self.summary = summary
        self.folder = folder

    @property
    def stop_reason(self) -> str:
        return self.summary["stop_reason"]

    @property
    def completed(self) -> bool:
        return self.stop_reason == "completed"

    @property
    def pairs(self) -> Optional[Dict[str, np.ndarray]]:
        if self.folder is None or not (self.folder / "pairs.csv").is_file():
            return None
        return _read_csv(self.folder / "pairs.csv", whole=("i", "j", "branch"))

    @property
    def frames(self) -> List[Frame]:
        if self.folder is None or not (self.folder / "run.pvd").is_file():
            return []
        tree = ElementTree.parse(self.folder / "run.pvd")
        parts: Dict[float, Dict[str, Path]] = {}
        for d in tree.iter("DataSet"):
            files = parts.setdefault(float(d.get("timestep")), {})
            files[d.get("part")] = self.folder / d.get("file")
        return [Frame(t, f["0"], f["1"], f["2"]) for t, f in parts.items()]

    def to_pandas(self):
        """The time series as a pandas DataFrame (needs pandas)."""
        return _to_pandas(self.timeseries)

    def __repr__(self) -> str:
        where = f", folder={str(self.folder)!r}" if self.folder else ""
        rows = len(next(iter(self.timeseries.values()), []))
        return f"Run({self.stop_reason!r}, {rows} rows{where})"


class Sweep:
    """What a sweep gave: ``table`` is ``sweep.csv`` (a numpy array per column, a row per
    run), ``trends`` is ``trends.json`` (the paper's trends with their statistics), ``folder``
    the sweep folder when it was kept."""

    def __init__(
        self,
        table: Dict[str, np.ndarray],
        trends: List[Dict[str, Any]],
        folder: Optional[Path] = None,
    ) -> None:
        self.table = table
        self.trends = trends
        self.folder = folder

    def runs(self) -> List[Run]:
        """Each run of a kept sweep folder, in the table's order."""
        if self.folder is None:
            raise ValueError("the sweep ran in a temporary folder: give sweep(..., out=...)")
        return [load(self.folder / f) for f in self.table["folder"] if f]

    def to_pandas(self):
        """The table as a pandas DataFrame (needs pandas)."""
        return _to_pandas(self.table)

    def __repr__(self) -> str:
        rows = len(next(iter(self.table.values()), []))
        return f"Sweep({rows} runs)"


def _sweep_table(text_or_path: Union[str, Path], from_text: bool) -> Dict[str, np.ndarray]:
    if from_text:
        import tempfile

        with tempfile.TemporaryDirectory() as dir:
            path = Path(dir) / "sweep.csv"
            path.write_text(text_or_path)
            return _sweep_table(path, False)
    path = Path(text_or_path)
    with open(path, newline="") as f:
        key = next(csv.reader(f))[0]
    # The swept key's values are the texts --set took ("inf", "4e9", "lattice").
    texts = (key, "stop_reason", "version", "commit", "scene_hash", "folder")
    return _read_csv(path, texts=texts, whole=("packing.seed",))


def run(
    scene: Scene,
    engine: Optional[str] = None,
    out: Optional[PathLike] = None,
    on_row: Optional[Callable[[Dict[str, float]], Optional[bool]]] = None,
    every: Optional[float] = None,
) -> Run:
    """Runs ``scene`` as ``dem2d run`` does.

    * ``engine``: ``"rapier"`` or ``"reference"`` (None: the scene's ``run.engine``);
    * ``out``: a run folder to write, as ``dem2d run --out`` writes it (None: in memory; a
      scene that records files, pairs or frames, needs one);
    * ``on_row(row)``: called at each recorded row with a dict keyed by the CSV columns;
      returning ``False`` stops the run cleanly (``stop_reason`` ``"stopped: on_row returned
      False"``), raising stops it and raises here;
    * ``every``: the time between recorded rows (s), ``run.record_interval``.

    The GIL is released while the run steps. Ctrl-C (SIGINT) stops the run cleanly, its
    files finished, and raises ``KeyboardInterrupt``. An unstable run returns with its
    ``stop_reason``, as ``dem2d run`` exits 3.
    """
    if every is not None:
        scene = scene.copy().set("run.record_interval", float(every))
    columns, summary, folder = _native.run(
        scene._native, engine, None if out is None else os.fspath(out), on_row
    )
    return Run(_columns(columns), json.loads(summary), None if folder is None else Path(folder))


def resume(
    path: PathLike,
    t_end: Optional[float] = None,
    threads: Optional[int] = None,
    checkpoint_interval: Optional[float] = None,
) -> Run:
    """Continues the run in folder ``path`` from its checkpoint, as ``dem2d resume`` does,
    to a new ``t_end`` if given; returns the whole run, read from the folder."""
    overrides = [
        f"run.{key}={_setting_text(value)}"
        for key, value in (
            ("t_end", t_end),
            ("threads", threads),
            ("checkpoint_interval", checkpoint_interval),
        )
        if value is not None
    ]
    _native.resume(os.fspath(path), overrides)
    return load(path)


def sweep(
    scene: Scene,
    key: Optional[str] = None,
    values: Iterable[Any] = (),
    seeds: Optional[int] = None,
    jobs: Optional[int] = None,
    out: Optional[PathLike] = None,
) -> Sweep:
    """Sweeps ``key`` over ``values``, on ``seeds`` packings each, as ``dem2d sweep`` does
    (the same code, ``jobs`` runs at a time, default the machine's cores): the table of
    ``sweep.csv`` and the trends of ``trends.json``. Without ``key``, the scene's own
    ``[sweep]`` table (``paper-fig1``'s: P_pl over five values). Into folder ``out`` if given
    (its run folders, tables and figures kept), else a temporary one."""
    texts = [_setting_text(v) for v in values]
    table, trends, folder = _native.sweep(
        scene._native, key, texts, seeds, jobs, None if out is None else os.fspath(out)
    )
    return Sweep(
        _sweep_table(table, True), json.loads(trends), None if folder is None else Path(folder)
    )


def load(path: PathLike) -> Union[Run, Sweep]:
    """A run folder (``timeseries.csv``, ``summary.json``) or a sweep folder (``sweep.csv``,
    ``trends.json``) read into the objects :func:`run` and :func:`sweep` return."""
    path = Path(path)
    if (path / "sweep.csv").is_file():
        trends = path / "trends.json"
        return Sweep(
            _sweep_table(path / "sweep.csv", False),
            json.loads(trends.read_text()) if trends.is_file() else [],
            path,
        )
    if (path / "timeseries.csv").is_file():
        summary = path / "summary.json"
        return Run(
            _read_csv(path / "timeseries.csv", whole=_COUNTS),
            json.loads(summary.read_text()) if summary.is_file() else {"stop_reason": "unknown"},
            path,
        )
    raise ValueError(f"{path}: holds neither a run (timeseries.csv) nor a sweep (sweep.csv)")

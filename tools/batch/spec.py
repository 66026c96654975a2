"""Batch spec: the YAML a user writes (configs/batch/default.yaml documents every key), validated
into a BatchSpec, and expanded into the jobs of a plan (one existing CLI call each).

Unknown keys, wrong types and impossible values are errors naming the file, line and key. Relative
paths in a spec are resolved against the spec file's folder, as in the simulator's scenarios.
"""

import dataclasses
import math
import os
import re
import shlex
from typing import Optional

import yaml

# Backends of vio_run, each with the arguments that select it (vio_run --backend): the sliding
# window (the config's default) and the MSCKF.
BACKENDS = {"window": [], "msckf": ["--backend", "msckf"]}
MODES = ("run", "init")
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_CONFIG = os.path.join(REPO, "configs", "euroc_mono.yaml")


class SpecError(Exception):
    """A spec problem, its message naming file, line and key."""


@dataclasses.dataclass
class Dataset:
    name: str                    # unique label: folder or trajectory/scenario file stem unless given
    label: str                   # runs.csv's `dataset`: the path as given (real) or the name (rendered)
    path: Optional[str] = None   # EuRoC ASL folder (absolute)
    scenario: Optional[str] = None
    trajectory: Optional[str] = None
    start_s: Optional[float] = None
    duration_s: Optional[float] = None
    td_ms: Optional[float] = None
    seeds: tuple = ()


@dataclasses.dataclass
class BatchSpec:
    file: str
    datasets: list
    shifts_ms: list
    repeats: int
    modes: list
    backends: list
    configs: list                # (as given, absolute path)
    start_every_s: float
    window_s: float
    max_seconds: float


KIND_NAMES = {int: "an integer", float: "a number", str: "a string", bool: "true or false"}


class _Reader:
    """Walks a composed YAML node tree so that every error can name its line."""

    def __init__(self, path):
        self.path = path

    def fail(self, node, message):
        line = node.start_mark.line + 1 if node is not None else 1
        raise SpecError(f"{self.path}:{line}: {message}")

    def mapping(self, node, where, known):
        if not isinstance(node, yaml.MappingNode):
            self.fail(node, f"{where} must be a mapping")
        out = {}
        for key_node, value_node in node.value:
            key = key_node.value
            if key not in known:
                self.fail(key_node, f"unknown key '{key}' in {where} (known: {', '.join(known)})")
            if key in out:
                self.fail(key_node, f"key '{key}' given twice in {where}")
            out[key] = value_node
        return out

    def sequence(self, node, where):
        if not isinstance(node, yaml.SequenceNode) or not node.value:
            self.fail(node, f"'{where}' must be a non-empty list")
        return node.value

    def scalar(self, node, where, kind):
        if not isinstance(node, yaml.ScalarNode):
            self.fail(node, f"'{where}' must be {KIND_NAMES[kind]}")
        value = yaml.constructor.SafeConstructor().construct_object(node)
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kind) or isinstance(value, bool) != (kind is bool):
            self.fail(node, f"'{where}' must be {KIND_NAMES[kind]}, got '{node.value}'")
        if kind is float and not math.isfinite(value):
            self.fail(node, f"'{where}' must be finite")
        return value

    def number(self, node, where, minimum=None, positive=False):
        value = self.scalar(node, where, float)
        if positive and not value > 0.0:
            self.fail(node, f"'{where}' must be > 0, got {value:g}")
        if minimum is not None and value < minimum:
            self.fail(node, f"'{where}' must be >= {minimum:g}, got {value:g}")
        return value

    def file(self, node, where, want_dir=False):
        value = self.scalar(node, where, str)
        path = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(self.path)), value))
        exists = os.path.isdir(path) if want_dir else os.path.isfile(path)
        # A real dataset folder that is missing or corrupt fails its own jobs, not the whole batch.
        if not exists and not want_dir:
            self.fail(node, f"'{where}': no such file {path}")
        return value, path

    def choices(self, node, where, allowed):
        values = [self.scalar(n, where, str) for n in self.sequence(node, where)]
        for n, v in zip(node.value, values):
            if v not in allowed:
                self.fail(n, f"'{where}': unknown value '{v}' (known: {', '.join(allowed)})")
        if len(set(values)) != len(values):
            self.fail(node, f"'{where}' lists a value twice")
        return values


DATASET_KEYS = ("path", "scenario", "name", "trajectory", "start_s", "duration_s", "td_ms", "seeds")
TOP_KEYS = ("datasets", "shifts_ms", "repeats", "modes", "backends", "configs", "init", "run")


def _stem(path):
    return os.path.splitext(os.path.basename(os.path.normpath(path)))[0]


def _dataset(reader, node, index):
    where = f"datasets[{index}]"
    keys = reader.mapping(node, where, DATASET_KEYS)
    if ("path" in keys) == ("scenario" in keys):
        reader.fail(node, f"{where} needs exactly one of 'path' (an EuRoC ASL folder) or 'scenario' (vio_sim)")
    name = reader.scalar(keys["name"], where + ".name", str) if "name" in keys else None
    if name is not None and not re.fullmatch(r"[A-Za-z0-9_.+-]+", name):
        reader.fail(keys["name"], f"{where}.name may hold only letters, digits and _.+-")
    if "path" in keys:
        for key in DATASET_KEYS[3:]:
            if key in keys:
                reader.fail(keys[key], f"{where}: '{key}' applies to a rendered dataset ('scenario') only")
        given, path = reader.file(keys["path"], where + ".path", want_dir=True)
        return Dataset(name=name or _stem(given), label=given, path=path)
    given, scenario = reader.file(keys["scenario"], where + ".scenario")
    d = Dataset(name=name or "", label="", scenario=scenario, seeds=(1,))
    if "trajectory" in keys:
        d.trajectory = reader.file(keys["trajectory"], where + ".trajectory")[1]
    if "start_s" in keys:
        d.start_s = reader.number(keys["start_s"], where + ".start_s", minimum=0.0)
    if "duration_s" in keys:
        d.duration_s = reader.number(keys["duration_s"], where + ".duration_s", positive=True)
    if "td_ms" in keys:
        d.td_ms = reader.number(keys["td_ms"], where + ".td_ms")
    if "seeds" in keys:
        seeds = [reader.scalar(n, where + ".seeds", int) for n in reader.sequence(keys["seeds"], where + ".seeds")]
        if any(s < 0 for s in seeds) or len(set(seeds)) != len(seeds):
            reader.fail(keys["seeds"], f"'{where}.seeds' must be distinct non-negative integers")
        d.seeds = tuple(seeds)
    d.name = d.name or _stem(d.trajectory or given)
    d.label = d.name
    return d


def _shifts(reader, node):
    if isinstance(node, yaml.MappingNode):
        keys = reader.mapping(node, "shifts_ms", ("from", "to", "step"))
        for k in ("from", "to", "step"):
            if k not in keys:
                reader.fail(node, f"shifts_ms range needs '{k}'")
        start, stop = reader.number(keys["from"], "shifts_ms.from"), reader.number(keys["to"], "shifts_ms.to")
        step = reader.number(keys["step"], "shifts_ms.step", positive=True)
        if stop < start:
            reader.fail(node, "shifts_ms: 'to' must be >= 'from'")
        count = int(math.floor((stop - start) / step + 1e-9)) + 1
        # Rounded so that -200 + 10 * 20 is 0, not 2.8e-14.
        shifts = [round(start + i * step, 9) for i in range(count)]
    else:
        shifts = [reader.number(n, "shifts_ms") for n in reader.sequence(node, "shifts_ms")]
    if len(set(shifts)) != len(shifts):
        reader.fail(node, "shifts_ms lists a shift twice")
    return shifts


def load_spec(path):
    """Reads and validates a spec file; raises SpecError."""
    reader = _Reader(path)
    try:
        with open(path, encoding="utf-8") as f:
            root = yaml.compose(f, Loader=yaml.SafeLoader)
    except OSError as error:
        raise SpecError(f"{path}: {error.strerror}") from None
    except yaml.YAMLError as error:
        raise SpecError(f"{path}: not valid YAML: {error}") from None
    if root is None:
        raise SpecError(f"{path}: empty spec; 'datasets' is required")
    keys = reader.mapping(root, "the spec", TOP_KEYS)
    if "datasets" not in keys:
        reader.fail(root, "'datasets' is required")
    datasets = [_dataset(reader, n, i) for i, n in enumerate(reader.sequence(keys["datasets"], "datasets"))]
    names = [d.name for d in datasets]
    for d, n in zip(datasets, keys["datasets"].value):
        if names.count(d.name) > 1:
            reader.fail(n, f"two datasets are named '{d.name}'; give one a 'name'")
    spec = BatchSpec(file=os.path.abspath(path), datasets=datasets,
                     shifts_ms=_shifts(reader, keys["shifts_ms"]) if "shifts_ms" in keys else [0.0],
                     repeats=1, modes=["run"], backends=["window"], configs=[], start_every_s=2.0,
                     window_s=10.0, max_seconds=0.0)
    if "repeats" in keys:
        spec.repeats = reader.scalar(keys["repeats"], "repeats", int)
        if spec.repeats < 1:
            reader.fail(keys["repeats"], "'repeats' must be >= 1")
    if "modes" in keys:
        spec.modes = reader.choices(keys["modes"], "modes", MODES)
    if "backends" in keys:
        spec.backends = reader.choices(keys["backends"], "backends", tuple(BACKENDS))
    if "configs" in keys:
        spec.configs = [reader.file(n, "configs") for n in reader.sequence(keys["configs"], "configs")]
        stems = [_stem(p) for _, p in spec.configs]
        if len(set(stems)) != len(stems):
            reader.fail(keys["configs"], "two configs share a file name; job folders are named after it")
    else:
        spec.configs = [(os.path.relpath(DEFAULT_CONFIG, REPO), DEFAULT_CONFIG)]
    if "init" in keys:
        init = reader.mapping(keys["init"], "init", ("start_every_s", "window_s"))
        if "start_every_s" in init:
            spec.start_every_s = reader.number(init["start_every_s"], "init.start_every_s", positive=True)
        if "window_s" in init:
            spec.window_s = reader.number(init["window_s"], "init.window_s", positive=True)
    if "run" in keys:
        run = reader.mapping(keys["run"], "run", ("max_seconds",))
        if "max_seconds" in run:
            spec.max_seconds = reader.number(run["max_seconds"], "run.max_seconds", minimum=0.0)
    return spec


def _shift_tag(shift_ms):
    return f"{shift_ms:+g}ms"


def make_plan(spec, out_dir, build_dir):
    """Every render and job of the spec, each with its command line (absolute paths)."""
    tools = os.path.join(build_dir, "tools")
    renders, instances = [], []
    for d in spec.datasets:
        if d.path is not None:
            instances.append((d, None, d.path, None))
            continue
        for seed in d.seeds:
            rid = f"{d.name}_s{seed}"
            seq_dir = os.path.join(out_dir, "sequences", rid)
            cmd = [os.path.join(tools, "sim", "vio_sim"), "--scenario", d.scenario, "--out", seq_dir,
                   "--seed", str(seed), "--logtostderr=1"]
            for flag, value in (("--trajectory", d.trajectory), ("--start_s", d.start_s),
                                ("--duration_s", d.duration_s), ("--td_ms", d.td_ms)):
                if value is not None:
                    cmd += [flag, f"{value:.17g}" if isinstance(value, float) else value]
            renders.append({"id": rid, "dataset": d.label, "seed": seed, "command": shlex.join(cmd)})
            instances.append((d, seed, seq_dir, rid))
    jobs = []
    for d, seed, data_dir, rid in instances:
        instance = d.name if seed is None else f"{d.name}_s{seed}"
        for config_given, config in spec.configs:
            for shift in spec.shifts_ms:
                for repeat in range(spec.repeats):
                    # Repeat r shifts by r more microseconds: the same problem, other rounding.
                    applied = shift + repeat * 1e-3
                    common = {"dataset": d.label, "seed": seed, "config": config_given, "shift_ms": shift,
                              "repeat": repeat, "applied_shift_ms": applied, "render": rid,
                              "dataset_dir": data_dir}
                    tail = f"{instance}/{_shift_tag(shift)}_r{repeat}"
                    stem = _stem(config)
                    for mode in spec.modes:
                        if mode == "run":
                            for backend in spec.backends:
                                jid = f"run/{backend}/{stem}/{tail}"
                                cmd = [os.path.join(tools, "run", "vio_run"), "--dataset", data_dir,
                                       "--out", os.path.join(out_dir, "jobs", jid, "out"), "--config", config,
                                       f"--time_shift_ms={applied:.17g}",
                                       # A batch runs jobs side by side (--cores); a decoding thread
                                       # per job would take more than the one core each job is given.
                                       "--prefetch_images=0"] + BACKENDS[backend]
                                if spec.max_seconds > 0:
                                    cmd.append(f"--max_seconds={spec.max_seconds:.17g}")
                                jobs.append(dict(common, id=jid, mode="run", backend=backend,
                                                 command=shlex.join(cmd)))
                        else:
                            jid = f"init/{stem}/{tail}"
                            cmd = [os.path.join(tools, "init_bench", "vio_init_bench"), "--dataset", data_dir,
                                   "--out", os.path.join(out_dir, "jobs", jid, "out"), "--config", config,
                                   f"--time_shifts_ms={applied:.17g}",
                                   f"--start_every_s={spec.start_every_s:.17g}",
                                   f"--window_s={spec.window_s:.17g}", "--logtostderr=1"]
                            # The initializer alone: no backend takes part.
                            jobs.append(dict(common, id=jid, mode="init", backend="",
                                             command=shlex.join(cmd)))
    return {"spec": spec.file, "out": out_dir, "shifts_ms": spec.shifts_ms, "renders": renders, "jobs": jobs}

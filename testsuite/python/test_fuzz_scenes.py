"""Property-based fuzzing of the scene reader (python3-hypothesis): the sample scenes mutated
(lines dropped, doubled or cut, values replaced by numbers, NaN, inf, huge and negative ones,
strings, booleans, arrays and tables, keys misspelt, garbage inserted) and random scenes drawn
from the schema's own keys. Each is read (``runner.load``), its derived numbers computed
(``runner.report``) and, when its lattice is small, built (``runner.prepare``, what ``check``
and ``run`` do before the first step). Each either succeeds or raises ValueError, RuntimeError
or OSError (a file the scene names) with a message; never another exception, a crash or a hang.

About 25 s in the default suite; CORTEXFLOW_FULL_VALIDATION=1 runs 10 times more examples.
Examples are derandomized (the same every run); CORTEXFLOW_FUZZ_RANDOM=1 draws new ones."""

import math
import pathlib
import tempfile
import tomllib
import warnings

import pytest

from cortexflow.scenes import runner, schema

hypothesis = pytest.importorskip("hypothesis")
import fuzzing  # noqa: E402  (testsuite/python/fuzzing.py)
from fuzzing import Hang, fuzz_settings  # noqa: E402
from hypothesis import given, strategies as st  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
SAMPLES = {p.name: p.read_text() for p in sorted((ROOT / "samples" / "scenes").glob("*.toml"))}
SECONDS_PER_EXAMPLE = 20.0
# Scenes whose lattice is larger are read and judged but not built (the build allocates it).
LARGEST_BUILT_LATTICE = 200_000
ALLOWED = (ValueError, RuntimeError, OSError)


def time_limit(seconds=SECONDS_PER_EXAMPLE):
    return fuzzing.time_limit(seconds)


def small_enough(scene):
    fluid = scene["fluid"]
    if fluid is None:
        return True
    nodes = 1.0
    for length in scene["box"]["size"]:
        nodes *= max(length / fluid["agrid"], 1.0)
    return nodes <= LARGEST_BUILT_LATTICE and all(
        spec["mesh"].get("subdivisions", 0) <= 4 and spec["mesh"].get("resolution", 0) <= 64
        for spec in scene["cells"])


def exercise(text):
    """What check does with a scene text; returns the exception raised, if any (an allowed one)."""
    with tempfile.TemporaryDirectory() as folder, time_limit(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        path = pathlib.Path(folder) / "scene.toml"
        path.write_text(text)
        try:
            scene, units, _ = runner.load(path)
            runner.report(scene, units, folder)
            if small_enough(scene):
                system, _, _ = runner.prepare(scene, folder)
                runner.report(scene, units, folder, system)
        except ALLOWED as error:
            assert str(error).strip(), f"{type(error).__name__} without a message for:\n{text}"
            return error
        except Hang:
            raise
        except BaseException as error:  # noqa: BLE001 - any other type is the finding
            raise AssertionError(f"{type(error).__name__}: {error}\nfor the scene:\n{text}") from error
    return None


def toml_value(value):
    """A Python value as TOML (the values the fuzzer draws)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(value)


numbers = st.one_of(st.integers(-10**6, 10**6), st.integers(-2**70, 2**70),
                    st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0, 1, -1, 0.5, 1e-300, 1e300, 2.5, 1e9]))
strings = st.one_of(st.text(max_size=12), st.sampled_from(
    ["1 um", "5 uN/m", "1.2 mPa s", "3 parsec", "nan m", "module:function", "x.npy", "x.off", "", "1e400 um",
     "trt", "mrt", "single", "2-point", "x-", "juelicher", "icosphere", "file"]))
scalars = st.one_of(numbers, strings, st.booleans())
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4),
    st.dictionaries(st.sampled_from(["type", "radius", "peak", "width", "a", "path", "x"]), inner, max_size=3)),
    max_leaves=6)


@st.composite
def mutated_samples(draw):
    name = draw(st.sampled_from(sorted(SAMPLES)))
    lines = SAMPLES[name].splitlines()
    for _ in range(draw(st.integers(1, 3))):
        if not lines:
            break
        k = draw(st.integers(0, len(lines) - 1))
        action = draw(st.sampled_from(["value", "value", "value", "drop", "double", "key", "cut", "garbage"]))
        line = lines[k]
        if action == "value" and "=" in line and not line.lstrip().startswith("#"):
            key = line.split("=", 1)[0]
            lines[k] = f"{key}= {toml_value(draw(values))}"
        elif action == "drop":
            del lines[k]
        elif action == "double":
            lines.insert(k, line)
        elif action == "key" and "=" in line:
            key, rest = line.split("=", 1)
            lines[k] = key.rstrip() + draw(st.sampled_from(["s", "_", "x"])) + " =" + rest
        elif action == "cut":
            lines[k] = line[:draw(st.integers(0, max(len(line) - 1, 0)))]
        elif action == "garbage":
            lines.insert(k, draw(st.text(max_size=20)))
    return "\n".join(lines) + "\n"


def schema_tables():
    """(table path, Table) of every table of the schema, for drawing scenes from its keys."""
    found = []

    def walk(prefix, table):
        for key, sub in table.tables.items():
            path = f"{prefix}.{key}" if prefix else key
            found.append((path, sub))
            walk(path, sub)

    walk("", schema.SCHEMA)
    return found


TABLES = schema_tables()


@st.composite
def schema_scenes(draw):
    """A scene from the schema's keys with values of any kind: mostly the right kinds (so that
    deeper validations are reached), sometimes anything."""
    sections = {"box": {"size": [draw(st.integers(1, 16)) for _ in range(3)]}, "run": {"steps": draw(st.integers(0, 5))}}
    for path, table in draw(st.lists(st.sampled_from(TABLES), max_size=4)):
        entry = {}
        fields = dict(table.fields)
        if table.kinds:
            kind = draw(st.sampled_from(sorted(table.kinds)))
            entry["type"] = kind
            fields.update(table.kinds[kind][1])
        for key in draw(st.lists(st.sampled_from(sorted(fields) or ["x"]), max_size=4, unique=True)):
            field = fields.get(key)
            kind = field.kind if field is not None else None
            plausible = {"int": st.integers(-3, 40), "bool": st.booleans(),
                         "quantity": st.floats(-2.0, 30.0), "vector": st.lists(st.floats(-2.0, 20.0), min_size=3,
                                                                                 max_size=3),
                         "bools": st.lists(st.booleans(), min_size=3, max_size=3),
                         "string": st.sampled_from(list(field.choices) if field is not None and field.choices
                                                   else ["a", "x.npy", "m:f"]),
                         "list": st.lists(st.sampled_from(list(field.choices) if field is not None and field.choices
                                                          else ["m:f"]), max_size=2)}.get(kind, values)
            entry[key] = draw(st.one_of(plausible, plausible, values))
        sections.setdefault(path, [] if table.many else {})
        if table.many:
            sections[path].append(entry)
        elif isinstance(sections[path], dict):
            sections[path].update(entry)
    lines = []
    for path, content in sections.items():
        if isinstance(content, list):
            for entry in content:
                lines.append(f"[[{path}]]")
                lines += [f"{k} = {toml_value(v)}" for k, v in entry.items()]
        else:
            lines.append(f"[{path}]")
            lines += [f"{k} = {toml_value(v)}" for k, v in content.items()]
    return "\n".join(lines) + "\n"


@fuzz_settings(120)
@given(mutated_samples())
def test_mutated_sample_scenes_fail_only_with_clear_errors(text):
    exercise(text)


@fuzz_settings(150)
@given(schema_scenes())
def test_scenes_drawn_from_the_schema_fail_only_with_clear_errors(text):
    try:
        tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        hypothesis.assume(False)  # the drawing made a table twice; not a scene
    exercise(text)


@fuzz_settings(60)
@given(st.binary(max_size=200) | st.text(max_size=200))
def test_random_bytes_are_refused_as_a_scene(data):
    with tempfile.TemporaryDirectory() as folder, time_limit():
        path = pathlib.Path(folder) / "scene.toml"
        path.write_bytes(data if isinstance(data, bytes) else data.encode("utf-8", "surrogatepass"))
        try:
            runner.load(path)
        except ALLOWED as error:
            assert str(path) in str(error), error
        except BaseException as error:  # noqa: BLE001 - any other type is the finding
            raise AssertionError(f"{type(error).__name__}: {error} for {data!r}") from error


def test_the_fuzzer_reaches_deep_validations():
    # The drawing is not vacuous: mutated samples that are still valid scenes get built, and
    # errors from the build itself (not only the reader) are among the outcomes.
    assert exercise(SAMPLES["capsule_in_shear.toml"]) is None
    error = exercise(SAMPLES["capsule_in_shear.toml"].replace("radius = 6.0", "radius = 40.0"))
    assert isinstance(error, ValueError) and "cells.add" in str(error)

"""Fuzz of robot files: mutations of the shipped robots (keys dropped, values replaced by other
types and by extremes, aliases, alias bombs, recursive structures, tags, cut or garbled text)
given to ``wrenchset check``.

Each file is either accepted (exit 0, the summary and ``FILE: ok`` on stdout, nothing on stderr)
or refused (exit 2, nothing on stdout, every stderr line naming the file and of bounded length):
never a traceback, never more than :data:`SECONDS` seconds nor :data:`MEGABYTES` MB for one file.

The run is derandomized (the same examples every run) and bounded (:data:`EXAMPLES` examples,
each stopped after :data:`SECONDS`), so that it takes well under a minute; it runs with the rest
of the suite.
"""

from __future__ import annotations

import copy
import io
import resource
import tempfile
import time
import tracemalloc
from contextlib import redirect_stderr, redirect_stdout
from datetime import timedelta
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from timeouts import time_limit
from wrenchset._validate import MAX_PROBLEMS
from wrenchset.cli import main
from wrenchset.exchange import robot_file

CONFIGS = sorted((Path(__file__).resolve().parents[1] / "configs").glob("*.yaml"))
SHIPPED = {p.stem: robot_file.load_robot_data(p)[0] for p in CONFIGS}

#: Examples run, seconds and megabytes allowed for one file, longest stderr line after the file name.
EXAMPLES = 500
SECONDS = 10.0
MEGABYTES = 500
LINE_LIMIT = 300


# --------------------------------------------------------------------------- mutations
def _paths(data: Any) -> list[tuple]:
    """Every key path in ``data`` (not the root), parents before children; a list or mapping held in
    several places (an alias, a bomb, a loop) is entered once.
    """
    out: list[tuple] = []
    seen: set[int] = set()
    stack: list[tuple[Any, tuple]] = [(data, ())]
    while stack:
        value, prefix = stack.pop()
        if not isinstance(value, (dict, list)) or id(value) in seen:
            continue
        seen.add(id(value))
        items = list(value.items()) if isinstance(value, dict) else list(enumerate(value))
        for key, child in reversed(items):
            out.append(prefix + (key,))
            stack.append((child, prefix + (key,)))
    return out


def _get(data: Any, path: tuple) -> Any:
    for key in path:
        data = data[key]
    return data


def _bomb(levels: int) -> list:
    """``9 ** levels`` strings once aliases are expanded; a few lines once dumped."""
    value: list = ["lol"] * 9
    for _ in range(levels - 1):
        value = [value] * 9
    return value


def _recursive() -> list:
    value: list = [1.0]
    value.append(value)
    return value


SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(), st.floats(),
    st.text(max_size=20),
    st.sampled_from(["", "spatial", "point", "planar", "1e3", "0x1F", "0o17", "1_000", "1:30", "2001-02-03",
                     "2001-13-45", ".inf", "-.nan", "~", "yes", "off", "<<", "&a", "*a", "!!python/name:os.system"]),
)
VALUES = st.recursive(SCALARS, lambda kids: st.lists(kids, max_size=6) | st.dictionaries(st.text(max_size=8), kids,
                                                                                          max_size=4),
                      max_leaves=12)
EXTREMES = st.sampled_from([
    0, -0.0, -1, 5e-324, 1e-308, 1e308, -1e308, 2**63, -(2**63) - 1, 10**400, -(10**999), float("inf"),
    float("-inf"), float("nan"), "x" * 100_000, [0.0] * 20_000, [[1.0, 2.0, 3.0]] * 3000, {}, [], [[[[[]]]]],
    {f"k{i}": i for i in range(2000)},
]).map(copy.deepcopy)  # a fresh object each time: a later mutation may edit it
KINDS = ["drop", "replace", "extreme", "alias", "bomb", "recursive"]
TEXT_KINDS = ["none", "none", "tag", "tag", "cut", "garble", "deep", "duplicate"]


@st.composite
def robot_files(draw) -> str:
    """The text of a mutated shipped robot file."""
    data = copy.deepcopy(SHIPPED[draw(st.sampled_from(sorted(SHIPPED)))])
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(data)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent, key = _get(data, path[:-1]), path[-1]
        kind = draw(st.sampled_from(KINDS))
        if kind == "drop":
            del parent[key]
        elif kind == "replace":
            parent[key] = draw(VALUES)
        elif kind == "extreme":
            parent[key] = draw(EXTREMES)
        elif kind == "alias":  # the same object in two places: dumped as an anchor and an alias
            parent[key] = _get(data, draw(st.sampled_from(paths)))
        elif kind == "bomb":
            parent[key] = _bomb(draw(st.integers(2, 9)))
        else:
            parent[key] = _recursive()
    try:
        text = yaml.safe_dump(data, sort_keys=False, width=1000)
    except RecursionError:  # an alias mutation that put a value inside itself: dump it by hand
        text = "name: x\nloop: &l [1, *l]\n"
    kind = draw(st.sampled_from(TEXT_KINDS))
    lines = text.splitlines(keepends=True)
    at = draw(st.integers(0, max(len(lines) - 1, 0)))
    if kind == "tag":
        tag = draw(st.sampled_from(["!!python/object/apply:os.system ['true'] ", "!!python/name:os.system ",
                                    "!local ", "!!binary ", "!!float ", "!!int ", "!!bool ", "!!str ", "!!map ",
                                    "!!set "]))
        keyed = [i for i, line in enumerate(lines) if ": " in line] or [at]
        at = draw(st.sampled_from(keyed))
        lines[at] = lines[at].replace(": ", ": " + tag, 1)
    elif kind == "cut":
        return text[: draw(st.integers(0, len(text)))]
    elif kind == "garble":
        pos = draw(st.integers(0, len(text)))
        junk = draw(st.text(alphabet="[]{}:,&*!|>'\"\t%@`#-? \n\\\x00\x85\ufeff", min_size=1, max_size=4))
        return text[:pos] + junk + text[pos:]
    elif kind == "deep":
        depth = draw(st.sampled_from([63, 64, 65, 999, 1001, 5000]))
        lines.append("x: " + "[" * depth + "]" * depth + "\n")
    elif kind == "duplicate":
        lines.insert(at + 1, lines[at])
    return "".join(lines)


# --------------------------------------------------------------------------- running
def _check(path: Path) -> tuple[int, str, str, float, float]:
    """Exit status, stdout, stderr, seconds and peak megabytes (Python allocations) of ``wrenchset check``."""
    out, err = io.StringIO(), io.StringIO()
    tracemalloc.start()
    tracemalloc.reset_peak()
    start = time.perf_counter()
    try:
        with time_limit(SECONDS, "wrenchset check"), redirect_stdout(out), redirect_stderr(err):
            code = main(["check", str(path)])
        peak = tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()
    return code, out.getvalue(), err.getvalue(), time.perf_counter() - start, peak


def _max_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # kB on Linux


def _assert_accepted_or_refused(path: Path, code: int, out: str, err: str) -> None:
    if code == 0:
        assert err == "" and out.startswith("robot ") and out.endswith(f"{path}: ok\n"), (out[-300:], err[-300:])
        return
    assert code == 2, (code, err[-2000:])
    assert out == "" and "Traceback" not in err
    lines = err.splitlines()
    assert lines and err.endswith("\n")
    assert lines[0].startswith(f"wrenchset: error: {path}: "), lines[0][:400]
    assert all(line.startswith(f"  {path}: ") for line in lines[1:]), err[:2000]
    assert len(lines) <= MAX_PROBLEMS + 1
    longest = max(len(line) for line in lines) - len(f"wrenchset: error: {path}: ")
    assert longest <= LINE_LIMIT, max(lines, key=len)[:400]


_DIR = tempfile.TemporaryDirectory(prefix="wrenchset-fuzz-")


@settings(derandomize=True, database=None, max_examples=EXAMPLES, deadline=timedelta(seconds=SECONDS),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.large_base_example])
@given(text=robot_files())
def test_check_accepts_or_refuses_every_mutated_file_in_one_line_per_problem(text):
    path = Path(_DIR.name) / "robot.yaml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    rss = _max_rss_mb()
    code, out, err, seconds, peak = _check(path)
    _assert_accepted_or_refused(path, code, out, err)
    assert seconds < SECONDS and peak < MEGABYTES, (seconds, peak)
    assert _max_rss_mb() - rss < MEGABYTES


def test_the_mutations_reach_both_outcomes_and_every_kind_of_refusal():
    """The strategy is not vacuous: over a fixed sample it gives accepted files, and refusals by the
    reader (syntax, tags, aliases, recursion, depth) and by the schema (each kind about 10 times or
    more in this sample).
    """
    seen: dict[str, int] = {}

    @settings(derandomize=True, database=None, max_examples=300, deadline=None,
              suppress_health_check=list(HealthCheck))
    @given(text=robot_files())
    def sample(text):
        path = Path(_DIR.name) / "sample.yaml"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        code, out, err, _, _ = _check(path)
        if code == 0:
            seen["ok"] = seen.get("ok", 0) + 1
        for marker in ("not valid YAML", "the tag", "aliases expand", "recursive structure", "nested deeper",
                       "exceeded maximum nesting", "unknown key", "missing key", "expected", "duplicate key"):
            if marker in err:
                seen[marker] = seen.get(marker, 0) + 1

    sample()
    assert seen.get("ok", 0) > 0
    assert seen.get("not valid YAML", 0) > 0 and seen.get("the tag", 0) > 0
    assert seen.get("aliases expand", 0) > 0 and seen.get("recursive structure", 0) > 0
    assert seen.get("nested deeper", 0) + seen.get("exceeded maximum nesting", 0) > 0
    assert seen.get("missing key", 0) > 0 and seen.get("expected", 0) > 0

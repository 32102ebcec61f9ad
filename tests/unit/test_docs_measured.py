"""Every timing and size the docs quote comes from docs/measurements.json (scripts/bench_docs.py): it is a marked
span ``<!-- measured:KEY -->TEXT<!-- /measured -->`` whose TEXT is that value's, never a hand-copied number."""
from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _bench_docs():
    spec = importlib.util.spec_from_file_location("bench_docs", ROOT / "scripts" / "bench_docs.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


BENCH = _bench_docs()
DATA = json.loads((ROOT / "docs" / "measurements.json").read_text())
DOC_FILES = BENCH.doc_files(ROOT)

# What a timing or a size looks like in prose (outside the spans none may appear): data sizes, durations in
# minutes or hours, CPU seconds, seconds or milliseconds of a machine ("... s wall", "... s on 2 cores", "ms per"),
# and the words for them.
UNMARKED = [
    re.compile(r"\b\d[\d.,]*\s?(kB|MB|GB|TB|KiB|MiB|GiB)\b"),
    re.compile(r"\b\d[\d.]*(\s?-\s?\d[\d.]*)?\s?(min|minutes?|h|hours?)\b"),
    re.compile(r"\bCPU[- ]s\b"),
    re.compile(r"\b\d[\d.]*\s?s\b[^.;\n]{0,12}\b(wall|on \d|on this|on a)\b"),
    re.compile(r"\b\d[\d.]*(\s?-\s?\d[\d.]*)?\s?ms\b"),
    re.compile(r"\b(a|one)[- ]minute\b|\bunder a minute\b|\bseconds? on\b", re.I),
]
TARGET = re.compile(r"\bin at most \d+ minutes\b")  # a target the measurement is held against, not a measurement


def test_the_measurements_name_their_machine():
    m = DATA["machine"]
    assert m["cpu_model"] and m["cores"] >= 1 and m["versions"]["numpy"]
    assert "found" in m["numpy_simd"] and DATA["date"] and len(DATA["load_before"]) == 3


def test_measurements_md_is_rendered_from_the_json():
    assert (ROOT / "docs" / "measurements.md").read_text() == BENCH.render_md(DATA)
    assert DATA["values"] == json.loads(json.dumps(BENCH.values(DATA)))


@pytest.mark.parametrize("path", DOC_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_marked_span_matches_the_json(path):
    for m in BENCH.SPAN.finditer(path.read_text()):
        key = m.group("key")
        assert key in DATA["values"], f"{path.name} marks {key!r}, not in docs/measurements.json"
        assert m.group("text") == DATA["values"][key]["text"], (
            f"{path.name}: span {key!r} says {m.group('text')!r}, the measurement {DATA['values'][key]['text']!r}; "
            "run `python scripts/bench_docs.py --render`")


@pytest.mark.parametrize("path", DOC_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_hand_copied_timing_or_size(path):
    text = TARGET.sub("", BENCH.SPAN.sub("", path.read_text()))
    found = []
    for n, line in enumerate(text.splitlines(), 1):
        found += [f"line {n}: {m.group(0)!r}" for rx in UNMARKED for m in rx.finditer(line)]
    assert not found, (f"{path.relative_to(ROOT)} quotes timings or sizes by hand (mark them "
                       f"<!-- measured:KEY -->...<!-- /measured --> from docs/measurements.json): {found}")


def test_the_guard_catches_the_numbers_it_replaced():
    for text in ("75 shards, 147 MB;", "2 min 5 s on 2 cores", "(124.8 s; 239 CPU-s", "~4-5 min on 2 cores",
                 "builds in under a minute", "143.7 s on 2 cores", "0.2-0.4 ms per window"):
        assert any(rx.search(text) for rx in UNMARKED), text
    for text in ("runs of 1 s at 20 kHz", "the 0.2 s warm-up", "`--max-duration` (600 s)", "2.5 mm crack"):
        assert not any(rx.search(text) for rx in UNMARKED), text
